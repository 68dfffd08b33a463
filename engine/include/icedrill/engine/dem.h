// The DEM core: particles in a cylindrical bucket with a floor, an optional rigid triangle-
// mesh drill, Hertz–Mindlin contacts found through linked cells and a half Verlet list with
// a skin, velocity-Verlet integration, OpenMP that gives the same bits for the same thread
// count, and the per-contact integrals (∫a dt, dissipated energy by channel) that the heat
// side needs, accumulated inside the one contact loop.
#pragma once

#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <span>
#include <utility>
#include <vector>

#include "icedrill/engine/drill_motion.h"
#include "icedrill/engine/material.h"
#include "icedrill/engine/particles.h"
#include "icedrill/engine/thermal_coupling.h"
#include "icedrill/engine/triangle_mesh.h"

namespace icedrill::engine {

struct DemSettings {
  double dt = 1e-6;              // s
  double skin = 0.0005;          // Verlet skin [m]; rebuild when a particle moved skin/2
  double gravity = 1.62;         // m/s², along −z
  int reorder_every = 25;        // re-order along a Morton curve every N list rebuilds (0: never)
  int threads = 1;               // OpenMP threads (results are identical for a fixed count)
  bool accumulate_heat = false;  // keep ∫a dt and dissipated energy per contact
  // With accumulate_heat: also the power dissipated at particle–particle contacts by channel
  // (what frictional heating needs); off, those contacts keep ∫a dt alone (conduction).
  bool accumulate_power = true;
  // Rolling resistance at drill contacts acts on the particle's spin relative to the turning
  // drill (true, physical) or on the particle's own spin (false: LIGGGHTS 3.8's moving-mesh
  // convention, for peer comparison).
  bool drill_rolling_relative = true;
};

struct ContainerSettings {
  bool cylinder = true;
  double radius = 0.0225;  // inner radius of the bucket, axis through (0, 0) [m]
  bool floor = true;
  double floor_z = 0.0;
};

struct DrillSettings {
  bool enabled = false;
  TriangleMesh mesh;  // body frame: axis z, bit's lowest point at z = 0
  double axis_x = 0.0, axis_y = 0.0;
  DrillMotion motion;
  int elements = 30;
  double element_length = 0.005;
  double outer_radius = 0.0125, shaft_radius = 0.0075;
  double length = 0.150;
};

// Sums over the current step (forces on the drill are the particles' reaction).
struct StepTotals {
  double drill_force_z = 0.0;        // upward force of the particles on the drill [N]
  double drill_torque = 0.0;         // torque the drill applies to the particles about its axis,
                                     // in the sense of its rotation (the drive torque) [N·m]
  double drill_couple_torque = 0.0;  // the part of drill_torque from rolling couples [N·m]
  double drill_power = 0.0;          // Σ F·v at the drill's contacts (drive power) [W]
  std::int64_t pair_contacts = 0, drill_contacts = 0, wall_contacts = 0;
  double dissipated_power = 0.0;  // all channels, all contacts [W] (only with heat on)

  StepTotals& operator+=(const StepTotals& o) {
    drill_force_z += o.drill_force_z;
    drill_torque += o.drill_torque;
    drill_couple_torque += o.drill_couple_torque;
    drill_power += o.drill_power;
    pair_contacts += o.pair_contacts;
    drill_contacts += o.drill_contacts;
    wall_contacts += o.wall_contacts;
    dissipated_power += o.dissipated_power;
    return *this;
  }
};

// The mechanically frozen far field: farther than `radius` from the drill axis, or below
// `z_limit`. The one rule for the initial freeze (far_field_mask) and for thawing (Dem::thaw).
inline bool in_far_field(double x, double y, double z, double z_limit, double radius) {
  return std::hypot(x, y) > radius || z < z_limit;
}

class Dem {
 public:
  static constexpr int kMeshSlots = 4;  // drill contacts kept per particle

  Dem(Particles particles, const Material& soil, const Material& drill_material,
      DampingModel damping, DemSettings settings, ContainerSettings container, DrillSettings drill);

  // Advances one step of dt. With `defer_kick` the step's closing half kick is left to the
  // next step(), whose first pass applies it just before its own half kick: the same
  // operations in the same order, so the trajectory is bit-identical, one pass over the
  // particles fewer. Only for a step after which nothing reads or changes the particles before
  // the next step() (totals() and step_count() are complete; particles() asserts that none is
  // left, the methods that change the particles complete it first).
  void step(bool defer_kick = false);
  void run(std::int64_t steps) {
    for (std::int64_t k = 0; k < steps; ++k) step(k + 1 < steps);
  }
  bool kick_pending() const { return kick_pending_; }
  // Applies a deferred closing half kick (none left: nothing to do).
  void complete_kick();

