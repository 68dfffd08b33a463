// The drill's elements: axial conduction against the analytic 1-D solution of a rod heated at
// one end, the drill-string leak, the bit heat source and the thermocouple lag.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "heat_test_util.h"
#include "icedrill/core/error.h"

using namespace heat_test;

namespace {

Bed one_particle() {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  return bed;
}

en::ThermalStepInput drive_step(double t0, double dt, double power) {
  en::ThermalStepInput in;
  in.t0 = t0;
  in.dt = dt;
  in.torque_omega_mean = power;
  in.drive_work = power * dt;
  return in;
}

}  // namespace

// A uniform rod of length ℓ, heat flux q = P/A into x = 0, insulated at x = ℓ (Carslaw &
// Jaeger §3.3): T − T0 = (qℓ/k) [Dt/ℓ² + 1/3 − ξ + ξ²/2 − (2/π²) Σ e^{−n²π²Dt/ℓ²} cos(nπξ)/n²].
TEST(HeatDrill, ElementsAgainstAnalyticRod) {
  const Bed bed = one_particle();
  const double k = 40.0, c = 500.0, area = 1e-4, power = 1.0;
  Json s = scenario(
      {"drill_axial", "bit_source"}, Json::object(),
      {{"thermal_conductivity", k}, {"specific_heat", c}, {"initial_temperature_c", -100.0}});
  s["heat"]["drill"] = {{"cross_section_m2", area}, {"bit_cross_section_m2", area}};
  s["heat"]["bit_source"] = {{"mode", "drive_power"}, {"efficiency", 1.0}};
  auto m = make(s, bed);
  const double len = 30 * 0.005, diff = k / (7850.0 * c), scale = power / area * len / k;
  const double dt = 0.05;
  const int steps = static_cast<int>(std::lround(0.2 * len * len / diff / dt));  // Dt/ℓ² = 0.2
  for (int n = 0; n < steps; ++n) m->advance(drive_step(n * dt, dt, power), bed.view(), bed.drill);
  const double t = steps * dt, fo = diff * t / (len * len);
  double worst = 0.0;
  for (int e = 0; e < 30; ++e) {
    const double xi = (e + 0.5) / 30.0;
    double series = 0.0;
    for (int n = 1; n < 200; ++n)
      series += std::exp(-n * n * M_PI * M_PI * fo) * std::cos(n * M_PI * xi) / (n * n);
    const double exact =
        scale * (fo + 1.0 / 3.0 - xi + 0.5 * xi * xi - 2.0 / (M_PI * M_PI) * series);
    worst = std::max(worst, std::abs(m->drill_temperatures()(e, 0) - 173.15 - exact));
  }
  // 30 cells of a smooth profile: the second-order spatial error is ~ (h/ℓ)²/ 24 of the
  // curvature scale, ≈ 1e-4 · qℓ/k; the explicit time step adds ~ dt/(2τ_cell) of the cell's
  // change per step. 1e-3 of qℓ/k (0.04 K of 37.5 K) bounds both.
  EXPECT_LT(worst, 1e-3 * scale);
  EXPECT_GT(m->drill_temperatures()(0, 0), m->drill_temperatures()(29, 0) + 0.1 * scale);
  const auto r = m->results()[0];
  EXPECT_NEAR(r.stored_drill_j, power * t, 1e-9 * power * t);
  EXPECT_LT(r.energy_balance_relative_error, 1e-9);
}

// The semi-infinite string draws k A θ · 2√dt / sqrt(π α) over the first step.
TEST(HeatDrill, DrillStringLeak) {
  const Bed bed = one_particle();
  Json s = scenario({"drill_string"}, Json::object(),
                    {{"thermal_conductivity", 27.5},
                     {"specific_heat", 600.0},
                     {"initial_temperature_c", -115.0}});
  s["heat"]["drill_string"] = {{"string_temperature_c", -180.0}};
  auto m = make(s, bed);
  const double dt = 0.5;
  m->advance(drive_step(0.0, dt, 0.0), bed.view(), bed.drill);
  const double ro = 0.0125, rs = 0.0075;
  const double area = M_PI * rs * rs + M_PI * (ro * ro - rs * rs) * 0.15;
  const double alpha = 27.5 / (7850.0 * 600.0);
  const double expected = 27.5 * area * 65.0 * 2.0 * std::sqrt(dt) / std::sqrt(M_PI * alpha);
  const auto r = m->results()[0];
  ASSERT_EQ(r.ledger.size(), 1u);
  EXPECT_EQ(r.ledger[0].name, "drill_string");
  EXPECT_NEAR(r.ledger[0].joules, expected, 1e-12 * expected);
  EXPECT_NEAR(r.stored_drill_j, -expected, 1e-12 * expected);
}

