#include "icedrill/diagnose/engine_simulator.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/units.h"
#include "icedrill/engine/bed.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/simulation.h"

namespace icedrill::diagnose {
namespace {

using core::Json;

// CPU time of the process, or of the calling thread only (a one-thread mechanical run may
// share the process with other runs going on side by side: the process clock would count
// theirs too).
double cpu_now(bool this_thread = false) {
  timespec ts{};
  clock_gettime(this_thread ? CLOCK_THREAD_CPUTIME_ID : CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// The heat terms of the paper's model, which the engine uses when heat.terms is absent
// (docs/heat.md, `heat.terms`).
const std::vector<std::string> kPaperTerms = {"contact_conduction", "drill_conduction", "friction",
                                              "drill_axial"};
constexpr const char* kThermalMaterialKeys[] = {"thermal_conductivity",
                                                "specific_heat",
                                                "initial_temperature_c",
                                                "moisture_content",
                                                "emissivity",
                                                "k_model",
                                                "cp_model",
                                                "real_shear_modulus",
                                                "real_youngs_modulus"};
constexpr const char* kCommonHeatKeys[] = {
    "enabled", "lanes", "thermal_dt_s", "probe_interval_s", "stability_safety", "sample", "drill"};

// Accumulates the thermal steps of one window into a TraceStep (indices by original id).
class WindowMerger {
 public:
  void add(const engine::ThermalStepInput& in, const std::vector<std::int32_t>& id) {
    if (steps_ == 0) {
      cur_ = TraceStep{};
      cur_.t0 = in.t0;
      pairs_.clear();
      drill_.clear();
      walls_.clear();
    }
    ++steps_;
    cur_.dt += in.dt;
    cur_.drive_work += in.drive_work;
    cur_.torque_omega_mean += in.torque_omega_mean * in.dt;  // ∫ until close()
    cur_.mean_omega += in.mean_omega * in.dt;
    for (const auto& p : in.pairs) {
      std::int32_t a = id[std::size_t(p.i)], b = id[std::size_t(p.j)];
      if (a > b) std::swap(a, b);
      auto& s = pairs_[key(a, b)];
      s.i = a;
      s.j = b;
      s.radius_time += p.radius_time;
      s.energy += p.energy;
    }
    for (const auto& c : in.drill) {
      const std::int32_t a = id[std::size_t(c.particle)];
      auto& s = drill_[key(a, c.element)];
      s.particle = a;
      s.element = c.element;
      s.radius_time += c.radius_time;
      s.energy += c.energy;
    }
    for (const auto& w : in.walls) {
      const std::int32_t a = id[std::size_t(w.particle)];
      auto& s = walls_[key(a, w.wall)];
      s.particle = a;
      s.wall = w.wall;
      s.radius_time += w.radius_time;
    }
  }
  int steps() const { return steps_; }
  TraceStep close(const engine::ParticleView& p, const engine::DrillView& d,
                  const std::vector<std::int32_t>& id) {
    TraceStep out = std::move(cur_);
    if (out.dt > 0.0) {
      out.torque_omega_mean /= out.dt;
      out.mean_omega /= out.dt;
    }
    out.pairs.reserve(pairs_.size());
    for (const auto& [k, v] : pairs_) out.pairs.push_back(v);
    for (const auto& [k, v] : drill_) out.drill.push_back(v);
    for (const auto& [k, v] : walls_) out.walls.push_back(v);
    out.drill_view = d;
    const std::size_t n = p.x.size();
    out.x.resize(n);
    out.y.resize(n);
    out.z.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto o = std::size_t(id[i]);
      out.x[o] = p.x[i];
      out.y[o] = p.y[i];
      out.z[o] = p.z[i];
    }
    steps_ = 0;
    return out;
  }

 private:
  static std::uint64_t key(std::int32_t a, std::int32_t b) {
    return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
  }
  int steps_ = 0;
  TraceStep cur_;
  std::map<std::uint64_t, TraceStep::Pair> pairs_;
  std::map<std::uint64_t, TraceStep::Drill> drill_;
  std::map<std::uint64_t, TraceStep::Wall> walls_;
};

// A replay step as the heat side's input (original-id order throughout).
engine::ThermalStepInput to_input(const TraceStep& s) {
  engine::ThermalStepInput in;
  in.t0 = s.t0;
  in.dt = s.dt;
  in.drive_work = s.drive_work;
  in.torque_omega_mean = s.torque_omega_mean;
  in.mean_omega = s.mean_omega;
  in.pairs.reserve(s.pairs.size());
  for (const auto& p : s.pairs) {
    engine::PairExchange e;
    e.i = p.i;
    e.j = p.j;
    e.radius_time = p.radius_time;
    e.energy = p.energy;
    in.pairs.push_back(e);
  }
  for (const auto& c : s.drill) {
    engine::DrillExchange e;
    e.particle = c.particle;
    e.element = c.element;
    e.radius_time = c.radius_time;
    e.energy = c.energy;
    in.drill.push_back(e);
  }
  for (const auto& w : s.walls) in.walls.push_back({w.particle, w.wall, w.radius_time});
  return in;
}

// Sensor names of docs/recording.md from one lane's results.
void add_sample(Series& s, double t, const engine::heat::LaneResult& r) {
  s.time_s.push_back(t);
  auto put = [&](const std::string& name, double v) { s.sensors_c[name].push_back(v); };
  put("bit", r.bit_temperature_c);
  put("bit_element", r.bit_element_c);
  put("sample", r.sample_mean_temperature_c);
  put("sample_min", r.sample_min_temperature_c);
  put("sample_max", r.sample_max_temperature_c);
  put("sample_peak", r.sample_peak_temperature_c);
  for (std::size_t e = 0; e < r.drill_elements_c.size(); ++e)
    put("element_" + std::to_string(e), r.drill_elements_c[e]);
}

void set_path(Json& doc, const std::string& path, const Json& value) {
  Json* node = &doc;
  const auto parts = core::split(path, '.');
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    if (!node->contains(parts[k]) || !(*node)[parts[k]].is_object())
      (*node)[parts[k]] = Json::object();
    node = &(*node)[parts[k]];
  }
  (*node)[parts.back()] = value;
}

// Binary writing/reading of plain values (the trace file is read only by this code, on the
// machine family that wrote it; the header records the format and sizes).
class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void put_vec(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_str(const std::string& s) {
    put<std::uint64_t>(s.size());
    out_ += s;
  }
  std::string& str() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& data, std::string path) : d_(data), path_(std::move(path)) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, d_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> get_vec() {
    const auto n = get<std::uint64_t>();
    if (n > (d_.size() - pos_) / sizeof(T)) bad();
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), d_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_str() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = d_.substr(pos_, n);
    pos_ += n;
    return s;
  }

