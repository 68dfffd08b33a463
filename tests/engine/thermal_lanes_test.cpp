// Thermal lanes: a lane of an L-lane run equals a separate one-lane run with that lane's
// settings (round-off; here bit-for-bit, since every lane does the same operations), lanes
// that try to change mechanical or shared parameters are refused, and the ledger closes.
#include <gtest/gtest.h>

#include <cmath>

#include "heat_test_util.h"
#include "icedrill/core/error.h"

using namespace heat_test;

namespace {

// A 5×5×4 cubic lattice below a drill whose lower elements touch the central column.
Bed lattice_bed() {
  Bed bed;
  const double r = 1e-3;
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 5; ++j)
      for (int i = 0; i < 5; ++i) bed.add((i - 2) * 2 * r, (j - 2) * 2 * r, 0.08 + k * 2 * r, r);
  bed.drill.tip_z = 0.083;
  bed.drill.feed_speed = 40e-3 / 60;
  bed.bed_top_z = 0.087;
  return bed;
}

// Contacts between lattice neighbours with a time-varying radius and dissipated energy, and
// drill contacts for the particles near the axis: a stand-in for a mechanical run.
en::ThermalStepInput synthetic_step(const Bed& bed, int step, double dt) {
  en::ThermalStepInput in;
  in.t0 = step * dt;
  in.dt = dt;
  const int n = static_cast<int>(bed.x.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double dx = bed.x[i] - bed.x[j], dy = bed.y[i] - bed.y[j], dz = bed.z[i] - bed.z[j];
      if (dx * dx + dy * dy + dz * dz > 4.1e-6) continue;
      const double a = 4e-5 * (1.0 + 0.5 * std::sin(0.37 * step + i + 2 * j));
      in.pairs.push_back({i, j, a * dt, 1e-7 * (1 + std::cos(0.1 * step + j))});
    }
  for (int i = 0; i < n; ++i) {
    if (std::hypot(bed.x[i], bed.y[i]) > 2.1e-3) continue;
    const int e = std::clamp(static_cast<int>((bed.z[i] - bed.drill.tip_z) / 0.005), 0, 29);
    in.drill.push_back(
        {i, e, 6e-5 * dt * (1.2 + std::sin(0.2 * step + i)), 2e-5 * dt * (i % 3 + 1)});
  }
  in.walls.push_back({0, 0, 3e-5 * dt});
  in.torque_omega_mean = 0.8 + 0.1 * std::sin(0.05 * step);
  in.drive_work = in.torque_omega_mean * dt * 1.02;
  return in;
}

Json base_scenario() {
  Json s;
  s["materials"]["soil"] = {{"thermal_conductivity", 50.5},
                            {"specific_heat", 600.0},
                            {"initial_temperature_c", -180.0},
                            {"moisture_content", 0.05}};
  s["materials"]["drill"] = {
      {"thermal_conductivity", 27.5}, {"specific_heat", 600.0}, {"initial_temperature_c", -115.0}};
  s["environment"] = {{"preset", "rig"}};
  s["heat"]["terms"] = {"contact_conduction", "drill_conduction", "friction",   "drill_axial",
                        "bit_source",         "radiation",        "convection", "wall_conduction",
                        "drill_string",       "sensor_lag"};
  s["heat"]["friction"] = {{"particle_particle", true}};
  return s;
}

Json lanes() {
  return Json::array({
      {{"name", "centre"}, {"set", Json::object()}},
      {{"name", "kp_axial"}, {"set", {{"materials.soil.thermal_conductivity", 100.0}}}},
      {{"name", "cp_low"},
       {"set",
        {{"materials.soil.specific_heat", 200.0}, {"materials.drill.specific_heat", 400.0}}}},
      {{"name", "hayne_ice"},
       {"set",
        {{"materials.soil.cp_model", "hayne2017"},
         {"materials.soil.k_model", "hayne2017"},
         {"materials.soil.initial_temperature_c", -80.0},
         {"heat.terms",
          {"contact_conduction", "drill_conduction", "friction", "drill_axial", "ice"}},
         {"heat.ice.surfaces", "all"}}}},
      {{"name", "steel_fits"},
       {"set",
        {{"materials.drill.cp_model", "nist304"},
         {"materials.drill.k_model", "nist304"},
         {"heat.bit_source.efficiency", 0.9},
         {"heat.contact_conduction.area_correction", false},
         {"environment.preset", "lunar"}}}},
  });
}

std::unique_ptr<eh::HeatModel> run(const Json& s, const Bed& bed, int steps, double dt,
                                   bool permute_midway = false) {
  auto m = make(s, bed);
  Bed b = bed;
  std::vector<int> current(b.x.size());
  for (std::size_t i = 0; i < current.size(); ++i) current[i] = int(i);
  for (int k = 0; k < steps; ++k) {
    m->advance(synthetic_step(bed, k, dt), bed.view(), bed.drill);
    (void)permute_midway;
  }
  m->finish(steps * dt);
  return m;
}

}  // namespace

