// Axial conduction along the drill's elements (5 mm each by default): neighbouring element
// centres exchange G (T_e+1 − T_e) with 1/G = (L/2)/(k_e A_e) + (L/2)/(k_e+1 A_e+1), the
// cross-sections A from the drill geometry (heat.drill in docs/heat.md).
#include "../heat_term.h"

namespace icedrill::engine::heat {
namespace {

class DrillAxial final : public HeatTerm {
 public:
  explicit DrillAxial(const TermSetup& s) : geom_(s.geom) {
    s.check_keys({});
    on_ = s.on;
    g_.resize(s.lane_count());
    sum_.resize(s.geom.elements, s.lane_count());
  }

  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    conductances(ctx.state);
    sum_.setZero();
    for (int e = 0; e + 1 < ctx.state.elements; ++e) {
      sum_.row(e) += gs_.row(e);
      sum_.row(e + 1) += gs_.row(e);
    }
    LaneRow worst = LaneRow::Zero(ctx.state.lanes);
    for (int e = 0; e < ctx.state.elements; ++e)
      worst = worst.max(sum_.row(e) / ctx.state.drill_capacity.row(e));
    rate += on_ * worst;
  }

  void apply(StepContext& ctx) override {
    const auto& st = ctx.state;
    conductances(st);
    for (int e = 0; e + 1 < st.elements; ++e) {
      g_ = gs_.row(e) * ctx.dt_sub * on_ *
           (st.drill_temperature.row(e + 1) - st.drill_temperature.row(e));
      ctx.d_drill_energy.row(e) += g_;
      ctx.d_drill_energy.row(e + 1) -= g_;
    }
  }

 private:
  void conductances(const ThermalState& st) {
    gs_.resize(std::max(st.elements - 1, 0), st.lanes);
    const double half = 0.5 * geom_.element_length;
    for (int e = 0; e + 1 < st.elements; ++e) {
      const double a0 = geom_.element_area[static_cast<std::size_t>(e)];
      const double a1 = geom_.element_area[static_cast<std::size_t>(e + 1)];
      gs_.row(e) = 1.0 / (half / (st.drill_conductivity.row(e) * a0) +
                          half / (st.drill_conductivity.row(e + 1) * a1));
    }
  }

  const BodyGeometry& geom_;
  LaneRow on_, g_;
  LaneField gs_, sum_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(drill_axial) {
  return std::make_unique<DrillAxial>(setup);
}

}  // namespace icedrill::engine::heat