 private:
  void need(std::size_t n) {
    if (n > d_.size() - pos_) bad();
  }
  [[noreturn]] void bad() {
    throw core::InputError("trace file is truncated or corrupt", path_,
                           "delete it and let icedrill diagnose --run write it again");
  }
  const std::string& d_;
  std::string path_;
  std::size_t pos_ = 0;
};

// DrillView field by field (the struct has padding, whose bytes are undefined).
void put_view(Writer& w, const engine::DrillView& v) {
  for (double x : {v.axis_x, v.axis_y, v.tip_z, v.angle, v.omega, v.feed_speed, v.element_length,
                   v.outer_radius, v.shaft_radius})
    w.put(x);
  w.put<std::int32_t>(v.elements);
}

engine::DrillView get_view(Reader& r) {
  engine::DrillView v;
  for (double* x : {&v.axis_x, &v.axis_y, &v.tip_z, &v.angle, &v.omega, &v.feed_speed,
                    &v.element_length, &v.outer_radius, &v.shaft_radius})
    *x = r.get<double>();
  v.elements = r.get<std::int32_t>();
  return v;
}

constexpr char kMagic[] = "ICEDRILL-DIAGNOSE-TRACE";
constexpr std::uint32_t kTraceVersion = 2;

}  // namespace

std::size_t MechanicalTrace::bytes() const {
  std::size_t b = 0;
  for (const auto& s : steps) {
    b += sizeof(TraceStep) + s.pairs.size() * sizeof(TraceStep::Pair) +
         s.drill.size() * sizeof(TraceStep::Drill) + s.walls.size() * sizeof(TraceStep::Wall) +
         3 * s.x.size() * sizeof(double);
  }
  return b;
}

std::string mechanics_key(const core::Json& scenario) {
  Json m = scenario;
  if (m.is_object()) {
    for (const char* k : {"heat", "environment", "name", "description", "output"}) m.erase(k);
    if (m.contains("materials") && m["materials"].is_object()) {
      for (auto& [name, mat] : m["materials"].items()) {
        if (!mat.is_object()) continue;
        for (const char* k : kThermalMaterialKeys) mat.erase(k);
      }
    }
  }
  return m.dump();  // nlohmann's objects are sorted maps: the dump is canonical
}

