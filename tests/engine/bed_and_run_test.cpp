// The bed (insertion, settling, cache), the scenario parser's validation, and the driver's
// checkpoint/restart, on small particle counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/engine/bed.h"
#include "icedrill/engine/scenario.h"
#include "icedrill/engine/simulation.h"
#include "icedrill/engine/triangle_mesh.h"
#include "support/cli.h"

namespace icedrill::engine {
namespace {

core::Json small_doc(const std::string& cache) {
  core::Json d = core::Json::parse(R"({
    "schema_version": 1,
    "bed": {"bucket_diameter_mm": 16, "depth_mm": 6, "seed": 3,
            "zones": [{"outer_radius_mm": 8, "radius_min_mm": 0.9, "radius_max_mm": 1.1}],
            "settle": {"max_time_s": 0.5}},
    "drill": {"outer_diameter_mm": 8, "shaft_diameter_mm": 4, "pitch_mm": 4, "length_mm": 20,
              "bit_height_mm": 2, "elements": 4, "segments_per_turn": 18},
    "protocol": {"rpm": 300, "feed_mm_per_min": 3000,
                 "phases": [{"type": "drill", "duration_s": 0.01}]},
    "output": {"series_interval_s": 0.001, "snapshot_interval_s": 0.005}
  })");
  d["bed"]["cache_dir"] = cache;
  return d;
}

TEST(Bed, SettledBedKeepsEveryParticleAndComesToRest) {
  const auto dir = icedrill::testing::temp_dir("bed-settle");
  const Scenario sc = parse_scenario(small_doc(dir.string()), "small.json");
  const auto counts = zone_counts(sc);
  const PreparedBed bed = prepare_bed(sc, 1, false);
  EXPECT_FALSE(bed.from_cache);
  ASSERT_EQ(static_cast<long long>(bed.particles), counts[0]);
  const Dem dem = make_dem(sc, bed.state, 1, DrillSettings{}, false);
  const Particles& p = dem.particles();
  ASSERT_EQ(p.size(), bed.particles);
  // Every particle is inside the bucket, above the floor (to the overlap scale), at rest.
  double ke = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_LT(std::hypot(p.x[i], p.y[i]) + p.radius[i], sc.bed.bucket_radius + 0.05 * p.radius[i]);
    EXPECT_GT(p.z[i] - p.radius[i], -0.05 * p.radius[i]);
    ke += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
  }
  // "At rest": below the settling threshold per particle (1e-10 J ≈ 5 mm/s for 1 mm grains).
  EXPECT_LT(ke / static_cast<double>(p.size()), sc.bed.settle_ke_per_particle);
  // It fell and compacted: the surface is well below the loose insertion column's top, and
  // above the depth the count was sized for (packing 0.56; the top layer's tops are higher).
  double top0 = 0.0;
  const Particles loose = insert_bed(sc);
  for (std::size_t i = 0; i < loose.size(); ++i)
    top0 = std::max(top0, loose.z[i] + loose.radius[i]);
  EXPECT_LT(bed.surface_z, 0.8 * top0);
  EXPECT_GT(bed.surface_z, sc.bed.depth);
  // The second time it comes from the cache, bit for bit.
  const PreparedBed again = prepare_bed(sc, 1, false);
  EXPECT_TRUE(again.from_cache);
  EXPECT_EQ(again.state, bed.state);
  // A mechanical change means another bed; a thermal one does not.
  core::Json d2 = small_doc(dir.string());
  d2["materials"]["soil"]["friction"] = 0.5;
  EXPECT_NE(bed_cache_key(parse_scenario(d2, "x")), bed_cache_key(sc));
  core::Json d3 = small_doc(dir.string());
  d3["materials"]["soil"]["thermal_conductivity"] = 10.0;
  d3["protocol"]["rpm"] = 100;
  EXPECT_EQ(bed_cache_key(parse_scenario(d3, "x")), bed_cache_key(sc));
  std::filesystem::remove_all(dir);
}

