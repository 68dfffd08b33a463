// Conduction into the container (cylinder wall and floor) held at a fixed temperature, Eq. 1
// with the harmonic mean of the particle's and the wall's conductivities. The container is
// adiabatic unless this term is on (the default, like the paper's bucket).
#include <vector>

#include "../heat_term.h"
#include "icedrill/core/units.h"

namespace icedrill::engine::heat {
namespace {

class WallConduction final : public HeatTerm {
 public:
  explicit WallConduction(const TermSetup& s) : line_(s.ledger.add("walls", Ledger::Kind::kSink)) {
    s.check_keys({"temperature_c", "conductivity", "radius_factor"});
    const LaneRow tc = s.number("temperature_c", -180.0, -273.15, 1000.0);
    const LaneRow kw = s.number("conductivity", 16.0, 1e-6, 1e4);
    const LaneRow factor = s.number("radius_factor", 1.0, 0.0, 100.0);
    const int L = s.lane_count();
    coef_.resize(L);
    tw_.resize(L);
    for (int l = 0; l < L; ++l) {
      const double kp = s.lanes[static_cast<std::size_t>(l)].soil.conductivity;
      coef_(l) = 2.0 * factor(l) * 2.0 * kp * kw(l) / (kp + kw(l)) * s.on(l);
      tw_(l) = core::units::celsius_to_kelvin(tc(l));
    }
    q_.resize(L);
    acc_.resize(L);
  }

  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    const auto& st = ctx.state;
    sum_.assign(static_cast<std::size_t>(st.n), 0.0);
    for (const auto& w : ctx.in.walls)
      sum_[static_cast<std::size_t>(w.particle)] += w.radius_time / ctx.dt;
    LaneRow worst = LaneRow::Zero(st.lanes);
    for (int i = 0; i < st.n; ++i)
      if (sum_[static_cast<std::size_t>(i)] > 0.0)
        worst = worst.max(sum_[static_cast<std::size_t>(i)] / st.capacity.row(i));
    rate += coef_ * worst;
  }

  void apply(StepContext& ctx) override {
    const auto& T = ctx.state.temperature;
    acc_.setZero();
    for (const auto& w : ctx.in.walls) {
      const double a = w.radius_time / ctx.dt;
      if (!(a > 0.0)) continue;
      q_ = (a * coef_) * ctx.dt_sub * (T.row(w.particle) - tw_);
      ctx.d_energy.row(w.particle) -= q_;
      acc_ += q_;
    }
    ctx.ledger.book(line_, acc_);
  }

 private:
  int line_;
  LaneRow coef_, tw_, q_, acc_;
  std::vector<double> sum_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(wall_conduction) {
  return std::make_unique<WallConduction>(setup);
}

}  // namespace icedrill::engine::heat