TEST(ThermalLanes, LaneEqualsSeparateRun) {
  const Bed bed = lattice_bed();
  Json multi = base_scenario();
  multi["heat"]["lanes"] = lanes();
  const int steps = 300;
  const double dt = 2e-3;
  auto all = run(multi, bed, steps, dt);
  ASSERT_EQ(all->lanes(), 5);
  const auto results = all->results();
  for (int l = 0; l < 5; ++l) {
    Json single = base_scenario();
    single["heat"]["lanes"] = Json::array({lanes()[l]});
    auto one = run(single, bed, steps, dt);
    const auto& a = all->particle_temperatures();
    const auto& b = one->particle_temperatures();
    // Each lane performs exactly the operations of its own run; allow round-off anyway.
    for (int i = 0; i < a.rows(); ++i)
      EXPECT_NEAR(a(i, l), b(i, 0), 1e-12 * b(i, 0)) << l << " " << i;
    for (int e = 0; e < 30; ++e)
      EXPECT_NEAR(all->drill_temperatures()(e, l), one->drill_temperatures()(e, 0), 1e-12 * 300);
    const auto r1 = one->results()[0];
    const auto& rl = results[std::size_t(l)];
    EXPECT_EQ(rl.name, r1.name);
    EXPECT_NEAR(rl.bit_temperature_c, r1.bit_temperature_c, 1e-10);
    EXPECT_NEAR(rl.frictional_heat_j, r1.frictional_heat_j, 1e-12 * std::abs(r1.frictional_heat_j));
    EXPECT_NEAR(rl.ice_lost_kg, r1.ice_lost_kg, 1e-12 * r1.ice_lost_kg + 1e-30);
    EXPECT_LT(rl.energy_balance_relative_error, 1e-9) << rl.name;
  }
  // The lanes really differ (the test would be empty otherwise).
  EXPECT_GT(std::abs(results[0].bit_element_c - results[4].bit_element_c), 1e-3);
  EXPECT_GT(std::abs(all->particle_temperatures()(62, 0) - all->particle_temperatures()(62, 1)),
            1e-4);
  EXPECT_GT(results[3].ice_lost_kg, 0.0);
  EXPECT_GT(results[0].frictional_heat_j, 0.0);
}

// The heat model follows the mechanics' re-ordering of particles.
TEST(ThermalLanes, PermutationIsFollowed) {
  const Bed bed = lattice_bed();
  Json s = base_scenario();
  s["heat"]["lanes"] = lanes();
  const double dt = 2e-3;
  auto plain = run(s, bed, 100, dt);
  // Same run, but halfway the particles are reversed in order (positions too).
  auto m = make(s, bed);
  for (int k = 0; k < 50; ++k) m->advance(synthetic_step(bed, k, dt), bed.view(), bed.drill);
  const int n = int(bed.x.size());
  std::vector<std::int32_t> new_to_old(n);
  for (int i = 0; i < n; ++i) new_to_old[i] = n - 1 - i;
  m->permute(new_to_old);
  Bed rev = bed;
  for (int i = 0; i < n; ++i) {
    rev.x[i] = bed.x[n - 1 - i];
    rev.y[i] = bed.y[n - 1 - i];
    rev.z[i] = bed.z[n - 1 - i];
    rev.radius[i] = bed.radius[n - 1 - i];
    rev.mass[i] = bed.mass[n - 1 - i];
  }
  for (int k = 50; k < 100; ++k) {
    auto in = synthetic_step(bed, k, dt);
    for (auto& p : in.pairs) p = {n - 1 - p.i, n - 1 - p.j, p.radius_time, p.energy};
    for (auto& d : in.drill) d.particle = n - 1 - d.particle;
    for (auto& w : in.walls) w.particle = n - 1 - w.particle;
    m->advance(in, rev.view(), rev.drill);
  }
  m->finish(100 * dt);
  for (int l = 0; l < 5; ++l)
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(m->particle_temperatures()(n - 1 - i, l), plain->particle_temperatures()(i, l),
                  1e-9);
}

TEST(ThermalLanes, MechanicalPathsAreRefused) {
  const Bed bed = lattice_bed();
  for (const char* path :
       {"materials.soil.density", "materials.soil.shear_modulus", "drill.rpm",
        "protocol.feed_mm_per_min", "heat.thermal_dt_s", "heat.sample.height_mm"}) {
    Json s = base_scenario();
    s["heat"]["lanes"] = Json::array({{{"name", "bad"}, {"set", {{path, 1.0}}}}});
    try {
      eh::make_heat_model(s, "scenario.json", bed.context());
      ADD_FAILURE() << path << " was accepted";
    } catch (const icedrill::core::InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("heat.lanes[0]"), std::string::npos) << what;
    }
  }
  // Misspelt parameters and terms are refused too, naming the lane.
  Json s = base_scenario();
  s["heat"]["lanes"] =
      Json::array({{{"name", "typo"}, {"set", {{"heat.friction.partiton", "fixed"}}}}});
  EXPECT_THROW(eh::make_heat_model(s, "scenario.json", bed.context()), icedrill::core::InputError);
  s["heat"]["lanes"] = Json::array({{{"name", "typo"}, {"set", {{"heat.terms", {"conduction"}}}}}});
  EXPECT_THROW(eh::make_heat_model(s, "scenario.json", bed.context()), icedrill::core::InputError);
  s["heat"].erase("lanes");
  s["heat"]["enabled"] = false;
  EXPECT_EQ(eh::make_heat_model(s, "scenario.json", bed.context()), nullptr);
}