TEST(Bed, TheDrillsFootprintIsItsOwnRadius) {
  // The auger's outer radius; for an STL drill the mesh's, here a plate 24 mm square (its
  // corners 12√2 mm from the axis) in millimetres, wider than the auger default: the start
  // height must count the spheres under all of it.
  const auto dir = icedrill::testing::temp_dir("footprint");
  const Scenario auger = parse_scenario(small_doc(dir.string()), "small.json");
  EXPECT_DOUBLE_EQ(drill_footprint(auger), 0.004);
  TriangleMesh m;
  m.add({-12, -12, 0}, {12, -12, 0}, {12, 12, 0});
  m.add({-12, -12, 0}, {12, 12, 0}, {-12, 12, 0});
  {
    std::ofstream f(dir / "plate.stl", std::ios::binary);
    f << to_binary_stl(m);
  }
  core::Json d = small_doc(dir.string());
  d["bed"]["bucket_diameter_mm"] = 40;
  d["drill"]["geometry"] = "stl";
  d["drill"]["stl_file"] = "plate.stl";
  d["drill"]["stl_scale"] = 1e-3;
  const Scenario stl = parse_scenario(d, (dir / "s.json").string());
  EXPECT_NEAR(drill_footprint(stl), 12e-3 * std::sqrt(2.0), 1e-9);
  std::filesystem::remove_all(dir);
}

TEST(Bed, StartTrimRemovesTheHighestSpheresInTheFootprintOnly) {
  const auto dir = icedrill::testing::temp_dir("start-trim");
  core::Json d = small_doc(dir.string());
  d["drill"]["start_trim"] = 3;
  const Scenario sc = parse_scenario(d, "small.json");
  const PreparedBed settled = prepare_settled_bed(sc, 1, false);
  const PreparedBed bed = prepare_bed(sc, 1, false);
  EXPECT_TRUE(bed.from_cache);  // the cached bed is the untrimmed one
  EXPECT_EQ(bed.trimmed, 3u);
  ASSERT_EQ(bed.particles + 3, settled.particles);
  // The tops of the spheres that reach into the footprint, highest first: the three highest
  // are gone and the drill starts on the fourth.
  const double fp = drill_footprint(sc);
  auto tops = [&](const Particles& p, bool inside) {
    std::vector<double> t;
    for (std::size_t i = 0; i < p.size(); ++i)
      if ((std::hypot(p.x[i], p.y[i]) < fp + p.radius[i]) == inside)
        t.push_back(p.z[i] + p.radius[i]);
    std::sort(t.rbegin(), t.rend());
    return t;
  };
  const Dem before = make_dem(sc, settled.state, 1, DrillSettings{}, false);
  const Dem after = make_dem(sc, bed.state, 1, DrillSettings{}, false);
  const auto in0 = tops(before.particles(), true), in1 = tops(after.particles(), true);
  ASSERT_GT(in0.size(), 4u);
  EXPECT_EQ(in1.size() + 3, in0.size());
  EXPECT_DOUBLE_EQ(bed.top_z, in0[3]);
  EXPECT_DOUBLE_EQ(in1[0], in0[3]);
  EXPECT_EQ(tops(after.particles(), false), tops(before.particles(), false));  // the rest stays
  // Without the key nothing is removed.
  const PreparedBed plain = prepare_bed(parse_scenario(small_doc(dir.string()), "s"), 1, false);
  EXPECT_EQ(plain.trimmed, 0u);
  EXPECT_EQ(plain.state, settled.state);
  EXPECT_DOUBLE_EQ(plain.top_z, in0[0]);
  std::filesystem::remove_all(dir);
}

