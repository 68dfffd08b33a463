#include "icedrill/engine/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/progress.h"
#include "icedrill/engine/auger.h"
#include "icedrill/engine/heat/heat_model.h"
#include "icedrill/engine/run_file.h"

namespace icedrill::engine {

core::Json RunSummary::to_json() const {
  core::Json j = {
      {"particles", particles},
      {"steps", steps},
      {"simulated_time_s", simulated_time},
      {"wall_time_s", wall_time},
      {"loop_time_s", loop_time},
      {"loop_cpu_time_s", loop_cpu_time},
      {"particle_steps_per_s",
       loop_time > 0 ? static_cast<double>(particles) * static_cast<double>(steps) / loop_time
                     : 0.0},
      {"timestep_s", dt},
      {"final_depth_mm", final_depth * 1e3},
      {"mean_torque_n_m", mean_torque},
      {"mean_couple_torque_n_m", mean_couple_torque},
      {"mean_force_n", mean_force},
      {"drive_work_j", work},
      {"kinetic_energy_j", kinetic_energy},
      {"mean_coordination", mean_coordination},
      {"neighbour_rebuilds", rebuilds},
      {"bed_from_cache", bed_from_cache},
      {"bed_top_mm", bed_top * 1e3},
      {"bed_surface_mm", bed_surface * 1e3},
      {"bed_trimmed_particles", bed_trimmed},
      {"frozen_particles", frozen},
      {"thawed_particles", thawed},
      {"heat", heat}};
  if (!heat_summary.is_null()) j["lanes"] = heat_summary;  // issue 5: one entry per lane
  return j;
}

DrillSettings drill_settings(const Scenario& sc, double bed_top) {
  DrillSettings d;
  if (sc.drill.geometry == "none") return d;
  d.enabled = true;
  d.mesh = sc.drill.geometry == "stl" ? read_stl(sc.drill.stl_file, sc.drill.stl_scale)
                                      : make_auger(sc.drill.auger);
  d.motion = DrillMotion(bed_top + sc.drill.start_gap, sc.phases);
  d.elements = sc.drill.elements;
  d.length = sc.drill.auger.length;
  d.element_length = sc.drill.auger.length / sc.drill.elements;
  d.outer_radius = sc.drill.auger.outer_radius;
  d.shaft_radius = sc.drill.auger.shaft_radius;
  if (sc.drill.geometry == "stl") {
    double zmax = 0.0;
    for (const Triangle& t : d.mesh.triangles)
      for (const Vec3& v : {t.a, t.b, t.c}) zmax = std::max(zmax, v.z);
    d.outer_radius = max_radius_about_z(d.mesh);
    d.length = zmax;
    d.element_length = zmax / sc.drill.elements;
  }
  return d;
}

MechanicalContext mechanical_context(const Scenario& sc, const Particles& p, double bed_top) {
  MechanicalContext ctx;
  ctx.soil_youngs_sim = sc.soil.youngs();
  ctx.soil_poisson = sc.soil.poisson;
  ctx.drill_youngs = sc.drill_material.youngs();
  ctx.drill_poisson = sc.drill_material.poisson;
  ctx.mechanical_dt = sc.dt();
  ctx.bucket_radius = sc.bed.bucket_radius;
  ctx.floor_z = 0.0;
  ctx.bed_top_z = bed_top;
  ctx.radius = p.radius;
  ctx.mass = p.mass;
  const DrillSettings d0 = drill_settings(sc, bed_top);
  DrillView v;
  v.tip_z = bed_top + sc.drill.start_gap;
  v.elements = d0.elements;
  v.element_length = d0.element_length;
  v.outer_radius = d0.outer_radius;
  v.shaft_radius = d0.shaft_radius;
  ctx.drill = v;
  return ctx;
}

std::vector<std::uint8_t> far_field_mask(const Scenario& sc, const Particles& p, double bed_top) {
  std::vector<std::uint8_t> m(p.size(), 0);
  if (!sc.bed.freeze) return m;
  // From the deepest bit position, or, when the frozen region follows the bit, from where it
  // starts (the run thaws particles as it descends).
  double deepest = bed_top + sc.drill.start_gap;
  double z = deepest;
  if (!sc.bed.freeze_follow)
    for (const MotionPhase& ph : sc.phases) {
      z -= ph.feed_speed * ph.duration;
      deepest = std::min(deepest, z);
    }
  for (std::size_t i = 0; i < p.size(); ++i)
    m[i] =
        in_far_field(p.x[i], p.y[i], p.z[i], deepest - sc.bed.freeze_below, sc.bed.freeze_radius);
  return m;
}

double followed_freeze_limit(const Scenario& sc, const DrillMotion& motion, double t) {
  // Whole steps of the deepest travel so far: the limit depends on the time alone, so a
  // restart recomputes it, and thawing does not depend on any output setting.
  const double travel = motion.start_tip_z() - motion.deepest_until(t);
  const double steps = std::floor(travel / sc.bed.freeze_thaw_step);
  return motion.start_tip_z() - steps * sc.bed.freeze_thaw_step - sc.bed.freeze_below;
}

namespace {

const char kCkptMagic[] = "icedrill-checkpoint 1\n";

struct Recorder {
  Series series;
  double force_sum = 0, torque_sum = 0, couple_sum = 0, power_sum = 0;
  std::int64_t n = 0;
};

void write_string(std::ostream& o, const std::string& s) {
  const std::uint64_t n = s.size();
  o.write(reinterpret_cast<const char*>(&n), 8);
  o.write(s.data(), static_cast<std::streamsize>(n));
}
std::string read_string(std::istream& in) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), 8);
  if (!in || n > (1ull << 32)) throw core::InputError("checkpoint is truncated or corrupt");
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  if (!in) throw core::InputError("checkpoint is truncated");
  return s;
}

