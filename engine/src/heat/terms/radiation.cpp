// Radiation of exposed surfaces to the environment: q = ε σ (T⁴ − T_env⁴) per unit exposed
// area, ε from materials.soil / materials.drill, T_env from the environment (preset `lunar`:
// −240 °C, `rig`: the box walls at −196 °C). Exposed: the drill above the bed surface and the
// top layer of the bed (ThermalState::exposed_area).
#include "icedrill/core/units.h"
#include "surface_loss.h"

namespace icedrill::engine::heat {
namespace {

class Radiation final : public HeatTerm {
 public:
  explicit Radiation(const TermSetup& s) : line_(s.ledger.add("radiation", Ledger::Kind::kSink)) {
    s.check_keys({"surfaces"});
    const auto surfaces = s.text("surfaces", "both", {"both", "drill", "bed"});
    const int L = s.lane_count();
    bed_.resize(L);
    drill_.resize(L);
    env4_.resize(L);
    for (int l = 0; l < L; ++l) {
      const auto& lane = s.lanes[static_cast<std::size_t>(l)];
      const auto& w = surfaces[static_cast<std::size_t>(l)];
      const double sigma = core::units::kStefanBoltzmann;
      bed_(l) = (w != "drill") ? s.on(l) * lane.soil.emissivity * sigma : 0.0;
      drill_(l) = (w != "bed") ? s.on(l) * lane.drill.emissivity * sigma : 0.0;
      const double te = lane.env.radiative_k;
      env4_(l) = te * te * te * te;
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
      if (a > 0.0)
        worst = worst.max(4.0 * a * bed_ * st.temperature.row(i).cube() / st.capacity.row(i));
    }
    for (int e = 0; e < st.elements; ++e) {
      const double a = st.drill_exposed_area[static_cast<std::size_t>(e)];
      if (a > 0.0)
        worst = worst.max(4.0 * a * drill_ * st.drill_temperature.row(e).cube() /
                          st.drill_capacity.row(e));
    }
    rate += worst;
  }

  void apply(StepContext& ctx) override {
    apply_surface_loss(ctx, line_, bed_, drill_, q_, acc_,
                       [this](const auto& t) { return t.square().square() - env4_; });
  }

 private:
  int line_;
  LaneRow bed_, drill_, env4_, q_, acc_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(radiation) {
  return std::make_unique<Radiation>(setup);
}

}  // namespace icedrill::engine::heat
