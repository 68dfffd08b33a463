// The engine simulator adapter on a tiny drilling run (≈ 100 spheres, 0.02 s): the recorded
// driver reproduces `icedrill simulate`'s heat results, an exact replay (window 1) reproduces
// the inline lanes, a windowed replay stays close, run_batch lanes equal separate replays,
// settings reach the heat model, the trace file round-trips and refuses foreign input, and a
// planted effect is named through the engine.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"
#include "icedrill/diagnose/attribution.h"
#include "icedrill/diagnose/candidate.h"
#include "icedrill/diagnose/engine_simulator.h"
#include "icedrill/diagnose/run_file_series.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/simulation.h"
#include "support/cli.h"
#include "support/tiny_drilling.h"

namespace icedrill::diagnose {
namespace {

// Thermally fast (small heat capacities, a warm drill in cold soil) so that temperatures move
// by kelvins in 0.02 s, as in tests/engine/thermal_run_test.cpp.
core::Json tiny_doc(const std::string& cache) {
  core::Json d = icedrill::testing::tiny_drilling_doc(cache);
  d["heat"] = core::Json::parse(R"({
    "terms": ["contact_conduction", "drill_conduction", "friction", "drill_axial"],
    "thermal_dt_s": 0.0005, "probe_interval_s": 0.0005,
    "contact_conduction": {"area_correction": false},
    "drill_conduction": {"area_correction": false},
    "sample": {"offset_mm": -10, "height_mm": 20, "diameter_mm": 16}})");
  d["output"] = core::Json::parse(R"({"series_interval_s": 0.001, "snapshot_interval_s": 0})");
  return d;
}

core::Json with_lanes(core::Json d) {
  d["heat"]["lanes"] = core::Json::parse(R"([
    {"name": "base", "set": {}},
    {"name": "convective", "set": {"heat.terms": ["contact_conduction", "drill_conduction",
                                                  "friction", "drill_axial", "convection"],
                                   "heat.convection.coefficient": 2000}}])");
  return d;
}

// One shared folder (bed cache) and one exact and one windowed trace for the whole suite: the
// mechanics is the slow part.
struct Shared {
  std::filesystem::path dir;
  core::Json doc;
  MechanicalTrace exact, windowed;
  std::vector<Series> inline_lanes;
};

