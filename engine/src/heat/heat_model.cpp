// The heat model: lanes of state, the sub-stepped explicit update that calls the terms, the
// probes and the ledger. Terms live in terms/; the scenario is parsed in heat_config.cpp.
#include "icedrill/engine/heat/heat_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "../io/binary_io.h"
#include "heat_config.h"
#include "heat_series.h"
#include "heat_term.h"
#include "icedrill/core/error.h"
#include "icedrill/core/units.h"

namespace icedrill::engine::heat {

// Defined in heat_hdf5.cpp.
void write_heat_hdf5(std::int64_t file, const SeriesStore& series,
                     const std::vector<LaneResult>& results);

namespace {

using core::units::kelvin_to_celsius;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

BodyGeometry make_geometry(const MechanicalContext& ctx, const CommonSettings& c) {
  BodyGeometry g;
  g.mech = ctx;
  g.elements = ctx.drill.elements;
  g.element_length = ctx.drill.element_length;
  g.drill_density = c.drill_density;
  if (g.elements < 1 || !(g.element_length > 0.0))
    throw core::InternalError("heat: the drill needs at least one element of positive length");
  const double ro = ctx.drill.outer_radius, rs = ctx.drill.shaft_radius;
  const double pi = std::numbers::pi;
  // The auger: a solid shaft plus the helical flight, whose axial share of the annulus is its
  // thickness over the pitch. The bit (element 0) is a full disc of the outer radius.
  const double auger =
      c.cross_section > 0.0
          ? c.cross_section
          : pi * rs * rs + pi * (ro * ro - rs * rs) * std::min(1.0, c.flight_thickness / c.pitch);
  const double bit = c.bit_cross_section > 0.0 ? c.bit_cross_section : pi * ro * ro;
  for (int e = 0; e < g.elements; ++e) {
    const double a = e == 0 ? bit : auger;
    g.element_area.push_back(a);
    g.element_mass.push_back(g.drill_density * a * g.element_length);
    g.element_surface.push_back(2.0 * pi * ro * g.element_length);
  }
  double rho = 0.0;
  for (std::size_t i = 0; i < ctx.mass.size(); ++i)
    rho += ctx.mass[i] / (4.0 / 3.0 * pi * std::pow(ctx.radius[i], 3));
  if (!ctx.mass.empty()) g.soil_density = rho / double(ctx.mass.size());
  return g;
}

class HeatModelImpl final : public HeatModel {
 public:
  HeatModelImpl(HeatConfig cfg, const MechanicalContext& ctx)
      : cfg_(std::move(cfg)),
        geom_(make_geometry(ctx, cfg_.common)),
        ledger_(static_cast<int>(cfg_.lanes.size())) {
    const int L = lanes();
    if (ctx.radius.size() != ctx.mass.size())
      throw core::InternalError("heat: radius and mass lists differ in length");
    // One instance per term any lane uses, in registry order so that every lane (and a
    // separate one-lane run) applies the terms in the same order.
    for (const auto& info : term_registry()) {
      LaneRow on = LaneRow::Zero(L);
      for (int l = 0; l < L; ++l) on(l) = cfg_.lanes[std::size_t(l)].has_term(info.name) ? 1 : 0;
      if (on.maxCoeff() == 0.0) continue;
      TermSetup setup{std::string(info.name), cfg_.lanes, geom_, ledger_, on};
      terms_.push_back(info.make(setup));
      exposure_ = exposure_ || terms_.back()->needs_exposure();
    }
    // Lanes whose state is linear in temperature (constant c_p and k, no ice): T = T0 + ΔE/C.
    simple_.resize(L);
    ice_on_.resize(L);
    sensor_on_.resize(L);
    for (int l = 0; l < L; ++l) {
      const auto& lane = cfg_.lanes[std::size_t(l)];
      ice_on_(l) = lane.has_term("ice") && lane.soil.moisture > 0.0 ? 1.0 : 0.0;
      simple_(l) = lane.soil.cp.is_constant() && lane.soil.k.is_constant() && ice_on_(l) == 0.0;
      sensor_on_(l) = lane.has_term("sensor_lag") ? 1.0 : 0.0;
    }
    const double mdt = ctx.mechanical_dt;
    substeps_ = (cfg_.common.thermal_dt > 0.0 && mdt > 0.0)
                    ? std::max(1, static_cast<int>(std::lround(cfg_.common.thermal_dt / mdt)))
                    : 1;
    st_.n = static_cast<int>(ctx.mass.size());
    st_.lanes = L;
    st_.elements = geom_.elements;
    st_.mass = ctx.mass;
    st_.radius = ctx.radius;
  }