// A thermal step far beyond the explicit limit is split into stable sub-steps: the
// temperatures stay within the initial range and match a run with many short steps.
TEST(ThermalLanes, UnstableStepIsSubCycled) {
  Bed bed;
  bed.add(0.0, 0.0, 0.05, 1e-3);
  bed.add(2.5e-3, 0.0, 0.05, 1.5e-3);
  Json s = scenario({"contact_conduction"}, {{"thermal_conductivity", 100.0}});
  s["heat"]["initial_regions"] =
      Json::array({{{"box_mm", {-5, 1, -5, 5, 0, 100}}, {"temperature_c", 0.0}}});
  s["heat"]["contact_conduction"]["area_correction"] = false;
  const double a = 2e-4;
  auto big = make(s, bed);
  auto small = make(s, bed);
  const double dt = 2.0;  // C/G ≈ 0.19 s for the small sphere
  en::ThermalStepInput in;
  in.dt = dt;
  in.pairs.push_back({0, 1, a * dt, 0.0});
  big->advance(in, bed.view(), bed.drill);
  EXPECT_GT(big->results()[0].max_split, 10);
  const int n = 2000;
  in.dt = dt / n;
  in.pairs[0].radius_time = a * in.dt;
  for (int k = 0; k < n; ++k) {
    in.t0 = k * in.dt;
    small->advance(in, bed.view(), bed.drill);
  }
  for (int i = 0; i < 2; ++i) {
    const double t = big->particle_temperatures()(i, 0);
    EXPECT_GE(t, 93.15);
    EXPECT_LE(t, 273.15);
    // Sub-steps of ≈ safety·C/ΣG against 1 ms steps: both resolve the 0.19 s decay; their
    // difference is the first-order Euler error, below 1 % of the 180 K step.
    EXPECT_NEAR(t, small->particle_temperatures()(i, 0), 1.8);
  }
}

// Lanes with constant properties take the heat model's fast paths (one pass over all lanes of
// a contact, one pass over the particles for T); a lane that needs more stable sub-steps than
// the others leaves them idle in the extra ones. Each lane must still do exactly the
// operations of its own one-lane run: equal to the bit, not just to round-off.
TEST(ThermalLanes, ConstantPropertyLanesMatchSeparateRunsBitForBit) {
  const Bed bed = lattice_bed();
  Json base = base_scenario();
  base["materials"]["soil"]["moisture_content"] = 0.0;
  base["heat"]["terms"] = {"contact_conduction", "drill_conduction", "friction", "drill_axial"};
  const Json lane_list = Json::array({
      {{"name", "centre"}, {"set", Json::object()}},
      {{"name", "k_high"}, {"set", {{"materials.soil.thermal_conductivity", 20000.0}}}},
      {{"name", "cp_low"}, {"set", {{"materials.soil.specific_heat", 200.0}}}},
  });
  Json multi = base;
  multi["heat"]["lanes"] = lane_list;
  const int steps = 200;
  const double dt = 2e-3;
  auto all = run(multi, bed, steps, dt);
  const auto results = all->results();
  // The high-conductivity lane is sub-cycled, the others are not (the idle-lane path runs).
  ASSERT_GE(results[1].max_split, 2);
  ASSERT_EQ(results[0].max_split, 1);
  for (int l = 0; l < 3; ++l) {
    Json single = base;
    single["heat"]["lanes"] = Json::array({lane_list[std::size_t(l)]});
    auto one = run(single, bed, steps, dt);
    for (int i = 0; i < all->particle_temperatures().rows(); ++i)
      ASSERT_EQ(all->particle_temperatures()(i, l), one->particle_temperatures()(i, 0))
          << l << " " << i;
    for (int e = 0; e < 30; ++e)
      ASSERT_EQ(all->drill_temperatures()(e, l), one->drill_temperatures()(e, 0)) << l << " " << e;
    EXPECT_EQ(results[std::size_t(l)].frictional_heat_j, one->results()[0].frictional_heat_j);
  }
  EXPECT_GT(std::abs(all->particle_temperatures()(62, 0) - all->particle_temperatures()(62, 1)),
            1e-4);
  EXPECT_GT(std::abs(all->particle_temperatures()(62, 0) - all->particle_temperatures()(62, 2)),
            1e-4);
}
