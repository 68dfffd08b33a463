// Campaign planning and results with the FakeRunner test double (campaign_fake_runner.h):
// grouping into mechanical runs and lanes, scenario building, the results table, and the
// bad-input contract (exit-2 errors, nothing overwritten).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "campaign_fake_runner.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"
#include "support/cli.h"

namespace fs = std::filesystem;
namespace core = icedrill::core;
namespace engine = icedrill::engine;
namespace itest = icedrill::testing;
using engine::campaign::CampaignOptions;
using icedrill::testing::FakeRunner;

namespace {

// A scenario the mechanics' parser accepts, 100 s long (the fake runner never simulates it).
core::Json base_scenario() {
  return core::Json::parse(R"({
    "schema_version": 1,
    "bed": {"bucket_diameter_mm": 16, "depth_mm": 6, "seed": 3,
            "zones": [{"outer_radius_mm": 8, "radius_min_mm": 0.9, "radius_max_mm": 1.1}]},
    "materials": {"soil": {"thermal_conductivity": 50, "specific_heat": 600,
                           "initial_temperature_c": -180},
                  "drill": {"thermal_conductivity": 27.5, "specific_heat": 600,
                            "initial_temperature_c": -115}},
    "drill": {"outer_diameter_mm": 8, "shaft_diameter_mm": 4, "pitch_mm": 4, "length_mm": 20,
              "elements": 4},
    "protocol": {"rpm": 200, "feed_mm_per_min": 1,
                 "phases": [{"type": "drill", "duration_s": 100}]},
    "heat": {"terms": ["contact_conduction"]}
  })");
}

core::Json base_map() {
  return core::Json::parse(R"({
    "schema_version": 1,
    "bindings": {"Kp": "materials.soil.thermal_conductivity",
                 "Cg": {"path": "materials.drill.specific_heat", "scale": 1000},
                 "rpm": "protocol.rpm"},
    "times_s": [80, 12.5]
  })");
}

// Columns as `icedrill design` writes them; Cg in kJ/(kg K) (the map scales it by 1000).
const char* kDesign =
    "std_order,run_order,block,point_type,Kp,Cg,rpm,Kp_coded,Cg_coded,rpm_coded\n"
    "1,1,1,factorial,10,0.4,100,-1,-1,-1\n"
    "2,2,1,factorial,90,0.4,100,1,-1,-1\n"
    "3,3,1,factorial,10,0.8,300,-1,1,1\n"
    "4,4,1,factorial,90,0.8,300,1,1,1\n"
    "5,5,1,center,50,0.6,200,0,0,0\n"
    "6,6,1,center,50,0.6,200,0,0,0\n"
    "7,7,1,axial,10,0.6,200,-1,0,0\n";

struct Folder {
  fs::path dir;
  CampaignOptions opt;
  explicit Folder(const std::string& name, const core::Json& sc = base_scenario(),
                  const core::Json& map = base_map(), const std::string& design = kDesign) {
    dir = itest::temp_dir("campaign-" + name);
    write(dir / "scenario.json", sc.dump(2));
    write(dir / "map.json", map.dump(2));
    write(dir / "design.csv", design);
    opt.scenario_path = (dir / "scenario.json").string();
    opt.map_path = (dir / "map.json").string();
    opt.design_path = (dir / "design.csv").string();
    opt.out_dir = (dir / "out").string();
  }
  static void write(const fs::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary) << s;
  }
  ~Folder() { fs::remove_all(dir); }
};

}  // namespace

