#include "icedrill/engine/dem.h"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <istream>
#include <numeric>
#include <ostream>

#include "../io/binary_io.h"
#include "icedrill/core/error.h"
#include "icedrill/engine/contact_law.h"
#include "pair_batch.h"

namespace icedrill::engine {

namespace {

inline bool nonzero3(const double* s) {
  return s[0] != 0.0 || s[1] != 0.0 || s[2] != 0.0;
}
inline bool nonzero4(const double* s) {
  return s[0] != 0.0 || s[1] != 0.0 || s[2] != 0.0 || s[3] != 0.0;
}
inline bool nonzero5(const double* s) {
  return s[0] != 0.0 || nonzero4(s + 1);
}

// Interleaves the low 21 bits of three integers (Morton / Z-order key).
std::uint64_t spread3(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

using binio::read_pod;
using binio::read_vec;
using binio::write_pod;
using binio::write_vec;

// What Velocity Verlet's half kick adds to particle i's velocity and spin: h (F/m − g ẑ) and
// h T/I (the one formula for half_kick and the drift pass of Dem::step).
struct KickIncrement {
  double vx, vy, vz, wx, wy, wz;
};
inline KickIncrement kick_increment(const Particles& p, std::size_t i, double h, double g) {
  return {h * p.fx[i] * p.inv_mass[i],       h * p.fy[i] * p.inv_mass[i],
          h * (p.fz[i] * p.inv_mass[i] - g), h * p.tx[i] * p.inv_inertia[i],
          h * p.ty[i] * p.inv_inertia[i],    h * p.tz[i] * p.inv_inertia[i]};
}

// Velocity Verlet's half kick of particle i.
inline void half_kick(Particles& p, std::size_t i, double h, double g) {
  const KickIncrement a = kick_increment(p, i, h, g);
  p.vx[i] += a.vx;
  p.vy[i] += a.vy;
  p.vz[i] += a.vz;
  p.wx[i] += a.wx;
  p.wy[i] += a.wy;
  p.wz[i] += a.wz;
}

// The step totals as checkpoints store them (the layout of format "icedrlc1"; fields added
// to StepTotals later are recomputed by the next step and not stored).
struct StoredTotals {
  double drill_force_z, drill_torque, drill_power;
  std::int64_t pair_contacts, drill_contacts, wall_contacts;
  double dissipated_power;

  static StoredTotals of(const StepTotals& t) {
    return {t.drill_force_z,  t.drill_torque,  t.drill_power,     t.pair_contacts,
            t.drill_contacts, t.wall_contacts, t.dissipated_power};
  }
  // The step totals a checkpoint holds (the others start from zero).
  StepTotals totals() const {
    StepTotals t{};
    t.drill_force_z = drill_force_z;
    t.drill_torque = drill_torque;
    t.drill_power = drill_power;
    t.pair_contacts = pair_contacts;
    t.drill_contacts = drill_contacts;
    t.wall_contacts = wall_contacts;
    t.dissipated_power = dissipated_power;
    return t;
  }
};

struct Carry {
  std::int32_t a, b;
  std::int64_t k;  // old entry
  bool flip;       // a/b swapped relative to the old entry (ξ changes sign)
};

// Every parallel loop splits the particles into s_.threads fixed shares (owned_range); a
// team with fewer threads than asked (OMP_THREAD_LIMIT, OMP_DYNAMIC, a nested region) would
// leave the missing threads' shares unmoved without a word. So dynamic teams are switched off
// and the team size checked once, before anything runs.
void check_thread_team(int threads) {
  omp_set_dynamic(0);
  int team = 0;
#pragma omp parallel num_threads(threads)
  {
#pragma omp single
    team = omp_get_num_threads();
  }
  if (team != threads)
    throw core::InputError(
        "OpenMP gave a team of " + std::to_string(team) + " where " + std::to_string(threads) +
            " threads were asked for (OMP_THREAD_LIMIT is " +
            std::to_string(omp_get_thread_limit()) + ")",
        "--threads", "ask for at most that many threads or raise OMP_THREAD_LIMIT");
}

}  // namespace

Dem::Dem(Particles particles, const Material& soil, const Material& drill_material,
         DampingModel damping, DemSettings settings, ContainerSettings container,
         DrillSettings drill)
    : p_(std::move(particles)),
      soil_(soil),
      drill_mat_(drill_material),
      s_(settings),
      c_(container),
      d_(std::move(drill)) {
  pp_ = mix(soil_, soil_, soil_.friction, soil_.rolling_friction, soil_.restitution, damping);
  pd_ = mix(soil_, drill_mat_, drill_mat_.friction, drill_mat_.rolling_friction,
            drill_mat_.restitution, damping);
  s_.threads = std::max(1, s_.threads);
  check_thread_team(s_.threads);
  const std::size_t n = p_.size();
  wall_shear_.assign(3 * n, 0.0);
  floor_shear_.assign(3 * n, 0.0);
  wall_adt_.assign(n, 0.0);
  floor_adt_.assign(n, 0.0);
  mesh_tri_.assign(kMeshSlots * n, -1);
  mesh_shear_.assign(3 * kMeshSlots * n, 0.0);
  mesh_heat_.assign(6 * kMeshSlots * n, 0.0);
  init_grid();
  build_lists();
  compute_forces();
}

void Dem::init_grid() {
  if (drill_active()) {
    double rmax = 0.0;
    for (double r : p_.radius) rmax = std::max(rmax, r);
    grid_ = MeshGrid(d_.mesh, std::max(2.0 * rmax, 0.001), rmax * 1.0001);
    tri_plane_.assign(4 * d_.mesh.triangles.size(), 0.0);
    for (std::size_t k = 0; k < d_.mesh.triangles.size(); ++k) {
      const Triangle& t = d_.mesh.triangles[k];
      const Vec3 n = cross(t.b - t.a, t.c - t.a);
      const double l = norm(n);
      if (!(l > 0.0)) continue;
      const Vec3 u = (1.0 / l) * n;
      tri_plane_[4 * k] = u.x;
      tri_plane_[4 * k + 1] = u.y;
      tri_plane_[4 * k + 2] = u.z;
      tri_plane_[4 * k + 3] = dot(u, t.a);
    }
  }
}

DrillState Dem::drill_state() const {
  return d_.motion.at(time());
}

DrillView Dem::drill_view() const {
  const DrillState st = drill_state();
  DrillView v;
  v.axis_x = d_.axis_x;
  v.axis_y = d_.axis_y;
  v.tip_z = st.tip_z;
  v.angle = st.angle;
  v.omega = st.omega;
  v.feed_speed = st.feed_speed;
  v.elements = d_.elements;
  v.element_length = d_.element_length;
  v.outer_radius = d_.outer_radius;
  v.shaft_radius = d_.shaft_radius;
  return v;
}

void Dem::set_frozen(std::span<const std::uint8_t> frozen) {
  complete_kick();
  for (std::size_t i = 0; i < p_.size(); ++i) {
    p_.frozen[i] = frozen[i];
    if (frozen[i]) {
      p_.vx[i] = p_.vy[i] = p_.vz[i] = 0.0;
      p_.wx[i] = p_.wy[i] = p_.wz[i] = 0.0;
    }
  }
  // Re-order (frozen particles last) and rebuild, so that every per-particle loop runs over
  // the free prefix only.
  reorder();
  find_static_contacts();
  for (auto* v : {&p_.fx, &p_.fy, &p_.fz, &p_.tx, &p_.ty, &p_.tz})
    std::fill(v->begin(), v->end(), 0.0);
  compute_forces();
}

std::size_t Dem::thaw(double z_min, double radius) {
  complete_kick();
  std::size_t freed = 0;
  for (std::size_t i = 0; i < p_.size(); ++i)
    if (p_.frozen[i] && !in_far_field(p_.x[i], p_.y[i], p_.z[i], z_min, radius)) {
      p_.frozen[i] = 0;
      ++freed;
    }
  if (freed == 0) return 0;
  // The freed particles join the free prefix; contacts among frozen ones are found anew.
  reorder();
  find_static_contacts();
  return freed;
}

double Dem::drill_reach_floor() const {
  // Quantised to steps of a fifth of the drill's radius below the deepest tip position so far
  // (a function of the time alone, so that a restart selects what the run had selected).
  const double dz = 0.2 * d_.outer_radius;
  const double deepest = d_.motion.deepest_until(static_cast<double>(step_ + 1) * s_.dt);
  return dz * std::floor(deepest / dz) - dz;
}

void Dem::find_body_candidates() {
  // Particles that can touch the container or the drill before the next list build: a
  // particle moves less than skin/2 between builds, and the drill's axis is fixed, so one
  // within r + skin of a wall or of the drill's bounding cylinder at the build is a
  // candidate; the others cannot touch anything but particles until the next build (their
  // wall and drill history was cleared while they were still candidates). Positions are those
  // of the build (x0_), so that a restart, or a selection between builds, gives the same set.
  // Below the drill: a particle whose top (plus the skin) is below drill_reach_floor() cannot
  // touch the drill while the tip stays above that floor, and step() selects again whenever
  // the floor moves (the tip is never below it). A particle below it never touched the drill:
  // that would have kept it above.
  body_cand_.clear();
  const bool drill_on = drill_active();
  const double margin = s_.skin;
  cand_floor_z_ = drill_on ? drill_reach_floor() : 0.0;
  for (std::size_t i = 0; i < na_; ++i) {
    if (p_.frozen[i]) continue;
    const double r = p_.radius[i] + margin;
    bool near = false;
    if (c_.cylinder) near |= c_.radius - std::hypot(x0_[i], y0_[i]) < r;
    if (c_.floor) near |= z0_[i] - c_.floor_z < r;
    if (drill_on)
      near |= std::hypot(x0_[i] - d_.axis_x, y0_[i] - d_.axis_y) < d_.outer_radius + r &&
              z0_[i] + r >= cand_floor_z_;
    if (near) body_cand_.push_back(static_cast<std::int32_t>(i));
  }
}

void Dem::count_active() {
  const std::size_t n = p_.size();
  std::size_t na = 0;
  while (na < n && !p_.frozen[na]) ++na;
  bool prefix = true;
  for (std::size_t i = na; i < n && prefix; ++i) prefix = p_.frozen[i] != 0;
  // A state whose frozen particles are not all at the end (never made by set_frozen or
  // reorder) keeps every loop over all particles; the frozen checks inside still hold.
  na_ = prefix ? na : n;
}

void Dem::find_static_contacts() {
  // Contacts between two frozen particles, and of frozen particles with the container, never
  // change: their contact radius is found once, for the heat side's conduction (they are
  // left out of the neighbour list and the wall loop).
  static_pairs_.clear();
  static_walls_.clear();
  const std::size_t n = p_.size();
  if (!s_.accumulate_heat || na_ >= n) return;
  std::vector<std::size_t> ids;
  for (std::size_t i = na_; i < n; ++i) ids.push_back(i);
  // Frozen particles are few thousand to tens of thousands: bin them like build_lists does.
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
  for (std::size_t i : ids) {
    const double c[3] = {p_.x[i], p_.y[i], p_.z[i]};
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], c[d]);
      hi[d] = std::max(hi[d], c[d]);
    }
    rmax = std::max(rmax, p_.radius[i]);
  }
  const double cell = 2.0 * rmax, inv = 1.0 / cell;
  int nc[3];
  for (int d = 0; d < 3; ++d) nc[d] = std::max(1, std::min(4096, int((hi[d] - lo[d]) * inv) + 1));
  auto cidx = [&](double v, int d) { return std::min(nc[d] - 1, int((v - lo[d]) * inv)); };
  std::vector<std::vector<std::int32_t>> bins(static_cast<std::size_t>(nc[0]) * nc[1] * nc[2]);
  auto cell_of = [&](int x, int y, int z) { return (std::size_t(z) * nc[1] + y) * nc[0] + x; };
  for (std::size_t i : ids)
    bins[cell_of(cidx(p_.x[i], 0), cidx(p_.y[i], 1), cidx(p_.z[i], 2))].push_back(
        static_cast<std::int32_t>(i));
  for (std::size_t i : ids) {
    const int cx = cidx(p_.x[i], 0), cy = cidx(p_.y[i], 1), cz = cidx(p_.z[i], 2);
    for (int z = std::max(0, cz - 1); z <= std::min(nc[2] - 1, cz + 1); ++z)
      for (int y = std::max(0, cy - 1); y <= std::min(nc[1] - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(nc[0] - 1, cx + 1); ++x)
          for (std::int32_t j : bins[cell_of(x, y, z)]) {
            if (static_cast<std::size_t>(j) <= i) continue;
            const double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j], dz = p_.z[i] - p_.z[j];
            const double rs = p_.radius[i] + p_.radius[j];
            const double d2 = dx * dx + dy * dy + dz * dz;
            if (d2 >= rs * rs) continue;
            const double r_eff = p_.radius[i] * p_.radius[j] / rs;
            static_pairs_.push_back(
                {static_cast<std::int32_t>(i), j, std::sqrt(r_eff * (rs - std::sqrt(d2)))});
          }
    const double ri = p_.radius[i];
    if (c_.cylinder) {
      const double delta = ri - (c_.radius - std::hypot(p_.x[i], p_.y[i]));
      if (delta > 0.0)
        static_walls_.push_back({static_cast<std::int32_t>(i), 0, std::sqrt(ri * delta)});
    }
    if (c_.floor) {
      const double delta = ri - (p_.z[i] - c_.floor_z);
      if (delta > 0.0)
        static_walls_.push_back({static_cast<std::int32_t>(i), 1, std::sqrt(ri * delta)});
    }
  }
}