  int substeps() const override { return substeps_; }
  bool needs_contact_power() const override {
    for (const auto& t : terms_)
      if (t->needs_contact_power()) return true;
    return false;
  }
  int lanes() const override { return static_cast<int>(cfg_.lanes.size()); }
  std::vector<std::string> lane_names() const override {
    std::vector<std::string> n;
    for (const auto& l : cfg_.lanes) n.push_back(l.name);
    return n;
  }
  const LaneField& particle_temperatures() const override { return st_.temperature; }
  const LaneField& drill_temperatures() const override { return st_.drill_temperature; }
  const LaneField& ice_mass() const override { return st_.ice; }

  void begin(const ParticleView& particles, const DrillView& drill) override {
    const int n = st_.n, L = st_.lanes, ne = st_.elements;
    if (static_cast<int>(particles.x.size()) != n)
      throw core::InternalError("heat: particle count changed between creation and begin()");
    auto resize = [&](LaneField& f, int rows) { f.setZero(rows, L); };
    for (LaneField* f :
         {&st_.energy, &st_.temperature, &st_.capacity, &st_.conductivity, &st_.specific_heat,
          &st_.ice, &energy0_, &ice0_, &peak_, &d_energy_, &d_ice_, &t_init_})
      resize(*f, n);
    for (LaneField* f :
         {&st_.drill_energy, &st_.drill_temperature, &st_.drill_capacity, &st_.drill_conductivity,
          &st_.drill_specific_heat, &drill_energy0_, &d_drill_energy_})
      resize(*f, ne);
    st_.dry_fraction = LaneRow::Ones(L);
    st_.ice_lost = LaneRow::Zero(L);
    st_.sensor.resize(L);
    for (int l = 0; l < L; ++l) {
      const auto& lane = cfg_.lanes[std::size_t(l)];
      const double w = ice_on_(l) > 0.0 ? lane.soil.moisture : 0.0;
      st_.dry_fraction(l) = 1.0 - w;
      for (int i = 0; i < n; ++i) {
        const double m = st_.mass[std::size_t(i)];
        double t = lane.soil.initial_k;
        for (const auto& r : lane.regions) {
          const double px = particles.x[std::size_t(i)], py = particles.y[std::size_t(i)],
                       pz = particles.z[std::size_t(i)];
          if (px >= r.box[0] && px <= r.box[1] && py >= r.box[2] && py <= r.box[3] &&
              pz >= r.box[4] && pz <= r.box[5])
            t = r.temperature_k;
        }
        st_.ice(i, l) = w * m;
        st_.temperature(i, l) = t;
        t_init_(i, l) = t;
        energy0_(i, l) = m * (1.0 - w) * lane.soil.cp.h(t) + w * m * ice_enthalpy(t);
      }
      for (int e = 0; e < ne; ++e) {
        st_.drill_temperature(e, l) = lane.drill.initial_k;
        drill_energy0_(e, l) =
            geom_.element_mass[std::size_t(e)] * lane.drill.cp.h(lane.drill.initial_k);
      }
      st_.sensor(l) = lane.drill.initial_k;
    }
    ice0_ = st_.ice;
    derive_all();
    peak_ = st_.temperature;
    collected_.assign(std::size_t(n), 0);
    captured_ = false;
    time_ = 0.0;
    next_probe_ = 0.0;
    max_split_.assign(std::size_t(L), 1);
    series_ = SeriesStore{};
    series_.lanes = L;
    series_.elements = ne;
    series_.lane_names = lane_names();
    series_.columns = {"bit_element_c",    "bit_sensor_c", "sample_mean_c",
                       "sample_min_c",     "sample_max_c", "sample_particles",
                       "collected_peak_c", "ice_lost_kg",  "stored_particles_j",
                       "stored_drill_j",   "drive_work_j", "torque_omega_work_j"};
    for (int id = 0; id < ledger_.size(); ++id) series_.columns.push_back(ledger_.name(id) + "_j");
    series_.values.assign(series_.columns.size(), {});
    began_ = true;
    if (exposure_) compute_exposure(particles, drill);
    capture(particles, drill);
    record(particles, drill);
  }