  const Particles& particles() const {
    assert(!kick_pending_);
    return p_;
  }
  Particles& mutable_particles() {
    complete_kick();
    return p_;
  }
  double time() const { return static_cast<double>(step_) * s_.dt; }
  std::int64_t step_count() const { return step_; }
  const StepTotals& totals() const { return totals_; }
  DrillState drill_state() const;
  DrillView drill_view() const;
  const DemSettings& settings() const { return s_; }
  const ContainerSettings& container() const { return c_; }
  const DrillSettings& drill() const { return d_; }
  std::int64_t rebuilds() const { return rebuilds_; }
  double work() const { return work_; }  // ∫ drill power dt since t = 0 [J]
  const PairConstants& soil_pair() const { return pp_; }
  const PairConstants& drill_pair() const { return pd_; }
  void set_gravity(double g) {
    complete_kick();
    s_.gravity = g;
  }
  // Restarts the clock and the work integral at t = 0 (a settled bed becomes a run's start).
  void reset_clock() {
    step_ = 0;
    work_ = 0.0;
  }
  // Stops every particle and forgets all contact history (tangential springs), then
  // recomputes the forces: a settled bed as a peer code reads it from a data file.
  void reset_at_rest();
  // Freezes (1) or frees (0) particles; the neighbour list is rebuilt.
  void set_frozen(std::span<const std::uint8_t> frozen);
  // Frees the frozen particles that are outside the far field for these limits
  // (in_far_field: within `radius` of the z axis and at or above `z_min`), at rest, with no
  // tangential history among themselves; re-orders and rebuilds when any is freed. Their
  // force until the next step is zero (a frozen particle is at rest in a settled bed).
  // Returns how many were freed.
  std::size_t thaw(double z_min, double radius);

  // Removes the flagged particles (one flag per particle, in the current order) with every
  // contact history that names them; the others keep theirs, their order and, renumbered
  // 0..size−1 in the same order, their ids; the forces are computed again. The permute
  // listener is told (new_to_old shorter than the old size). Returns how many went.
  std::size_t remove(std::span<const std::uint8_t> drop);

  // Hands over, and clears, everything accumulated for the heat side since the last call.
  void take_thermal(ThermalStepInput& out);
  // Called with new_to_old whenever particles are re-ordered.
  void set_permute_listener(std::function<void(std::span<const std::int32_t>)> f) {
    on_permute_ = std::move(f);
  }

  // Exact state for checkpoint/restart (continues bit-identically for the same threads).
  void save(std::ostream& out) const;
  void load(std::istream& in);

 private:
  void init_grid();
  void build_lists();
  void precompute_pairs();
  // Sets nb_live_ from the tangential histories (after a build, a load or a restore).
  void flag_live_histories();
  void reorder();
  // Re-orders to new_to_old (new index k is old new_to_old[k]); old indices it does not list
  // are dropped, with their histories. Rebuilds the lists.
  void apply_order(std::span<const std::int32_t> new_to_old);
  void compute_forces(bool book_heat = false);
  template <bool kHeat>
  void pair_forces();
  template <bool kHeat>
  void body_pass(int phase);
  void body_totals();
  void count_active();
  // The free particles thread t owns in the per-particle loops (kick, drift, the pair loop's
  // force reduction, the drill and wall contacts): [na t / T, na (t + 1) / T).
  std::pair<std::size_t, std::size_t> owned_range(int t) const {
    const std::size_t T = static_cast<std::size_t>(s_.threads), u = static_cast<std::size_t>(t);
    return {na_ * u / T, na_ * (u + 1) / T};
  }
  // The drill takes part in the contacts (enabled, with a mesh).
  bool drill_active() const { return d_.enabled && !d_.mesh.triangles.empty(); }
  void find_body_candidates();
  // The lowest z a drill candidate's top may reach (find_body_candidates) for this step.
  double drill_reach_floor() const;
  void find_static_contacts();

  struct StaticPair {
    std::int32_t i, j;
    double a;  // contact radius [m]
  };
  struct StaticWall {
    std::int32_t i, wall;
    double a;
  };