void Dem::precompute_pairs() {
  // Per-entry constants of the pair (radii and masses never change): R* and sqrt(m*).
  const std::size_t n = p_.size();
  nb_reff_.resize(nb_j_.size());
  nb_sqm_.resize(nb_j_.size());
  nb_i_.resize(nb_j_.size());
  const std::size_t rows = nb_start_.empty() ? 0 : std::min(n, nb_start_.size() - 1);
#pragma omp parallel for num_threads(s_.threads) schedule(static)
  for (std::size_t i = 0; i < rows; ++i)
    for (std::int32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
      const std::size_t j = static_cast<std::size_t>(nb_j_[k]);
      nb_i_[k] = static_cast<std::int32_t>(i);
      const double ri = p_.radius[i], rj = p_.radius[j], mi = p_.mass[i], mj = p_.mass[j];
      nb_reff_[k] = ri * rj / (ri + rj);
      nb_sqm_[k] = std::sqrt(mi * mj / (mi + mj));
    }
  flag_live_histories();
}

void Dem::flag_live_histories() {
  const std::size_t m = nb_j_.size();
  nb_live_.resize(m);
  for (std::size_t k = 0; k < m; ++k)
    nb_live_[k] = nonzero3(&nb_shear_[3 * k]) ? Live::kYes : Live::kNo;
}

void Dem::reset_at_rest() {
  complete_kick();
  for (auto* v : {&p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz})
    std::fill(v->begin(), v->end(), 0.0);
  for (auto* v : {&nb_shear_, &wall_shear_, &floor_shear_, &mesh_shear_})
    std::fill(v->begin(), v->end(), 0.0);
  std::fill(mesh_tri_.begin(), mesh_tri_.end(), -1);
  build_lists();
  compute_forces();
}

void Dem::reorder() {
  const std::size_t n = p_.size();
  if (n < 2) {
    build_lists();
    return;
  }
  double lo[3] = {1e300, 1e300, 1e300}, rmax = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lo[0] = std::min(lo[0], p_.x[i]);
    lo[1] = std::min(lo[1], p_.y[i]);
    lo[2] = std::min(lo[2], p_.z[i]);
    rmax = std::max(rmax, p_.radius[i]);
  }
  const double inv = 1.0 / std::max(2.0 * rmax, 1e-9);
  std::vector<std::uint64_t> key(n);
  for (std::size_t i = 0; i < n; ++i) {
    const auto cx = static_cast<std::uint64_t>((p_.x[i] - lo[0]) * inv);
    const auto cy = static_cast<std::uint64_t>((p_.y[i] - lo[1]) * inv);
    const auto cz = static_cast<std::uint64_t>((p_.z[i] - lo[2]) * inv);
    // Frozen particles sort after the free ones (bit 63 is above the 63 Morton bits).
    key[i] = spread3(cx) | spread3(cy) << 1 | spread3(cz) << 2 |
             (p_.frozen[i] ? std::uint64_t(1) << 63 : 0);
  }
  std::vector<std::int32_t> new_to_old(n);
  std::iota(new_to_old.begin(), new_to_old.end(), 0);
  std::stable_sort(new_to_old.begin(), new_to_old.end(),
                   [&](std::int32_t a, std::int32_t b) { return key[a] < key[b]; });
  apply_order(new_to_old);
}

std::size_t Dem::remove(std::span<const std::uint8_t> drop) {
  complete_kick();
  const std::size_t n = p_.size();
  if (drop.size() != n)
    throw core::InternalError("Dem::remove: " + std::to_string(drop.size()) + " flags for " +
                              std::to_string(n) + " particles");
  std::vector<std::int32_t> new_to_old;
  for (std::size_t i = 0; i < n; ++i)
    if (!drop[i]) new_to_old.push_back(static_cast<std::int32_t>(i));
  const std::size_t removed = n - new_to_old.size();
  if (removed == 0) return 0;
  apply_order(new_to_old);
  // Ids stay a numbering 0..size−1 (outputs are ordered by id), in their old order.
  std::vector<std::int32_t> renum(n, 0);
  for (std::int32_t id : p_.id) renum[static_cast<std::size_t>(id)] = 1;
  std::int32_t next = 0;
  for (std::int32_t& r : renum) r = r ? next++ : -1;
  for (std::int32_t& id : p_.id) id = renum[static_cast<std::size_t>(id)];
  // The forces of the step to come are the last step's less the removed contacts. That step
  // evaluated them at the half-step velocities and advanced each tangential spring by its
  // slip over dt; they are evaluated again at those velocities (the last half kick undone)
  // with dt = 0, which leaves the springs as the step left them. Velocities and histories
  // are then put back bit for bit.
  const auto nb = nb_shear_, wall = wall_shear_, floor = floor_shear_, mesh = mesh_shear_;
  const auto tri = mesh_tri_;
  const std::array velocity{&p_.vx, &p_.vy, &p_.vz, &p_.wx, &p_.wy, &p_.wz};
  std::array<std::vector<double>, 6> saved;
  for (std::size_t d = 0; d < 6; ++d) saved[d] = *velocity[d];
  const double dt = s_.dt;
  for (std::size_t i = 0; i < na_; ++i)
    if (!p_.frozen[i]) half_kick(p_, i, -0.5 * dt, s_.gravity);
  s_.dt = 0.0;
  compute_forces();
  s_.dt = dt;
  for (std::size_t d = 0; d < 6; ++d) *velocity[d] = std::move(saved[d]);
  nb_shear_ = nb;
  flag_live_histories();
  wall_shear_ = wall;
  floor_shear_ = floor;
  mesh_shear_ = mesh;
  mesh_tri_ = tri;
  return removed;
}