// Specific-energy mode: P = e_c · π r_o² · feed while the bit is below the bed surface.
TEST(HeatDrill, BitSourceSpecificEnergy) {
  Bed bed = one_particle();
  bed.drill.feed_speed = 40e-3 / 60.0;
  bed.drill.tip_z = 0.08;  // below bed_top_z = 0.09
  Json s = scenario({"bit_source"});
  s["heat"]["bit_source"] = {{"mode", "specific_energy"}, {"specific_energy_j_per_m3", 2e8}};
  auto m = make(s, bed);
  m->advance(drive_step(0.0, 1.0, 123.0), bed.view(), bed.drill);
  const double p = 2e8 * M_PI * 0.0125 * 0.0125 * 40e-3 / 60.0;
  EXPECT_NEAR(m->results()[0].stored_drill_j, p, 1e-12 * p);
  bed.drill.tip_z = 0.1;  // above the surface: no cutting
  m->advance(drive_step(1.0, 1.0, 123.0), bed.view(), bed.drill);
  EXPECT_NEAR(m->results()[0].stored_drill_j, p, 1e-12 * p);
}

// Sensor lag on a linear ramp of the bit: T_m = T − r τ (1 − e^{−t/τ}).
TEST(HeatDrill, SensorLagOnRamp) {
  const Bed bed = one_particle();
  Json s = scenario({"bit_source", "sensor_lag"});
  s["heat"]["bit_source"] = {{"efficiency", 1.0}};
  s["heat"]["sensor_lag"] = {{"time_constant_s", 4.0}};
  auto m = make(s, bed);
  const double cap = 7850.0 * M_PI * 0.0125 * 0.0125 * 0.005 * 600.0;
  const double power = 2.0, ramp = power / cap, tau = 4.0, dt = 0.01;
  const int steps = 1000;
  for (int n = 0; n < steps; ++n) m->advance(drive_step(n * dt, dt, power), bed.view(), bed.drill);
  const double t = steps * dt;
  const auto r = m->results()[0];
  EXPECT_NEAR(r.bit_element_c, -115.0 + ramp * t, 1e-9);
  const double lagged = -115.0 + ramp * t - ramp * tau * (1 - std::exp(-t / tau));
  // Holding T at its end-of-step value leads the exact lag by at most r·dt.
  EXPECT_NEAR(r.bit_temperature_c, lagged, ramp * dt);
  EXPECT_LT(r.bit_temperature_c, r.bit_element_c - 0.5 * ramp * tau);
}

// The heat pulse: P over [start, start + duration] into the bit, split exactly at the window's
// ends whatever the steps (0.3 s steps against a 0.45-s pulse from 0.2 s), nothing outside.
TEST(HeatDrill, HeatPulseDepositsPowerTimesOverlap) {
  const Bed bed = one_particle();
  Json s = scenario({"heat_pulse"});
  s["heat"]["heat_pulse"] = {{"power_w", 3.0}, {"start_s", 0.2}, {"duration_s", 0.45}};
  auto m = make(s, bed);
  const double dt = 0.3;
  const double cap = 7850.0 * M_PI * 0.0125 * 0.0125 * 0.005 * 600.0;
  // Step [0, 0.3): overlap 0.1 s; [0.3, 0.6): 0.3 s; [0.6, 0.9): 0.05 s; [0.9, 1.2): none.
  const double expected[] = {0.3, 1.2, 1.35, 1.35};
  for (int n = 0; n < 4; ++n) {
    m->advance(drive_step(n * dt, dt, 0.0), bed.view(), bed.drill);
    const auto r = m->results()[0];
    EXPECT_NEAR(r.stored_drill_j, expected[n], 1e-12) << "step " << n;
    ASSERT_EQ(r.ledger.size(), 1u);
    EXPECT_EQ(r.ledger[0].name, "heat_pulse");
    EXPECT_NEAR(r.ledger[0].joules, expected[n], 1e-12);
    EXPECT_NEAR(r.bit_element_c, -115.0 + expected[n] / cap, 1e-9);
    EXPECT_DOUBLE_EQ(m->drill_temperatures()(1, 0), 158.15);
  }
  // Unknown keys and negative power are input errors.
  s["heat"]["heat_pulse"] = {{"power", 3.0}};
  EXPECT_THROW(make(s, bed), icedrill::core::InputError);
  s["heat"]["heat_pulse"] = {{"power_w", -1.0}};
  EXPECT_THROW(make(s, bed), icedrill::core::InputError);
}