Shared& shared() {
  static Shared s = [] {
    Shared x;
    x.dir = icedrill::testing::temp_dir("diag-engine");
    x.doc = with_lanes(tiny_doc((x.dir / "cache").string()));
    TraceOptions o;
    o.window = 1;
    x.exact = record_trace(x.doc, "tiny.json", o, &x.inline_lanes);
    x.windowed = coarsen_trace(x.exact, 4);
    return x;
  }();
  return s;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

// The recording driver steps the mechanics as `icedrill simulate` does: its inline heat model
// ends where run_simulation's does (same bed, same steps, same inputs to the heat side).
TEST(EngineSimulator, RecordingDriverMatchesRunSimulation) {
  Shared& s = shared();
  engine::RunOptions opt;
  opt.output = (s.dir / "run.h5").string();
  const engine::RunSummary sum =
      engine::run_simulation(engine::parse_scenario(s.doc, "tiny.json"), opt);
  ASSERT_TRUE(sum.heat);
  // The run file's /heat series, read back as diagnose Series (what --export-lanes writes).
  const auto lanes = read_run_heat_series(opt.output);
  ASSERT_EQ(lanes.size(), 2u);
  EXPECT_EQ(lanes[1].first, "convective");
  for (std::size_t l = 0; l < 2; ++l) {
    const auto& series = lanes[l].second;
    ASSERT_GT(series.time_s.size(), 10u);
    EXPECT_NEAR(series.sensors_c.at("bit_element").back(),
                sum.heat_summary.at(l)["bit_element_c"].get<double>(), 1e-9);
    EXPECT_NEAR(series.sensors_c.at("element_3").back(),
                sum.heat_summary.at(l)["drill_elements_c"][3].get<double>(), 1e-9);
  }
  const std::string csv = series_to_csv(lanes[0].second);
  EXPECT_EQ(csv.rfind("time_s,bit_c,bit_element_c,", 0), 0u) << csv.substr(0, 80);
  for (std::size_t l = 0; l < 2; ++l) {
    const double want = sum.heat_summary.at(l)["bit_element_c"].get<double>();
    // Identical inputs in the same order: equal to round-off.
    EXPECT_NEAR(s.inline_lanes[l].sensors_c.at("bit_element").back(), want, 1e-9);
  }
  // The run is not trivial: the bit cooled by more than half a kelvin, convection cooled it more.
  EXPECT_LT(s.inline_lanes[0].sensors_c.at("bit_element").back(), 20.0 - 0.5);
  EXPECT_LT(s.inline_lanes[1].sensors_c.at("bit_element").back(),
            s.inline_lanes[0].sensors_c.at("bit_element").back() - 0.1);
}

// Window 1: the replay hands the heat model the same inputs (in original-id order instead of
// the mechanics' current order), so it reproduces the inline lanes to round-off.
TEST(EngineSimulator, ExactReplayReproducesInlineLanes) {
  Shared& s = shared();
  const std::vector<Series> r = replay_trace(s.exact, s.doc, "tiny.json");
  ASSERT_EQ(r.size(), 2u);
  for (std::size_t l = 0; l < 2; ++l) {
    ASSERT_EQ(r[l].time_s.size(), s.inline_lanes[l].time_s.size());
    for (const char* sensor : {"bit", "bit_element", "element_3"})
      EXPECT_LT(max_abs_diff(r[l].sensors_c.at(sensor), s.inline_lanes[l].sensors_c.at(sensor)),
                1e-9)
          << sensor;
  }
}

// Window 4 (2 ms replay steps): contacts are merged over the window and temperatures are
// exchanged less often. Measured: the bit's reading is within 2 % of its change over the run
// (the tolerance; docs/diagnose.md gives the benchmark's figure).
TEST(EngineSimulator, WindowedReplayStaysCloseToInline) {
  Shared& s = shared();
  const std::vector<Series> r = replay_trace(s.windowed, s.doc, "tiny.json");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(s.windowed.steps.size(), (s.exact.steps.size() + 3) / 4);
  EXPECT_EQ(s.windowed.window, 4);
  for (std::size_t l = 0; l < 2; ++l) {
    const auto& in = s.inline_lanes[l];
    const auto on = on_recording_times(
        r[l],
        [&] {
          Recording rec;
          rec.time_s = in.time_s;
          rec.sensors.push_back({"bit", "bit_c", in.sensors_c.at("bit")});
          return rec;
        }(),
        "replay");
    const double change = std::abs(in.sensors_c.at("bit").back() - in.sensors_c.at("bit").front());
    EXPECT_LT(max_abs_diff(on.at("bit"), in.sensors_c.at("bit")), 0.02 * change);
  }
}

// run_batch replays all settings as lanes of one replay; each lane equals its own replay.
TEST(EngineSimulator, BatchLanesEqualSeparateRuns) {
  Shared& s = shared();
  auto trace = std::make_shared<MechanicalTrace>(s.windowed);
  core::Json plain = tiny_doc((s.dir / "cache").string());
  EngineSimulator sim(plain, "tiny.json", trace);
  SimSettings lag;
  lag.enable_terms = {"sensor_lag"};
  lag.values["heat.sensor_lag.time_constant_s"] = 0.01;
  SimSettings cp;
  cp.values["materials.drill.specific_heat"] = 10.0;
  const std::vector<Series> batch = sim.run_batch({SimSettings{}, lag, cp});
  ASSERT_EQ(batch.size(), 3u);
  EXPECT_EQ(sim.replays(), 1);
  EXPECT_EQ(sim.lanes_replayed(), 3);
  const Series one_lag = sim.run(lag), one_cp = sim.run(cp), base = sim.run({});
  EXPECT_LT(max_abs_diff(batch[1].sensors_c.at("bit"), one_lag.sensors_c.at("bit")), 1e-12);
  EXPECT_LT(max_abs_diff(batch[2].sensors_c.at("bit"), one_cp.sensors_c.at("bit")), 1e-12);
  EXPECT_LT(max_abs_diff(batch[0].sensors_c.at("bit"), base.sensors_c.at("bit")), 1e-12);
  // The settings reached the heat model: the lagged reading trails the element (warmer, as the
  // bit cools), a halved drill heat capacity cools the bit faster.
  EXPECT_GT(one_lag.sensors_c.at("bit").back(), one_lag.sensors_c.at("bit_element").back() + 0.01);
  EXPECT_LT(max_abs_diff(base.sensors_c.at("bit"), base.sensors_c.at("bit_element")), 1e-12);
  EXPECT_LT(one_cp.sensors_c.at("bit_element").back(),
            base.sensors_c.at("bit_element").back() - 0.1);
}

TEST(EngineSimulator, SupportsOnlyThermalPathsAndKnownTerms) {
  Shared& s = shared();
  EngineSimulator sim(tiny_doc((s.dir / "cache").string()), "tiny.json",
                      std::make_shared<MechanicalTrace>(s.windowed));
  EXPECT_TRUE(sim.supports("materials.soil.thermal_conductivity"));
  EXPECT_TRUE(sim.supports("heat.contact_conduction.real_shear_modulus"));
  EXPECT_TRUE(sim.supports("environment.temperature_c"));
  EXPECT_FALSE(sim.supports("materials.soil.density"));
  EXPECT_FALSE(sim.supports("heat.thermal_dt_s"));
  EXPECT_FALSE(sim.supports("protocol.rpm"));
  EXPECT_TRUE(sim.supports_term("convection"));
  EXPECT_FALSE(sim.supports_term("magic"));
  // Every path and term of the built-in library is one the engine can apply.
  for (const auto& c : default_candidate_library()) {
    for (const auto& p : c.paths()) EXPECT_TRUE(sim.supports(p)) << c.name << " " << p;
    for (const auto& t : c.terms) EXPECT_TRUE(sim.supports_term(t)) << c.name << " " << t;
  }
  // A trace of other mechanics is refused.
  core::Json other = tiny_doc((s.dir / "cache").string());
  other["protocol"]["rpm"] = 100;
  EXPECT_THROW(EngineSimulator(other, "other.json", std::make_shared<MechanicalTrace>(s.windowed)),
               core::InputError);
}

TEST(EngineSimulator, TraceFileRoundTripsAndRefusesForeignFiles) {
  Shared& s = shared();
  const std::string path = (s.dir / "tiny.trace").string();
  save_trace(s.windowed, path);
  const MechanicalTrace back = load_trace(path, mechanics_key(s.doc));
  ASSERT_EQ(back.steps.size(), s.windowed.steps.size());
  const auto a = replay_trace(s.windowed, s.doc, "tiny.json");
  const auto b = replay_trace(back, s.doc, "tiny.json");
  EXPECT_EQ(a[1].sensors_c.at("bit"), b[1].sensors_c.at("bit"));  // bit-identical
  // Another scenario's mechanics, a truncated file, an HDF5 file, a text file.
  core::Json other = s.doc;
  other["bed"]["seed"] = 4;
  EXPECT_THROW(load_trace(path, mechanics_key(other)), core::InputError);
  const std::string data = icedrill::testing::slurp(path);
  const std::string cut = (s.dir / "cut.trace").string();
  std::ofstream(cut, std::ios::binary) << data.substr(0, data.size() / 2);
  EXPECT_THROW(load_trace(cut, mechanics_key(s.doc)), core::InputError);
  const std::string h5 = (s.dir / "run.h5").string();
  std::ofstream(h5, std::ios::binary) << "\x89HDF\r\n\x1a\n and more";
  EXPECT_THROW(load_trace(h5, mechanics_key(s.doc)), core::InputError);
  const std::string txt = (s.dir / "notes.txt").string();
  std::ofstream(txt) << "hello";
  EXPECT_THROW(load_trace(txt, mechanics_key(s.doc)), core::InputError);
  // Thermal keys do not change the mechanics key (the trace serves every thermal variant).
  core::Json thermal = s.doc;
  thermal["materials"]["soil"]["specific_heat"] = 900;
  thermal["heat"]["terms"] = {"contact_conduction"};
  EXPECT_EQ(mechanics_key(thermal), mechanics_key(s.doc));
}

// A planted drill heat capacity (15 instead of 20 J/(kg K)) in a recording made from the
// inline run, with AR(1) + white noise: the engine-backed attribution names it and its
// interval holds the truth. (Same bed as the simulator: this tests the wiring; the concealed
// benchmark in examples/concealed avoids the inverse crime.)
TEST(EngineSimulator, AttributionThroughTheEngineNamesAPlantedEffect) {
  Shared& s = shared();
  core::Json truth_doc = tiny_doc((s.dir / "cache").string());
  truth_doc["heat"]["lanes"] =
      core::Json::parse(R"([{"name": "t", "set": {"materials.drill.specific_heat": 15}}])");
  const std::vector<Series> truth = replay_trace(s.exact, truth_doc, "truth.json");
  Recording rec;
  rec.source = "planted";
  std::vector<double> bit;
  core::Rng rng(5);
  double a = 0.0;
  for (std::size_t k = 2; k < truth[0].time_s.size(); k += 1) {
    rec.time_s.push_back(truth[0].time_s[k]);
    a = 0.8 * a + 0.006 * rng.normal();  // AR(1) sd 0.01 K
    bit.push_back(truth[0].sensors_c.at("bit")[k] + 0.05 + a + 0.005 * rng.normal());
  }
  rec.sensors.push_back({"bit", "bit_c", bit});
  EngineSimulator sim(tiny_doc((s.dir / "cache").string()), "tiny.json",
                      std::make_shared<MechanicalTrace>(s.exact));
  // The tiny run's heat capacities are 20 J/(kg K), below the library's ranges: the drill's
  // is searched over 5–40 here.
  std::vector<Candidate> lib =
      select_candidates(default_candidate_library(), "soil_conductivity,sensor_lag,convection");
  Candidate cp;
  cp.name = "drill_specific_heat";
  cp.kind = "miscalibration";
  cp.parameters = {{"materials.drill.specific_heat", "J/(kg K)", 5.0, 40.0, true}};
  lib.push_back(cp);
  const Attribution att = attribute(rec, sim, lib);
  ASSERT_EQ(att.verdict, "missing_physics") << att.reason;
  EXPECT_EQ(att.named, "drill_specific_heat");
  const auto& e = att.best()->estimates.at(0);
  EXPECT_LE(e.lower95, 15.0);
  EXPECT_GE(e.upper95, 15.0);
  EXPECT_GT(att.baseline.rmse_all_c, 3.0 * att.best()->stats.rmse_all_c);
}

}  // namespace
}  // namespace icedrill::diagnose