void Dem::apply_order(std::span<const std::int32_t> new_to_old) {
  const std::size_t n = p_.size(), m = new_to_old.size();
  constexpr std::int32_t kGone = -1;
  std::vector<std::int32_t> old_to_new(n, kGone);
  for (std::size_t k = 0; k < m; ++k)
    old_to_new[static_cast<std::size_t>(new_to_old[k])] = static_cast<std::int32_t>(k);
  p_.permute(new_to_old);
  auto perm = [&](auto& v, std::size_t w) {
    std::remove_reference_t<decltype(v)> tmp(m * w);
    for (std::size_t k = 0; k < m; ++k)
      for (std::size_t q = 0; q < w; ++q)
        tmp[k * w + q] = v[static_cast<std::size_t>(new_to_old[k]) * w + q];
    v.swap(tmp);
  };
  perm(wall_shear_, 3);
  perm(floor_shear_, 3);
  perm(wall_adt_, 1);
  perm(floor_adt_, 1);
  perm(mesh_tri_, kMeshSlots);
  perm(mesh_shear_, 3 * kMeshSlots);
  perm(mesh_heat_, 6 * kMeshSlots);
  // Entries that name a removed particle go with it (the heat a removed particle had
  // exchanged this thermal step is not handed on).
  auto renumber = [&](auto& list, auto&& ends) {
    std::erase_if(list, [&](auto& e) {
      for (std::int32_t* q : ends(e)) {
        *q = old_to_new[static_cast<std::size_t>(*q)];
        if (*q == kGone) return true;
      }
      return false;
    });
  };
  renumber(spilled_, [](PairExchange& e) { return std::array{&e.i, &e.j}; });
  renumber(static_pairs_, [](StaticPair& e) { return std::array{&e.i, &e.j}; });
  renumber(static_walls_, [](StaticWall& e) { return std::array{&e.i}; });
  for (StaticPair& e : static_pairs_)
    if (e.i > e.j) std::swap(e.i, e.j);
  // Re-map the list's history to the new indices, then rebuild.
  std::vector<Carry> carry;
  for (std::size_t i = 0; i < n; ++i)
    for (std::int32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
      if (!nonzero3(&nb_shear_[3 * std::size_t(k)]) && !has_heat(static_cast<std::size_t>(k)))
        continue;
      std::int32_t a = old_to_new[i], b = old_to_new[static_cast<std::size_t>(nb_j_[k])];
      if (a == kGone || b == kGone) continue;
      const bool flip = a > b;
      if (flip) std::swap(a, b);
      carry.push_back({a, b, k, flip});
    }
  std::sort(carry.begin(), carry.end(),
            [](const Carry& u, const Carry& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
  // build_lists with an explicit carry: emulate by temporarily swapping in carried data.
  std::vector<double> old_shear = std::move(nb_shear_), old_adt = std::move(nb_adt_),
                      old_pow = std::move(nb_pow_);
  nb_shear_.clear();
  nb_adt_.clear();
  nb_pow_.clear();
  nb_start_.assign(m + 1, 0);
  nb_j_.clear();
  // Build a temporary list holding only the carried entries, sorted, so that
  // build_lists() transfers them as if they had always been in this order.
  std::vector<std::int32_t> cnt(m + 1, 0);
  for (const Carry& c : carry) ++cnt[static_cast<std::size_t>(c.a) + 1];
  for (std::size_t i = 0; i < m; ++i) nb_start_[i + 1] = nb_start_[i] + cnt[i + 1];
  nb_j_.resize(carry.size());
  nb_shear_.resize(3 * carry.size());
  nb_adt_.resize(s_.accumulate_heat ? carry.size() : 0);
  nb_pow_.resize(s_.accumulate_heat ? 4 * carry.size() : 0);
  for (std::size_t q = 0; q < carry.size(); ++q) {
    const Carry& c = carry[q];
    nb_j_[q] = c.b;
    const double sg = c.flip ? -1.0 : 1.0;
    for (int d = 0; d < 3; ++d) nb_shear_[3 * q + d] = sg * old_shear[3 * std::size_t(c.k) + d];
    if (s_.accumulate_heat) {
      nb_adt_[q] = old_adt[std::size_t(c.k)];
      for (int d = 0; d < 4; ++d) nb_pow_[4 * q + d] = old_pow[4 * std::size_t(c.k) + d];
    }
  }
  build_lists();
  if (on_permute_) on_permute_(new_to_old);
}

void Dem::build_lists() {
  const std::size_t n = p_.size();
  ++rebuilds_;
  count_active();
  packed_frozen_ = packed_active_ = false;
  pos_.resize(4 * n);
  vel_.resize(6 * n);
  x0_ = p_.x;
  y0_ = p_.y;
  z0_ = p_.z;
  std::vector<std::int32_t> start(n + 1, 0), nbj;
  if (n > 0) {
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300}, rmax = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      lo[0] = std::min(lo[0], p_.x[i]);
      hi[0] = std::max(hi[0], p_.x[i]);
      lo[1] = std::min(lo[1], p_.y[i]);
      hi[1] = std::max(hi[1], p_.y[i]);
      lo[2] = std::min(lo[2], p_.z[i]);
      hi[2] = std::max(hi[2], p_.z[i]);
      rmax = std::max(rmax, p_.radius[i]);
    }
    // Cells of the largest cut-off (2 rmax + skin), searched one cell each way: each (z, y)
    // row of the 3 × 3 × 3 box is one run of the cell-ordered arrays below. (Cells of half
    // that, two each way, read 0.58 as many candidates but cost more in runs: slower.)
    const double cell = 2.0 * rmax + s_.skin;
    const double inv = 1.0 / cell;
    constexpr int kReach = 1;
    int nc[3];
    for (int d = 0; d < 3; ++d) nc[d] = std::max(1, std::min(4096, int((hi[d] - lo[d]) * inv) + 1));
    const std::size_t ncell = std::size_t(nc[0]) * nc[1] * nc[2];
    std::vector<std::int32_t> cell_of(n), cstart(ncell + 1, 0), items(n);
    auto cidx = [&](double v, int d) { return std::min(nc[d] - 1, int((v - lo[d]) * inv)); };
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t c =
          (std::size_t(cidx(p_.z[i], 2)) * nc[1] + cidx(p_.y[i], 1)) * nc[0] + cidx(p_.x[i], 0);
      cell_of[i] = static_cast<std::int32_t>(c);
      ++cstart[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) cstart[c + 1] += cstart[c];
    {
      std::vector<std::int32_t> fill(cstart.begin(), cstart.end() - 1);
      for (std::size_t i = 0; i < n; ++i)
        items[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_of[i])]++)] =
            static_cast<std::int32_t>(i);
    }
    // Position and radius in cell order (x, y, z, r per item), and whether each item may pair
    // with a frozen particle: a candidate run is read front to back.
    std::vector<double> cpos(4 * n);
    std::vector<std::uint8_t> cfrozen(n);
    for (std::size_t q = 0; q < n; ++q) {
      const std::size_t j = static_cast<std::size_t>(items[q]);
      cpos[4 * q] = p_.x[j];
      cpos[4 * q + 1] = p_.y[j];
      cpos[4 * q + 2] = p_.z[j];
      cpos[4 * q + 3] = p_.radius[j];
      cfrozen[q] = p_.frozen[j];
    }
    // Per-thread lists over contiguous ranges of i, joined in order (deterministic).
    const int T = s_.threads;
    std::vector<std::vector<std::int32_t>> part(T);
    std::vector<std::int32_t> count(n, 0);