  Particles p_;
  Material soil_, drill_mat_;
  PairConstants pp_, pd_;  // soil–soil, soil–drill (the container is steel-like: drill's)
  DemSettings s_;
  ContainerSettings c_;
  DrillSettings d_;
  MeshGrid grid_;
  // Per drill triangle (body frame): unit normal and offset, n·x − offset = signed distance
  // of x from the triangle's plane; a zero normal (degenerate triangle) never rejects.
  std::vector<double> tri_plane_;  // 4 per triangle
  std::int64_t step_ = 0, rebuilds_ = 0;
  bool kick_pending_ = false;  // the last step's closing half kick not yet applied (step())
  // Particles [0, na_) are free; frozen ones are kept at the end by reorder() (na_ = size
  // when they are not, e.g. none is frozen).
  std::size_t na_ = 0;
  bool packed_frozen_ = false;  // pos_/vel_ hold the frozen suffix since the last build
  bool packed_active_ = false;  // pos_/vel_ hold the free prefix (set by the drift in step())
  std::vector<std::int32_t> body_cand_;  // free particles near a wall or the drill
  double cand_floor_z_ = 0.0;            // drill_reach_floor() when body_cand_ was selected
  // What body_pass's phase 0 leaves per candidate for phase 1: the wall and drill forces and
  // torques (6), and with heat the contacts to book (at most 2 walls + kMeshSlots).
  struct BodyDeferred {
    double nx, ny, nz, delta, vrx, vry, vrz, wrx, wry, wrz;
    double shear[3];
    double* heat;  // the drill contact's heat sums, or null for a wall
  };
  static constexpr std::size_t kBodyChunk = 32;
  static constexpr std::size_t kBodyDeferSlots = 2 + kMeshSlots;
  std::vector<double> body_f_;
  std::vector<std::uint8_t> body_nd_;
  std::vector<BodyDeferred> body_def_;
  std::vector<StaticPair> static_pairs_;  // frozen–frozen contacts (heat side only)
  std::vector<StaticWall> static_walls_;  // frozen–container contacts (heat side only)
  double work_ = 0.0;
  StepTotals totals_;

  // Half neighbour list (j > i, sorted), with per-entry tangential history and heat sums.
  std::vector<std::int32_t> nb_start_, nb_j_;
  std::vector<double> nb_shear_;  // 3 per entry
  // kYes where an entry may hold a nonzero tangential history: an entry that stops touching
  // has its history cleared when flagged, without reading the history itself. (A scoped enum,
  // not a char type, so that storing a flag does not alias every other array for the
  // compiler.)
  enum class Live : std::uint8_t { kNo = 0, kYes = 1 };
  std::vector<Live> nb_live_;
  std::vector<double> nb_reff_, nb_sqm_;  // R* and sqrt(m*) per entry
  std::vector<std::int32_t> nb_i_;        // the entry's row (particle i)
  // Heat sums per entry (heat side only): ∫a dt, one per entry, apart from the four power
  // channels (sliding, n-damp, t-damp, rolling; 4 per entry), so that conduction alone
  // streams 8 bytes a touching entry instead of 40.
  std::vector<double> nb_adt_, nb_pow_;
  bool has_heat(std::size_t k) const;
  // Entry k's heat sums as handed to the heat side (row i); the sums stay as they are.
  PairExchange pair_heat(std::int32_t i, std::size_t k) const;
  std::vector<double> x0_, y0_, z0_;  // positions at the last build
  // Per-particle wall history: cylinder, floor (3 each) and their ∫a dt.
  std::vector<double> wall_shear_, floor_shear_, wall_adt_, floor_adt_;
  // Per-particle drill contact slots.
  std::vector<std::int32_t> mesh_tri_;  // kMeshSlots per particle, −1 free
  std::vector<double> mesh_shear_;      // 3 per slot
  std::vector<double> mesh_heat_;       // 6 per slot: ∫a dt, 4 channels, element
  std::vector<PairExchange> spilled_;   // heat of pairs that left the list mid-step
  // Per-thread force buffers (threads > 1) and per-thread totals.
  std::vector<double> tbuf_;
  std::vector<std::pair<std::size_t, std::size_t>> buffer_rows_;  // rows each thread's buffer uses
  std::vector<double> pos_, vel_;  // packed x,y,z,r and v,ω for the pair loop
  std::vector<StepTotals> tsum_;
  std::vector<StepTotals> body_chunks_;  // body_pass: totals per chunk of candidates
  // Heat bookkeeping over the thermal step.
  double drive_work_ = 0.0, torque_omega_ = 0.0, omega_sum_ = 0.0;
  std::int64_t heat_steps_ = 0;
  std::function<void(std::span<const std::int32_t>)> on_permute_;
};

}  // namespace icedrill::engine
