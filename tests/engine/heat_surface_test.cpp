// Radiative and convective cooling of an isolated exposed body against the exact solutions,
// and the environment presets.
#include <gtest/gtest.h>

#include <cmath>

#include "heat_test_util.h"
#include "icedrill/core/error.h"

using namespace heat_test;

namespace {

Bed lone_grain() {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);  // alone in its column: the top layer, exposing π r²
  bed.drill.tip_z = 0.5;          // drill far above the bed: nothing touches the grain
  return bed;
}

en::ThermalStepInput idle(double t0, double dt) {
  en::ThermalStepInput in;
  in.t0 = t0;
  in.dt = dt;
  return in;
}

}  // namespace

// dT/dt = −a (T⁴ − Te⁴), a = ε σ A / (m c), has the exact implicit solution
// F(T) − F(T0) = 4 a Te³ t with F(T) = ln((T + Te)/(T − Te)) + 2 atan(T/Te).
TEST(HeatSurface, RadiativeCoolingExact) {
  const Bed bed = lone_grain();
  Json s =
      scenario({"radiation"},
               {{"initial_temperature_c", 26.85}, {"emissivity", 0.9}, {"specific_heat", 600.0}});
  s["environment"] = {{"preset", "lunar"}};
  auto m = make(s, bed);
  const double dt = 0.05;
  const int steps = 20000;  // 1000 s
  for (int n = 0; n < steps; ++n) m->advance(idle(n * dt, dt), bed.view(), bed.drill);
  const double te = 33.15, t0 = 300.0;
  const double a = 0.9 * 5.670374419e-8 * M_PI * 1e-6 / (bed.mass[0] * 600.0);
  const double t = m->particle_temperatures()(0, 0);
  auto f = [&](double x) { return std::log((x + te) / (x - te)) + 2.0 * std::atan(x / te); };
  const double elapsed = (f(t) - f(t0)) / (4.0 * a * te * te * te);
  EXPECT_LT(t, t0 - 50.0);  // it cooled substantially
  // Explicit Euler's global error in time is ≲ dt/2 per unit of the local time scale; 1e-4 of
  // 1000 s (0.1 s, two steps) bounds it.
  EXPECT_NEAR(elapsed, steps * dt, 1e-4 * steps * dt);
  const auto r = m->results()[0];
  EXPECT_LT(r.energy_balance_relative_error, 1e-9);
  EXPECT_GT(r.lost_j, 0.0);
}

// q = h (T − T_gas): T − T_gas decays as exp(−h A t / C); explicit Euler as (1 − h A dt/C)^n.
TEST(HeatSurface, ConvectiveCoolingExact) {
  const Bed bed = lone_grain();
  Json s = scenario({"convection"}, {{"initial_temperature_c", -100.0}, {"specific_heat", 300.0}});
  s["environment"] = {{"preset", "rig"}};  // N₂ at −196 °C, h = 5
  auto m = make(s, bed);
  const double dt = 0.1;
  const int steps = 10000;
  for (int n = 0; n < steps; ++n) m->advance(idle(n * dt, dt), bed.view(), bed.drill);
  const double rate = 5.0 * M_PI * 1e-6 / (bed.mass[0] * 300.0);
  const double ratio = (m->particle_temperatures()(0, 0) - 77.15) / 96.0;
  EXPECT_NEAR(ratio, std::pow(1.0 - rate * dt, steps), 1e-12);
  // Euler's error n (rate dt)²/2 e^{−rate t} ≈ 4e-4 here.
  EXPECT_NEAR(ratio, std::exp(-rate * steps * dt), 5e-4);
  EXPECT_LT(ratio, 0.5);
}

TEST(HeatSurface, PresetsAndOverrides) {
  const Bed bed = lone_grain();
  // Lunar: no convection at all even with the term on.
  Json s = scenario({"convection"}, {{"initial_temperature_c", -100.0}});
  s["environment"] = {{"preset", "lunar"}};
  auto m = make(s, bed);
  m->advance(idle(0, 1.0), bed.view(), bed.drill);
  EXPECT_DOUBLE_EQ(m->particle_temperatures()(0, 0), 173.15);
  // An explicit coefficient overrides the preset.
  s["heat"]["convection"] = {{"coefficient", 10.0}};
  s["environment"]["gas_temperature_c"] = -150.0;
  m = make(s, bed);
  m->advance(idle(0, 1.0), bed.view(), bed.drill);
  const double expected = 173.15 - 10.0 * M_PI * 1e-6 * 50.0 / (bed.mass[0] * 600.0);
  EXPECT_NEAR(m->particle_temperatures()(0, 0), expected, 1e-12);
  s["environment"]["preset"] = "mars";
  EXPECT_THROW(eh::make_heat_model(s, "t.json", bed.context()), icedrill::core::InputError);
}

// Only the top layer of a column is exposed: a buried grain neither radiates nor convects.
TEST(HeatSurface, BuriedGrainIsNotExposed) {
  Bed bed;
  bed.add(0.0, 0.0, 0.050, 1e-3);
  bed.add(0.0, 0.0, 0.052, 1e-3);
  bed.add(0.0, 0.0, 0.054, 1e-3);
  bed.drill.tip_z = 0.5;
  Json s = scenario({"convection"}, {{"initial_temperature_c", -100.0}});
  s["environment"] = {{"preset", "rig"}};
  auto m = make(s, bed);
  m->advance(idle(0, 1.0), bed.view(), bed.drill);
  EXPECT_DOUBLE_EQ(m->particle_temperatures()(0, 0), 173.15);
  EXPECT_DOUBLE_EQ(m->particle_temperatures()(1, 0), 173.15);
  EXPECT_LT(m->particle_temperatures()(2, 0), 173.15);
}
