// The bit thermocouple as a first-order lag, τ dT_m/dt = T_bit − T_m, advanced exactly over
// each thermal step with T_bit held at its end-of-step value. Without this term the sensor
// reads element 0 directly. Not part of the energy ledger (the sensor has no heat capacity).
#include <cmath>

#include "../heat_term.h"

namespace icedrill::engine::heat {
namespace {

class SensorLag final : public HeatTerm {
 public:
  explicit SensorLag(const TermSetup& s) {
    s.check_keys({"time_constant_s"});
    tau_ = s.number("time_constant_s", 5.0, 1e-9, 1e6);
    on_ = s.on;
  }
  void apply(StepContext&) override {}
  void end_step(const StepContext& ctx, ThermalState& st) override {
    for (int l = 0; l < st.lanes; ++l) {
      if (on_(l) == 0.0) continue;
      const double w = -std::expm1(-ctx.dt / tau_(l));
      st.sensor(l) += (st.drill_temperature(0, l) - st.sensor(l)) * w;
    }
  }

 private:
  LaneRow tau_, on_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(sensor_lag) {
  return std::make_unique<SensorLag>(setup);
}

}  // namespace icedrill::engine::heat