  void advance(const ThermalStepInput& in, const ParticleView& particles,
               const DrillView& drill) override {
    if (!began_) throw core::InternalError("heat: advance() before begin()");
    check_input(in, particles);
    const int L = st_.lanes;
    if (exposure_) compute_exposure(particles, drill);
    // The per-lane rows live in the model (no allocation per thermal step).
    sub_t0_.setZero(L);
    dt_sub_.setZero(L);
    fraction_.setZero(L);
    StepContext ctx{in,    particles, drill,   st_,     d_energy_, d_drill_energy_, d_ice_,
                    in.t0, in.dt,     sub_t0_, dt_sub_, fraction_, ledger_};
    LaneRow& rate = rate_;
    rate.setZero(L);
    for (auto& t : terms_) t->add_rate(ctx, rate);
    std::vector<int>& split = split_;
    split.assign(std::size_t(L), 1);
    int most = 1;
    for (int l = 0; l < L; ++l) {
      const double want = in.dt * rate(l) / cfg_.common.safety;
      if (!std::isfinite(want) || want > 1e7)
        throw core::InternalError("heat: lane '" + cfg_.lanes[std::size_t(l)].name +
                                  "' would need " + std::to_string(want) +
                                  " sub-steps in one thermal step (conductance too large)");
      split[std::size_t(l)] = std::max(1, static_cast<int>(std::ceil(want)));
      most = std::max(most, split[std::size_t(l)]);
      max_split_[std::size_t(l)] = std::max(max_split_[std::size_t(l)], split[std::size_t(l)]);
    }
    for (int s = 0; s < most; ++s) {
      for (int l = 0; l < L; ++l) {
        const int nl = split[std::size_t(l)];
        const bool active = s < nl;
        ctx.dt_sub(l) = active ? in.dt / nl : 0.0;
        ctx.fraction(l) = active ? 1.0 / nl : 0.0;
        ctx.sub_t0(l) = in.t0 + s * (in.dt / nl);
      }
      d_energy_.setZero();
      d_drill_energy_.setZero();
      d_ice_.setZero();
      for (auto& t : terms_) t->apply(ctx);
      st_.energy += d_energy_;
      st_.drill_energy += d_drill_energy_;
      if (ice_on_.maxCoeff() > 0.0) {
        st_.ice += d_ice_;
        st_.ice_lost -= d_ice_.colwise().sum();
      }
      derive(ctx.dt_sub > 0.0, false);
    }
    for (auto& t : terms_) t->end_step(ctx, st_);
    for (int l = 0; l < L; ++l)
      if (sensor_on_(l) == 0.0) st_.sensor(l) = st_.drill_temperature(0, l);
    peak_ = peak_.max(st_.temperature);
    drive_work_ += in.drive_work;
    torque_omega_work_ += in.torque_omega_mean * in.dt;
    time_ = in.t0 + in.dt;
    // Until lifting starts the collected sample follows the region; at the first step with
    // the drill moving up it is frozen (PHYSICS.md: the particles inside when lifting starts).
    if (!captured_) {
      capture(particles, drill);
      captured_ = drill.feed_speed < 0.0;
    }
    if (time_ >= next_probe_ - 1e-9 * std::max(1.0, cfg_.common.probe_interval))
      record(particles, drill);
  }

  void permute(std::span<const std::int32_t> new_to_old) override {
    if (static_cast<int>(new_to_old.size()) != st_.n)
      throw core::InternalError("heat: permutation of the wrong length");
    // One scratch field for all (a re-ordering every few list rebuilds should not allocate).
    auto perm = [&](LaneField& f) {
      if (f.rows() != st_.n) return;
      const std::size_t L = std::size_t(f.cols());
      perm_scratch_.resize(f.rows(), f.cols());
      const double* __restrict src = f.data();
      double* __restrict dst = perm_scratch_.data();
      for (int k = 0; k < st_.n; ++k) {
        const double* from = src + std::size_t(new_to_old[std::size_t(k)]) * L;
        std::copy(from, from + L, dst + std::size_t(k) * L);
      }
      f.swap(perm_scratch_);
    };
    for (LaneField* f : {&st_.energy, &st_.temperature, &st_.capacity, &st_.conductivity,
                         &st_.specific_heat, &st_.ice, &energy0_, &ice0_, &peak_, &t_init_})
      perm(*f);
    auto perm_vec = [&](auto& v) {
      if (static_cast<int>(v.size()) != st_.n) return;
      auto w = v;
      for (int k = 0; k < st_.n; ++k)
        w[std::size_t(k)] = v[std::size_t(new_to_old[std::size_t(k)])];
      v.swap(w);
    };
    perm_vec(st_.mass);
    perm_vec(st_.radius);
    perm_vec(collected_);
    perm_vec(st_.exposed_area);
  }

  void finish(double t) override {
    if (!began_) return;
    time_ = std::max(time_, t);
    // Without a lift the collected sample is the region's content at the last step.
    captured_ = true;
    if (series_.time.empty() || series_.time.back() < time_) record_values();
  }