#pragma omp parallel num_threads(T)
    {
      const int t = omp_get_thread_num();
      // Frozen particles form the suffix from na_ and pair only with free ones (j < i there):
      // their rows stay empty.
      const std::size_t i0 = na_ * t / T, i1 = na_ * (t + 1) / T;
      auto& out = part[t];
      out.reserve((i1 - i0) * 8);
      std::vector<std::int32_t> tmp;
      const std::int32_t* it = items.data();
      const double* cp = cpos.data();
      const std::uint8_t* cf = cfrozen.data();
      for (std::size_t i = i0; i < i1; ++i) {
        const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i] + s_.skin;
        const bool fi = p_.frozen[i];
        const std::int32_t si = static_cast<std::int32_t>(i);
        const int cx = cidx(xi, 0), cy = cidx(yi, 1), cz = cidx(zi, 2);
        const int x0 = std::max(0, cx - kReach), x1 = std::min(nc[0] - 1, cx + kReach);
        // Every candidate is written and kept only if it pairs (j > i, not both frozen,
        // within the cut-off): no branch on the outcome, which is close to random along a run.
        std::size_t k = 0;
        for (int z = std::max(0, cz - kReach); z <= std::min(nc[2] - 1, cz + kReach); ++z) {
          for (int y = std::max(0, cy - kReach); y <= std::min(nc[1] - 1, cy + kReach); ++y) {
            const std::size_t row = (std::size_t(z) * nc[1] + y) * nc[0];
            const std::size_t q0 = static_cast<std::size_t>(cstart[row + x0]),
                              q1 = static_cast<std::size_t>(cstart[row + x1 + 1]);
            if (tmp.size() < k + (q1 - q0)) tmp.resize(2 * (k + (q1 - q0)));
            std::int32_t* w = tmp.data();
            for (std::size_t u = q0; u < q1; ++u) {
              const std::int32_t j = it[u];
              const double ddx = xi - cp[4 * u], ddy = yi - cp[4 * u + 1], ddz = zi - cp[4 * u + 2];
              const double cut = ri + cp[4 * u + 3];
              w[k] = j;
              k += static_cast<std::size_t>((j > si) & !(fi & (cf[u] != 0)) &
                                            (ddx * ddx + ddy * ddy + ddz * ddz < cut * cut));
            }
          }
        }
        std::sort(tmp.begin(), tmp.begin() + static_cast<std::ptrdiff_t>(k));
        count[i] = static_cast<std::int32_t>(k);
        out.insert(out.end(), tmp.begin(), tmp.begin() + static_cast<std::ptrdiff_t>(k));
      }
    }
    for (std::size_t i = 0; i < n; ++i) start[i + 1] = start[i] + count[i];
    nbj.reserve(static_cast<std::size_t>(start[n]));
    for (auto& v : part) nbj.insert(nbj.end(), v.begin(), v.end());
  }
  // Carry history (and heat sums) from the old list; entries that are gone spill their heat.
  const std::size_t m = nbj.size();
  std::vector<double> shear(3 * m, 0.0), adt(s_.accumulate_heat ? m : 0, 0.0),
      pw(s_.accumulate_heat ? 4 * m : 0, 0.0);
  if (!nb_start_.empty() && nb_start_.size() == n + 1) {
    // Rows are independent: contiguous ranges per thread, the spilled heat of each range kept
    // apart and appended in range order (the order of a serial pass).
    const int T = s_.threads;
    std::vector<std::vector<PairExchange>> spill(static_cast<std::size_t>(T));
#pragma omp parallel num_threads(T)
    {
      const int t = omp_get_thread_num();
      auto& out = spill[static_cast<std::size_t>(t)];
      const std::size_t i0 = n * static_cast<std::size_t>(t) / static_cast<std::size_t>(T),
                        i1 = n * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(T);
      for (std::size_t i = i0; i < i1; ++i) {
        std::int32_t ko = nb_start_[i], kn = start[i];
        const std::int32_t eo = nb_start_[i + 1], en = start[i + 1];
        while (ko < eo) {
          const std::size_t uo = static_cast<std::size_t>(ko);
          const bool heated = has_heat(uo);
          if (!heated && !nonzero3(&nb_shear_[3 * uo])) {
            ++ko;
            continue;
          }
          while (kn < en && nbj[static_cast<std::size_t>(kn)] < nb_j_[uo]) ++kn;
          if (kn < en && nbj[static_cast<std::size_t>(kn)] == nb_j_[uo]) {
            const std::size_t un = static_cast<std::size_t>(kn);
            for (int d = 0; d < 3; ++d) shear[3 * un + d] = nb_shear_[3 * uo + d];
            if (s_.accumulate_heat) {
              adt[un] = nb_adt_[uo];
              for (int d = 0; d < 4; ++d) pw[4 * un + d] = nb_pow_[4 * uo + d];
            }
          } else if (heated) {
            out.push_back(pair_heat(static_cast<std::int32_t>(i), uo));
          }
          ++ko;
        }
      }
    }
    for (const auto& v : spill) spilled_.insert(spilled_.end(), v.begin(), v.end());
  }
  nb_start_ = std::move(start);
  nb_j_ = std::move(nbj);
  find_body_candidates();
  nb_shear_ = std::move(shear);
  nb_adt_ = std::move(adt);
  nb_pow_ = std::move(pw);
  precompute_pairs();
  tsum_.assign(static_cast<std::size_t>(s_.threads), StepTotals{});
}