TEST(CampaignPlan, ThermalPointsShareARunMechanicalOnesDoNot) {
  Folder f("group");
  const auto plan = engine::campaign::plan_campaign(f.opt);
  // rpm takes 3 values (100, 300, 200) -> 3 mechanical runs; Kp and Cg are thermal.
  ASSERT_EQ(plan.groups.size(), 3u);
  EXPECT_EQ(plan.rows.size(), 7u);
  // rpm 100: two lanes; rpm 300: two; rpm 200: the two centre rows share one lane + axial.
  EXPECT_EQ(plan.groups[0].lane_names.size(), 2u);
  EXPECT_EQ(plan.groups[1].lane_names.size(), 2u);
  EXPECT_EQ(plan.groups[2].lane_names.size(), 2u);
  EXPECT_EQ(plan.rows[4].group, 2);
  EXPECT_EQ(plan.rows[5].group, 2);
  EXPECT_EQ(plan.rows[4].lane, plan.rows[5].lane);
  EXPECT_NE(plan.rows[6].lane, plan.rows[4].lane);
  // The run's scenario carries its mechanical value; the lanes carry the thermal ones, in SI
  // after the map's conversion (0.8 kJ/(kg K) -> 800 J/(kg K)).
  const auto& g1 = plan.groups[1].scenario;
  EXPECT_EQ(g1["protocol"]["rpm"].get<double>(), 300.0);
  const auto& lanes = g1["heat"]["lanes"];
  ASSERT_EQ(lanes.size(), 2u);
  EXPECT_DOUBLE_EQ(lanes[0]["set"]["materials.drill.specific_heat"].get<double>(), 800.0);
  EXPECT_DOUBLE_EQ(lanes[1]["set"]["materials.soil.thermal_conductivity"].get<double>(), 90.0);
  EXPECT_FALSE(lanes[0]["set"].contains("protocol.rpm"));
}

TEST(CampaignPlan, PaperCcdIsOneMechanicalRun) {
  // The paper's 4 thermal factors: a 30-run CCD (16 cube, 8 axial, 6 centres) is one run;
  // the six identical centre rows share a lane, so 25 distinct lanes serve 30 rows.
  std::string design = "std_order,run_order,block,point_type,Kp,Cp,Kg,Cg\n";
  int n = 0;
  auto row = [&](const char* type, double a, double b, double c, double d) {
    ++n;
    design += std::to_string(n) + "," + std::to_string(n) + ",1," + type + "," +
              std::to_string(50.5 + 24.75 * a) + "," + std::to_string(600 + 200 * b) + "," +
              std::to_string(27.5 + 11.25 * c) + "," + std::to_string(600 + 100 * d) + "\n";
  };
  for (int i = 0; i < 16; ++i)
    row("factorial", i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1, i & 8 ? 1 : -1);
  for (int k = 0; k < 4; ++k)
    for (int s : {-2, 2})
      row("axial", k == 0 ? s : 0, k == 1 ? s : 0, k == 2 ? s : 0, k == 3 ? s : 0);
  for (int i = 0; i < 6; ++i) row("center", 0, 0, 0, 0);
  core::Json map = core::Json::parse(R"({"schema_version": 1, "bindings": {
      "Kp": "materials.soil.thermal_conductivity", "Cp": "materials.soil.specific_heat",
      "Kg": "materials.drill.thermal_conductivity", "Cg": "materials.drill.specific_heat"}})");
  Folder f("ccd", base_scenario(), map, design);
  const auto plan = engine::campaign::plan_campaign(f.opt);
  ASSERT_EQ(plan.groups.size(), 1u);
  EXPECT_EQ(plan.rows.size(), 30u);
  EXPECT_EQ(plan.groups[0].lane_names.size(), 25u);
  EXPECT_EQ(plan.response_columns().front(), "bit_c@80s");
}