  std::vector<LaneResult> results() const override {
    std::vector<LaneResult> out;
    const LaneRow stored_p = st_.energy.colwise().sum();
    const LaneRow stored_d = st_.drill_energy.colwise().sum();
    // The heat moved between bodies (Σ |ΔE| over particles and elements): without sources
    // and sinks (conduction alone) it is the scale of the balance's round-off.
    const LaneRow moved = st_.energy.abs().colwise().sum() + st_.drill_energy.abs().colwise().sum();
    const LaneRow gen = ledger_.total(Ledger::Kind::kSource);
    const LaneRow lost = ledger_.total(Ledger::Kind::kSink);
    for (int l = 0; l < st_.lanes; ++l) {
      LaneResult r;
      r.name = cfg_.lanes[std::size_t(l)].name;
      r.bit_element_c = kelvin_to_celsius(st_.drill_temperature(0, l));
      r.bit_temperature_c = kelvin_to_celsius(st_.sensor(l));
      const bool sampled = sample_mean_.size() == std::size_t(st_.lanes);
      r.sample_mean_temperature_c =
          sampled ? kelvin_to_celsius(sample_mean_[std::size_t(l)]) : kNaN;
      r.sample_min_temperature_c = sampled ? kelvin_to_celsius(sample_min_[std::size_t(l)]) : kNaN;
      r.sample_max_temperature_c = sampled ? kelvin_to_celsius(sample_max_[std::size_t(l)]) : kNaN;
      r.sample_particles = sample_count_;
      const auto [peak, peak_mean, count] = collected_peak(l);
      r.sample_peak_temperature_c = kelvin_to_celsius(peak);
      r.sample_peak_mean_temperature_c = kelvin_to_celsius(peak_mean);
      r.collected_particles = count;
      r.ice_lost_kg = st_.ice_lost(l);
      r.drive_work_j = drive_work_;
      r.torque_omega_work_j = torque_omega_work_;
      for (int e = 0; e < st_.elements; ++e)
        r.drill_elements_c.push_back(kelvin_to_celsius(st_.drill_temperature(e, l)));
      for (int id = 0; id < ledger_.size(); ++id) {
        const auto kind = ledger_.kind(id);
        if (kind == Ledger::Kind::kInfo) continue;
        r.ledger.push_back({ledger_.name(id), kind == Ledger::Kind::kSource, ledger_.value(id)(l)});
        if (ledger_.name(id).rfind("friction", 0) == 0) r.frictional_heat_j += ledger_.value(id)(l);
      }
      r.stored_particles_j = stored_p(l);
      r.stored_drill_j = stored_d(l);
      r.generated_j = gen(l);
      r.lost_j = lost(l);
      const double stored = stored_p(l) + stored_d(l);
      const double scale =
          std::max({std::abs(gen(l)), std::abs(stored), std::abs(lost(l)), moved(l)});
      r.energy_balance_relative_error =
          scale > 0.0 ? std::abs(gen(l) - stored - lost(l)) / scale : 0.0;
      r.max_split = max_split_.empty() ? 1 : max_split_[std::size_t(l)];
      out.push_back(std::move(r));
    }
    return out;
  }

  void write_hdf5(std::int64_t file_id) const override {
    write_heat_hdf5(file_id, series_, results());
  }
  std::vector<std::string> snapshot_fields() const override {
    std::vector<std::string> f;
    for (const auto& lane : cfg_.lanes) {
      std::string s = "temperature_c_";
      for (char ch : lane.name)
        s += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-') ? ch : '_';
      f.push_back(s);
    }
    return f;
  }

  void save(std::ostream& o) const override {
    using namespace binio;
    write_pod(o, kHeatStateMagic);
    write_pod(o, st_.n);
    write_pod(o, st_.lanes);
    write_pod(o, st_.elements);
    write_pod(o, static_cast<std::int32_t>(terms_.size()));
    write_vec(o, st_.mass);
    write_vec(o, st_.radius);
    for (const LaneField* f : fields()) write_field(o, *f);
    for (const LaneRow* r : {&st_.dry_fraction, &st_.ice_lost, &st_.sensor}) write_row(o, *r);
    write_vec(o, st_.exposed_area);
    write_vec(o, st_.drill_exposed_area);
    write_vec(o, simple_c_);
    write_vec(o, collected_);
    write_vec(o, max_split_);
    write_pod(o, captured_);
    for (double v : {time_, next_probe_, drive_work_, torque_omega_work_}) write_pod(o, v);
    write_vec(o, sample_mean_);
    write_vec(o, sample_min_);
    write_vec(o, sample_max_);
    write_pod(o, sample_count_);
    write_vec(o, series_.time);
    write_pod(o, static_cast<std::uint64_t>(series_.values.size()));
    for (const auto& v : series_.values) write_vec(o, v);
    write_vec(o, series_.drill);
    write_pod(o, static_cast<std::uint64_t>(ledger_.rows().size()));
    for (const LaneRow& r : ledger_.rows()) write_row(o, r);
    for (const auto& t : terms_) t->save_state(o);
  }