// After the mechanics a checkpoint holds one byte (1: the heat model's state follows as a
// string, 0: none); one written before heat runs could restart ends with the mechanics.
void save_checkpoint(const std::string& path, const Scenario& sc, const Dem& dem,
                     const Recorder& rec, double bed_top, const std::string* heat_state) {
  std::ostringstream o;
  o.write(kCkptMagic, sizeof kCkptMagic - 1);
  write_string(o, sc.doc.dump());
  o.write(reinterpret_cast<const char*>(&bed_top), 8);
  const std::uint64_t ncol = rec.series.names.size();
  o.write(reinterpret_cast<const char*>(&ncol), 8);
  for (const std::string& name : rec.series.names) {
    write_string(o, name);
    const auto& c = rec.series.columns.at(name);
    write_string(o, std::string(reinterpret_cast<const char*>(c.data()), c.size() * 8));
  }
  dem.save(o);
  const std::uint8_t has_heat = heat_state ? 1 : 0;
  o.write(reinterpret_cast<const char*>(&has_heat), 1);
  if (heat_state) write_string(o, *heat_state);
  core::write_file_atomic(path, o.str());
}

// The head of a checkpoint: the magic, the scenario it was written for (checked against
// `sc`) and the drill's start height over the bed it ran on, which it returns.
double read_checkpoint_head(std::istream& in, const std::string& path, const Scenario& sc) {
  std::string magic(sizeof kCkptMagic - 1, '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in || magic != kCkptMagic)
    throw core::InputError("'" + path + "' is not an icedrill checkpoint", "--restart",
                           "give a file written by icedrill simulate");
  if (read_string(in) != sc.doc.dump())
    throw core::InputError("checkpoint '" + path + "' was written for a different scenario",
                           "--restart", "restart with the scenario that wrote it");
  double bed_top = 0.0;
  in.read(reinterpret_cast<char*>(&bed_top), 8);
  if (!in) throw core::InputError("checkpoint '" + path + "' is truncated", "--restart", "");
  return bed_top;
}

// The drill's start height a checkpoint was written over (its head read, the rest not).
double checkpoint_bed_top(const std::string& path, const Scenario& sc) {
  std::ifstream f(path, std::ios::binary);
  if (!f)
    throw core::InputError("cannot read checkpoint '" + path + "'", "--restart", "check the path");
  return read_checkpoint_head(f, path, sc);
}

// A checkpoint continues only over the settled bed it was written on. The drill's motion,
// the heat side's context and the far-field mask are set up from the bed this run prepared,
// before the checkpoint's state replaces the particles; a bed settled again with another
// thread count (the settling is reproducible per thread count only) is another packing with
// another drill start height, and the checkpoint's particles would meet the auger where it
// never was (a runaway within a few hundred steps, or a quietly wrong run). The start height,
// the highest particle top under the drill, differs between two packings in practice always.
void check_restart_bed(const std::string& path, double ckpt_top, const PreparedBed& bed) {
  if (ckpt_top == bed.top_z) return;
  std::ostringstream o;
  o.precision(12);
  o << "checkpoint '" << path << "' was written over another settled bed: the drill started at "
    << ckpt_top * 1e3 << " mm there and at " << bed.top_z * 1e3 << " mm over this run's bed ("
    << (bed.from_cache ? "loaded from " + bed.cache_file : std::string("settled now")) << ")";
  throw core::InputError(o.str(), "--restart",
                         "restart beside the bed cache (bed.cache_dir) of the run that wrote it, "
                         "or with no cache and that run's thread count, which settles the same "
                         "bed again");
}

// Returns whether the checkpoint carries a heat state (then in heat_state).
bool load_checkpoint(const std::string& path, const Scenario& sc, Dem& dem, Recorder& rec,
                     double& bed_top, std::string& heat_state) {
  std::istringstream in(core::read_text_file(path));
  bed_top = read_checkpoint_head(in, path, sc);
  std::uint64_t ncol = 0;
  in.read(reinterpret_cast<char*>(&ncol), 8);
  for (std::uint64_t k = 0; k < ncol && in; ++k) {
    const std::string name = read_string(in);
    const std::string raw = read_string(in);
    std::vector<double> c(raw.size() / 8);
    std::memcpy(c.data(), raw.data(), c.size() * 8);
    rec.series.names.push_back(name);
    rec.series.columns[name] = std::move(c);
  }
  dem.load(in);
  char has_heat = 0;
  if (!in.get(has_heat)) return false;
  if (has_heat != 1) return false;
  heat_state = read_string(in);
  return true;
}

}  // namespace