TEST(Run, RestartContinuesBitIdentically) {
  const auto dir = icedrill::testing::temp_dir("restart");
  const Scenario sc = parse_scenario(small_doc(dir.string()), "small.json");
  for (int threads : {1, 2}) {
    RunOptions full;
    full.threads = threads;
    full.output = (dir / "full.h5").string();
    full.checkpoint_at = 0.004;
    full.checkpoint_path = (dir / "mid.ckpt").string();
    const RunSummary a = run_simulation(sc, full);
    RunOptions rest;
    rest.threads = threads;
    rest.output = (dir / "rest.h5").string();
    rest.restart = full.checkpoint_path;
    rest.checkpoint_at = 0.01;  // the final state of both, for a byte comparison
    rest.checkpoint_path = (dir / "end_b.ckpt").string();
    const RunSummary b = run_simulation(sc, rest);
    EXPECT_GT(a.steps, b.steps);
    EXPECT_EQ(a.simulated_time, b.simulated_time);
    EXPECT_EQ(a.work, b.work);  // doubles compared exactly: bit-identical continuation
    EXPECT_EQ(a.kinetic_energy, b.kinetic_energy);
    EXPECT_EQ(a.mean_torque, b.mean_torque);
    EXPECT_GT(a.work, 0.0);  // the drill did touch the bed
  }
  std::filesystem::remove_all(dir);
}

// A checkpoint is continued only over the bed it ran on: the drill's start height it stores
// is compared with the prepared bed's (the restart of a t = 66 s reference checkpoint over a
// bed settled again with one thread instead of two ran into a 45 m/s runaway within 300 steps;
// docs/run-file.md). Here the stored height is moved by 1 µm, as another packing
// would move it, and the restart must refuse with a message naming both heights.
TEST(Run, RestartRefusesACheckpointWrittenOverAnotherBed) {
  const auto dir = icedrill::testing::temp_dir("restart-bed");
  const Scenario sc = parse_scenario(small_doc(dir.string()), "small.json");
  RunOptions first;
  first.output = (dir / "a.h5").string();
  first.checkpoint_at = 0.004;
  first.checkpoint_path = (dir / "mid.ckpt").string();
  const RunSummary a = run_simulation(sc, first);
  std::string bytes;
  {
    std::ifstream f(first.checkpoint_path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  }
  // Layout (simulation.cpp, save_checkpoint): magic line, u64 length + scenario text, then the
  // drill start height as a double.
  const std::size_t magic = std::string("icedrill-checkpoint 1\n").size();
  std::uint64_t n = 0;
  std::memcpy(&n, bytes.data() + magic, 8);
  const std::size_t at = magic + 8 + n;
  double top = 0.0;
  std::memcpy(&top, bytes.data() + at, 8);
  ASSERT_EQ(top, a.bed_top);  // the layout read right
  const double moved = top + 1e-6;
  std::memcpy(bytes.data() + at, &moved, 8);
  const auto other = dir / "other-bed.ckpt";
  { std::ofstream(other, std::ios::binary) << bytes; }
  RunOptions rest;
  rest.output = (dir / "b.h5").string();
  rest.restart = other.string();
  try {
    run_simulation(sc, rest);
    ADD_FAILURE() << "a checkpoint written over another bed was continued";
  } catch (const core::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("another settled bed"), std::string::npos) << m;
    EXPECT_NE(m.find("loaded from"), std::string::npos) << m;  // the bed came from the cache
    EXPECT_NE(m.find("--restart"), std::string::npos) << m;
    EXPECT_EQ(e.exit_code(), core::kExitBadInput);
  }
  EXPECT_FALSE(std::filesystem::exists(rest.output));  // nothing written
  // The untouched checkpoint still continues (RestartContinuesBitIdentically has the rest).
  rest.restart = first.checkpoint_path;
  EXPECT_NO_THROW(run_simulation(sc, rest));
  std::filesystem::remove_all(dir);
}