  void load(std::istream& in) override {
    using namespace binio;
    if (!began_) throw core::InternalError("heat: load() before begin()");
    std::uint64_t magic = 0;
    read_pod(in, magic);
    if (magic != kHeatStateMagic)
      throw core::InputError(
          "the checkpoint holds no heat state (written without heat or by "
          "an older icedrill)");
    int n = 0, lanes = 0, elements = 0;
    std::int32_t terms = 0;
    read_pod(in, n);
    read_pod(in, lanes);
    read_pod(in, elements);
    read_pod(in, terms);
    if (n != st_.n || lanes != st_.lanes || elements != st_.elements ||
        terms != static_cast<std::int32_t>(terms_.size()))
      throw core::InputError("the checkpoint's heat state has " + std::to_string(n) +
                             " particles, " + std::to_string(lanes) + " lanes and " +
                             std::to_string(elements) + " drill elements; this run has " +
                             std::to_string(st_.n) + ", " + std::to_string(st_.lanes) + " and " +
                             std::to_string(st_.elements));
    read_vec(in, st_.mass);
    read_vec(in, st_.radius);
    for (LaneField* f : fields()) read_field(in, *f);
    for (LaneRow* r : {&st_.dry_fraction, &st_.ice_lost, &st_.sensor}) read_row(in, *r);
    read_vec(in, st_.exposed_area);
    read_vec(in, st_.drill_exposed_area);
    read_vec(in, simple_c_);
    read_vec(in, collected_);
    read_vec(in, max_split_);
    read_pod(in, captured_);
    for (double* v : {&time_, &next_probe_, &drive_work_, &torque_omega_work_}) read_pod(in, *v);
    read_vec(in, sample_mean_);
    read_vec(in, sample_min_);
    read_vec(in, sample_max_);
    read_pod(in, sample_count_);
    read_vec(in, series_.time);
    std::uint64_t cols = 0;
    read_pod(in, cols);
    if (cols != series_.values.size())
      throw core::InputError("the checkpoint's heat series has another set of columns");
    for (auto& v : series_.values) read_vec(in, v);
    read_vec(in, series_.drill);
    std::uint64_t lines = 0;
    read_pod(in, lines);
    if (lines != ledger_.rows().size())
      throw core::InputError("the checkpoint's heat ledger has another set of lines");
    std::vector<LaneRow> rows(lines);
    for (LaneRow& r : rows) read_row(in, r);
    ledger_.set_rows(std::move(rows));
    for (auto& t : terms_) t->load_state(in);
  }

 private:
  static constexpr std::uint64_t kHeatStateMagic = 0x6963656874737431ULL;  // "icehtst1"

  // The fields a checkpoint carries (the per-step scratch d_* is not state).
  std::vector<LaneField*> fields() {
    return {&st_.energy,
            &st_.temperature,
            &st_.capacity,
            &st_.conductivity,
            &st_.specific_heat,
            &st_.ice,
            &st_.drill_energy,
            &st_.drill_temperature,
            &st_.drill_capacity,
            &st_.drill_conductivity,
            &st_.drill_specific_heat,
            &energy0_,
            &drill_energy0_,
            &ice0_,
            &peak_,
            &t_init_};
  }
  std::vector<const LaneField*> fields() const {
    auto f = const_cast<HeatModelImpl*>(this)->fields();
    return {f.begin(), f.end()};
  }
  static void write_field(std::ostream& o, const LaneField& f) {
    binio::write_pod(o, static_cast<std::int64_t>(f.rows()));
    binio::write_pod(o, static_cast<std::int64_t>(f.cols()));
    o.write(reinterpret_cast<const char*>(f.data()),
            static_cast<std::streamsize>(f.size() * sizeof(double)));
  }
  static void read_field(std::istream& in, LaneField& f) {
    std::int64_t rows = 0, cols = 0;
    binio::read_pod(in, rows);
    binio::read_pod(in, cols);
    if (rows != f.rows() || cols != f.cols())
      throw core::InputError("the checkpoint's heat state is corrupt (a field of another shape)");
    in.read(reinterpret_cast<char*>(f.data()),
            static_cast<std::streamsize>(f.size() * sizeof(double)));
    if (!in) throw core::InputError("checkpoint is truncated");
  }
  static void write_row(std::ostream& o, const LaneRow& r) {
    binio::write_vec(o, std::vector<double>(r.data(), r.data() + r.size()));
  }
  static void read_row(std::istream& in, LaneRow& r) {
    std::vector<double> v;
    binio::read_vec(in, v);
    r = Eigen::Map<const LaneRow>(v.data(), static_cast<Eigen::Index>(v.size()));
  }

