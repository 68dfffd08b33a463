// The attribution framework on a SURROGATE simulator (tests/diagnose/lumped_simulator.h), not
// on the DEM engine: each effect is planted in a truth run (finer timestep and a power ripple
// that the baseline does not have, so that the diagnosis does not simulate the exact truth),
// thermocouple noise (white + AR(1)), an offset and quantisation are added, and the diagnosis
// must name the effect (or its declared group), cover the truth with its 95 % interval, stay
// silent on nulls and answer "unexplained" (or flag a poor held-out fit) for effects outside
// the library.
#include "icedrill/diagnose/attribution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include <gtest/gtest.h>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"
#include "lumped_simulator.h"
#include "synthetic_recording.h"

namespace icedrill::diagnose {
namespace {

using testing::LumpedSimulator;
using testing::LumpedTruthExtras;
using testing::make_recording;
using testing::truth_run;

void print(const Attribution& a) {
  std::printf("verdict %s named %s closest %s | %s\n", a.verdict.c_str(), a.named.c_str(),
              a.closest.c_str(), a.reason.c_str());
  for (std::size_t i = 0; i < std::min<std::size_t>(4, a.ranked.size()); ++i) {
    const auto& f = a.ranked[i];
    std::printf("   %-32s dBIC %9.1f", f.name.c_str(), f.delta_bic);
    for (const auto& e : f.estimates)
      std::printf("  %s=%.4g [%.4g, %.4g]", e.path.c_str(), e.value, e.lower95, e.upper95);
    std::printf("  rmse %.3f\n", f.stats.rmse_all_c);
  }
  std::printf("   baseline rmse %.3f  holdout ratio %.2f p %.3g ok %d  sims %d\n",
              a.baseline.rmse_all_c, a.holdout.ratio, a.holdout.p_value, a.holdout.ok,
              a.evaluations);
}

struct EffectCase {
  std::string effect;  // candidate that was hidden
  SimSettings hidden;  // what the truth run switched on
  std::string path;    // the parameter whose truth the interval must cover
  double truth;
};

// Names the hidden effect or its declared group; covers the truth; improves RMSE ≥ 3×.
void expect_diagnosed(const EffectCase& c, std::uint64_t seed) {
  SCOPED_TRACE(c.effect + " seed " + std::to_string(seed));
  LumpedSimulator sim;
  const Recording rec = make_recording(truth_run(c.hidden, seed), seed);
  const Attribution a = attribute(rec, sim, default_candidate_library());
  print(a);
  ASSERT_EQ(a.verdict, "missing_physics") << a.reason;
  const bool named = a.named == c.effect ||
                     (std::find(a.members.begin(), a.members.end(), c.effect) != a.members.end());
  EXPECT_TRUE(named) << "named " << a.named;
  ASSERT_NE(a.best(), nullptr);
  // The interval is that of the winning member; when a group is named the hidden effect's own
  // fit is the one to check.
  const CandidateFit* fit = nullptr;
  for (const auto& f : a.ranked) {
    if (f.name == c.effect) fit = &f;
  }
  ASSERT_NE(fit, nullptr);
  ASSERT_EQ(fit->estimates.size(), 1u);
  const ParameterEstimate& e = fit->estimates[0];
  EXPECT_EQ(e.path, c.path);
  EXPECT_LE(e.lower95, c.truth) << e.value;
  EXPECT_GE(e.upper95, c.truth) << e.value;
  EXPECT_GE(a.baseline.rmse_all_c / fit->stats.rmse_all_c, 3.0);
  EXPECT_TRUE(a.holdout.done);
  EXPECT_TRUE(a.holdout.ok);
  EXPECT_FALSE(a.after.significant() && a.after.sensors.empty());
  EXPECT_TRUE(a.before.significant());
  // JSON carries the verdict and the improvement.
  const core::Json j = a.to_json(rec);
  EXPECT_EQ(j["verdict"], "missing_physics");
  EXPECT_GE(j["improvement"]["rmse_ratio"].get<double>(), 3.0);
}

const std::vector<EffectCase>& effect_cases() {
  // Built one by one: GCC 12 warns (maybe-uninitialized, a known false positive) on the
  // nested brace initialisation of maps inside aggregates.
  static const std::vector<EffectCase> cases = [] {
    auto make = [](std::string effect, std::vector<std::string> terms, ParameterSet values,
                   std::string path, double truth) {
      EffectCase c;
      c.effect = std::move(effect);
      c.hidden.enable_terms = std::move(terms);
      c.hidden.values = std::move(values);
      c.path = std::move(path);
      c.truth = truth;
      return c;
    };
    std::vector<EffectCase> v;
    v.push_back(make("convection", {"convection"}, {{"heat.convection.coefficient", 10.0}},
                     "heat.convection.coefficient", 10.0));
    v.push_back(make(
        "drill_string_sink", {"drill_string"},
        {{"heat.drill_string.mode", "conductance"}, {"heat.drill_string.conductance_w_per_k", 0.3}},
        "heat.drill_string.conductance_w_per_k", 0.3));
    v.push_back(make("sensor_lag", {"sensor_lag"}, {{"heat.sensor_lag.time_constant_s", 8.0}},
                     "heat.sensor_lag.time_constant_s", 8.0));
    v.push_back(make("drive_power_heat", {"bit_source"}, {{"heat.bit_source.efficiency", 0.3}},
                     "heat.bit_source.efficiency", 0.3));
    v.push_back(make("soil_specific_heat", {}, {{"materials.soil.specific_heat", 900.0}},
                     "materials.soil.specific_heat", 900.0));
    // G_real 3e9/15.625 Pa: 2.5× the default contact conductance.
    v.push_back(make("contact_conductance", {},
                     {{"heat.contact_conduction.real_shear_modulus", 3e9 / 15.625}},
                     "heat.contact_conduction.real_shear_modulus", 3e9 / 15.625));
    return v;
  }();
  return cases;
}

TEST(AttributionSurrogate, NamesHeatTermsWithIntervalsCoveringTruth) {
  for (std::size_t i = 0; i < 3; ++i) expect_diagnosed(effect_cases()[i], 1);
}

TEST(AttributionSurrogate, NamesMiscalibrationsAndDrivePower) {
  for (std::size_t i = 3; i < 6; ++i) expect_diagnosed(effect_cases()[i], 2);
}

TEST(AttributionSurrogate, NullsStaySilent) {
  for (std::uint64_t seed = 10; seed < 14; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    LumpedSimulator sim;
    const Recording rec = make_recording(truth_run({}, seed), seed);
    const Attribution a = attribute(rec, sim, default_candidate_library());
    print(a);
    EXPECT_EQ(a.verdict, "no_significant_missing_physics") << a.reason;
    EXPECT_TRUE(a.named.empty());
  }
}

void expect_not_confidently_named(const LumpedTruthExtras& extras) {
  LumpedSimulator sim;
  const Recording rec = make_recording(truth_run({}, 5, extras), 5);
  const Attribution a = attribute(rec, sim, default_candidate_library());
  print(a);
  const bool unexplained = a.verdict == "unexplained";
  const bool flagged = a.verdict == "missing_physics" && a.holdout.done && !a.holdout.ok;
  EXPECT_TRUE(unexplained || flagged) << a.verdict << " " << a.named << ": " << a.reason;
}

// A recording whose noise holds a short-period oscillation (an AR(2) component, period ≈ 6
// samples) besides the thermocouple's AR(1) + white: the true refit's innovations under the
// AR(1) + white model keep that structure and fail Ljung–Box, so the plain test answers
// "unexplained"; with whiteness_after_ar (the default) the test is on what an AR(p) fit of
// them leaves, and the hidden convection is named.
TEST(AttributionSurrogate, WhitenessAfterArTestsTheArFitOfTheInnovations) {
  const EffectCase& c = effect_cases()[0];  // convection, h = 10
  constexpr std::uint64_t kSeed = 3;
  Recording rec = make_recording(truth_run(c.hidden, kSeed), kSeed);
  core::Rng rng(kSeed + 101);
  for (auto& s : rec.sensors) {
    double x1 = 0.0, x2 = 0.0;
    for (double& v : s.values_c) {
      const double x = 1.0 * x1 - 0.8 * x2 + 0.06 * rng.normal();
      x2 = x1;
      x1 = x;
      v += x;
    }
  }
  LumpedSimulator sim;
  AttributionOptions plain_test;
  plain_test.whiteness_after_ar = false;
  const Attribution plain = attribute(rec, sim, default_candidate_library(), plain_test);
  print(plain);
  EXPECT_EQ(plain.verdict, "unexplained");
  EXPECT_NE(plain.reason.find("not white"), std::string::npos) << plain.reason;
  EXPECT_EQ(plain.closest, c.effect);
  const Attribution after = attribute(rec, sim, default_candidate_library());
  print(after);
  EXPECT_EQ(after.verdict, "missing_physics") << after.reason;
  EXPECT_EQ(after.named, c.effect);
  ASSERT_NE(after.best(), nullptr);
  EXPECT_GT(after.best()->stats.whiteness.p_value, plain.best()->stats.whiteness.p_value);
}

// A winner from a declared group is answered as the whole group (name_whole_group, the
// default): every member that explains the mismatch nearly as well (ΔBIC above
// delta_bic_min, RMSE within group_rmse_ratio_max of the winner's) joins it, also beyond the
// ΔBIC margin; with the option off only members within the margin join, as before. On the
// lumped surrogate a hidden drill conductivity of 15 is fitted best by drill_conductivity,
// and contact_conductance and soil_conductivity explain part of it (ΔBIC ≈ 22 against ≈ 124,
// RMSE ≈ 1.7× the winner's): at the default ratio 1.5 they stay out, at 2 they join.
TEST(AttributionSurrogate, AWinnerFromADeclaredGroupIsAnsweredAsTheGroup) {
  SimSettings hidden;
  hidden.values = {{"materials.drill.thermal_conductivity", 15.0}};
  constexpr std::uint64_t kSeed = 1;
  const Recording rec = make_recording(truth_run(hidden, kSeed), kSeed);
  LumpedSimulator sim;
  AttributionOptions split, wide;
  split.name_whole_group = false;
  wide.group_rmse_ratio_max = 2.0;
  const Attribution by_margin = attribute(rec, sim, default_candidate_library(), split);
  const Attribution standard = attribute(rec, sim, default_candidate_library());
  const Attribution widened = attribute(rec, sim, default_candidate_library(), wide);
  print(standard);
  for (const Attribution* a : {&by_margin, &standard, &widened}) {
    ASSERT_EQ(a->verdict, "missing_physics") << a->reason;
    ASSERT_NE(a->best(), nullptr);
    EXPECT_EQ(a->best()->name, "drill_conductivity");  // the same fits, named differently
    EXPECT_EQ(a->members.front(), "drill_conductivity");
  }
  // What each rule admits, from the ranking.
  const CandidateFit& best = *standard.best();
  auto admitted = [&](double ratio, bool whole) {
    std::set<std::string> m;
    for (const auto& f : standard.ranked) {
      if (!f.supported || f.group != best.group) continue;
      const bool near = f.delta_bic >= best.delta_bic - split.group_margin;
      const bool as_good = f.delta_bic > AttributionOptions{}.delta_bic_min &&
                           f.stats.rmse_all_c <= ratio * best.stats.rmse_all_c;
      if (near || (whole && as_good)) m.insert(f.name);
    }
    return m;
  };
  const auto m_margin = admitted(0.0, false), m_standard = admitted(1.5, true),
             m_wide = admitted(2.0, true);
  // The case separates the rules: members join only at the wider ratio.
  ASSERT_EQ(m_standard.size(), 1u);
  ASSERT_GE(m_wide.size(), 3u);
  EXPECT_TRUE(m_wide.count("contact_conductance") && m_wide.count("soil_conductivity"));
  EXPECT_EQ(std::set<std::string>(by_margin.members.begin(), by_margin.members.end()), m_margin);
  EXPECT_EQ(std::set<std::string>(standard.members.begin(), standard.members.end()), m_standard);
  EXPECT_EQ(std::set<std::string>(widened.members.begin(), widened.members.end()), m_wide);
  EXPECT_EQ(standard.named, "drill_conductivity");
  EXPECT_EQ(widened.named, "bit_conductance");
  EXPECT_NE(widened.reason.find("declared group"), std::string::npos) << widened.reason;
}

TEST(AttributionSurrogate, DriftingFrictionIsUnexplained) {
  LumpedTruthExtras drift;
  drift.friction_drift_per_s = 0.012;  // frictional power drifting up ~1 %/s while drilling
  expect_not_confidently_named(drift);
}

TEST(AttributionSurrogate, ShortHeatPulseIsUnexplained) {
  LumpedTruthExtras pulse;
  pulse.pulse_w = 40.0;  // 3 s, 40 W at the bit at t = 40 s
  expect_not_confidently_named(pulse);
}

TEST(AttributionSurrogate, CandidatesTheSimulatorCannotApplyAreSkipped) {
  LumpedSimulator sim;
  Candidate odd;
  odd.name = "gas_in_gaps";
  odd.kind = "heat_term";
  odd.terms = {"gas_gap"};
  odd.parameters = {{"heat.gas_gap.knudsen_beta", "1", 0.1, 10.0, true}};
  const Recording rec = make_recording(truth_run({}, 3), 3);
  const Attribution a = attribute(rec, sim, {odd});
  ASSERT_EQ(a.ranked.size(), 1u);
  EXPECT_FALSE(a.ranked[0].supported);
  EXPECT_EQ(a.verdict, "no_significant_missing_physics");
}

TEST(CandidateLibrary, SelectsByNameAndRejectsUnknown) {
  const auto lib = default_candidate_library();
  EXPECT_EQ(lib.size(), 13u);
  EXPECT_EQ(select_candidates(lib, "all").size(), lib.size());
  const auto two = select_candidates(lib, "convection, sensor_lag");
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[1].name, "sensor_lag");
  EXPECT_THROW(select_candidates(lib, "convection,warp_drive"), core::InputError);
  const auto parsed = parse_candidate_library(
      core::parse_json(R"({"schema_version": 1, "candidates": [{"name": "x", "parameters":
        [{"path": "a.b", "lower": 1, "upper": 2}]}]})"),
      "lib.json");
  ASSERT_EQ(parsed.size(), 1u);
  EXPECT_EQ(parsed[0].parameters[0].path, "a.b");
  EXPECT_THROW(parse_candidate_library(core::parse_json(R"({"schema_version": 1, "candidates":
        [{"name": "x", "parameters": [{"path": "a", "lower": 2, "upper": 1}]}]})"),
                                       "lib.json"),
               core::InputError);
}

}  // namespace
}  // namespace icedrill::diagnose
