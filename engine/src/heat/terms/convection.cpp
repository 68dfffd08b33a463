// Convection from exposed surfaces to the gas: q = h (T − T_gas) per unit exposed area, h and
// T_gas from the environment (preset `rig`: nitrogen at −196 °C, h = 5 W/(m²·K); `lunar`:
// h = 0, vacuum). heat.convection.coefficient overrides h.
#include "surface_loss.h"

namespace icedrill::engine::heat {
namespace {

class Convection final : public HeatTerm {
 public:
  explicit Convection(const TermSetup& s) : line_(s.ledger.add("convection", Ledger::Kind::kSink)) {
    s.check_keys({"surfaces", "coefficient"});
    const auto surfaces = s.text("surfaces", "both", {"both", "drill", "bed"});
    const LaneRow h = s.number("coefficient", -1.0, -1.0, 1e5);
    const int L = s.lane_count();
    bed_.resize(L);
    drill_.resize(L);
    gas_.resize(L);
    for (int l = 0; l < L; ++l) {
      const auto& lane = s.lanes[static_cast<std::size_t>(l)];
      const auto& w = surfaces[static_cast<std::size_t>(l)];
      const double hl = h(l) >= 0.0 ? h(l) : lane.env.convection;  // −1: from the environment
      bed_(l) = (w != "drill") ? s.on(l) * hl : 0.0;
      drill_(l) = (w != "bed") ? s.on(l) * hl : 0.0;
      gas_(l) = lane.env.gas_k;
    }
    q_.resize(L);
    acc_.resize(L);
  }
  bool needs_exposure() const override { return true; }

  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    const auto& st = ctx.state;
    LaneRow worst = LaneRow::Zero(st.lanes);
    for (int i = 0; i < st.n; ++i) {
      const double a = st.exposed_area[static_cast<std::size_t>(i)];
      if (a > 0.0) worst = worst.max(a * bed_ / st.capacity.row(i));
    }
    for (int e = 0; e < st.elements; ++e) {
      const double a = st.drill_exposed_area[static_cast<std::size_t>(e)];
      if (a > 0.0) worst = worst.max(a * drill_ / st.drill_capacity.row(e));
    }
    rate += worst;
  }

  void apply(StepContext& ctx) override {
    apply_surface_loss(ctx, line_, bed_, drill_, q_, acc_,
                       [this](const auto& t) { return t - gas_; });
  }

 private:
  int line_;
  LaneRow bed_, drill_, gas_, q_, acc_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(convection) {
  return std::make_unique<Convection>(setup);
}

}  // namespace icedrill::engine::heat