  void check_input(const ThermalStepInput& in, const ParticleView& particles) const {
    if (!(in.dt > 0.0)) throw core::InternalError("heat: thermal step with dt <= 0");
    if (static_cast<int>(particles.x.size()) != st_.n)
      throw core::InternalError("heat: particle count changed during the run");
    const auto bad = [&](std::int32_t i) { return i < 0 || i >= st_.n; };
    for (const auto& p : in.pairs)
      if (bad(p.i) || bad(p.j) || p.i == p.j)
        throw core::InternalError("heat: pair exchange with an invalid particle index");
    for (const auto& c : in.drill)
      if (bad(c.particle) || c.element < 0 || c.element >= st_.elements)
        throw core::InternalError("heat: drill exchange with an invalid index");
    for (const auto& w : in.walls)
      if (bad(w.particle)) throw core::InternalError("heat: wall exchange with an invalid index");
  }

  void derive_all() { derive(LaneRow::Ones(st_.lanes) > 0.0, true); }

  // Temperatures, capacities and conductivities from the stored enthalpy, lanes in `active`.
  // In lanes with constant properties only the temperature changes after the first call
  // (`all`: also write their constant capacity, conductivity and specific heat).
  template <typename Mask>
  void derive(const Mask& active, bool all) {
    const int n = st_.n;
    derive_simple(active);
    for (int l = 0; l < st_.lanes; ++l) {
      if (!active(l)) continue;
      const auto& lane = cfg_.lanes[std::size_t(l)];
      const auto& soil = lane.soil;
      if (simple_(l) > 0.0) {
        const double c = soil.specific_heat;
        if (all)
          for (int i = 0; i < n; ++i) {
            st_.capacity(i, l) = st_.mass[std::size_t(i)] * c;
            st_.conductivity(i, l) = soil.conductivity;
            st_.specific_heat(i, l) = c;
          }
      } else {
        const double dry = st_.dry_fraction(l);
        for (int i = 0; i < n; ++i) {
          const double ms = st_.mass[std::size_t(i)] * dry, mi = st_.ice(i, l);
          const double target = energy0_(i, l) + st_.energy(i, l);
          double t = st_.temperature(i, l);
          // Newton on m_s h_s(T) + m_i h_i(T) = H; both enthalpies are smooth and increasing.
          for (int it = 0; it < 60; ++it) {
            const double f = ms * soil.cp.h(t) + mi * ice_enthalpy(t) - target;
            const double c = ms * soil.cp.c(t) + mi * ice_specific_heat(t);
            const double step = f / std::max(c, 1e-30);
            t -= step;
            if (std::abs(step) <= 1e-14 * std::abs(t)) break;
          }
          st_.temperature(i, l) = t;
          st_.capacity(i, l) = ms * soil.cp.c(t) + mi * ice_specific_heat(t);
          st_.conductivity(i, l) = soil.k.k(t);
          st_.specific_heat(i, l) = st_.capacity(i, l) / st_.mass[std::size_t(i)];
        }
      }
      const auto& dr = lane.drill;
      for (int e = 0; e < st_.elements; ++e) {
        const double m = geom_.element_mass[std::size_t(e)];
        double t;
        if (dr.cp.is_constant())
          t = dr.initial_k + st_.drill_energy(e, l) / (m * dr.specific_heat);
        else
          t = dr.cp.temperature((drill_energy0_(e, l) + st_.drill_energy(e, l)) / m,
                                st_.drill_temperature(e, l));
        st_.drill_temperature(e, l) = t;
        st_.drill_capacity(e, l) = m * dr.cp.c(t);
        st_.drill_conductivity(e, l) = dr.k.k(t);
        st_.drill_specific_heat(e, l) = dr.cp.c(t);
      }
    }
  }

  // T = T0 + ΔE / (m c) in the active lanes with constant properties, in one pass over the
  // particles (each particle's lanes are contiguous).
  template <typename Mask>
  void derive_simple(const Mask& active) {
    const std::size_t L = std::size_t(st_.lanes);
    simple_c_.assign(L, 0.0);
    std::size_t on = 0;
    for (std::size_t l = 0; l < L; ++l)
      if (active(int(l)) && simple_(int(l)) > 0.0) {
        simple_c_[l] = cfg_.lanes[l].soil.specific_heat;
        ++on;
      }
    if (on == 0) return;
    const double* __restrict mass = st_.mass.data();
    const double* __restrict c = simple_c_.data();
    const double* __restrict t0 = t_init_.data();
    const double* __restrict e = st_.energy.data();
    double* __restrict t = st_.temperature.data();
    const std::size_t n = std::size_t(st_.n);
    if (on == L) {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t l = 0, k = i * L; l < L; ++l, ++k) t[k] = t0[k] + e[k] / (mass[i] * c[l]);
    } else {
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t l = 0, k = i * L; l < L; ++l, ++k)
          if (c[l] > 0.0) t[k] = t0[k] + e[k] / (mass[i] * c[l]);
    }
  }