template <bool kHeat>
void Dem::pair_forces() {
  const std::size_t n = p_.size();
  const int T = s_.threads;
  const double dt = s_.dt;
  // Packed copies of what the loop reads at j (position and radius, velocity and spin) and
  // a packed force buffer per thread: a neighbour costs two or three cache lines instead of
  // one per array. Packing is O(N) per step, small next to the contacts.
  pos_.resize(4 * n);
  vel_.resize(6 * n);
  tbuf_.resize(static_cast<std::size_t>(T) * 6 * n);
  // Frozen particles (the suffix from na) neither move nor receive forces: they are packed
  // once per list build, and forces on them are not summed.
  // The free prefix is packed by the drift loop of step() when no rebuild came between.
  const std::size_t na = na_;
  const std::size_t pack_begin = packed_active_ ? na : 0;
  const std::size_t pack_end = packed_frozen_ ? na : n;
  packed_frozen_ = true;
  packed_active_ = false;
#pragma omp parallel for num_threads(T) schedule(static)
  for (std::size_t i = pack_begin; i < pack_end; ++i) {
    pos_[4 * i] = p_.x[i];
    pos_[4 * i + 1] = p_.y[i];
    pos_[4 * i + 2] = p_.z[i];
    pos_[4 * i + 3] = p_.radius[i];
    vel_[6 * i] = p_.vx[i];
    vel_[6 * i + 1] = p_.vy[i];
    vel_[6 * i + 2] = p_.vz[i];
    vel_[6 * i + 3] = p_.wx[i];
    vel_[6 * i + 4] = p_.wy[i];
    vel_[6 * i + 5] = p_.wz[i];
  }
  const double* __restrict pos = pos_.data();
  const double* __restrict vel = vel_.data();
  const std::int32_t* start = nb_start_.data();
  const std::int32_t* nbj = nb_j_.data();
  double* __restrict shear = nb_shear_.data();
  Live* __restrict live = nb_live_.data();
  double* __restrict adt = kHeat ? nb_adt_.data() : nullptr;
  double* __restrict pw = kHeat ? nb_pow_.data() : nullptr;
  const PairConstants pc = pp_;
  const double* __restrict reff = nb_reff_.data();
  const double* __restrict sqm = nb_sqm_.data();
  const double* __restrict iinv = p_.inv_inertia.data();
  const double* __restrict imass = p_.inv_mass.data();
  const std::int64_t total = start[n];
  constexpr std::int64_t kAhead = 12;
  buffer_rows_.resize(static_cast<std::size_t>(T));
#pragma omp parallel num_threads(T)
  {
    const int t = omp_get_thread_num();
    double* __restrict f = tbuf_.data() + std::size_t(t) * 6 * n;
    // Split by list entries so that threads get equal work; the split depends only on the
    // list, so a fixed thread count always sums in the same order.
    const std::int64_t e0 = total * t / T, e1 = total * (t + 1) / T;
    const std::size_t i0 =
        static_cast<std::size_t>(std::upper_bound(start, start + n + 1, e0) - start - 1);
    const std::size_t i1 =
        t == T - 1
            ? n
            : static_cast<std::size_t>(std::upper_bound(start, start + n + 1, e1) - start - 1);
    // The buffer rows this thread can touch: its own particles and their partners (j > i,
    // the last of a sorted row the largest). Only those are cleared and summed.
    std::size_t hi = i1;
    for (std::size_t i = i0; i < i1; ++i)
      if (start[i + 1] > start[i])
        hi = std::max(hi, static_cast<std::size_t>(nbj[start[i + 1] - 1]) + 1);
    hi = std::min(hi, na);
    const std::size_t lo = std::min(i0, hi);
    buffer_rows_[static_cast<std::size_t>(t)] = {lo, hi};
    // The rows are zero: every row a step writes lies in some thread's [lo, hi), is read by
    // the reduction below and cleared there (and a resize keeps zeros zero).
    std::int64_t contacts = 0;
    double dissipated = 0.0;
    // Dissipated power only where the heat side turns it into friction heat.
    const bool power = kHeat && s_.accumulate_power;
    const detail::BatchExtras extras = !kHeat  ? detail::BatchExtras::kNone
                                       : power ? detail::BatchExtras::kAreaAndPower
                                               : detail::BatchExtras::kArea;
    // One batch per thread, reused across steps (thread-local storage: about 25 kB).
    static thread_local detail::PairBatch b;
    int m = 0;
    // The force and torque on particle `cur` summed over its contacts so far; added to the
    // buffer when the next particle's contacts begin. Particle i's buffer row receives its
    // partners' shares (as j, from particles before i) first and its own sum last, as if
    // each particle's contacts were evaluated one after the other.
    std::size_t cur = n;
    double acc[6] = {0, 0, 0, 0, 0, 0};
    auto commit = [&] {
      if (cur == n) return;
      double* fi = f + 6 * cur;
      for (int d = 0; d < 6; ++d) fi[d] += acc[d];
      for (double& v : acc) v = 0.0;
    };
    // Evaluates the batched contacts and scatters forces, torques, histories and heat sums,
    // contact by contact in list order (a fixed order for a fixed thread count).
    auto flush = [&] {
      detail::pair_batch_forces(b, m, pc, dt, extras);
      for (int c = 0; c < m; ++c) {
        const std::size_t k = static_cast<std::size_t>(b.k[c]);
        const std::size_t i = static_cast<std::size_t>(b.i[c]);
        const std::size_t j = static_cast<std::size_t>(b.j[c]);
        double* sh = shear + 3 * k;
        sh[0] = b.sx[c];
        sh[1] = b.sy[c];
        sh[2] = b.sz[c];
        live[k] = Live::kYes;
        if (i != cur) {
          commit();
          cur = i;
        }
        acc[0] += b.fx[c];
        acc[1] += b.fy[c];
        acc[2] += b.fz[c];
        acc[3] += b.tix[c];
        acc[4] += b.tiy[c];
        acc[5] += b.tiz[c];
        if (j < na) {
          double* fj = f + 6 * j;
          fj[0] -= b.fx[c];
          fj[1] -= b.fy[c];
          fj[2] -= b.fz[c];
          fj[3] += b.tjx[c];
          fj[4] += b.tjy[c];
          fj[5] += b.tjz[c];
        }
        if constexpr (kHeat) {
          adt[k] += b.a[c] * dt;
          if (power) {
            double* hk = pw + 4 * k;
            hk[0] += b.p_slide[c] * dt;
            hk[1] += b.p_ndamp[c] * dt;
            hk[2] += b.p_tdamp[c] * dt;
            hk[3] += b.p_roll[c] * dt;
            dissipated += b.p_slide[c] + b.p_ndamp[c] + b.p_tdamp[c] + b.p_roll[c];
          }
        }
      }
      contacts += m;
      m = 0;
    };
    // Copies what the law reads for the touching entries [0, m) of the batch (b.k, b.i set
    // by the walk below) into it. The separation is computed again here: carrying it over
    // from the walk (four more stores per entry) measured no faster.
    auto fill = [&] {
      for (int c = 0; c < m; ++c) {
        const std::size_t k = static_cast<std::size_t>(b.k[c]);
        const std::size_t i = static_cast<std::size_t>(b.i[c]);
        const std::size_t j = static_cast<std::size_t>(nbj[k]);
        const double* pi = pos + 4 * i;
        const double* pj = pos + 4 * j;
        const double* vi = vel + 6 * i;
        const double* vj = vel + 6 * j;
        const double* sh = shear + 3 * k;
        const double dx = pi[0] - pj[0], dy = pi[1] - pj[1], dz = pi[2] - pj[2];
        b.j[c] = static_cast<std::int32_t>(j);
        b.dx[c] = dx;
        b.dy[c] = dy;
        b.dz[c] = dz;
        b.r2[c] = dx * dx + dy * dy + dz * dz;
        b.ri[c] = pi[3];
        b.rj[c] = pj[3];
        b.dvx[c] = vi[0] - vj[0];
        b.dvy[c] = vi[1] - vj[1];
        b.dvz[c] = vi[2] - vj[2];
        b.wxi[c] = vi[3];
        b.wyi[c] = vi[4];
        b.wzi[c] = vi[5];
        b.wxj[c] = vj[3];
        b.wyj[c] = vj[4];
        b.wzj[c] = vj[5];
        b.reff[c] = reff[k];
        b.sqm[c] = sqm[k];
        b.sx[c] = sh[0];
        b.sy[c] = sh[1];
        b.sz[c] = sh[2];
        if (kHeat && power) {
          b.mob_n[c] = imass[i] + imass[j];
          b.mob_t[c] = imass[i] + imass[j] + pi[3] * pi[3] * iinv[i] + pj[3] * pj[3] * iinv[j];
          b.mob_r[c] = iinv[i] + iinv[j];
        }
      }
    };
    // The walk tests every list entry for overlap without a branch: each entry's index is
    // written to the next batch slot, which only a touching entry keeps (m advances), and an
    // entry that does not touch but holds a tangential history (flagged in live) is listed
    // in `opened` to be cleared. The thread's entries are walked in one sequence (each
    // entry's particle i from nbi), in pieces that fit the batch's free slots.
    std::int32_t opened[detail::kPairBatch];
    const std::int32_t* nbi = nb_i_.data();
    const std::int32_t kend = start[i1];
    for (std::int32_t k0 = start[i0]; k0 < kend;) {
      const std::int32_t k1 = std::min<std::int32_t>(kend, k0 + (detail::kPairBatch - m));
      int no = 0;
      for (std::int32_t k = k0; k < k1; ++k) {
        // The neighbour a few entries on: its position is in cache when its turn comes.
        if (k + kAhead < total) __builtin_prefetch(pos + 4 * std::size_t(nbj[k + kAhead]));
        const std::int32_t i = nbi[k];
        const double* pi = pos + 4 * std::size_t(i);
        const double* pj = pos + 4 * std::size_t(nbj[k]);
        const double dx = pi[0] - pj[0], dy = pi[1] - pj[1], dz = pi[2] - pj[2];
        const double rs = pi[3] + pj[3];
        const double r2 = dx * dx + dy * dy + dz * dz;
        const int apart = r2 >= rs * rs;
        b.k[m] = k;
        b.i[m] = i;
        m += 1 - apart;
        opened[no] = k;
        no += apart & static_cast<int>(live[k]);
      }
      for (int q = 0; q < no; ++q) {
        const std::size_t k = static_cast<std::size_t>(opened[q]);
        shear[3 * k] = shear[3 * k + 1] = shear[3 * k + 2] = 0.0;
        live[k] = Live::kNo;
      }
      k0 = k1;
      if (m == detail::kPairBatch) {
        fill();
        flush();
      }
    }
    if (m > 0) {
      fill();
      flush();
    }
    commit();
    tsum_[static_cast<std::size_t>(t)].pair_contacts = contacts;
    tsum_[static_cast<std::size_t>(t)].dissipated_power = dissipated;
    // The drill and wall contacts of this thread's candidates, before the barrier: they need
    // no pair force, and the threads' shares of the two loops then even out (bench/README.md,
    // "Session 23").
    body_pass<kHeat>(0);
#pragma omp barrier
    // Fixed-order reduction of the per-thread buffers into the particle arrays.
    for (auto [q, q1] = owned_range(t); q < q1; ++q) {
      double a0 = 0, a1 = 0, a2 = 0, a3 = 0, a4 = 0, a5 = 0;
      for (int u = 0; u < T; ++u) {
        const auto [ulo, uhi] = buffer_rows_[static_cast<std::size_t>(u)];
        if (q < ulo || q >= uhi) continue;  // a row that thread never touched
        double* buf = tbuf_.data() + (std::size_t(u) * n + q) * 6;
        a0 += buf[0];
        a1 += buf[1];
        a2 += buf[2];
        a3 += buf[3];
        a4 += buf[4];
        a5 += buf[5];
        std::fill_n(buf, 6, 0.0);
      }
      p_.fx[q] = a0;
      p_.fy[q] = a1;
      p_.fz[q] = a2;
      p_.tx[q] = a3;
      p_.ty[q] = a4;
      p_.tz[q] = a5;
    }
    // A chunk at the edge of this thread's range may hold a particle the next thread owns and
    // has just summed: every sum is in before the contacts' forces are added.
#pragma omp barrier
    body_pass<kHeat>(1);
  }
}

