// Particle ice and temperature-dependent properties: sublimation loss against Hertz–Knudsen at
// a (nearly) fixed temperature, the ice's heat capacity, the Hayne c_p(T) with enthalpy as
// state, and the NIST 304 steel fits against PHYSICS.md's values.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "heat_test_util.h"
#include "icedrill/engine/heat/properties.h"
#include "icedrill/engine/heat/water_ice.h"

using namespace heat_test;
namespace ice = icedrill::engine::ice;

namespace {

en::ThermalStepInput heat_pulse(double t0, double dt, double joules) {
  en::ThermalStepInput in;
  in.t0 = t0;
  in.dt = dt;
  if (joules != 0.0) in.drill.push_back({0, 0, 0.0, joules});
  return in;
}

Json all_to_particle() {
  return {{"partition", "fixed"}, {"drill_fraction", 0.0}};
}

}  // namespace

// A 1 mm grain with 5 wt% ice at 190 K, its whole surface sublimating (the vacuum limit), its
// heat capacity made large so that T stays within a few mK: the ice lost over 80 s is
// J(190 K) · A_ice · 80 s with A_ice = 4π r² · w ρ_p / ρ_ice.
TEST(HeatIce, SublimationAgainstHertzKnudsen) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 0.5e-3);
  bed.drill.tip_z = 0.5;
  Json s = scenario({"ice"}, {{"initial_temperature_c", 190.0 - 273.15},
                              {"moisture_content", 0.05},
                              {"specific_heat", 1e6}});
  s["heat"]["ice"] = {{"surfaces", "all"}};
  auto m = make(s, bed);
  const double dt = 0.5;
  for (int n = 0; n < 160; ++n) m->advance(heat_pulse(n * dt, dt, 0.0), bed.view(), bed.drill);
  const double area = 4 * M_PI * 0.25e-6 * (0.05 * 3000.0 / 920.0);
  const double expected = ice::hertz_knudsen_flux(190.0) * area * 80.0;
  const auto r = m->results()[0];
  // T fell by ≈ 3 mK; d ln J/dT ≈ 0.17 /K makes the flux 5e-4 lower at the end: 1e-3 relative.
  EXPECT_NEAR(r.ice_lost_kg, expected, 1e-3 * expected);
  EXPECT_GT(r.ice_lost_kg, 1e-10);
  EXPECT_NEAR(m->ice_mass()(0, 0), 0.05 * bed.mass[0] - r.ice_lost_kg, 1e-18);
  // The sink carries the latent heat plus the ice's enthalpy.
  double sink = 0.0;
  for (const auto& line : r.ledger)
    if (line.name == "sublimation") sink = line.joules;
  const double per_kg = ice::latent_heat_j_per_kg(190.0) + eh::ice_enthalpy(190.0);
  EXPECT_NEAR(sink, r.ice_lost_kg * per_kg, 2e-4 * sink);
  EXPECT_LT(r.energy_balance_relative_error, 1e-9);
  EXPECT_LT(m->particle_temperatures()(0, 0), 190.0);
}

// At the paper's −180 °C the loss over 80 s is ~1e-23 kg, 1e-16 of the ice: still exactly the
// Hertz–Knudsen amount (the temperature does not move at all).
TEST(HeatIce, NegligibleAtNinetyKelvin) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 0.5e-3);
  Json s = scenario({"ice"}, {{"initial_temperature_c", -180.0}});
  s["heat"]["ice"] = {{"surfaces", "all"}};
  auto m = make(s, bed);
  m->advance(heat_pulse(0, 80.0, 0.0), bed.view(), bed.drill);
  const double area = 4 * M_PI * 0.25e-6 * (0.05 * 3000.0 / 920.0);
  const double expected = ice::hertz_knudsen_flux(93.15) * area * 80.0;
  EXPECT_NEAR(m->results()[0].ice_lost_kg, expected, 1e-9 * expected);
  EXPECT_LT(expected, 1e-15 * 0.05 * bed.mass[0]);
}