  // The bed's top layer (particles whose top lies within one radius of the highest particle
  // top in their column of a 2-D grid) exposes its projected area π r² upwards; the drill
  // exposes its envelope above the bed surface, and the bit's face while above it.
  void compute_exposure(const ParticleView& p, const DrillView& d) {
    const int n = st_.n;
    st_.exposed_area.assign(std::size_t(n), 0.0);
    double rmax = 0.0;
    for (int i = 0; i < n; ++i) rmax = std::max(rmax, st_.radius[std::size_t(i)]);
    if (n > 0 && rmax > 0.0) {
      const double cell = 2.0 * rmax;
      const double rb = std::max(geom_.mech.bucket_radius, rmax);
      const int m = std::max(1, static_cast<int>(std::ceil(2.0 * rb / cell)) + 2);
      std::vector<double> top(std::size_t(m) * std::size_t(m),
                              -std::numeric_limits<double>::infinity());
      std::vector<int> index(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i) {
        const int cx = std::clamp(
            static_cast<int>((p.x[std::size_t(i)] - d.axis_x + rb) / cell) + 1, 0, m - 1);
        const int cy = std::clamp(
            static_cast<int>((p.y[std::size_t(i)] - d.axis_y + rb) / cell) + 1, 0, m - 1);
        const int k = cy * m + cx;
        index[std::size_t(i)] = k;
        top[std::size_t(k)] =
            std::max(top[std::size_t(k)], p.z[std::size_t(i)] + st_.radius[std::size_t(i)]);
      }
      for (int i = 0; i < n; ++i) {
        const double r = st_.radius[std::size_t(i)];
        if (p.z[std::size_t(i)] + r >= top[std::size_t(index[std::size_t(i)])] - r)
          st_.exposed_area[std::size_t(i)] = std::numbers::pi * r * r;
      }
    }
    st_.drill_exposed_area.assign(std::size_t(st_.elements), 0.0);
    const double surface = geom_.mech.bed_top_z;
    for (int e = 0; e < st_.elements; ++e) {
      const double lo = d.tip_z + e * geom_.element_length, hi = lo + geom_.element_length;
      const double frac = std::clamp((hi - std::max(lo, surface)) / geom_.element_length, 0.0, 1.0);
      double a = frac * geom_.element_surface[std::size_t(e)];
      if (e == 0 && d.tip_z > surface) a += std::numbers::pi * d.outer_radius * d.outer_radius;
      st_.drill_exposed_area[std::size_t(e)] = a;
    }
  }

  bool in_sample(const ParticleView& p, const DrillView& d, int i) const {
    const auto& c = cfg_.common;
    const double off = c.sample_offset > -1e299 ? c.sample_offset : geom_.element_length;
    const double dx = p.x[std::size_t(i)] - d.axis_x, dy = p.y[std::size_t(i)] - d.axis_y;
    const double z = p.z[std::size_t(i)] - d.tip_z;
    const double r = 0.5 * c.sample_diameter;
    return dx * dx + dy * dy < r * r && z >= off && z < off + c.sample_height;
  }

  void capture(const ParticleView& p, const DrillView& d) {
    for (int i = 0; i < st_.n; ++i) collected_[std::size_t(i)] = in_sample(p, d, i) ? 1 : 0;
  }

  std::tuple<double, double, int> collected_peak(int l) const {
    double peak = -std::numeric_limits<double>::infinity(), sum = 0.0;
    int count = 0;
    for (int i = 0; i < st_.n; ++i) {
      if (!collected_[std::size_t(i)]) continue;
      peak = std::max(peak, peak_(i, l));
      sum += peak_(i, l);
      ++count;
    }
    if (count == 0) return {kNaN, kNaN, 0};
    return {peak, sum / count, count};
  }

  void sample_stats(const ParticleView& p, const DrillView& d) {
    const int L = st_.lanes;
    sample_mean_.assign(std::size_t(L), kNaN);
    sample_min_.assign(std::size_t(L), kNaN);
    sample_max_.assign(std::size_t(L), kNaN);
    LaneRow sum = LaneRow::Zero(L),
            lo = LaneRow::Constant(L, std::numeric_limits<double>::infinity());
    LaneRow hi = -lo;
    double weight = 0.0;
    sample_count_ = 0;
    for (int i = 0; i < st_.n; ++i) {
      if (!in_sample(p, d, i)) continue;
      const double w = std::pow(st_.radius[std::size_t(i)], 3);  // volume weight
      sum += w * st_.temperature.row(i);
      lo = lo.min(st_.temperature.row(i));
      hi = hi.max(st_.temperature.row(i));
      weight += w;
      ++sample_count_;
    }
    if (sample_count_ == 0) return;
    for (int l = 0; l < L; ++l) {
      sample_mean_[std::size_t(l)] = sum(l) / weight;
      sample_min_[std::size_t(l)] = lo(l);
      sample_max_[std::size_t(l)] = hi(l);
    }
  }