// Phase 0, the contacts, runs inside the pair loop's parallel region before its barrier, so
// that a thread with few drill candidates spends the time on its pair rows instead of
// waiting; phase 1, after the pair forces are summed, books the contacts' power at the
// full-step velocities and adds the forces. Each thread calls both with its own chunks.
template <bool kHeat>
void Dem::body_pass(int phase) {
  // Only the particles that can touch the container or the drill (find_body_candidates).
  const std::size_t nc = body_cand_.size();
  const std::int32_t* near_drill_or_wall = body_cand_.data();
  const double dt = s_.dt;
  const DrillState ds = d_.motion.at(static_cast<double>(step_ + 1) * dt);
  // Rotation is clockwise seen from above: ω about −z. Body frame → world: Rz(−angle).
  const double ca = std::cos(ds.angle), sa = std::sin(ds.angle);
  const double om = ds.omega, feed = ds.feed_speed;
  const double om_roll = s_.drill_rolling_relative ? om : 0.0;
  const bool drill_on = drill_active();
  const double ax = d_.axis_x, ay = d_.axis_y;
  const PairConstants pd = pd_;
  // Each chunk of candidates keeps its own totals, summed in chunk order afterwards: the
  // drill's force and torque do not depend on the thread count or on which thread took which
  // chunk. Forces go to the candidate's own particle. A thread takes the chunks whose
  // particles it owns in the kick and drift loops (owned_range), so a candidate's lines stay
  // in one core's cache from step to step; letting threads take chunks as they finish (the
  // drill's candidates cost far more than the wall's) balanced the loop but moved those lines
  // between the cores every step, which cost more than the imbalance (bench/README.md,
  // "Session 7").
  constexpr std::size_t kChunk = kBodyChunk;
  const std::size_t nchunks = (nc + kChunk - 1) / kChunk;
  {
    // The chunks that begin with a candidate this thread owns (candidates are in index order).
    const auto [own0, own1] = owned_range(omp_get_thread_num());
    auto first_chunk_from = [&](std::size_t particle) {
      const std::size_t k =
          static_cast<std::size_t>(std::lower_bound(near_drill_or_wall, near_drill_or_wall + nc,
                                                    static_cast<std::int32_t>(particle)) -
                                   near_drill_or_wall);
      return (k + kChunk - 1) / kChunk;
    };
    const std::size_t chunk0 = first_chunk_from(own0);
    const std::size_t chunk1 = own1 >= na_ ? nchunks : first_chunk_from(own1);
    ContactForce cf;
    using Deferred = BodyDeferred;
    if (phase == 1) {
      for (std::size_t chunk = chunk0; chunk < chunk1; ++chunk) {
        [[maybe_unused]] StepTotals& loc = body_chunks_[chunk];
        for (std::size_t k = chunk * kChunk; k < std::min(nc, (chunk + 1) * kChunk); ++k) {
          const auto i = static_cast<std::size_t>(near_drill_or_wall[k]);
          const double* bf = &body_f_[6 * k];
          const double fx = bf[0], fy = bf[1], fz = bf[2], tx = bf[3], ty = bf[4], tz = bf[5];
          if constexpr (kHeat) {
            const double ri = p_.radius[i];
            const double smi = std::sqrt(p_.mass[i]);
            const Deferred* deferred = &body_def_[kBodyDeferSlots * k];
            const int nd = body_nd_[k];
            // The whole half kick this particle gets at the end of the step (pair forces are
            // in p_ already, the wall and drill forces in the local sums); a frozen one gets
            // none. The contacts are evaluated again from the history the step found, with the
            // same forces, and their power booked at the full-step velocities.
            const bool moves = !p_.frozen[i];
            const double hm = moves ? 0.5 * dt * p_.inv_mass[i] : 0.0;
            const double hj = moves ? 0.5 * dt * p_.inv_inertia[i] : 0.0;
            const double dvx = hm * (p_.fx[i] + fx), dvy = hm * (p_.fy[i] + fy);
            const double dvz = hm * (p_.fz[i] + fz) - (moves ? 0.5 * dt * s_.gravity : 0.0);
            const double dwx = hj * (p_.tx[i] + tx), dwy = hj * (p_.ty[i] + ty),
                         dwz = hj * (p_.tz[i] + tz);
            for (int q = 0; q < nd; ++q) {
              const Deferred& e = deferred[q];
              const FullStepKick kick{dvx - ri * (dwy * e.nz - dwz * e.ny),
                                      dvy - ri * (dwz * e.nx - dwx * e.nz),
                                      dvz - ri * (dwx * e.ny - dwy * e.nx),
                                      dwx,
                                      dwy,
                                      dwz};
              double sh[3] = {e.shear[0], e.shear[1], e.shear[2]};
              hertz_mindlin<true>(pd, e.nx, e.ny, e.nz, e.delta, ri, smi, e.vrx, e.vry, e.vrz,
                                  e.wrx, e.wry, e.wrz, dt, sh, cf, kick);
              if (e.heat != nullptr) {
                e.heat[1] += cf.power.sliding * dt;
                e.heat[2] += cf.power.normal_damping * dt;
                e.heat[3] += cf.power.tangential_damping * dt;
                e.heat[4] += cf.power.rolling * dt;
              }
              loc.dissipated_power += cf.power.sliding + cf.power.normal_damping +
                                      cf.power.tangential_damping + cf.power.rolling;
            }
          }
          if (fx != 0.0 || fy != 0.0 || fz != 0.0 || tx != 0.0 || ty != 0.0 || tz != 0.0) {
            p_.fx[i] += fx;
            p_.fy[i] += fy;
            p_.fz[i] += fz;
            p_.tx[i] += tx;
            p_.ty[i] += ty;
            p_.tz[i] += tz;
          }
        }
      }
      return;
    }
    Deferred* deferred = nullptr;
    int nd = 0;
    struct Hit {
      std::int32_t tri;
      Vec3 q;
      double d;
      Feature f;
    };
    Hit hits[16];
    // Closest points of the candidate triangles that pass the plane test, in candidate order.
    struct Near {
      std::int32_t tri;
      ClosestPoint cp;
    };
    std::vector<Near> near;
    for (std::size_t chunk = chunk0; chunk < chunk1; ++chunk) {
      StepTotals& loc = body_chunks_[chunk];
      for (std::size_t k = chunk * kChunk; k < std::min(nc, (chunk + 1) * kChunk); ++k) {
        const auto i = static_cast<std::size_t>(near_drill_or_wall[k]);
        const double xi = p_.x[i], yi = p_.y[i], zi = p_.z[i], ri = p_.radius[i];
        const double smi = std::sqrt(p_.mass[i]);
        const double wxi = p_.wx[i], wyi = p_.wy[i], wzi = p_.wz[i];
        double fx = 0, fy = 0, fz = 0, tx = 0, ty = 0, tz = 0;
        // With heat, each wall and drill contact's dissipated power is booked once all of
        // this particle's forces are known (the full-step velocities need the whole kick,
        // contact_law.h): the contact is kept here with its history as the step found it.
        nd = 0;
        if constexpr (kHeat) deferred = &body_def_[kBodyDeferSlots * k];
        // A wall's power feeds only the step's dissipated_power total, booked with the pair
        // contacts' (accumulate_power); the drill's feeds its frictional heat.
        const bool book_wall = kHeat && s_.accumulate_power;
        auto defer = [&](double nx, double ny, double nz, double delta, double vrx, double vry,
                         double vrz, double wrx, double wry, double wrz, const double* sh,
                         double* heat) {
          Deferred& e = deferred[nd++];
          e = {nx, ny, nz, delta, vrx, vry, vrz, wrx, wry, wrz, {sh[0], sh[1], sh[2]}, heat};
        };
        // Static wall contact with normal n (wall → particle) and overlap delta.
        auto wall = [&](double nx, double ny, double nz, double delta, double* sh) {
          const double vrx = p_.vx[i] - ri * (wyi * nz - wzi * ny);
          const double vry = p_.vy[i] - ri * (wzi * nx - wxi * nz);
          const double vrz = p_.vz[i] - ri * (wxi * ny - wyi * nx);
          if (book_wall) defer(nx, ny, nz, delta, vrx, vry, vrz, wxi, wyi, wzi, sh, nullptr);
          hertz_mindlin<false>(pd, nx, ny, nz, delta, ri, smi, vrx, vry, vrz, wxi, wyi, wzi, dt, sh,
                               cf);
          fx += cf.fx;
          fy += cf.fy;
          fz += cf.fz;
          tx += -ri * cf.cx + cf.mx;
          ty += -ri * cf.cy + cf.my;
          tz += -ri * cf.cz + cf.mz;
          ++loc.wall_contacts;
        };
        if (c_.cylinder) {
          double* sh = &wall_shear_[3 * i];
          const double rin = c_.radius - ri;
          const double rxy2 = xi * xi + yi * yi;
          const double rxy = rxy2 > rin * rin ? std::sqrt(rxy2) : 0.0;
          const double delta = ri - (c_.radius - rxy);
          if (rxy > 0.0 && delta > 0.0) {
            wall(-xi / rxy, -yi / rxy, 0.0, delta, sh);
            if constexpr (kHeat) wall_adt_[i] += cf.a * dt;
          } else if (nonzero3(sh)) {
            sh[0] = sh[1] = sh[2] = 0.0;
          }
        }
        if (c_.floor) {
          double* sh = &floor_shear_[3 * i];
          const double delta = ri - (zi - c_.floor_z);
          if (delta > 0.0) {
            wall(0.0, 0.0, 1.0, delta, sh);
            if constexpr (kHeat) floor_adt_[i] += cf.a * dt;
          } else if (nonzero3(sh)) {
            sh[0] = sh[1] = sh[2] = 0.0;
          }
        }
        std::int32_t* slot = &mesh_tri_[kMeshSlots * i];
        int nh = 0;
        if (drill_on) {
          const double px = xi - ax, py = yi - ay;
          const double lz = zi - ds.tip_z;
          if (lz > -ri && lz < d_.length + ri &&
              px * px + py * py < (d_.outer_radius + ri) * (d_.outer_radius + ri)) {
            // World → body: rotate by +angle about z (the body turned by −angle).
            const Vec3 pl{ca * px - sa * py, sa * px + ca * py, lz};
            std::int32_t cnt = 0;
            const std::int32_t* cand = grid_.candidates(pl, cnt);
            // A triangle whose plane is farther than the radius cannot be touched: one dot
            // product instead of the closest point (the margin keeps the test strictly on the
            // safe side of rounding, so the accepted contacts are exactly those without it).
            near.clear();
            const double reject2 = ri * ri * (1.0 + 1e-9);
            for (std::int32_t c = 0; c < cnt; ++c) {
              const double* pn = &tri_plane_[4 * static_cast<std::size_t>(cand[c])];
              const double sd = pn[0] * pl.x + pn[1] * pl.y + pn[2] * pl.z - pn[3];
              if (sd * sd > reject2) continue;
              near.push_back(
                  {cand[c],
                   closest_point(d_.mesh.triangles[static_cast<std::size_t>(cand[c])], pl)});
            }
            // Faces first, then edges and vertices that are not part of an accepted face
            // (a sphere over a face also "touches" the neighbours' shared edge) and not the
            // same point as an accepted contact (an edge shared by two triangles).
            for (int pass = 0; pass < 2; ++pass)
              for (const Near& nr : near) {
                const ClosestPoint& cp = nr.cp;
                if ((cp.feature == Feature::kFace) != (pass == 0)) continue;
                const Vec3 dv = pl - cp.point;
                const double d2 = dot(dv, dv);
                if (d2 >= ri * ri || d2 == 0.0) continue;
                bool dup = false;
                const double eps = 1e-6 * ri;
                for (int h = 0; h < nh && !dup; ++h) {
                  if (norm(hits[h].q - cp.point) < eps) dup = true;
                  if (pass == 1 && hits[h].f == Feature::kFace) {
                    const Triangle& ta = d_.mesh.triangles[static_cast<std::size_t>(hits[h].tri)];
                    if (norm(closest_point(ta, cp.point).point - cp.point) < eps) dup = true;
                  }
                }
                if (dup || nh >= kMeshSlots) continue;
                hits[nh++] = {nr.tri, cp.point, std::sqrt(d2), cp.feature};
              }
          }
        }
        // Free the slots whose contact has ended. Their heat sums stay in the slot (same
        // particle) and are handed over at the next thermal step.
        for (int s = 0; s < kMeshSlots && drill_on; ++s) {
          if (slot[s] < 0) continue;
          bool live = false;
          for (int h = 0; h < nh; ++h) live |= hits[h].tri == slot[s];
          if (live) continue;
          slot[s] = -1;
          double* sh = &mesh_shear_[3 * (kMeshSlots * i + s)];
          sh[0] = sh[1] = sh[2] = 0.0;
        }
        for (int h = 0; h < nh; ++h) {
          int s = -1;
          for (int q = 0; q < kMeshSlots; ++q)
            if (slot[q] == hits[h].tri) s = q;
          if (s < 0)
            for (int q = 0; q < kMeshSlots && s < 0; ++q)
              if (slot[q] < 0) s = q;
          if (s < 0) continue;
          slot[s] = hits[h].tri;
          const std::size_t us = kMeshSlots * i + static_cast<std::size_t>(s);
          // Body-frame normal and contact point back to the world frame.
          const Vec3 dl =
              (1.0 / hits[h].d) * (Vec3{ca * (xi - ax) - sa * (yi - ay),
                                        sa * (xi - ax) + ca * (yi - ay), zi - ds.tip_z} -
                                   hits[h].q);
          const double nx = ca * dl.x + sa * dl.y, ny = -sa * dl.x + ca * dl.y, nz = dl.z;
          const double qx = ca * hits[h].q.x + sa * hits[h].q.y + ax;
          const double qy = -sa * hits[h].q.x + ca * hits[h].q.y + ay;
          // Drill surface velocity at q: ω = (0, 0, −om), feed along −z.
          const double vdx = om * (qy - ay), vdy = -om * (qx - ax), vdz = -feed;
          const double vrx = p_.vx[i] - ri * (wyi * nz - wzi * ny) - vdx;
          const double vry = p_.vy[i] - ri * (wzi * nx - wxi * nz) - vdy;
          const double vrz = p_.vz[i] - ri * (wxi * ny - wyi * nx) - vdz;
          // Rolling resistance acts on the spin relative to the drill (ω_drill = −om ẑ), or,
          // as LIGGGHTS 3.8 does for moving meshes, on the particle's own spin.
          if constexpr (kHeat)
            defer(nx, ny, nz, ri - hits[h].d, vrx, vry, vrz, wxi, wyi, wzi + om_roll,
                  &mesh_shear_[3 * us], &mesh_heat_[6 * us]);
          hertz_mindlin<false>(pd, nx, ny, nz, ri - hits[h].d, ri, smi, vrx, vry, vrz, wxi, wyi,
                               wzi + om_roll, dt, &mesh_shear_[3 * us], cf);
          fx += cf.fx;
          fy += cf.fy;
          fz += cf.fz;
          tx += -ri * cf.cx + cf.mx;
          ty += -ri * cf.cy + cf.my;
          tz += -ri * cf.cz + cf.mz;
          loc.drill_force_z -= cf.fz;
          // Torque on the particles about the axis, along −z (the rotation sense): the moment
          // of the contact force, plus the rolling couple the drill exerts (M on the particle,
          // −M on the drill). The drive power is F·v_drill + M·ω_drill, ω_drill = −om ẑ.
          loc.drill_torque -= (qx - ax) * cf.fy - (qy - ay) * cf.fx + cf.mz;
          loc.drill_couple_torque -= cf.mz;
          loc.drill_power += cf.fx * vdx + cf.fy * vdy + cf.fz * vdz - om * cf.mz;
          ++loc.drill_contacts;
          if constexpr (kHeat) {
            double* hh = &mesh_heat_[6 * us];
            hh[0] += cf.a * dt;
            hh[5] = std::clamp(std::floor(hits[h].q.z / d_.element_length), 0.0,
                               double(d_.elements - 1));
          }
        }
        double* bf = &body_f_[6 * k];
        bf[0] = fx;
        bf[1] = fy;
        bf[2] = fz;
        bf[3] = tx;
        bf[4] = ty;
        bf[5] = tz;
        if constexpr (kHeat) body_nd_[k] = static_cast<std::uint8_t>(nd);
      }
    }
  }
}