RunSummary run_simulation(const Scenario& sc, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  RunSummary sum;
  // The heat section is checked before the bed is settled (which can take minutes).
  if (opt.heat) validate_heat(sc.doc, sc.source);
  // A restart's checkpoint is checked before the bed is prepared too (its scenario), and
  // against it after (the bed it ran over).
  const double ckpt_top = opt.restart.empty() ? 0.0 : checkpoint_bed_top(opt.restart, sc);
  const PreparedBed bed = prepare_bed(sc, opt.threads, opt.progress);
  if (!opt.restart.empty()) check_restart_bed(opt.restart, ckpt_top, bed);
  sum.bed_from_cache = bed.from_cache;
  double bed_top = bed.top_z;
  const double dt = sc.dt();
  sum.dt = dt;

  std::unique_ptr<ThermalCoupling> coupling;
  int substeps = 1;
  core::Json heat_summary;
  std::unique_ptr<HeatModel> heat_model;
  bool heat_on = false;
  {
    // A first Dem to know the particles at t = 0 for the heat side's context.
    Dem probe = make_dem(sc, bed.state, 1, DrillSettings{}, false);
    if (opt.heat) {
      const MechanicalContext ctx = mechanical_context(sc, probe.particles(), bed_top);
      heat_model = make_heat_model(sc.doc, sc.source, ctx);
      if (heat_model) {
        substeps = std::max(1, heat_model->substeps());
        heat_on = true;
      }
    }
  }
  bool contact_power = true;
  if (heat_model) contact_power = heat_model->needs_contact_power();
  Dem dem =
      make_dem(sc, bed.state, opt.threads, drill_settings(sc, bed_top), heat_on, contact_power);
  if (sc.bed.start_at_rest) dem.reset_at_rest();
  const std::vector<std::uint8_t> mask = far_field_mask(sc, dem.particles(), bed_top);
  // The heat side follows every re-ordering, including the one that puts frozen particles
  // last.
  if (heat_model)
    dem.set_permute_listener(
        [hm = heat_model.get()](std::span<const std::int32_t> m) { hm->permute(m); });
  if (sc.bed.freeze) dem.set_frozen(mask);

  Recorder rec;
  // A heat run restarts only from a checkpoint with the heat model's state (written at the
  // end of a thermal step): from the mechanics alone it would carry on from the initial
  // temperatures, silently wrong.
  std::string heat_state;
  bool restart_heat = false;
  if (!opt.restart.empty())
    restart_heat = load_checkpoint(opt.restart, sc, dem, rec, bed_top, heat_state);
  // Frozen at the start of this invocation (a restart's come from its checkpoint; --thaw
  // frees them after the heat side has its state, below).
  for (std::uint8_t f : dem.particles().frozen) sum.frozen += f;
  if (!opt.restart.empty() && heat_on && !restart_heat)
    throw core::InputError("--restart '" + opt.restart + "' holds no heat state", sc.source,
                           "it was written at a runaway stop or by an older icedrill: run this "
                           "heat scenario from t = 0");
  ThermalCoupling* hc = nullptr;
  hc = heat_model.get();
  auto view_of = [](const Dem& d) {
    const Particles& p = d.particles();
    return ParticleView{p.x, p.y, p.z, p.radius, p.mass, p.material};
  };
  if (hc) {
    dem.set_permute_listener([hc](std::span<const std::int32_t> m) { hc->permute(m); });
    hc->begin(view_of(dem), dem.drill_view());
  }
  if (heat_model && restart_heat) {
    std::istringstream hs(heat_state);
    try {
      heat_model->load(hs);
    } catch (const core::InputError& e) {
      throw core::InputError("--restart '" + opt.restart + "': " + e.what(), sc.source,
                             "restart with the checkpoint this scenario wrote");
    }
  }

  // A checkpoint is written at the end of a thermal step, where the followed freeze thaws
  // too, so the heat side meets the thawed contacts at a step boundary.
  const bool thaw_all = opt.thaw && !opt.restart.empty();
  if (thaw_all) {
    const double inf = std::numeric_limits<double>::infinity();
    sum.thawed += dem.thaw(-inf, inf);
  }

  std::unique_ptr<RunFileWriter> file;
  if (!opt.output.empty()) {
    file = std::make_unique<RunFileWriter>(opt.output);
    file->write_meta(sc.doc.dump(2), opt.version,
                     {{"timestep_s", dt},
                      {"particles", static_cast<double>(dem.particles().size())},
                      {"bed_top_z_m", bed_top},
                      {"bed_surface_z_m", bed.surface_z},
                      {"threads", opt.threads}});
  }
  const std::string ckpt_path =
      !opt.checkpoint_path.empty()
          ? opt.checkpoint_path
          : (opt.output.empty() ? std::string("icedrill.checkpoint") : opt.output + ".checkpoint");

  double t_end = sc.duration();
  if (opt.stop_time >= 0) t_end = std::min(t_end, opt.stop_time);
  const std::int64_t total_steps = static_cast<std::int64_t>(std::llround(t_end / dt));
  const std::int64_t every_series =
      std::max<std::int64_t>(1, std::llround(sc.output.series_interval / dt));
  const std::int64_t every_snap =
      sc.output.snapshot_interval > 0
          ? std::max<std::int64_t>(1, std::llround(sc.output.snapshot_interval / dt))
          : 0;
  const std::int64_t ckpt_step = opt.checkpoint_at >= 0 ? std::llround(opt.checkpoint_at / dt) : -1;
  const std::int64_t every_ckpt =
      sc.output.checkpoint_interval > 0
          ? std::max<std::int64_t>(1, std::llround(sc.output.checkpoint_interval / dt))
          : 0;
  // A checkpoint of a heat run carries the heat model's state; it is written at the end of a
  // thermal step, when the mechanics holds no heat that the model has not yet taken.
  auto checkpoint = [&] {
    std::string hs;
    if (heat_model) {
      std::ostringstream o;
      heat_model->save(o);
      hs = o.str();
    }
    save_checkpoint(ckpt_path, sc, dem, rec, bed_top, heat_on ? &hs : nullptr);
    if (opt.on_checkpoint) opt.on_checkpoint(dem.time(), t_end);
  };
  const std::int64_t first = dem.step_count();
  const std::size_t n = dem.particles().size();
  sum.particles = n;
  sum.heat = heat_on;
  double rmax = 0.0;
  for (double r : dem.particles().radius) rmax = std::max(rmax, r);

  auto snapshot = [&] {
    if (file) {
      const DrillState ds = dem.drill_state();
      std::vector<std::pair<std::string, std::vector<double>>> fields;
      // Per-lane particle temperatures (°C) for ParaView, in the particles' current order.
      if (heat_model) {
        const auto names = heat_model->snapshot_fields();
        const auto& temp = heat_model->particle_temperatures();
        for (std::size_t l = 0; l < names.size(); ++l) {
          std::vector<double> c(static_cast<std::size_t>(temp.rows()));
          for (std::size_t i = 0; i < c.size(); ++i)
            c[i] = temp(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(l)) - 273.15;
          fields.emplace_back(names[l], std::move(c));
        }
      }
      file->add_snapshot(dem.time(), dem.particles(), ds.tip_z, ds.angle, fields);
    }
  };
  auto check_runaway = [&] {
    const Particles& p = dem.particles();
    double vmax2 = 0.0;
    std::string bad;
    for (std::size_t i = 0; i < n && bad.empty(); ++i) {
      const double v2 = p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i];
      vmax2 = std::max(vmax2, v2);
      const double rxy = std::hypot(p.x[i], p.y[i]);
      if (!std::isfinite(v2) || !std::isfinite(p.x[i] + p.y[i] + p.z[i]))
        bad = "particle " + std::to_string(p.id[i]) + " has a non-finite state";
      else if (rxy > sc.bed.bucket_radius + 2 * rmax || p.z[i] < -2 * rmax ||
               p.z[i] > bed_top + 1.0)
        bad = "particle " + std::to_string(p.id[i]) +
              " left the domain (r = " + std::to_string(rxy * 1e3) +
              " mm, z = " + std::to_string(p.z[i] * 1e3) + " mm)";
    }
    if (bad.empty() && vmax2 > sc.solver.max_speed * sc.solver.max_speed)
      bad = "runaway kinetic energy: a particle moves at " + std::to_string(std::sqrt(vmax2)) +
            " m/s, above solver.max_speed_m_s = " + std::to_string(sc.solver.max_speed);
    if (!bad.empty()) {
      // Mid thermal step: the mechanics only (a heat run cannot restart from it).
      save_checkpoint(ckpt_path, sc, dem, rec, bed_top, nullptr);
      throw core::InternalError("the simulation stopped at t = " + std::to_string(dem.time()) +
                                " s: " + bad + ", " + sc.source +
                                ", reduce solver.timestep_s or check the materials; checkpoint "
                                "written to " +
                                ckpt_path);
    }
  };
  auto sample = [&] {
    const DrillState ds = dem.drill_state();
    const StepTotals& tt = dem.totals();
    const double k = rec.n > 0 ? 1.0 / static_cast<double>(rec.n) : 1.0;
    Series& s = rec.series;
    s.add("time", dem.time());
    s.add("depth", bed_top - ds.tip_z);
    s.add("tip_z", ds.tip_z);
    s.add("angle", ds.angle);
    s.add("force", rec.n > 0 ? rec.force_sum * k : tt.drill_force_z);
    s.add("torque", rec.n > 0 ? rec.torque_sum * k : tt.drill_torque);
    s.add("torque_couple", rec.n > 0 ? rec.couple_sum * k : tt.drill_couple_torque);
    s.add("power", rec.n > 0 ? rec.power_sum * k : tt.drill_power);
    s.add("work", dem.work());
    s.add("kinetic_energy", dem.particles().kinetic_energy());
    s.add("pair_contacts", static_cast<double>(tt.pair_contacts));
    s.add("drill_contacts", static_cast<double>(tt.drill_contacts));
    s.add("wall_contacts", static_cast<double>(tt.wall_contacts));
    s.add("rebuilds", static_cast<double>(dem.rebuilds()));
    rec.force_sum = rec.torque_sum = rec.couple_sum = rec.power_sum = 0.0;
    rec.n = 0;
  };
  if (first == 0) {
    sample();
    snapshot();
  }
  core::Progress bar("simulate", t_end, "s", opt.progress && core::Progress::stderr_is_terminal());
  ThermalStepInput tin;
  const auto loop0 = std::chrono::steady_clock::now();
  auto cpu_now = [] {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const double cpu0 = cpu_now();
  const std::int64_t rebuilds0 = dem.rebuilds();
  bool ckpt_due = false;
  const bool follow = sc.bed.freeze && sc.bed.freeze_follow && !thaw_all;
  const DrillMotion motion(bed_top + sc.drill.start_gap, sc.phases);
  // Where the last thaw left the limit (a restart's checkpoint comes after its step's thaw).
  double thaw_limit = follow ? followed_freeze_limit(sc, motion, dem.time()) : 0.0;
  // Whether anything below reads or changes the particles after step s; when nothing does,
  // the step leaves its closing half kick to the next one (Dem::step).
  auto observed = [&](std::int64_t s) {
    const bool thermal_end = hc && s % substeps == 0;
    return thermal_end || s % every_series == 0 || s == total_steps ||
           (follow && !hc &&
            followed_freeze_limit(sc, motion, static_cast<double>(s) * dem.settings().dt) <
                thaw_limit) ||
           (every_snap > 0 && s % every_snap == 0) || s == ckpt_step ||
           (every_ckpt > 0 && s % every_ckpt == 0) || ckpt_due;
  };
  for (std::int64_t k = first; k < total_steps; ++k) {
    dem.step(!observed(dem.step_count() + 1));
    const StepTotals& tt = dem.totals();
    rec.force_sum += tt.drill_force_z;
    rec.torque_sum += tt.drill_torque;
    rec.couple_sum += tt.drill_couple_torque;
    rec.power_sum += tt.drill_power;
    ++rec.n;
    const std::int64_t s = dem.step_count();
    if (hc && s % substeps == 0) {
      dem.take_thermal(tin);
      hc->advance(tin, view_of(dem), dem.drill_view());
    }
    if (s % every_series == 0 || s == total_steps) {
      sample();
      check_runaway();
      if (bar.enabled()) {
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - loop0).count();
        std::ostringstream extra;
        extra.precision(3);
        extra << static_cast<double>(s - first) / std::max(el, 1e-9) << " steps/s";
        bar.update(dem.time(), extra.str());
      }
    }
    // A frozen far field that follows the bit: when the limit has moved by a thaw step, the
    // particles above it thaw, at the end of a thermal step (the heat side integrates the
    // frozen contacts per thermal step) and before any checkpoint of the same step.
    if (follow && (!hc || s % substeps == 0)) {
      const double limit = followed_freeze_limit(sc, motion, dem.time());
      if (limit < thaw_limit) {
        sum.thawed += dem.thaw(limit, sc.bed.freeze_radius);
        thaw_limit = limit;
      }
    }
    if (every_snap > 0 && (s % every_snap == 0 || s == total_steps)) snapshot();
    if (s == ckpt_step || (every_ckpt > 0 && s % every_ckpt == 0)) ckpt_due = true;
    // With heat, at the end of the thermal step in progress.
    if (ckpt_due && (!hc || s % substeps == 0)) {
      checkpoint();
      ckpt_due = false;
    }
  }
  if (hc) {
    dem.take_thermal(tin);
    if (tin.dt > 0) hc->advance(tin, view_of(dem), dem.drill_view());
    // A checkpoint still due (the run stopped inside a thermal step): the state after that
    // shortened step.
    if (ckpt_due) checkpoint();
    hc->finish(dem.time());
  }
  bar.finish();
  sum.steps = dem.step_count() - first;
  sum.simulated_time = dem.time();
  sum.final_depth = bed_top - dem.drill_state().tip_z;
  sum.work = dem.work();
  sum.kinetic_energy = dem.particles().kinetic_energy();
  sum.mean_coordination = 2.0 * static_cast<double>(dem.totals().pair_contacts) /
                          static_cast<double>(std::max<std::size_t>(1, n));
  sum.rebuilds = dem.rebuilds() - rebuilds0;
  sum.bed_top = bed_top;
  sum.bed_surface = bed.surface_z;
  sum.bed_trimmed = bed.trimmed;
  {
    const auto& tq = rec.series.columns["torque"];
    const auto& fz = rec.series.columns["force"];
    const auto& tc = rec.series.columns["torque_couple"];
    const std::size_t m = tq.size(), k0 = m - std::max<std::size_t>(1, m / 10);
    double a = 0, b = 0, c = 0;
    for (std::size_t k = k0; k < m; ++k) {
      a += tq[k];
      b += fz[k];
      c += k < tc.size() ? tc[k] : 0.0;
    }
    sum.mean_couple_torque = c / static_cast<double>(m - k0);
    sum.mean_torque = a / static_cast<double>(m - k0);
    sum.mean_force = b / static_cast<double>(m - k0);
  }
  if (file) {
    file->write_series(rec.series);
    if (heat_model) heat_model->write_hdf5(file->file_id());
    file->commit(sc.output.xdmf);
  }
  if (!opt.series_csv.empty()) {
    // The same columns as /series in the run file, one row per sample.
    std::ostringstream o;
    o.precision(17);
    const Series& se = rec.series;
    for (std::size_t c = 0; c < se.names.size(); ++c) o << (c ? "," : "") << se.names[c];
    o << '\n';
    for (std::size_t r = 0; r < se.rows(); ++r) {
      for (std::size_t c = 0; c < se.names.size(); ++c) {
        const auto& col = se.columns.at(se.names[c]);
        o << (c ? "," : "") << (r < col.size() ? col[r] : 0.0);
      }
      o << '\n';
    }
    core::write_file_atomic(opt.series_csv, o.str());
  }
  if (heat_model) {
    heat_summary = core::Json::array();
    for (const auto& r : heat_model->results()) heat_summary.push_back(r.to_json());
  }
  sum.heat_summary = heat_summary;
  sum.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // The rate counts the stepping loop only (not bed preparation), as in the benchmarks.
  const double loop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop0).count();
  sum.loop_time = loop_s;
  sum.loop_cpu_time = cpu_now() - cpu0;
  return sum;
}

}  // namespace icedrill::engine
