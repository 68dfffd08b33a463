// The heat side driven by the real mechanics (run_simulation on a tiny bed): sub-cycled
// thermal steps against a thermal step every mechanical step, lanes against separate runs,
// the ledger, and the per-lane results the CLI prints.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "icedrill/core/error.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/simulation.h"
#include "support/cli.h"
#include "support/tiny_drilling.h"

namespace icedrill::engine {
namespace {

// A tiny drilling run (≈ 100 spheres, 0.02 s) made thermally fast: low heat capacities and a
// large drill–particle temperature difference, so that temperatures move by kelvins. The
// sample region is widened to the bed around and below the bit.
core::Json hot_doc(const std::string& cache) {
  core::Json d = icedrill::testing::tiny_drilling_doc(cache);
  d["heat"] = core::Json::parse(R"({
    "terms": ["contact_conduction", "drill_conduction", "friction", "drill_axial"],
    "contact_conduction": {"area_correction": false},
    "drill_conduction": {"area_correction": false},
    "sample": {"offset_mm": -10, "height_mm": 20, "diameter_mm": 16}})");
  d["output"] = core::Json::parse(R"({"series_interval_s": 0.001})");
  return d;
}

RunSummary run(const core::Json& doc) {
  RunOptions opt;
  return run_simulation(parse_scenario(doc, "hot.json"), opt);
}

const core::Json& lane(const RunSummary& s, int l) {
  return s.heat_summary.at(l);
}

// Sub-cycling (one thermal step per 0.5 ms, tens of mechanical steps) against a thermal step
// every mechanical step: the drill elements and the sample mean agree within 0.1 K while the
// particles warm by tens of kelvins.
TEST(ThermalRun, SubCyclingAgreesWithEveryStep) {
  const auto dir = icedrill::testing::temp_dir("heat-subcycle");
  core::Json every = hot_doc(dir.string());
  every["heat"]["thermal_dt_s"] = 0.0;
  core::Json sub = hot_doc(dir.string());
  sub["heat"]["thermal_dt_s"] = 0.0005;
  const RunSummary a = run(every), b = run(sub);
  ASSERT_TRUE(a.heat);
  const auto& la = lane(a, 0);
  const auto& lb = lane(b, 0);
  const double warmed = la["ledger"]["stored_particles_j"].get<double>();
  ASSERT_GT(warmed, 0.0);
  EXPECT_NEAR(la["bit_element_c"].get<double>(), lb["bit_element_c"].get<double>(), 0.1);
  // The hottest particle rose by tens of kelvins (the comparison is not of unchanged values).
  EXPECT_GT(la["sample_peak_temperature_c"].get<double>(), -180.0 + 20.0);
  EXPECT_NEAR(la["sample_mean_temperature_c"].get<double>(),
              lb["sample_mean_temperature_c"].get<double>(), 0.1);
  // One particle's peak is sampled only at thermal-step ends in the sub-cycled run and its
  // brief contacts with the hot bit are averaged over 0.5 ms: 1 % of its rise.
  const double rise = la["sample_peak_temperature_c"].get<double>() + 180.0;
  EXPECT_NEAR(la["sample_peak_temperature_c"].get<double>(),
              lb["sample_peak_temperature_c"].get<double>(), 0.01 * rise);
  for (std::size_t e = 0; e < la["drill_elements_c"].size(); ++e)
    EXPECT_NEAR(la["drill_elements_c"][e].get<double>(), lb["drill_elements_c"][e].get<double>(),
                0.1);
  EXPECT_LT(la["energy_balance_relative_error"].get<double>(), 1e-9);
  EXPECT_LT(lb["energy_balance_relative_error"].get<double>(), 1e-9);
  std::filesystem::remove_all(dir);
}

// Two lanes in one run equal two separate runs with each lane's settings.
TEST(ThermalRun, LanesEqualSeparateRuns) {
  const auto dir = icedrill::testing::temp_dir("heat-lanes");
  core::Json both = hot_doc(dir.string());
  both["heat"]["lanes"] = core::Json::array(
      {{{"name", "centre"}, {"set", core::Json::object()}},
       {{"name", "kp_low"}, {"set", {{"materials.soil.thermal_conductivity", 1.0}}}}});
  const RunSummary ab = run(both);
  ASSERT_EQ(ab.heat_summary.size(), 2u);
  core::Json one = hot_doc(dir.string());
  const RunSummary a = run(one);
  one["materials"]["soil"]["thermal_conductivity"] = 1.0;
  const RunSummary b = run(one);
  for (const char* key : {"bit_element_c", "sample_peak_temperature_c", "frictional_heat_j"}) {
    EXPECT_NEAR(lane(ab, 0)[key].get<double>(), lane(a, 0)[key].get<double>(), 1e-9) << key;
    EXPECT_NEAR(lane(ab, 1)[key].get<double>(), lane(b, 0)[key].get<double>(), 1e-9) << key;
  }
  EXPECT_GT(std::abs(lane(ab, 0)["bit_element_c"].get<double>() -
                     lane(ab, 1)["bit_element_c"].get<double>()),
            1e-3);
  EXPECT_EQ(lane(ab, 1)["name"], "kp_low");
  // The drive work is the mechanics' own, the same for every lane.
  EXPECT_NEAR(lane(ab, 0)["drive_work_j"].get<double>(), ab.work, 1e-6 * ab.work);
  std::filesystem::remove_all(dir);
}

// With constant properties the lanes' temperatures are affine in the bit source's
// efficiency η (the heat equation is linear and its conductances come from the mechanics):
// T(η = 0.25) is the mean of T(0) and T(0.5) to round-off. examples/paper/calibrate.py relies
// on this to evaluate the reference CCD at any η from two lanes per point.
TEST(ThermalRun, TemperaturesAreAffineInTheBitSourceEfficiency) {
  const auto dir = icedrill::testing::temp_dir("heat-affine");
  core::Json doc = hot_doc(dir.string());
  doc["heat"]["terms"].push_back("bit_source");
  doc["heat"]["lanes"] = core::Json::array();
  for (double eta : {0.0, 0.25, 0.5})
    doc["heat"]["lanes"].push_back({{"name", "eta" + std::to_string(int(eta * 100))},
                                    {"set", {{"heat.bit_source.efficiency", eta}}}});
  const RunSummary r = run(doc);
  ASSERT_EQ(r.heat_summary.size(), 3u);
  for (const char* key : {"bit_element_c", "bit_temperature_c", "sample_mean_temperature_c"}) {
    const double t0 = lane(r, 0)[key].get<double>(), t1 = lane(r, 1)[key].get<double>(),
                 t2 = lane(r, 2)[key].get<double>();
    if (std::string(key) != "sample_mean_temperature_c") {
      EXPECT_GT(t2 - t0, 1e-6) << key;  // the source does warm the bit
    }
    EXPECT_NEAR(t1, 0.5 * (t0 + t2), 1e-9 * (std::abs(t0) + std::abs(t2))) << key;
  }
  std::filesystem::remove_all(dir);
}

// The mechanics books the power dissipated at particle pairs only when a lane turns it into
// heat (heat.friction.particle_particle). A lane without it gives the same numbers, to the
// last bit, in a run that books the power for another lane as in a run that does not.
TEST(ThermalRun, PairPowerIsBookedOnlyForALaneThatHeatsPairs) {
  const auto dir = icedrill::testing::temp_dir("heat-pair-power");
  core::Json alone = hot_doc(dir.string());
  alone["heat"]["lanes"] = core::Json::array({{{"name", "drill"}, {"set", core::Json::object()}}});
  core::Json both = alone;
  both["heat"]["lanes"].push_back(
      {{"name", "pairs"}, {"set", {{"heat.friction.particle_particle", true}}}});
  const RunSummary a = run(alone), ab = run(both);
  ASSERT_EQ(ab.heat_summary.size(), 2u);
  // Temperatures and heats to the last bit (the stored-energy sums over lanes may differ in
  // the last digit: Eigen sums a two-lane field in another order).
  for (const char* key : {"bit_element_c", "sample_peak_temperature_c",
                          "sample_peak_mean_temperature_c", "frictional_heat_j", "drive_work_j"})
    EXPECT_EQ(lane(a, 0)[key].get<double>(), lane(ab, 0)[key].get<double>()) << key;
  EXPECT_EQ(lane(a, 0)["drill_elements_c"].dump(), lane(ab, 0)["drill_elements_c"].dump());
  auto pair_heat = [](const core::Json& l) {
    return l["ledger"]["generated.friction_particle_contacts_j"].get<double>();
  };
  EXPECT_EQ(pair_heat(lane(ab, 0)), 0.0);
  EXPECT_GT(pair_heat(lane(ab, 1)), 0.0);
  EXPECT_GT(lane(a, 0)["frictional_heat_j"].get<double>(), 0.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace icedrill::engine

namespace icedrill::engine {
namespace {

// A checkpoint of a heat run carries the heat model's state: a run stopped at a checkpoint
// and restarted from it ends with every lane's results equal, to the last bit, to the run
// that went through. Two lanes, with the drill-string leak (a term with its own state: the
// time its transient began) and the sensor lag on in the second; the checkpoint is asked for
// inside a thermal step and written at its end. One and two threads.
TEST(ThermalRun, RestartContinuesBitForBit) {
  const auto dir = icedrill::testing::temp_dir("heat-restart");
  core::Json doc = hot_doc((dir / "cache").string());
  doc["heat"]["thermal_dt_s"] = 0.0005;
  doc["heat"]["lanes"] = core::Json::parse(R"([
    {"name": "paper", "set": {}},
    {"name": "leaky", "set": {"materials.soil.thermal_conductivity": 5.0,
     "heat.terms": ["contact_conduction", "drill_conduction", "friction", "drill_axial",
                    "drill_string", "sensor_lag"]}}])");
  doc["heat"]["sensor_lag"] = {{"time_constant_s", 0.003}};
  const Scenario sc = parse_scenario(doc, "hot.json");
  for (int threads : {1, 2}) {
    RunOptions whole;
    whole.threads = threads;
    whole.output = (dir / "whole.h5").string();
    const RunSummary a = run_simulation(sc, whole);
    RunOptions first;
    first.threads = threads;
    first.output = (dir / "first.h5").string();
    first.stop_time = 0.0123;
    first.checkpoint_at = 0.0101;  // inside a thermal step: written at its end, 0.0105 s
    first.checkpoint_path = (dir / "mid.ckpt").string();
    run_simulation(sc, first);
    ASSERT_TRUE(std::filesystem::exists(dir / "mid.ckpt"));
    RunOptions rest;
    rest.threads = threads;
    rest.output = (dir / "rest.h5").string();
    rest.restart = first.checkpoint_path;
    const RunSummary b = run_simulation(sc, rest);
    ASSERT_TRUE(a.heat && b.heat);
    EXPECT_LT(b.steps, a.steps);
    EXPECT_EQ(a.simulated_time, b.simulated_time);
    EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
    ASSERT_EQ(a.heat_summary.size(), 2u);
    // The whole per-lane summary (temperatures, drill elements, peaks, ledger, balance) as
    // JSON text: equal doubles print equal.
    EXPECT_EQ(a.heat_summary.dump(), b.heat_summary.dump()) << "threads " << threads;
    // The lanes did change (the comparison is not of initial values).
    EXPECT_GT(lane(a, 0)["sample_peak_temperature_c"].get<double>(), -180.0 + 20.0);
    EXPECT_GT(lane(a, 1)["ledger"].dump().find("drill_string"), 0u);
    EXPECT_NE(lane(a, 1)["bit_temperature_c"].get<double>(),
              lane(a, 1)["bit_element_c"].get<double>());
  }
  std::filesystem::remove_all(dir);
}

// A checkpoint cut short is refused with exit code 2 and no output written.
// A frozen far field that follows the bit (bed.freeze.follow_drill): more is frozen at the
// start than under the deepest bit position, particles thaw as the bit comes near, every
// lane's ledger still closes, and a restart across the thawing continues bit for bit.
TEST(ThermalRun, FrozenFieldThatFollowsTheBitThawsAndRestartsBitForBit) {
  const auto dir = icedrill::testing::temp_dir("heat-follow");
  core::Json doc = hot_doc((dir / "cache").string());
  doc["heat"]["thermal_dt_s"] = 0.0005;
  doc["bed"]["freeze"] = {{"enabled", true}, {"below_mm", 4.0}, {"follow_drill", true}};
  core::Json fixed = doc;
  fixed["bed"]["freeze"]["follow_drill"] = false;
  const Scenario sc = parse_scenario(doc, "follow.json");
  RunOptions whole;
  whole.output = (dir / "whole.h5").string();
  const RunSummary a = run_simulation(sc, whole);
  const RunSummary f = run(fixed);
  EXPECT_GT(a.frozen, f.frozen);
  EXPECT_GT(a.thawed, 0u);
  EXPECT_LE(a.thawed, a.frozen);
  EXPECT_EQ(f.thawed, 0u);
  ASSERT_TRUE(a.heat);
  EXPECT_LT(std::abs(lane(a, 0)["energy_balance_relative_error"].get<double>()), 1e-9);
  EXPECT_GT(lane(a, 0)["sample_peak_temperature_c"].get<double>(), -180.0 + 20.0);

  RunOptions first;
  first.output = (dir / "first.h5").string();
  first.stop_time = 0.0123;
  first.checkpoint_at = 0.0101;
  first.checkpoint_path = (dir / "mid.ckpt").string();
  const RunSummary a1 = run_simulation(sc, first);
  RunOptions rest;
  rest.output = (dir / "rest.h5").string();
  rest.restart = first.checkpoint_path;
  const RunSummary b = run_simulation(sc, rest);
  EXPECT_GT(a1.thawed, 0u);
  EXPECT_GT(b.thawed, 0u);  // thawing goes on after the restart
  EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
  EXPECT_EQ(a.heat_summary.dump(), b.heat_summary.dump());

  // --thaw: the same checkpoint continued with its whole frozen field thawed (the freeze's
  // effect measured from one state). Everything frozen there is freed before the first step
  // and nothing thaws after; the frozen particles now take forces, so the run leaves the
  // frozen one's trajectory, and every lane's ledger still closes.
  RunOptions thawed = rest;
  thawed.output = (dir / "thawed.h5").string();
  thawed.thaw = true;
  const RunSummary c = run_simulation(sc, thawed);
  EXPECT_GT(c.frozen, 0u);
  EXPECT_EQ(c.thawed, c.frozen);
  EXPECT_LT(b.thawed, c.frozen);  // the plain restart still had a frozen field at its end
  EXPECT_NE(c.kinetic_energy, b.kinetic_energy);
  ASSERT_TRUE(c.heat);
  EXPECT_LT(std::abs(lane(c, 0)["energy_balance_relative_error"].get<double>()), 1e-9);
  std::filesystem::remove_all(dir);
}

// The followed limit moves in whole thaw steps of the deepest travel, never up on a lift, and
// thawing depends on the bit's travel only: a run with another series interval (output only)
// thaws the same particles at the same steps and ends with the same bits.
TEST(ThermalRun, FollowedFreezeLimitMovesByThawStepsAndIgnoresOutputSettings) {
  const auto dir = icedrill::testing::temp_dir("heat-follow-series");
  core::Json doc = hot_doc((dir / "cache").string());
  doc["heat"]["thermal_dt_s"] = 0.0005;
  doc["bed"]["freeze"] = {
      {"enabled", true}, {"below_mm", 4.0}, {"follow_drill", true}, {"thaw_step_mm", 0.25}};
  const Scenario sc = parse_scenario(doc, "follow.json");
  const DrillMotion motion(0.05, sc.phases);
  const double v = sc.phases.at(0).feed_speed;
  ASSERT_GT(v, 0.0);
  // Just short of one step of travel, one step, and 2.6 steps.
  EXPECT_DOUBLE_EQ(followed_freeze_limit(sc, motion, 0.0), 0.05 - 0.004);
  EXPECT_DOUBLE_EQ(followed_freeze_limit(sc, motion, 0.99 * 0.25e-3 / v), 0.05 - 0.004);
  EXPECT_NEAR(followed_freeze_limit(sc, motion, 1.0001 * 0.25e-3 / v), 0.05 - 0.004 - 0.25e-3,
              1e-15);
  EXPECT_NEAR(followed_freeze_limit(sc, motion, 2.6 * 0.25e-3 / v), 0.05 - 0.004 - 0.5e-3, 1e-15);

  const RunSummary a = run(doc);
  core::Json other = doc;
  other["output"]["series_interval_s"] = 0.0037;
  const RunSummary b = run(other);
  EXPECT_GT(a.thawed, 0u);
  EXPECT_EQ(a.thawed, b.thawed);
  EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
  EXPECT_EQ(a.heat_summary.dump(), b.heat_summary.dump());
  std::filesystem::remove_all(dir);
}

TEST(ThermalRun, TruncatedHeatCheckpointIsRefused) {
  const auto dir = icedrill::testing::temp_dir("heat-restart-bad");
  const Scenario sc = parse_scenario(hot_doc((dir / "cache").string()), "hot.json");
  RunOptions first;
  first.output = (dir / "a.h5").string();
  first.checkpoint_at = 0.01;
  first.checkpoint_path = (dir / "mid.ckpt").string();
  run_simulation(sc, first);
  const auto size = std::filesystem::file_size(dir / "mid.ckpt");
  for (std::uintmax_t keep : {size - 40, size / 2}) {
    std::filesystem::copy_file(dir / "mid.ckpt", dir / "cut.ckpt",
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(dir / "cut.ckpt", keep);
    RunOptions again;
    again.output = (dir / "b.h5").string();
    again.restart = (dir / "cut.ckpt").string();
    try {
      run_simulation(sc, again);
      ADD_FAILURE() << "a truncated checkpoint was accepted";
    } catch (const core::InputError& e) {
      EXPECT_EQ(e.exit_code(), 2);
      EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "b.h5"));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace icedrill::engine