void Dem::body_totals() {
  StepTotals tot;
  for (const StepTotals& c : body_chunks_) tot += c;  // chunk order
  for (std::size_t u = 0; u < tsum_.size(); ++u) {
    StepTotals& ts = tsum_[u];
    const bool first = u == 0;
    ts.drill_force_z = first ? tot.drill_force_z : 0.0;
    ts.drill_torque = first ? tot.drill_torque : 0.0;
    ts.drill_couple_torque = first ? tot.drill_couple_torque : 0.0;
    ts.drill_power = first ? tot.drill_power : 0.0;
    ts.drill_contacts = first ? tot.drill_contacts : 0;
    ts.wall_contacts = first ? tot.wall_contacts : 0;
    if (first) ts.dissipated_power += tot.dissipated_power;
  }
}

void Dem::compute_forces(bool book_heat) {
  // Forces on frozen particles stay zero (set_frozen clears them). Those of the free prefix
  // need no clearing: pair_forces assigns them (the sum of the thread buffers), and
  // body_pass adds to that.
  // Only a step books heat: forces evaluated outside one (construction, freezing, a reset)
  // span no time.
  // The drill and wall contacts are evaluated inside the pair loop's parallel region
  // (body_pass), their totals summed by chunk afterwards.
  const std::size_t nc = body_cand_.size();
  body_chunks_.assign((nc + kBodyChunk - 1) / kBodyChunk, StepTotals{});
  body_f_.resize(6 * nc);
  const bool heat = s_.accumulate_heat && book_heat;
  if (heat) {
    body_nd_.resize(nc);
    body_def_.resize(kBodyDeferSlots * nc);
    pair_forces<true>();
  } else {
    pair_forces<false>();
  }
  body_totals();
  StepTotals tot;
  for (const StepTotals& ts : tsum_) tot += ts;  // thread order: deterministic
  totals_ = tot;
}

void Dem::complete_kick() {
  if (!kick_pending_) return;
  kick_pending_ = false;
  const double h = 0.5 * s_.dt, g = s_.gravity;
  const std::uint8_t* fr = p_.frozen.data();
#pragma omp parallel num_threads(s_.threads)
  for (auto [i, i1] = owned_range(omp_get_thread_num()); i < i1; ++i)
    if (!fr[i]) half_kick(p_, i, h, g);
}

void Dem::step(bool defer_kick) {
  // Only the free prefix [0, na_) moves (owned_range splits it between the threads).
  const double dt = s_.dt, h = 0.5 * dt, g = s_.gravity;
  // The closing half kick of the step before, when it was deferred: applied first, with the
  // forces that step left (nothing ran in between), then this step's opening one.
  const bool pending = kick_pending_;
  kick_pending_ = false;
  // One pass: half kick (with the deferred one before it), drift, the rebuild criterion and
  // the packed copies the pair loop reads (valid unless the list is rebuilt, which may
  // re-order the particles). The kicks round as half_kick does.
  auto drift = [&]<bool kTwice>() {
    double *x = p_.x.data(), *y = p_.y.data(), *z = p_.z.data();
    double *vx = p_.vx.data(), *vy = p_.vy.data(), *vz = p_.vz.data();
    double *wx = p_.wx.data(), *wy = p_.wy.data(), *wz = p_.wz.data();
    const double* r = p_.radius.data();
    const double *x0 = x0_.data(), *y0 = y0_.data(), *z0 = z0_.data();
    const std::uint8_t* fr = p_.frozen.data();
    double* __restrict pos = pos_.data();
    double* __restrict vel = vel_.data();
    const double lim2 = 0.25 * s_.skin * s_.skin;
    bool any = false;
#pragma omp parallel num_threads(s_.threads) reduction(|| : any)
    for (auto [i, i1] = owned_range(omp_get_thread_num()); i < i1; ++i) {
      double xi = x[i], yi = y[i], zi = z[i];
      double vxi = vx[i], vyi = vy[i], vzi = vz[i], wxi = wx[i], wyi = wy[i], wzi = wz[i];
      if (!fr[i]) {
        const KickIncrement a = kick_increment(p_, i, h, g);
        if constexpr (kTwice) {
          vxi += a.vx, vyi += a.vy, vzi += a.vz, wxi += a.wx, wyi += a.wy, wzi += a.wz;
        }
        vxi += a.vx, vyi += a.vy, vzi += a.vz, wxi += a.wx, wyi += a.wy, wzi += a.wz;
        xi += dt * vxi, yi += dt * vyi, zi += dt * vzi;
        x[i] = xi, y[i] = yi, z[i] = zi;
        vx[i] = vxi, vy[i] = vyi, vz[i] = vzi, wx[i] = wxi, wy[i] = wyi, wz[i] = wzi;
      }
      const double dx = xi - x0[i], dy = yi - y0[i], dz = zi - z0[i];
      any |= dx * dx + dy * dy + dz * dz > lim2;
      pos[4 * i] = xi;
      pos[4 * i + 1] = yi;
      pos[4 * i + 2] = zi;
      pos[4 * i + 3] = r[i];
      vel[6 * i] = vxi;
      vel[6 * i + 1] = vyi;
      vel[6 * i + 2] = vzi;
      vel[6 * i + 3] = wxi;
      vel[6 * i + 4] = wyi;
      vel[6 * i + 5] = wzi;
    }
    return any;
  };
  const bool moved =  // some particle moved more than skin/2 since the last list build
      pending ? drift.template operator()<true>() : drift.template operator()<false>();
  packed_active_ = true;
  if (moved) {
    if (s_.reorder_every > 0 && (rebuilds_ % s_.reorder_every) == 0)
      reorder();
    else
      build_lists();
  } else if (drill_active() && drill_reach_floor() != cand_floor_z_) {
    find_body_candidates();  // the drill went deeper: the column below it comes in
  }
  compute_forces(true);
  kick_pending_ = true;
  if (!defer_kick) complete_kick();
  ++step_;
  work_ += totals_.drill_power * dt;
  if (s_.accumulate_heat) {
    const DrillState ds = drill_state();
    drive_work_ += totals_.drill_power * dt;
    torque_omega_ += totals_.drill_torque * ds.omega * dt;
    omega_sum_ += ds.omega * dt;
    ++heat_steps_;
  }
}