namespace icedrill::diagnose {
namespace {

// On demand (one mechanical run of the concealed benchmark's baseline, about a minute):
// the replay error against the window, measured against the inline lane of the same run.
//   build/tests/diagnose/icedrill_diagnose_tests --gtest_also_run_disabled_tests
//       --gtest_filter='*ReplayAgainstInlineOnTheBenchmarkBaseline*'
TEST(EngineSimulator, DISABLED_ReplayAgainstInlineOnTheBenchmarkBaseline) {
  const auto dir = icedrill::testing::temp_dir("diag-replay-bench");
  core::Json doc =
      core::read_json_file(icedrill::testing::source_path("examples/concealed/baseline.json"));
  doc["bed"]["cache_dir"] = (dir / "cache").string();
  TraceOptions o;
  o.window = 1;
  std::vector<Series> inline_lanes;
  const MechanicalTrace exact = record_trace(doc, "baseline.json", o, &inline_lanes);
  const auto& in = inline_lanes.at(0);
  Recording rec;
  rec.time_s = in.time_s;
  rec.sensors.push_back({"bit", "bit_c", in.sensors_c.at("bit")});
  rec.sensors.push_back({"element_6", "element_6_c", in.sensors_c.at("element_6")});
  const double change = std::abs(in.sensors_c.at("bit").back() - in.sensors_c.at("bit").front());
  std::printf("mechanical run %.1f s CPU, bit change over the run %.3e K\n", exact.mechanical_cpu_s,
              change);
  for (int w : {1, 5, 10, 20}) {
    const MechanicalTrace t = coarsen_trace(exact, w);
    const auto r = replay_trace(t, doc, "baseline.json");
    const auto on = on_recording_times(r.at(0), rec, "replay");
    const double d = max_abs_diff(on.at("bit"), in.sensors_c.at("bit"));
    std::printf(
        "window %2d: %4zu replay steps, %6.1f MB, max |bit replay - inline| %.3e K "
        "(%.2f %% of the change)\n",
        w, t.steps.size(), t.bytes() / 1e6, d, 100.0 * d / change);
    EXPECT_LT(d, 0.05 * change);
  }
}

}  // namespace
}  // namespace icedrill::diagnose
