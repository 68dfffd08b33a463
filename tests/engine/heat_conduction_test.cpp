// Contact conduction: the two-sphere time constant (VALIDATION.md), a chain against Fourier's
// solution, particle–drill conduction in both directions and the contact-radius correction.
#include <gtest/gtest.h>

#include <cmath>

#include "heat_test_util.h"

using namespace heat_test;

namespace {

// Two spheres 1 mm and 1.5 mm at 2 mm + 1.5 mm apart... positions only matter for the
// initial-temperature box: the left one starts hot.
Bed two_spheres() {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  bed.add(2.5e-3, 0.0, 0.05, 1.5e-3);
  return bed;
}

Json hot_left(double t_hot_c) {
  return Json::array({{{"box_mm", {-5, 1, -5, 5, 0, 100}}, {"temperature_c", t_hot_c}}});
}

en::ThermalStepInput pair_step(double t0, double dt, double a) {
  en::ThermalStepInput in;
  in.t0 = t0;
  in.dt = dt;
  in.pairs.push_back({0, 1, a * dt, 0.0});
  return in;
}

}  // namespace

// ΔT decays as exp(−t/τ) with 1/τ = G (1/(m1 c1) + 1/(m2 c2)), G = 2 k a.
TEST(HeatConduction, TwoSphereTimeConstant) {
  const Bed bed = two_spheres();
  Json s = scenario(
      {"contact_conduction"},
      {{"thermal_conductivity", 2.0}, {"specific_heat", 800.0}, {"initial_temperature_c", -100.0}});
  s["heat"]["contact_conduction"]["area_correction"] = false;
  s["heat"]["initial_regions"] = hot_left(0.0);
  auto m = make(s, bed);
  const double a = 5e-5, k = 2.0, c = 800.0;
  const double g = 2.0 * k * a;
  const double inv_tau = g * (1.0 / (bed.mass[0] * c) + 1.0 / (bed.mass[1] * c));
  const double tau = 1.0 / inv_tau;
  const int steps = 4000;
  const double dt = 2.0 * tau / steps;  // two time constants
  for (int n = 0; n < steps; ++n) m->advance(pair_step(n * dt, dt, a), bed.view(), bed.drill);
  const auto& T = m->particle_temperatures();
  const double ratio = (T(0, 0) - T(1, 0)) / 100.0;
  // Explicit Euler gives (1 − dt/τ)^n exactly for this linear system ...
  EXPECT_NEAR(ratio, std::pow(1.0 - dt / tau, steps), 1e-12);
  // ... which is exp(−2) to within n (dt/τ)²/2 · e^-2 ≈ 1.4e-4 (the step's truncation error).
  EXPECT_NEAR(ratio, std::exp(-2.0), 2e-4);
  // Energy is conserved between the two: m1 c ΔT1 + m2 c ΔT2 = 0.
  const double d1 = bed.mass[0] * c * (T(0, 0) - 273.15);
  const double d2 = bed.mass[1] * c * (T(1, 0) - 173.15);
  EXPECT_NEAR(d1 + d2, 0.0, 1e-12 * std::abs(d1));
  EXPECT_LT(m->results()[0].energy_balance_relative_error, 1e-9);
}

// With the correction on, the conductance scales by (E*_sim/E*_real)^(1/3): the decay rate of
// a single small step shows it directly.
TEST(HeatConduction, ContactRadiusCorrection) {
  Bed bed = two_spheres();
  bed.soil_youngs = 1e8;
  bed.soil_poisson = 0.25;
  Json s = scenario({"contact_conduction"}, {{"thermal_conductivity", 2.0}});
  s["heat"]["initial_regions"] = hot_left(0.0);
  s["heat"]["contact_conduction"]["real_shear_modulus"] = 3e9;
  s["heat"]["contact_conduction"]["real_poisson"] = 0.25;
  auto on = make(s, bed);
  s["heat"]["contact_conduction"]["area_correction"] = false;
  auto off = make(s, bed);
  const double dt = 1e-3, a = 5e-5;
  on->advance(pair_step(0, dt, a), bed.view(), bed.drill);
  off->advance(pair_step(0, dt, a), bed.view(), bed.drill);
  const double t_start = -180.0 + 273.15;
  const double q_on = on->particle_temperatures()(1, 0) - t_start;
  const double q_off = off->particle_temperatures()(1, 0) - t_start;
  // Same material on both sides: E*_sim/E*_real = E_sim/E_real, E_real = 2 G (1 + ν) = 7.5e9.
  // The rises (≈ 3e-6 K) are read off temperatures near 93 K, which resolve ~1e-14 K: the
  // ratio is good to ~1e-8.
  EXPECT_NEAR(q_on / q_off, std::cbrt(1e8 / 7.5e9), 1e-7);
  EXPECT_NEAR(q_off, 2.0 * 2.0 * a * 180.0 * dt / (bed.mass[1] * 600.0), 1e-7 * q_off);
}