void Dem::take_thermal(ThermalStepInput& out) {
  complete_kick();
  const double dt = s_.dt;
  const double span = static_cast<double>(heat_steps_) * dt;
  out.dt = span;
  out.t0 = time() - span;
  out.pairs.clear();
  out.drill.clear();
  out.walls.clear();
  out.pairs.insert(out.pairs.end(), spilled_.begin(), spilled_.end());
  spilled_.clear();
  const std::size_t n = p_.size();
  if (s_.accumulate_heat) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::int32_t k = nb_start_[i]; k < nb_start_[i + 1]; ++k) {
        const std::size_t u = static_cast<std::size_t>(k);
        if (!has_heat(u)) continue;
        out.pairs.push_back(pair_heat(static_cast<std::int32_t>(i), u));
        nb_adt_[u] = 0.0;
        std::fill_n(&nb_pow_[4 * u], 4, 0.0);
      }
    for (std::size_t u = 0; u < kMeshSlots * n; ++u) {
      double* h = &mesh_heat_[6 * u];
      if (!nonzero5(h)) continue;
      out.drill.push_back({static_cast<std::int32_t>(u / kMeshSlots),
                           static_cast<std::int32_t>(h[5]), h[0], h[1] + h[2] + h[3] + h[4], h[1],
                           h[2], h[3], h[4]});
      std::fill(h, h + 6, 0.0);
    }
    for (const StaticPair& e : static_pairs_)
      out.pairs.push_back({e.i, e.j, e.a * span, 0.0, 0.0, 0.0, 0.0, 0.0});
    for (const StaticWall& e : static_walls_) out.walls.push_back({e.i, e.wall, e.a * span});
    for (std::size_t i = 0; i < n; ++i) {
      if (wall_adt_[i] != 0.0) out.walls.push_back({static_cast<std::int32_t>(i), 0, wall_adt_[i]});
      if (floor_adt_[i] != 0.0)
        out.walls.push_back({static_cast<std::int32_t>(i), 1, floor_adt_[i]});
      wall_adt_[i] = floor_adt_[i] = 0.0;
    }
  }
  out.drive_work = drive_work_;
  out.torque_omega_mean = span > 0 ? torque_omega_ / span : 0.0;
  out.mean_omega = span > 0 ? omega_sum_ / span : 0.0;
  drive_work_ = torque_omega_ = omega_sum_ = 0.0;
  heat_steps_ = 0;
}

// Checkpoint versions: "icedrlc1" (mechanics), "icedrlc2" (plus the frozen contacts the
// heat side integrates, in their order, so that a restarted heat run sums them alike).
constexpr std::uint64_t kStateV1 = 0x69636564726c6331ULL, kStateV2 = 0x69636564726c6332ULL;

bool Dem::has_heat(std::size_t k) const {
  return s_.accumulate_heat && (nb_adt_[k] != 0.0 || nonzero4(&nb_pow_[4 * k]));
}

PairExchange Dem::pair_heat(std::int32_t i, std::size_t k) const {
  const double* h = &nb_pow_[4 * k];
  return {i, nb_j_[k], nb_adt_[k], h[0] + h[1] + h[2] + h[3], h[0], h[1], h[2], h[3]};
}

void Dem::save(std::ostream& o) const {
  if (kick_pending_)
    throw core::InternalError("a checkpoint was asked for between the halves of a step's kick");
  // The file keeps the entries' heat sums interleaved, 5 per entry (∫a dt, then the four
  // power channels), as every checkpoint version has.
  const std::vector<double> nb_heat = [&] {
    std::vector<double> v(nb_adt_.size() * 5);
    for (std::size_t k = 0; k < nb_adt_.size(); ++k) {
      v[5 * k] = nb_adt_[k];
      for (int d = 0; d < 4; ++d) v[5 * k + 1 + d] = nb_pow_[4 * k + d];
    }
    return v;
  }();
  const std::uint64_t magic = kStateV2;
  write_pod(o, magic);
  write_pod(o, step_);
  write_pod(o, rebuilds_);
  write_pod(o, work_);
  write_pod(o, s_.threads);
  for (const auto* v :
       {&p_.x,           &p_.y,         &p_.z,      &p_.vx,      &p_.vy,       &p_.vz,
        &p_.wx,          &p_.wy,        &p_.wz,     &p_.fx,      &p_.fy,       &p_.fz,
        &p_.tx,          &p_.ty,        &p_.tz,     &p_.radius,  &p_.mass,     &p_.inv_mass,
        &p_.inv_inertia, &nb_shear_,    &nb_heat,   &x0_,        &y0_,         &z0_,
        &wall_shear_,    &floor_shear_, &wall_adt_, &floor_adt_, &mesh_shear_, &mesh_heat_})
    write_vec(o, *v);
  write_vec(o, p_.material);
  write_vec(o, p_.id);
  write_vec(o, p_.frozen);
  write_vec(o, nb_start_);
  write_vec(o, nb_j_);
  write_vec(o, mesh_tri_);
  write_pod(o, StoredTotals::of(totals_));
  write_vec(o, static_pairs_);
  write_vec(o, static_walls_);
}

void Dem::load(std::istream& in) {
  kick_pending_ = false;
  std::uint64_t magic = 0;
  read_pod(in, magic);
  if (magic != kStateV1 && magic != kStateV2)
    throw core::InputError("not an icedrill checkpoint (bad magic number)");
  read_pod(in, step_);
  read_pod(in, rebuilds_);
  read_pod(in, work_);
  int threads = 0;
  read_pod(in, threads);
  std::vector<double> nb_heat;  // 5 per entry, interleaved (save)
  for (auto* v :
       {&p_.x,           &p_.y,         &p_.z,      &p_.vx,      &p_.vy,       &p_.vz,
        &p_.wx,          &p_.wy,        &p_.wz,     &p_.fx,      &p_.fy,       &p_.fz,
        &p_.tx,          &p_.ty,        &p_.tz,     &p_.radius,  &p_.mass,     &p_.inv_mass,
        &p_.inv_inertia, &nb_shear_,    &nb_heat,   &x0_,        &y0_,         &z0_,
        &wall_shear_,    &floor_shear_, &wall_adt_, &floor_adt_, &mesh_shear_, &mesh_heat_})
    read_vec(in, *v);
  read_vec(in, p_.material);
  read_vec(in, p_.id);
  read_vec(in, p_.frozen);
  read_vec(in, nb_start_);
  read_vec(in, nb_j_);
  read_vec(in, mesh_tri_);
  StoredTotals st{};
  read_pod(in, st);
  totals_ = st.totals();
  // A state saved without heat (a settled bed) carries no per-entry heat sums; a Dem that
  // accumulates them needs one zeroed slot per list entry (heat side, issue 5).
  const std::size_t entries = nb_j_.size();
  nb_adt_.assign(s_.accumulate_heat ? entries : 0, 0.0);
  nb_pow_.assign(s_.accumulate_heat ? 4 * entries : 0, 0.0);
  if (s_.accumulate_heat && nb_heat.size() == 5 * entries)
    for (std::size_t k = 0; k < entries; ++k) {
      nb_adt_[k] = nb_heat[5 * k];
      for (int d = 0; d < 4; ++d) nb_pow_[4 * k + d] = nb_heat[5 * k + 1 + d];
    }
  init_grid();
  precompute_pairs();
  count_active();
  packed_frozen_ = packed_active_ = false;
  pos_.resize(4 * p_.size());
  vel_.resize(6 * p_.size());
  find_body_candidates();
  if (magic == kStateV2) {
    read_vec(in, static_pairs_);
    read_vec(in, static_walls_);
  } else {
    find_static_contacts();
  }
  tsum_.assign(static_cast<std::size_t>(s_.threads), StepTotals{});
}

}  // namespace icedrill::engine