  void record(const ParticleView& p, const DrillView& d) {
    sample_stats(p, d);
    record_values();
    const double dt = cfg_.common.probe_interval;
    next_probe_ = dt > 0.0 ? (std::floor(time_ / dt + 1e-9) + 1.0) * dt : time_;
  }

  void record_values() {
    const int L = st_.lanes;
    series_.time.push_back(time_);
    const auto results_now = results();
    for (int l = 0; l < L; ++l) {
      const auto& r = results_now[std::size_t(l)];
      std::vector<double> v = {r.bit_element_c,
                               r.bit_temperature_c,
                               r.sample_mean_temperature_c,
                               r.sample_min_temperature_c,
                               r.sample_max_temperature_c,
                               double(r.sample_particles),
                               r.sample_peak_temperature_c,
                               r.ice_lost_kg,
                               r.stored_particles_j,
                               r.stored_drill_j,
                               r.drive_work_j,
                               r.torque_omega_work_j};
      for (int id = 0; id < ledger_.size(); ++id) v.push_back(ledger_.value(id)(l));
      for (std::size_t c = 0; c < v.size(); ++c) series_.values[c].push_back(v[c]);
    }
    for (int e = 0; e < st_.elements; ++e)
      for (int l = 0; l < L; ++l)
        series_.drill.push_back(kelvin_to_celsius(st_.drill_temperature(e, l)));
  }

  HeatConfig cfg_;
  BodyGeometry geom_;
  Ledger ledger_;
  std::vector<std::unique_ptr<HeatTerm>> terms_;
  bool exposure_ = false, began_ = false, captured_ = false;
  int substeps_ = 1;
  ThermalState st_;
  LaneField energy0_, drill_energy0_, ice0_, peak_, d_energy_, d_drill_energy_, d_ice_, t_init_;
  LaneField perm_scratch_;
  LaneRow simple_, ice_on_, sensor_on_;
  LaneRow sub_t0_, dt_sub_, fraction_, rate_;  // per thermal step, kept to avoid allocation
  std::vector<int> split_;
  std::vector<double> simple_c_;  // c_p of the lanes derive_simple() updates, 0 elsewhere
  std::vector<char> collected_;
  std::vector<int> max_split_;
  double time_ = 0.0, next_probe_ = 0.0, drive_work_ = 0.0, torque_omega_work_ = 0.0;
  std::vector<double> sample_mean_, sample_min_, sample_max_;
  int sample_count_ = 0;
  SeriesStore series_;
};

}  // namespace

core::Json LaneResult::to_json() const {
  auto num = [](double v) -> core::Json {
    if (std::isfinite(v)) return v;
    return nullptr;
  };
  core::Json j;
  j["name"] = name;
  j["bit_temperature_c"] = num(bit_temperature_c);
  j["bit_element_c"] = num(bit_element_c);
  j["sample_mean_temperature_c"] = num(sample_mean_temperature_c);
  j["sample_min_temperature_c"] = num(sample_min_temperature_c);
  j["sample_max_temperature_c"] = num(sample_max_temperature_c);
  j["sample_particles"] = sample_particles;
  j["sample_peak_temperature_c"] = num(sample_peak_temperature_c);
  j["sample_peak_mean_temperature_c"] = num(sample_peak_mean_temperature_c);
  j["collected_particles"] = collected_particles;
  j["ice_lost_kg"] = ice_lost_kg;
  j["frictional_heat_j"] = frictional_heat_j;
  j["drive_work_j"] = drive_work_j;
  j["torque_omega_work_j"] = torque_omega_work_j;
  j["energy_balance_relative_error"] = energy_balance_relative_error;
  core::Json ledger_json = core::Json::object();
  for (const auto& line : ledger)
    ledger_json[(line.source ? "generated." : "lost.") + line.name + "_j"] = line.joules;
  ledger_json["stored_particles_j"] = stored_particles_j;
  ledger_json["stored_drill_j"] = stored_drill_j;
  ledger_json["generated_j"] = generated_j;
  ledger_json["lost_j"] = lost_j;
  j["ledger"] = ledger_json;
  j["drill_elements_c"] = drill_elements_c;
  j["max_stable_substeps"] = max_split;
  return j;
}

std::unique_ptr<HeatModel> make_heat_model(const core::Json& scenario, const std::string& source,
                                           const MechanicalContext& ctx) {
  HeatConfig cfg = parse_heat_config(scenario, source);
  if (!cfg.enabled) return nullptr;
  return std::make_unique<HeatModelImpl>(std::move(cfg), ctx);
}

void validate_heat(const core::Json& scenario, const std::string& source) {
  (void)parse_heat_config(scenario, source);
}

std::vector<std::pair<std::string, std::string>> heat_term_names() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& t : term_registry())
    out.emplace_back(std::string(t.name), std::string(t.summary));
  return out;
}

}  // namespace icedrill::engine::heat
