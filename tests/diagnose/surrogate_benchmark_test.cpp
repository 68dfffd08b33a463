// The concealed-effect benchmark of issue 7 run on the LUMPED SURROGATE simulator, not on the
// DEM engine: 7 effects × 2 magnitudes × 2 noise seeds, 10 nulls, 2 out-of-library effects,
// scored like examples/concealed/score.sh will be. It takes tens of seconds, so it is DISABLED_
// (compiled always, run on demand):
//   build/tests/diagnose/icedrill_diagnose_tests --gtest_also_run_disabled_tests
//       --gtest_filter='*SurrogateBenchmark*'      (one command line)
// Its last line is the score line; docs/diagnose.md records the figures.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "icedrill/diagnose/attribution.h"
#include "lumped_simulator.h"
#include "synthetic_recording.h"

namespace icedrill::diagnose {
namespace {

using testing::LumpedSimulator;
using testing::LumpedTruthExtras;
using testing::make_recording;
using testing::truth_run;

struct Case {
  std::string effect;
  std::vector<std::string> terms;
  ParameterSet values;
  std::string path;
  double truth;
};

std::vector<Case> cases() {
  std::vector<Case> v;
  auto add = [&](std::string e, std::vector<std::string> t, std::string path, double truth,
                 ParameterSet extra = {}) {
    Case c;
    c.effect = std::move(e);
    c.terms = std::move(t);
    c.values = std::move(extra);
    c.values[path] = truth;
    c.path = std::move(path);
    c.truth = truth;
    v.push_back(std::move(c));
  };
  for (double h : {10.0, 4.0}) add("convection", {"convection"}, "heat.convection.coefficient", h);
  for (double g : {0.3, 0.12}) {
    add("drill_string_sink", {"drill_string"}, "heat.drill_string.conductance_w_per_k", g,
        {{"heat.drill_string.mode", "conductance"}});
  }
  for (double tau : {8.0, 3.0}) {
    add("sensor_lag", {"sensor_lag"}, "heat.sensor_lag.time_constant_s", tau);
  }
  for (double eta : {0.3, 0.08})
    add("drive_power_heat", {"bit_source"}, "heat.bit_source.efficiency", eta);
  for (double c : {900.0, 720.0}) add("soil_specific_heat", {}, "materials.soil.specific_heat", c);
  for (double f : {15.625, 2.744}) {  // 2.5× and 1.4× the contact conductance
    add("contact_conductance", {}, "heat.contact_conduction.real_shear_modulus", 3e9 / f);
  }
  for (double c : {750.0, 480.0})
    add("drill_specific_heat", {}, "materials.drill.specific_heat", c);
  return v;
}

TEST(SurrogateBenchmark, DISABLED_ConcealedEffectsOnTheLumpedModel) {
  int named = 0, covered = 0, effect_cases = 0, false_alarms = 0, ool_ok = 0;
  double min_improvement = 1e300;
  std::printf("%-20s %-10s | %-16s %-20s | %-34s | RMSE before -> after\n", "true effect", "truth",
              "verdict", "named", "estimate [95 % interval]");
  for (const Case& c : cases()) {
    for (std::uint64_t seed : {21ULL, 22ULL}) {
      SimSettings hidden;
      hidden.enable_terms = c.terms;
      hidden.values = c.values;
      LumpedSimulator sim;
      const Recording rec = make_recording(truth_run(hidden, seed), seed);
      const Attribution a = attribute(rec, sim, default_candidate_library());
      const bool ok =
          a.verdict == "missing_physics" &&
          (a.named == c.effect || std::count(a.members.begin(), a.members.end(), c.effect) > 0);
      const CandidateFit* f = nullptr;
      for (const auto& x : a.ranked) {
        if (x.name == c.effect) f = &x;
      }
      const ParameterEstimate* e =
          f != nullptr && !f->estimates.empty() ? &f->estimates[0] : nullptr;
      const bool cov = e != nullptr && e->lower95 <= c.truth && e->upper95 >= c.truth;
      // RMSE after the refit with whatever the diagnosis named (none: unchanged).
      const double after =
          a.verdict == "missing_physics" ? a.best()->stats.rmse_all_c : a.baseline.rmse_all_c;
      const double improvement = a.baseline.rmse_all_c / after;
      named += ok;
      covered += cov;
      ++effect_cases;
      min_improvement = std::min(min_improvement, improvement);
      std::printf("%-20s %-10.4g | %-16s %-20s | %-10.4g [%.4g, %.4g] | %.3f -> %.3f\n",
                  c.effect.c_str(), c.truth, a.verdict.c_str(), a.named.c_str(), e ? e->value : 0.0,
                  e ? e->lower95 : 0.0, e ? e->upper95 : 0.0, a.baseline.rmse_all_c, after);
    }
  }
  for (std::uint64_t seed = 100; seed < 110; ++seed) {
    LumpedSimulator sim;
    const Recording rec = make_recording(truth_run({}, seed), seed);
    const Attribution a = attribute(rec, sim, default_candidate_library());
    false_alarms += a.verdict != "no_significant_missing_physics";
    std::printf("%-20s %-10s | %-16s %-20s |\n", "(null)", "-", a.verdict.c_str(), a.named.c_str());
  }
  LumpedTruthExtras pulse, drift;
  pulse.pulse_w = 40.0;
  drift.friction_drift_per_s = 0.012;
  for (const auto& [name, extras] :
       {std::pair{"heat_pulse", pulse}, std::pair{"friction_drift", drift}}) {
    LumpedSimulator sim;
    const Recording rec = make_recording(truth_run({}, 31, extras), 31);
    const Attribution a = attribute(rec, sim, default_candidate_library());
    const bool ok = a.verdict == "unexplained" ||
                    (a.verdict == "missing_physics" && a.holdout.done && !a.holdout.ok);
    ool_ok += ok;
    std::printf("%-20s %-10s | %-16s %-20s |\n", name, "-", a.verdict.c_str(), a.named.c_str());
  }
  std::printf(
      "named_correctly=%d/%d null_false_alarms=%d/10 out_of_library_ok=%d/2 coverage=%d/%d "
      "min_rmse_improvement=%.2f\n",
      named, effect_cases, false_alarms, ool_ok, covered, effect_cases, min_improvement);
  // The targets (for the engine benchmark) applied to the surrogate; the coverage
  // and RMSE targets are reported, not asserted: see docs/diagnose.md for the measured values.
  EXPECT_GE(named * 10, effect_cases * 9);
  EXPECT_LE(false_alarms, 1);
  EXPECT_EQ(ool_ok, 2);
}

}  // namespace
}  // namespace icedrill::diagnose