// A chain of N equal spheres, insulated ends, the left half hot: the mean temperature of the
// cold half follows Fourier's solution for a rod of length N d with conductance G d (k_eff A)
// and heat capacity C/d per length, i.e. diffusivity D = G d² / C.
TEST(HeatConduction, ChainAgainstFourier) {
  const int n = 100;
  const double r = 1e-3, d = 2 * r;
  Bed bed;
  for (int i = 0; i < n; ++i) bed.add(i * d, 0.0, 0.05, r);
  Json s = scenario({"contact_conduction"}, {{"thermal_conductivity", 10.0},
                                             {"specific_heat", 700.0},
                                             {"initial_temperature_c", -100.0}});
  s["heat"]["contact_conduction"]["area_correction"] = false;
  s["heat"]["initial_regions"] =
      Json::array({{{"box_mm", {-1, (n / 2 - 0.5) * 2.0, -5, 5, 0, 100}}, {"temperature_c", 0.0}}});
  auto m = make(s, bed);
  const double a = 1e-4, g = 2.0 * 10.0 * a, cap = bed.mass[0] * 700.0;
  const double len = n * d, diff = g * d * d / cap;
  const double t_end = 0.05 * len * len / diff;  // D t / ℓ² = 0.05: far from equilibrium
  const int steps = 4000;
  const double dt = t_end / steps;
  ASSERT_LT(dt * 2 * g / cap, 0.26);  // a stable, accurate explicit step
  en::ThermalStepInput in;
  in.dt = dt;
  for (int i = 0; i + 1 < n; ++i) in.pairs.push_back({i, i + 1, a * dt, 0.0});
  double worst = 0.0;
  for (int k = 0; k < steps; ++k) {
    in.t0 = k * dt;
    m->advance(in, bed.view(), bed.drill);
    if ((k + 1) % 400) continue;
    const double t = (k + 1) * dt;
    double cold = 0.0;
    for (int i = n / 2; i < n; ++i) cold += m->particle_temperatures()(i, 0) - 173.15;
    cold /= (n / 2);
    // Fourier: T = 50 + Σ_odd (200/(jπ)) (−1)^((j−1)/2) cos(jπx/ℓ) e^{−D(jπ/ℓ)² t}; its mean
    // over the cold half [ℓ/2, ℓ] is 50 − Σ_odd 200/(jπ)² · 2 e^{−D(jπ/ℓ)² t}.
    double fourier = 50.0;
    for (int j = 1; j < 4000; j += 2)
      fourier -= 400.0 / std::pow(j * std::numbers::pi, 2) *
                 std::exp(-diff * std::pow(j * std::numbers::pi / len, 2) * t);
    worst = std::max(worst, std::abs(cold - fourier));
  }
  // The chain is Fourier's rod sampled at N = 100 cells; the cold-half mean converges as
  // 1/N²: an independent NumPy integration of the same chain differs from the series by
  // 0.0075 K at N = 100 and 0.061 K at N = 40 (of the 100 K step). 0.02 K sits between.
  EXPECT_LT(worst, 0.02) << worst;
  EXPECT_GT(worst, 0.0);
  // Conduction alone moves heat without generating or losing any: the particles' total
  // stays at its start to round-off, and the balance is judged against the heat moved.
  const auto res = m->results()[0];
  EXPECT_EQ(res.generated_j, 0.0);
  EXPECT_EQ(res.lost_j, 0.0);
  double moved = 0.0;
  for (int i = n / 2; i < n; ++i)
    moved += bed.mass[std::size_t(i)] * 700.0 * (m->particle_temperatures()(i, 0) - 173.15);
  EXPECT_GT(moved, 0.0);
  EXPECT_LT(std::abs(res.stored_particles_j), 1e-12 * moved) << res.stored_particles_j;
  EXPECT_LT(res.energy_balance_relative_error, 1e-12);
}

// One particle touching element 0: the same conductance 2 k_hm a carries heat from the hotter
// to the colder body whichever it is, k_hm = 2 k_p k_d / (k_p + k_d).
TEST(HeatConduction, ParticleDrillBothWays) {
  for (double t_drill_c : {-115.0, -250.0}) {
    Bed bed;
    bed.add(0.0, 0.0, 0.05, 1e-3);
    Json s = scenario({"drill_conduction"},
                      {{"thermal_conductivity", 2.0}, {"initial_temperature_c", -180.0}},
                      {{"thermal_conductivity", 40.0}, {"initial_temperature_c", t_drill_c}});
    s["heat"]["drill_conduction"]["area_correction"] = false;
    auto m = make(s, bed);
    const double a = 1e-4, dt = 2e-3;
    en::ThermalStepInput in;
    in.dt = dt;
    in.drill.push_back({0, 0, a * dt, 0.0});
    const double khm = 2 * 2.0 * 40.0 / 42.0;
    const double g = 2 * khm * a;
    const double cp = bed.mass[0] * 600.0;
    const auto& geom_area = 3.14159265358979 * 0.0125 * 0.0125;  // bit element: full disc
    const double cd = 7850.0 * geom_area * 0.005 * 600.0;
    const double dT0 = (t_drill_c + 180.0);
    // First step exactly: particle gains G ΔT dt.
    m->advance(in, bed.view(), bed.drill);
    EXPECT_NEAR(m->particle_temperatures()(0, 0) - 93.15, g * dT0 * dt / cp, 1e-9 * std::abs(dT0));
    // Then the difference decays with 1/τ = G (1/C_p + 1/C_d).
    const int steps = 3000;
    for (int k = 1; k < steps; ++k) {
      in.t0 = k * dt;
      m->advance(in, bed.view(), bed.drill);
    }
    const double diff = m->drill_temperatures()(0, 0) - m->particle_temperatures()(0, 0);
    const double rate = g * (1 / cp + 1 / cd);
    EXPECT_NEAR(diff / dT0, std::pow(1 - rate * dt, steps), 1e-10);
    EXPECT_GT(rate * dt * steps, 0.5);  // the test covers a real part of the decay
    const auto r = m->results()[0];
    EXPECT_LT(r.energy_balance_relative_error, 1e-9);
  }
}