MechanicalTrace record_trace(const core::Json& scenario, const std::string& source,
                             const TraceOptions& options, std::vector<Series>* inline_lanes) {
  using namespace engine;
  if (options.window < 1)
    throw core::InputError("trace window " + std::to_string(options.window), source,
                           "merge at least 1 thermal step per replay step");
  const bool one_thread = options.threads == 1;
  const double cpu0 = cpu_now(one_thread);
  const Scenario sc = parse_scenario(scenario, source);
  const PreparedBed bed = prepare_bed(sc, options.threads, false);
  const double bed_top = bed.top_z;
  const double dt = sc.dt();

  MechanicalTrace trace;
  trace.mechanics_key = mechanics_key(scenario);
  trace.window = options.window;
  std::unique_ptr<HeatModel> heat;
  {
    // As the simulation driver does: a first Dem tells the heat side the particles at t = 0.
    Dem probe = make_dem(sc, bed.state, 1, DrillSettings{}, false);
    const MechanicalContext ctx = mechanical_context(sc, probe.particles(), bed_top);
    heat = make_heat_model(sc.doc, sc.source, ctx);
    if (!heat)
      throw core::InputError("the scenario has no heat model", source,
                             "a diagnosis compares temperatures: give the scenario a heat section");
    // The trace's context is in original-id order.
    const auto& pid = probe.particles().id;
    trace.context = ctx;
    for (std::size_t i = 0; i < pid.size(); ++i) {
      trace.context.radius[std::size_t(pid[i])] = ctx.radius[i];
      trace.context.mass[std::size_t(pid[i])] = ctx.mass[i];
    }
  }
  const int substeps = std::max(1, heat->substeps());
  trace.thermal_dt = substeps * dt;
  Dem dem = make_dem(sc, bed.state, options.threads, drill_settings(sc, bed_top), true);
  if (sc.bed.start_at_rest) dem.reset_at_rest();
  HeatModel* hc = inline_lanes ? heat.get() : nullptr;
  // Attached before freezing: set_frozen re-orders the particles (frozen ones last).
  if (hc) dem.set_permute_listener([hc](std::span<const std::int32_t> m) { hc->permute(m); });
  if (sc.bed.freeze) dem.set_frozen(far_field_mask(sc, dem.particles(), bed_top));
  auto view_of = [](const Dem& d) {
    const Particles& p = d.particles();
    return ParticleView{p.x, p.y, p.z, p.radius, p.mass, p.material};
  };
  {
    const Particles& p = dem.particles();
    const std::size_t n = p.size();
    trace.x0.resize(n);
    trace.y0.resize(n);
    trace.z0.resize(n);
    trace.material.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto o = std::size_t(p.id[i]);
      trace.x0[o] = p.x[i];
      trace.y0[o] = p.y[i];
      trace.z0[o] = p.z[i];
      trace.material[o] = p.material[i];
    }
    trace.drill0 = dem.drill_view();
  }
  if (hc) {
    hc->begin(view_of(dem), dem.drill_view());
    inline_lanes->assign(std::size_t(hc->lanes()), Series{});
    sample_heat_model(*hc, 0.0, *inline_lanes);
  }
  const double t_end = sc.duration();
  const auto total_steps = static_cast<std::int64_t>(std::llround(t_end / dt));
  WindowMerger merger;
  ThermalStepInput tin;
  auto thermal_step = [&] {
    const std::vector<std::int32_t>& id = dem.particles().id;
    if (hc) {
      hc->advance(tin, view_of(dem), dem.drill_view());
      sample_heat_model(*hc, tin.t0 + tin.dt, *inline_lanes);
    }
    merger.add(tin, id);
  };
  for (std::int64_t k = dem.step_count(); k < total_steps; ++k) {
    dem.step();
    if (dem.step_count() % substeps == 0) {
      dem.take_thermal(tin);
      thermal_step();
      if (merger.steps() == options.window)
        trace.steps.push_back(merger.close(view_of(dem), dem.drill_view(), dem.particles().id));
    }
  }
  dem.take_thermal(tin);
  if (tin.dt > 0) thermal_step();
  if (merger.steps() > 0)
    trace.steps.push_back(merger.close(view_of(dem), dem.drill_view(), dem.particles().id));
  trace.end_time = dem.time();
  if (hc) hc->finish(dem.time());
  trace.mechanical_cpu_s = cpu_now(one_thread) - cpu0;
  return trace;
}