TEST(CampaignRun, ResultsHoldTheRunnersNumbersAtTheMapTimes) {
  Folder f("results");
  FakeRunner runner;
  const auto sum = engine::campaign::run_campaign(f.opt, runner);
  EXPECT_EQ(runner.calls, 3);
  EXPECT_EQ(sum.runs, 3);
  EXPECT_EQ(sum.rows, 7);
  const auto t = core::read_csv((fs::path(f.opt.out_dir) / "results.csv").string());
  ASSERT_EQ(t.rows.size(), 7u);
  // Design columns first, verbatim, then bed_seed and the responses.
  EXPECT_EQ(t.header[0], "std_order");
  EXPECT_EQ(t.header[9], "rpm_coded");
  EXPECT_EQ(t.header[10], "bed_seed");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const double k = t.number(r, t.column("Kp"));
    const double c = 1000 * t.number(r, t.column("Cg"));
    const double rpm = t.number(r, t.column("rpm"));
    // 80 s is a sample time of the fake series (exact); 12.5 s lies between samples, and the
    // table interpolates linearly: the fake curve's curvature over 1 s bounds that error
    // (|y''| ≤ (rpm/10)/τ² with τ = c/k + 1 ≥ 5.4 s here, times 1²/8 → < 0.06 °C).
    // %.10g in the table: 1e-6 °C relative is far below both.
    EXPECT_NEAR(t.number(r, t.column("bit_c@80s")), FakeRunner::fake_bit(80, k, c, rpm, 3), 1e-6);
    EXPECT_NEAR(t.number(r, t.column("sample_c@80s")), FakeRunner::fake_sample(80, k, c, rpm, 3),
                1e-6);
    EXPECT_NEAR(t.number(r, t.column("bit_c@12.5s")), FakeRunner::fake_bit(12.5, k, c, rpm, 3),
                0.06);
    EXPECT_NEAR(t.number(r, t.column("mean_torque_nm")), 0.01 * rpm + 0.003, 1e-9);
    EXPECT_EQ(t.rows[r][t.column("bed_seed")], "3");
  }
  // One journal entry per run.
  for (int g = 0; g < 3; ++g) {
    char name[32];
    std::snprintf(name, sizeof name, "runs/run-%03d.json", g);
    EXPECT_TRUE(fs::exists(fs::path(f.opt.out_dir) / name)) << name;
  }
}

TEST(CampaignRun, ReplicateSeedsAddCentreRunsOnOtherBeds) {
  Folder f("seeds");
  f.opt.replicate_seeds = 3;
  FakeRunner runner;
  const auto sum = engine::campaign::run_campaign(f.opt, runner);
  EXPECT_EQ(sum.rows, 10);
  EXPECT_EQ(runner.calls, 6);  // 3 design runs + 3 seeds
  const auto t = core::read_csv((fs::path(f.opt.out_dir) / "results.csv").string());
  for (std::size_t r = 7; r < 10; ++r) {
    EXPECT_EQ(t.rows[r][t.column("point_type")], "center");
    EXPECT_EQ(t.number(r, t.column("bed_seed")), 3.0 + double(r - 6));
    // A different bed gives a different (fake) response: real pure error for the fit.
    EXPECT_NE(t.rows[r][t.column("bit_c@80s")], t.rows[4][t.column("bit_c@80s")]);
  }
}

TEST(CampaignRun, ResumeSkipsFinishedRunsAndGivesTheSameTable) {
  Folder f("resume");
  FakeRunner first;
  engine::campaign::run_campaign(f.opt, first);
  const std::string full = itest::slurp(fs::path(f.opt.out_dir) / "results.csv");
  // Lose the table and one run's journal entry: only that run is redone.
  fs::remove(fs::path(f.opt.out_dir) / "results.csv");
  fs::remove(fs::path(f.opt.out_dir) / "runs" / "run-001.json");
  f.opt.resume = true;
  FakeRunner second;
  const auto sum = engine::campaign::run_campaign(f.opt, second);
  EXPECT_EQ(second.calls, 1);
  EXPECT_EQ(sum.runs_resumed, 2);
  EXPECT_EQ(itest::slurp(fs::path(f.opt.out_dir) / "results.csv"), full);
}

// --- bad input: InputError (exit 2), nothing written or overwritten ---

TEST(CampaignBadInput, UnknownScenarioParameter) {
  auto map = base_map();
  map["bindings"]["Kp"] = "materials.soil.thermal_conductivty";
  Folder f("unknown", base_scenario(), map);
  FakeRunner runner;
  try {
    engine::campaign::run_campaign(f.opt, runner);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("materials.soil.thermal_conductivty"), std::string::npos);
    EXPECT_EQ(e.exit_code(), 2);
  }
  EXPECT_FALSE(fs::exists(f.opt.out_dir));
  EXPECT_EQ(runner.calls, 0);
}

