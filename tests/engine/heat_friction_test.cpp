// Frictional heating: a block sliding at constant speed heats by μ F_n v, the effusivity
// partition between drill and particle, a fixed partition, and particle–particle heating.
// The mechanics' side (that the dissipated energy it reports is μ F_n v dt for a sliding
// contact) is tested with the contact law; here the heat side is given that energy.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "heat_test_util.h"

using namespace heat_test;

namespace {

double bit_capacity(double c) {
  return 7850.0 * std::numbers::pi * 0.0125 * 0.0125 * 0.005 * c;
}

}  // namespace

// A 1.5 mm particle pressed with F_n = 0.2 N against the bit and sliding at 0.26 m/s
// (200 rpm at r = 12.5 mm) with μ = 0.5 for 2 s: the heat booked and stored is μ F_n v t.
TEST(HeatFriction, SlidingBlockHeatsByMuFnV) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1.5e-3);
  Json s = scenario({"friction"}, {{"thermal_conductivity", 1.0}, {"specific_heat", 600.0}},
                    {{"thermal_conductivity", 27.5}, {"specific_heat", 600.0}});
  auto m = make(s, bed);
  const double mu = 0.5, fn = 0.2, v = 200.0 * 2 * std::numbers::pi / 60.0 * 0.0125;
  const double dt = 1e-3;
  const int steps = 2000;
  for (int k = 0; k < steps; ++k) {
    en::ThermalStepInput in;
    in.t0 = k * dt;
    in.dt = dt;
    in.drill.push_back({0, 0, 0.0, mu * fn * v * dt});
    m->advance(in, bed.view(), bed.drill);
  }
  const double expected = mu * fn * v * steps * dt;
  const auto r = m->results()[0];
  EXPECT_NEAR(r.frictional_heat_j, expected, 1e-12 * expected);
  EXPECT_NEAR(r.stored_particles_j + r.stored_drill_j, expected, 1e-12 * expected);
  // Both bodies warmed by their shares (no conduction term): ΔT = share / C.
  const double ep = std::sqrt(1.0 * 3000.0 * 600.0), ed = std::sqrt(27.5 * 7850.0 * 600.0);
  const double beta = ed / (ed + ep);
  EXPECT_NEAR(m->drill_temperatures()(0, 0) - (273.15 - 115.0),
              beta * expected / bit_capacity(600.0), 1e-9);
  EXPECT_NEAR(m->particle_temperatures()(0, 0) - (273.15 - 180.0),
              (1 - beta) * expected / (bed.mass[0] * 600.0), 1e-9);
  EXPECT_LT(r.energy_balance_relative_error, 1e-9);
}

// β = e_d / (e_d + e_p), e = sqrt(k ρ c), over the materials of several lanes.
TEST(HeatFriction, EffusivityPartition) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  for (auto [kp, cp, kd, cd] :
       {std::array{1.0, 200.0, 50.0, 800.0}, std::array{100.0, 1000.0, 5.0, 400.0},
        std::array{50.5, 600.0, 27.5, 600.0}}) {
    Json s = scenario({"friction"}, {{"thermal_conductivity", kp}, {"specific_heat", cp}},
                      {{"thermal_conductivity", kd}, {"specific_heat", cd}});
    auto m = make(s, bed);
    en::ThermalStepInput in;
    in.dt = 1e-3;
    in.drill.push_back({0, 0, 0.0, 1e-3});
    m->advance(in, bed.view(), bed.drill);
    const double ep = std::sqrt(kp * 3000.0 * cp), ed = std::sqrt(kd * 7850.0 * cd);
    const auto r = m->results()[0];
    EXPECT_NEAR(r.stored_drill_j / 1e-3, ed / (ed + ep), 1e-12);
    EXPECT_NEAR(r.stored_particles_j / 1e-3, ep / (ed + ep), 1e-12);
  }
}

TEST(HeatFriction, FixedPartitionAndParticleContacts) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  bed.add(2e-3, 0.0, 0.05, 1e-3);
  Json s = scenario({"friction"});
  s["heat"]["friction"] = {
      {"partition", "fixed"}, {"drill_fraction", 0.25}, {"particle_particle", true}};
  auto m = make(s, bed);
  en::ThermalStepInput in;
  in.dt = 1e-3;
  in.drill.push_back({0, 3, 0.0, 4e-3});
  in.pairs.push_back({0, 1, 0.0, 2e-3});
  m->advance(in, bed.view(), bed.drill);
  const auto r = m->results()[0];
  EXPECT_NEAR(r.stored_drill_j, 1e-3, 1e-15);
  EXPECT_NEAR(r.stored_particles_j, 3e-3 + 2e-3, 1e-15);
  EXPECT_NEAR(r.frictional_heat_j, 6e-3, 1e-15);
  // The pair's energy heats both particles equally.
  const double c = bed.mass[0] * 600.0;
  EXPECT_NEAR(m->particle_temperatures()(1, 0) - 93.15, 1e-3 / c, 1e-12);
  EXPECT_NEAR(m->particle_temperatures()(0, 0) - 93.15, (3e-3 + 1e-3) / c, 1e-12);
  // Element 3 took the drill share; the others did not move.
  EXPECT_GT(m->drill_temperatures()(3, 0), 158.15);
  EXPECT_DOUBLE_EQ(m->drill_temperatures()(2, 0), 158.15);
}

// A drifting friction coefficient's heat: the dissipated energy scaled by 1 + r t at each
// sub-step's midpoint, so that a constant dissipation power P gives P (t + r t²/2) exactly on
// steps of any length; r = 0 is the plain term, and 1 + r t is held at zero once negative.
TEST(HeatFriction, DriftScalesTheHeatByOnePlusRateTimesTime) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  Json s = scenario({"friction"});
  s["heat"]["lanes"] =
      Json::array({{{"name", "plain"}, {"set", Json::object()}},
                   {{"name", "up"}, {"set", {{"heat.friction.drift_per_s", 0.5}}}},
                   {{"name", "down"}, {"set", {{"heat.friction.drift_per_s", -2.0}}}}});
  auto m = make(s, bed);
  const double power = 1e-2, dt = 0.1;
  const int steps = 10;
  for (int k = 0; k < steps; ++k) {
    en::ThermalStepInput in;
    in.t0 = k * dt;
    in.dt = dt;
    in.drill.push_back({0, 0, 0.0, power * dt});
    m->advance(in, bed.view(), bed.drill);
  }
  const double t = steps * dt;
  const auto r = m->results();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(r[0].frictional_heat_j, power * t, 1e-15);
  EXPECT_NEAR(r[1].frictional_heat_j, power * (t + 0.5 * t * t / 2.0), 1e-15);
  // 1 − 2 t reaches zero at 0.5 s: the heat stops there (midpoints 0.05 … 0.45 give
  // P dt Σ(1 − 2 t_mid) = P (0.5 − 0.25) for the first five steps).
  EXPECT_NEAR(r[2].frictional_heat_j, power * 0.25, 1e-15);
  for (const auto& lane : r) EXPECT_LT(lane.energy_balance_relative_error, 1e-9);
}