MechanicalTrace coarsen_trace(const MechanicalTrace& trace, int factor) {
  if (factor < 1) throw core::InternalError("coarsen_trace: factor < 1");
  MechanicalTrace out = trace;
  out.steps.clear();
  out.window = trace.window * factor;
  auto key = [](std::int32_t a, std::int32_t b) {
    return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
  };
  for (std::size_t k0 = 0; k0 < trace.steps.size(); k0 += std::size_t(factor)) {
    const std::size_t k1 = std::min(trace.steps.size(), k0 + std::size_t(factor));
    TraceStep m;
    m.t0 = trace.steps[k0].t0;
    std::map<std::uint64_t, TraceStep::Pair> pairs;
    std::map<std::uint64_t, TraceStep::Drill> drill;
    std::map<std::uint64_t, TraceStep::Wall> walls;
    for (std::size_t k = k0; k < k1; ++k) {
      const TraceStep& s = trace.steps[k];
      m.dt += s.dt;
      m.drive_work += s.drive_work;
      m.torque_omega_mean += s.torque_omega_mean * s.dt;
      m.mean_omega += s.mean_omega * s.dt;
      for (const auto& p : s.pairs) {
        auto& q = pairs[key(p.i, p.j)];
        q.i = p.i;
        q.j = p.j;
        q.radius_time += p.radius_time;
        q.energy += p.energy;
      }
      for (const auto& c : s.drill) {
        auto& q = drill[key(c.particle, c.element)];
        q.particle = c.particle;
        q.element = c.element;
        q.radius_time += c.radius_time;
        q.energy += c.energy;
      }
      for (const auto& w : s.walls) {
        auto& q = walls[key(w.particle, w.wall)];
        q.particle = w.particle;
        q.wall = w.wall;
        q.radius_time += w.radius_time;
      }
    }
    if (m.dt > 0.0) {
      m.torque_omega_mean /= m.dt;
      m.mean_omega /= m.dt;
    }
    for (const auto& [k, v] : pairs) m.pairs.push_back(v);
    for (const auto& [k, v] : drill) m.drill.push_back(v);
    for (const auto& [k, v] : walls) m.walls.push_back(v);
    const TraceStep& last = trace.steps[k1 - 1];
    m.drill_view = last.drill_view;
    m.x = last.x;
    m.y = last.y;
    m.z = last.z;
    out.steps.push_back(std::move(m));
  }
  return out;
}

void sample_heat_model(const engine::HeatModel& model, double time_s, std::vector<Series>& out) {
  const auto results = model.results();
  if (out.size() != results.size()) out.resize(results.size());
  for (std::size_t l = 0; l < results.size(); ++l) add_sample(out[l], time_s, results[l]);
}

std::vector<Series> replay_trace(const MechanicalTrace& trace, const core::Json& scenario,
                                 const std::string& source) {
  if (mechanics_key(scenario) != trace.mechanics_key)
    throw core::InputError("the stored mechanical run belongs to another scenario", source,
                           "replay a trace of this scenario's mechanics (same bed, materials, "
                           "drill, protocol and solver)");
  std::unique_ptr<engine::HeatModel> heat =
      engine::make_heat_model(scenario, source, trace.context);
  if (!heat) throw core::InputError("the scenario has no heat model", source, "add heat");
  const engine::ParticleView v0{trace.x0,           trace.y0,      trace.z0, trace.context.radius,
                                trace.context.mass, trace.material};
  std::vector<Series> out(std::size_t(heat->lanes()));
  heat->begin(v0, trace.drill0);
  sample_heat_model(*heat, 0.0, out);
  for (const auto& s : trace.steps) {
    const engine::ThermalStepInput in = to_input(s);
    const engine::ParticleView v{s.x,           s.y, s.z, trace.context.radius, trace.context.mass,
                                 trace.material};
    heat->advance(in, v, s.drill_view);
    sample_heat_model(*heat, s.t0 + s.dt, out);
  }
  heat->finish(trace.end_time);
  return out;
}