// Heat capacity with ice: m(1−w) c_s ΔT + m w (h_ice(T1) − h_ice(T0)) = Q.
TEST(HeatIce, IceHeatCapacity) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  Json s =
      scenario({"ice", "friction"}, {{"initial_temperature_c", -180.0}, {"moisture_content", 0.1}});
  s["heat"]["friction"] = all_to_particle();
  s["heat"]["ice"] = {{"alpha", 1e-9}};
  auto m = make(s, bed);
  const double q = 0.05;
  m->advance(heat_pulse(0, 1e-3, q), bed.view(), bed.drill);
  const double t1 = m->particle_temperatures()(0, 0), t0 = 93.15, mass = bed.mass[0];
  const double lhs = mass * 0.9 * 600.0 * (t1 - t0) +
                     mass * 0.1 * ((185.0 * t1 + 3.445 * t1 * t1) - (185.0 * t0 + 3.445 * t0 * t0));
  EXPECT_NEAR(lhs, q, 1e-12);
  // Ice makes the particle warm less than dry soil would (c_ice(93 K) ≈ 826 > 600).
  EXPECT_LT(t1 - t0, q / (mass * 600.0));
}

// c_p(T) from Hayne et al. (2017): the stored state is enthalpy, and m ∫ c dT over the rise
// equals the heat put in. The antiderivative is integrated here independently (Simpson).
TEST(HeatIce, HayneSpecificHeatWithEnthalpyState) {
  EXPECT_NEAR(eh::hayne_specific_heat(77.0), 216.0, 1.0);
  EXPECT_NEAR(eh::hayne_specific_heat(150.0), 424.0, 1.0);
  EXPECT_NEAR(eh::hayne_specific_heat(300.0), 771.0, 1.0);
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  Json s = scenario({"friction"}, {{"initial_temperature_c", -180.0}, {"cp_model", "hayne2017"}});
  s["heat"]["friction"] = all_to_particle();
  auto m = make(s, bed);
  const double q = 1.0;  // J: a large rise, where constant c_p would be badly off
  m->advance(heat_pulse(0, 1e-3, q), bed.view(), bed.drill);
  const double t1 = m->particle_temperatures()(0, 0), t0 = 93.15;
  double integral = 0.0;
  const int n = 2000;
  const double h = (t1 - t0) / n;
  for (int k = 0; k < n; ++k) {
    const double a = t0 + k * h;
    integral += h / 6 *
                (eh::hayne_specific_heat(a) + 4 * eh::hayne_specific_heat(a + h / 2) +
                 eh::hayne_specific_heat(a + h));
  }
  EXPECT_NEAR(bed.mass[0] * integral, q, 1e-9);
  EXPECT_GT(t1 - t0, 100.0);
  EXPECT_LT(m->results()[0].energy_balance_relative_error, 1e-9);
}

// PHYSICS.md §3: c_p 205/362/469 J/(kg·K), k 7.9/11.2/15.3 W/(m·K) at 77/150/300 K.
TEST(HeatIce, Nist304Fits) {
  const double t[3] = {77, 150, 300}, c[3] = {205, 362, 469}, k[3] = {7.9, 11.2, 15.3};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(eh::nist304_specific_heat(t[i]), c[i], 0.005 * c[i]);
    EXPECT_NEAR(eh::nist304_conductivity(t[i]), k[i], 0.01 * k[i]);
    // The tabulated enthalpy's slope is the specific heat (the table's step is 0.25 K).
    eh::SpecificHeat cp(eh::SpecificHeat::Kind::kNist304, 0.0);
    EXPECT_NEAR(cp.c(t[i]), c[i], 0.01 * c[i]);
    EXPECT_NEAR(cp.temperature(cp.h(t[i]), 100.0), t[i], 1e-9);
  }
  // A drill of nist304 steel: bit heated by a known amount ends where h(T1) − h(T0) = Q/m.
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  Json s =
      scenario({"friction"}, Json::object(), {{"cp_model", "nist304"}, {"k_model", "nist304"}});
  s["heat"]["friction"] = {{"partition", "fixed"}, {"drill_fraction", 1.0}};
  auto m = make(s, bed);
  m->advance(heat_pulse(0, 1e-3, 5.0), bed.view(), bed.drill);
  eh::SpecificHeat cp(eh::SpecificHeat::Kind::kNist304, 0.0);
  const double mass = 7850.0 * M_PI * 0.0125 * 0.0125 * 0.005;
  EXPECT_NEAR(mass * (cp.h(m->drill_temperatures()(0, 0)) - cp.h(158.15)), 5.0, 1e-9);
}