std::string parse_error(core::Json doc) {
  try {
    parse_scenario(doc, "s.json");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, EveryErrorNamesKeyAndValue) {
  const core::Json base = small_doc("/tmp/x");
  auto with = [&](const std::string& path, const core::Json& v) {
    core::Json d = base;
    set_dotted(d, path, v);
    return parse_error(d);
  };
  EXPECT_NE(with("materials.soil.friction", -1).find("materials.soil.friction = -1"),
            std::string::npos);
  EXPECT_NE(
      with("materials.soil.shear_modulus", "soft").find("materials.soil.shear_modulus = \"soft\""),
      std::string::npos);
  EXPECT_NE(with("bed.zones", 3).find("bed.zones = 3"), std::string::npos);
  EXPECT_NE(with("drill.geometry", "cone").find("drill.geometry = \"cone\""), std::string::npos);
  EXPECT_NE(with("protocol.phases", core::Json::array({{{"type", "drill"}}}))
                .find("exactly one of depth_mm and duration_s"),
            std::string::npos);
  EXPECT_NE(with("bed.colour", "red").find("unknown key bed.colour"), std::string::npos);
  EXPECT_NE(with("schema_version", 7).find("schema_version"), std::string::npos);
  const std::string dt = with("solver.timestep_s", 1e-4);
  EXPECT_NE(dt.find("solver.timestep_s = 0.0001 is above the stable bound"), std::string::npos);
  EXPECT_NE(dt.find("Rayleigh"), std::string::npos);
  // The thermal keys and the heat/environment sections are accepted for the heat side.
  core::Json ok = base;
  set_dotted(ok, "materials.soil.thermal_conductivity", 50.5);
  set_dotted(ok, "materials.drill.specific_heat", 544);
  set_dotted(ok, "materials.soil.k_model", "constant");
  set_dotted(ok, "heat.lanes", core::Json::array());
  set_dotted(ok, "environment.preset", "lunar");
  EXPECT_EQ(parse_error(ok), "");
  EXPECT_EQ(parse_scenario(ok, "s.json").doc, ok);  // the whole document is kept
}

TEST(SimulateCli, DryRunJsonAndBadInput) {
  const auto dir = icedrill::testing::temp_dir("simcli");
  core::Json doc = small_doc((dir / "cache").string());
  const auto file = dir / "s.json";
  { std::ofstream(file) << doc.dump(); }
  auto r = icedrill::testing::run_cli("simulate -s '" + file.string() + "' --dry-run --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::Json j = core::Json::parse(r.out);
  EXPECT_GT(j["particles"].get<int>(), 10);
  EXPECT_GT(j["steps"].get<int>(), 100);
  EXPECT_GT(j["timestep_s"].get<double>(), 0.0);
  EXPECT_TRUE(j.contains("estimated_wall_time_s"));
  // A full (tiny) run with --json summary.
  r = icedrill::testing::run_cli("simulate -s '" + file.string() + "' -o '" +
                                 (dir / "run.h5").string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::Json s = core::Json::parse(r.out);
  for (const char* k :
       {"particles", "steps", "simulated_time_s", "wall_time_s", "particle_steps_per_s"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_TRUE(std::filesystem::exists(dir / "run.h5"));
  EXPECT_TRUE(std::filesystem::exists(dir / "run.xdmf"));
  // Bad input: one error line, exit 2, no output file.
  doc["materials"]["soil"]["restitution"] = 3;
  { std::ofstream(file) << doc.dump(); }
  r = icedrill::testing::run_cli("simulate -s '" + file.string() + "' -o '" +
                                 (dir / "bad.h5").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("icedrill: error: materials.soil.restitution = 3"), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.h5"));
  // More threads than OpenMP will give (each thread owns a fixed share of the particles, so a
  // smaller team would leave shares unmoved): refused before anything runs.
  doc["materials"]["soil"].erase("restitution");
  { std::ofstream(file) << doc.dump(); }
  ::setenv("OMP_THREAD_LIMIT", "1", 1);
  r = icedrill::testing::run_cli("simulate -s '" + file.string() + "' -o '" +
                                 (dir / "limit.h5").string() + "' --threads 2");
  ::unsetenv("OMP_THREAD_LIMIT");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("OpenMP gave a team of 1 where 2 threads were asked for"), std::string::npos)
      << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1);
  EXPECT_FALSE(std::filesystem::exists(dir / "limit.h5"));
  // An output that cannot be written is refused before the run, not found at its end: a
  // folder given as the run file (or as --series-csv), and a run file in a missing folder.
  // Nothing is written beside it, and HDF5 prints no error stack of its own.
  std::filesystem::create_directory(dir / "a-folder");
  const std::string sim = "simulate -s '" + file.string() + "' ";
  for (const std::string& args : {sim + "-o '" + (dir / "a-folder").string() + "'",
                                  sim + "-o '" + (dir / "missing" / "run.h5").string() + "'",
                                  sim + "-o '" + (dir / "run2.h5").string() + "' --series-csv '" +
                                      (dir / "a-folder").string() + "'"}) {
    r = icedrill::testing::run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("icedrill: error: output"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("HDF5"), std::string::npos) << r.err;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir / "a-folder"));
  EXPECT_FALSE(std::filesystem::exists(dir / "run2.h5"));
  // --thaw frees a checkpoint's frozen field: without --restart it has nothing to act on.
  r = icedrill::testing::run_cli(sim + "-o '" + (dir / "run3.h5").string() + "' --thaw");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--thaw needs --restart"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "run3.h5"));
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

// A bad value in the heat section is refused by --dry-run, and by a run before its bed is
// settled (which takes minutes for a large bed): exit 2, one line, no bed in the cache.
TEST(SimulateCli, ABadHeatValueIsRefusedBeforeTheBedIsSettled) {
  const auto dir = icedrill::testing::temp_dir("simcli-heat");
  core::Json doc = small_doc((dir / "cache").string());
  doc["heat"] = core::Json::parse(R"({"terms": ["contact_conduction", "nosuch_term"]})");
  const auto file = dir / "s.json";
  { std::ofstream(file) << doc.dump(); }
  for (const std::string& tail :
       {std::string(" --dry-run"), " -o '" + (dir / "r.h5").string() + "'"}) {
    const auto r = icedrill::testing::run_cli("simulate -s '" + file.string() + "'" + tail);
    EXPECT_EQ(r.exit_code, 2) << tail << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("nosuch_term"), std::string::npos) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "r.h5"));
  const bool no_bed =
      !std::filesystem::exists(dir / "cache") || std::filesystem::is_empty(dir / "cache");
  EXPECT_TRUE(no_bed) << "the bed was settled before the heat section was read";
  std::filesystem::remove_all(dir);
}

// A run file whose attributes outgrow an HDF5 object header (64 KiB): the scenario and the
// end-of-run results of a run with many thermal lanes (a 54-lane campaign's results are about
// 65 KB). The original file format refuses such an attribute; the run file uses a later one.
TEST(SimulateCli, ManyLanesFitTheRunFile) {
  const auto dir = icedrill::testing::temp_dir("simlanes");
  core::Json doc = small_doc((dir / "cache").string());
  doc["heat"] = {{"terms", {"contact_conduction", "drill_conduction", "friction", "drill_axial"}},
                 {"thermal_dt_s", 0.001},
                 {"lanes", core::Json::array()}};
  const int lanes = 240;
  for (int l = 0; l < lanes; ++l)
    doc["heat"]["lanes"].push_back(
        {{"name", "conductivity_" + std::to_string(l)},
         {"set", {{"materials.soil.thermal_conductivity", 1.0 + 0.4137 * l}}}});
  const auto file = dir / "s.json";
  { std::ofstream(file) << doc.dump(); }
  const auto run = dir / "run.h5";
  auto r = icedrill::testing::run_cli("simulate -s '" + file.string() + "' -o '" + run.string() +
                                      "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const core::Json s = core::Json::parse(r.out);
  ASSERT_EQ(s["lanes"].size(), static_cast<std::size_t>(lanes));
  EXPECT_GT(s["lanes"].dump().size(), 65536u);  // what /heat's results attribute holds
  ASSERT_TRUE(std::filesystem::exists(run));
  // The file reads back: every lane's series exported from it.
  r = icedrill::testing::run_cli("diagnose --export-lanes '" + run.string() + "' -o '" +
                                 (dir / "lanes").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "lanes" / "conductivity_0.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "lanes" /
                                      ("conductivity_" + std::to_string(lanes - 1) + ".csv")));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace icedrill::engine