void save_trace(const MechanicalTrace& t, const std::string& path) {
  Writer w;
  w.str().append(kMagic, sizeof(kMagic));
  w.put(kTraceVersion);
  w.put<std::uint32_t>(sizeof(TraceStep::Pair));
  w.put_str(t.mechanics_key);
  w.put(t.window);
  w.put(t.thermal_dt);
  w.put(t.end_time);
  w.put(t.mechanical_cpu_s);
  const auto& c = t.context;
  w.put(c.soil_youngs_sim);
  w.put(c.soil_poisson);
  w.put(c.drill_youngs);
  w.put(c.drill_poisson);
  w.put(c.mechanical_dt);
  put_view(w, c.drill);
  w.put(c.bucket_radius);
  w.put(c.floor_z);
  w.put(c.bed_top_z);
  w.put_vec(c.radius);
  w.put_vec(c.mass);
  w.put_vec(t.material);
  w.put_vec(t.x0);
  w.put_vec(t.y0);
  w.put_vec(t.z0);
  put_view(w, t.drill0);
  w.put<std::uint64_t>(t.steps.size());
  for (const auto& s : t.steps) {
    w.put(s.t0);
    w.put(s.dt);
    w.put(s.drive_work);
    w.put(s.torque_omega_mean);
    w.put(s.mean_omega);
    w.put_vec(s.pairs);
    w.put_vec(s.drill);
    w.put_vec(s.walls);
    put_view(w, s.drill_view);
    w.put_vec(s.x);
    w.put_vec(s.y);
    w.put_vec(s.z);
  }
  core::write_file_atomic(path, w.str());
}

MechanicalTrace load_trace(const std::string& path, const std::string& expected_key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw core::InputError("cannot open the stored run", path, "check the path");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  if (data.size() >= 8 && data.compare(1, 3, "HDF") == 0)
    throw core::InputError("this is an HDF5 run file (icedrill simulate), not a diagnose trace",
                           path,
                           "--run names the stored mechanical run of the diagnosis: give a new "
                           "path and icedrill diagnose writes it there for the next diagnosis");
  if (data.size() < sizeof(kMagic) || std::memcmp(data.data(), kMagic, sizeof(kMagic)) != 0)
    throw core::InputError("not a diagnose trace file", path,
                           "give a file written by icedrill diagnose --run, or a new path");
  const std::string body = data.substr(sizeof(kMagic));
  Reader r(body, path);
  if (r.get<std::uint32_t>() != kTraceVersion || r.get<std::uint32_t>() != sizeof(TraceStep::Pair))
    throw core::InputError("trace file of another version or build", path,
                           "delete it and let icedrill diagnose --run write it again");
  MechanicalTrace t;
  t.mechanics_key = r.get_str();
  if (t.mechanics_key != expected_key)
    throw core::InputError("the stored run belongs to another scenario's mechanics", path,
                           "give the trace of this scenario, or a new path to make one");
  t.window = r.get<int>();
  t.thermal_dt = r.get<double>();
  t.end_time = r.get<double>();
  t.mechanical_cpu_s = r.get<double>();
  auto& c = t.context;
  c.soil_youngs_sim = r.get<double>();
  c.soil_poisson = r.get<double>();
  c.drill_youngs = r.get<double>();
  c.drill_poisson = r.get<double>();
  c.mechanical_dt = r.get<double>();
  c.drill = get_view(r);
  c.bucket_radius = r.get<double>();
  c.floor_z = r.get<double>();
  c.bed_top_z = r.get<double>();
  c.radius = r.get_vec<double>();
  c.mass = r.get_vec<double>();
  t.material = r.get_vec<std::int32_t>();
  t.x0 = r.get_vec<double>();
  t.y0 = r.get_vec<double>();
  t.z0 = r.get_vec<double>();
  t.drill0 = get_view(r);
  const auto steps = r.get<std::uint64_t>();
  const std::size_t n = c.radius.size();
  for (std::uint64_t k = 0; k < steps; ++k) {
    TraceStep s;
    s.t0 = r.get<double>();
    s.dt = r.get<double>();
    s.drive_work = r.get<double>();
    s.torque_omega_mean = r.get<double>();
    s.mean_omega = r.get<double>();
    s.pairs = r.get_vec<TraceStep::Pair>();
    s.drill = r.get_vec<TraceStep::Drill>();
    s.walls = r.get_vec<TraceStep::Wall>();
    s.drill_view = get_view(r);
    s.x = r.get_vec<double>();
    s.y = r.get_vec<double>();
    s.z = r.get_vec<double>();
    if (s.x.size() != n || s.y.size() != n || s.z.size() != n)
      throw core::InputError("trace file is inconsistent", path, "delete it and make it again");
    t.steps.push_back(std::move(s));
  }
  if (c.mass.size() != n || t.x0.size() != n || t.material.size() != n)
    throw core::InputError("trace file is inconsistent", path, "delete it and make it again");
  return t;
}