TEST(CampaignBadInput, DesignMissingAMappedFactor) {
  std::string design = kDesign;
  // Rename the Cg column.
  design.replace(design.find(",Cg,"), 4, ",Cx,");
  Folder f("missing", base_scenario(), base_map(), design);
  FakeRunner runner;
  try {
    engine::campaign::run_campaign(f.opt, runner);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'Cg'"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(f.opt.out_dir));
}

TEST(CampaignBadInput, NegativeConductivity) {
  std::string design = kDesign;
  design.replace(design.find("7,7,1,axial,10,"), 15, "7,7,1,axial,-1,");
  Folder f("negative", base_scenario(), base_map(), design);
  FakeRunner runner;
  try {
    engine::campaign::run_campaign(f.opt, runner);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("thermal_conductivity = -1"), std::string::npos) << m;
    EXPECT_NE(m.find("design.csv:8"), std::string::npos) << m;  // file and line of the row
  }
  EXPECT_FALSE(fs::exists(f.opt.out_dir));
  EXPECT_EQ(runner.calls, 0);
}

TEST(CampaignBadInput, ResumeOnAFolderFromAnotherScenarioOrDesign) {
  Folder f("other");
  FakeRunner runner;
  engine::campaign::run_campaign(f.opt, runner);
  const fs::path results = fs::path(f.opt.out_dir) / "results.csv";
  const std::string before = itest::slurp(results);
  f.opt.resume = true;
  // Another scenario (a different initial temperature).
  auto sc = base_scenario();
  sc["materials"]["soil"]["initial_temperature_c"] = -170;
  Folder::write(f.dir / "scenario.json", sc.dump(2));
  EXPECT_THROW(engine::campaign::run_campaign(f.opt, runner), core::InputError);
  Folder::write(f.dir / "scenario.json", base_scenario().dump(2));
  // Another design (one value changed).
  std::string design = kDesign;
  design.replace(design.find("7,7,1,axial,10,"), 15, "7,7,1,axial,11,");
  Folder::write(f.dir / "design.csv", design);
  try {
    engine::campaign::run_campaign(f.opt, runner);
    FAIL() << "no error";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another design"), std::string::npos) << e.what();
  }
  EXPECT_EQ(runner.calls, 3);  // only the first campaign ran
  EXPECT_EQ(itest::slurp(results), before);
  // And without --resume an existing campaign folder is refused too.
  Folder::write(f.dir / "design.csv", kDesign);
  f.opt.resume = false;
  EXPECT_THROW(engine::campaign::run_campaign(f.opt, runner), core::InputError);
  EXPECT_EQ(itest::slurp(results), before);
}

TEST(CampaignBadInput, ResponseTimeAfterTheProtocol) {
  auto map = base_map();
  map["times_s"] = {120};
  Folder f("late", base_scenario(), map);
  EXPECT_THROW(engine::campaign::plan_campaign(f.opt), core::InputError);
}

TEST(CampaignMap, ThermalPathsFollowTheHeatSidesLaneRule) {
  using engine::campaign::is_thermal_path;
  EXPECT_TRUE(is_thermal_path("materials.soil.thermal_conductivity"));
  EXPECT_TRUE(is_thermal_path("materials.drill.specific_heat"));
  EXPECT_TRUE(is_thermal_path("environment.preset"));
  EXPECT_TRUE(is_thermal_path("heat.friction.partition"));
  EXPECT_FALSE(is_thermal_path("heat.thermal_dt_s"));
  EXPECT_FALSE(is_thermal_path("materials.soil.shear_modulus"));
  EXPECT_FALSE(is_thermal_path("protocol.rpm"));
}

TEST(CampaignMap, ValueAtInterpolatesLinearly) {
  const std::vector<double> t{0, 1, 2}, y{0, 10, 30};
  EXPECT_DOUBLE_EQ(engine::campaign::value_at(t, y, 1.5, "x"), 20.0);
  EXPECT_DOUBLE_EQ(engine::campaign::value_at(t, y, 2.0, "x"), 30.0);
  // Half a probe interval past the last record still reads the last value; beyond, an error.
  EXPECT_DOUBLE_EQ(engine::campaign::value_at(t, y, 2.4, "x"), 30.0);
  EXPECT_THROW(engine::campaign::value_at(t, y, 2.6, "x"), core::InputError);
}
