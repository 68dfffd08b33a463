// Heat leak from the top drill element into the drill string and drive. Mode "semi_infinite"
// (default): the string is a semi-infinite rod of the drill's material and cross-section,
// initially at the string temperature; with the top element's excess θ held over a step the
// transient flux k A θ / sqrt(π α t) integrates to k A θ · 2(√t1 − √t0)/sqrt(π α) (PHYSICS.md
// §3, ≈ 2 W for θ = 50 K at 150 s). Mode "conductance": Q = G θ with a given G.
#include <cmath>
#include <numbers>

#include "../../io/binary_io.h"
#include "../heat_term.h"
#include "icedrill/core/units.h"

namespace icedrill::engine::heat {
namespace {

class DrillString final : public HeatTerm {
 public:
  explicit DrillString(const TermSetup& s)
      : line_(s.ledger.add("drill_string", Ledger::Kind::kSink)), geom_(s.geom) {
    s.check_keys({"mode", "string_temperature_c", "conductance_w_per_k", "area_m2"});
    const auto mode = s.text("mode", "semi_infinite", {"semi_infinite", "conductance"});
    const LaneRow ts = s.number("string_temperature_c", -1000.0, -1000.0, 1000.0);
    const LaneRow g = s.number("conductance_w_per_k", 0.0, 0.0, 1e6);
    const LaneRow area = s.number("area_m2", 0.0, 0.0, 1.0);
    const int L = s.lane_count();
    on_ = s.on;
    semi_.resize(L);
    g_ = g;
    ts_.resize(L);
    area_.resize(L);
    const double top_area = s.geom.element_area.back();
    for (int l = 0; l < L; ++l) {
      semi_(l) = mode[static_cast<std::size_t>(l)] == "semi_infinite" ? 1.0 : 0.0;
      // −1000 °C: not given, the string starts at the drill's initial temperature.
      ts_(l) = ts(l) > -999.0 ? core::units::celsius_to_kelvin(ts(l))
                              : s.lanes[static_cast<std::size_t>(l)].drill.initial_k;
      area_(l) = area(l) > 0.0 ? area(l) : top_area;
    }
    q_.resize(L);
  }

  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    const int top = ctx.state.elements - 1;
    effective_conductance(ctx, ctx.t0, LaneRow::Constant(ctx.state.lanes, ctx.dt));
    rate += on_ * q_ / ctx.state.drill_capacity.row(top);
  }

  void apply(StepContext& ctx) override {
    const int top = ctx.state.elements - 1;
    effective_conductance(ctx, ctx.sub_t0, ctx.dt_sub);
    q_ = on_ * q_ * ctx.dt_sub * (ctx.state.drill_temperature.row(top) - ts_);
    ctx.d_drill_energy.row(top) -= q_;
    ctx.ledger.book(line_, q_);
  }

  // The time the leak began: the semi-infinite string's transient runs from it.
  void save_state(std::ostream& out) const override {
    binio::write_pod(out, started_);
    binio::write_pod(out, start_);
  }
  void load_state(std::istream& in) override {
    binio::read_pod(in, started_);
    binio::read_pod(in, start_);
  }

 private:
  // Leaves in q_ the mean conductance over [t0, t0 + dt] per lane, W/K.
  template <typename Row>
  void effective_conductance(const StepContext& ctx, const Row& t0, const LaneRow& dt) {
    if (!started_) {
      start_ = ctx.t0;
      started_ = true;
    }
    const int top = ctx.state.elements - 1;
    for (int l = 0; l < ctx.state.lanes; ++l) {
      if (semi_(l) == 0.0) {
        q_(l) = g_(l);
        continue;
      }
      if (!(dt(l) > 0.0)) {
        q_(l) = 0.0;
        continue;
      }
      const double k = ctx.state.drill_conductivity(top, l);
      const double alpha = k / (geom_.drill_density * ctx.state.drill_specific_heat(top, l));
      const double a = std::max(lane_t0(t0, l) - start_, 0.0), b = a + dt(l);
      q_(l) = k * area_(l) * 2.0 * (std::sqrt(b) - std::sqrt(a)) /
              (std::sqrt(std::numbers::pi * alpha) * dt(l));
    }
  }
  static double lane_t0(double t, int) { return t; }
  static double lane_t0(const LaneRow& t, int l) { return t(l); }

  int line_;
  const BodyGeometry& geom_;
  bool started_ = false;
  double start_ = 0.0;
  LaneRow on_, semi_, g_, ts_, area_, q_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(drill_string) {
  return std::make_unique<DrillString>(setup);
}

}  // namespace icedrill::engine::heat