bool lane_settable(const std::string& path) {
  const auto parts = core::split(path, '.');
  if (parts.size() >= 2 && parts[0] == "environment") return true;
  if (parts.size() == 3 && parts[0] == "materials" && (parts[1] == "soil" || parts[1] == "drill")) {
    // Only the keys the heat side's lanes accept (docs/heat.md); real_* moduli are heat keys
    // under heat.contact_conduction, not material keys a lane may set.
    for (const char* k : kThermalMaterialKeys) {
      if (parts[2] == k && std::string(k).rfind("real_", 0) != 0) return true;
    }
    return false;
  }
  if (parts.size() >= 2 && parts[0] == "heat") {
    for (const char* k : kCommonHeatKeys)
      if (parts[1] == k) return false;
    return true;
  }
  return false;
}

EngineSimulator::EngineSimulator(core::Json scenario, std::string source,
                                 std::shared_ptr<const MechanicalTrace> trace)
    : scenario_(std::move(scenario)), source_(std::move(source)), trace_(std::move(trace)) {
  if (!trace_) throw core::InternalError("EngineSimulator without a trace");
  if (mechanics_key(scenario_) != trace_->mechanics_key)
    throw core::InputError("the stored mechanical run belongs to another scenario", source_,
                           "give the trace of this scenario");
  // The baseline is the scenario's first lane (or the scenario itself without lanes).
  base_set_ = Json::object();
  Json base = scenario_;
  if (scenario_.contains("heat") && scenario_["heat"].contains("lanes")) {
    const Json& lanes = scenario_["heat"]["lanes"];
    if (lanes.is_array() && !lanes.empty() && lanes[0].contains("set")) base_set_ = lanes[0]["set"];
    for (const auto& [p, v] : base_set_.items()) set_path(base, p, v);
  }
  base_terms_ = kPaperTerms;
  if (base.contains("heat") && base["heat"].contains("terms") && base["heat"]["terms"].is_array()) {
    base_terms_.clear();
    for (const auto& t : base["heat"]["terms"]) base_terms_.push_back(t.get<std::string>());
  }
}

core::Json EngineSimulator::lanes_document(const std::vector<SimSettings>& sets) const {
  Json doc = scenario_;
  Json lanes = Json::array();
  for (std::size_t k = 0; k < sets.size(); ++k) {
    Json set = base_set_;
    std::vector<std::string> terms = base_terms_;
    for (const auto& t : sets[k].enable_terms) {
      if (std::find(terms.begin(), terms.end(), t) == terms.end()) terms.push_back(t);
    }
    if (terms != base_terms_ || set.contains("heat.terms")) set["heat.terms"] = terms;
    for (const auto& [p, v] : sets[k].values) set[p] = v;
    std::string name = "s";
    name += std::to_string(k);
    lanes.push_back({{"name", name}, {"set", set}});
  }
  doc["heat"]["lanes"] = lanes;
  return doc;
}

Series EngineSimulator::run(const SimSettings& settings) {
  return run_batch({settings}).front();
}

std::vector<Series> EngineSimulator::run_batch(const std::vector<SimSettings>& sets) {
  if (sets.empty()) return {};
  const double c0 = cpu_now();
  std::vector<Series> out = replay_trace(*trace_, lanes_document(sets), source_);
  replay_cpu_s_ += cpu_now() - c0;
  ++replays_;
  lanes_ += static_cast<int>(sets.size());
  return out;
}

bool EngineSimulator::supports(const std::string& path) const {
  return lane_settable(path);
}

bool EngineSimulator::supports_term(const std::string& term) const {
  for (const auto& [name, summary] : engine::heat::heat_term_names())
    if (name == term) return true;
  return false;
}

std::string EngineSimulator::describe() const {
  std::ostringstream s;
  s << "engine thermal replay of " << source_ << " (" << trace_->context.radius.size()
    << " particles, " << trace_->steps.size() << " replay steps of " << trace_->window
    << " thermal steps)";
  return s.str();
}

}  // namespace icedrill::diagnose
