// The bed-realisation ensemble of a diagnosis (docs/diagnose.md, "Bed realisation") on the
// lumped surrogate: there a "bed" is a scale of the bit–soil and soil contact conductances
// (through G_real, a ∝ G^(-1/3)), which is what another packing of the same soil does to the
// DEM bit's cooling. A recording made on a bed that conducts 12 % less than the simulated one
// is a mismatch that the packing explains: without the ensemble the diagnosis names it (a false
// alarm), with it the answer is "no significant missing physics"; a hidden heat term on top of
// such a gap is still named.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "icedrill/diagnose/attribution.h"
#include "lumped_simulator.h"
#include "synthetic_recording.h"

namespace icedrill::diagnose {
namespace {

using testing::LumpedSimulator;
using testing::LumpedTruthExtras;
using testing::make_recording;

// Lumped-model parameters of a bed conducting `scale` times the nominal bed.
ParameterSet bed(double scale) {
  return {{"heat.contact_conduction.real_shear_modulus", 3e9 / (scale * scale * scale)}};
}

// A heat term switched on with one parameter set.
SimSettings with_term(const std::string& term, const std::string& path, double value) {
  SimSettings s;
  s.enable_terms = {term};
  s.values[path] = value;
  return s;
}

// The baseline on four other beds (the primary, scale 1, is the simulator itself): sample
// standard deviation of the five scales 0.07.
std::vector<Series> ensemble() {
  std::vector<Series> out;
  for (double s : {0.9, 1.08, 0.96, 1.06}) out.push_back(LumpedSimulator(bed(s)).run({}));
  return out;
}

// A recording made on a bed of conductance scale `scale`, with the hidden settings, a 5×
// finer step and a power ripple as in the other attribution tests.
Recording recording_on_bed(double scale, const SimSettings& hidden, std::uint64_t seed) {
  LumpedTruthExtras extras;
  extras.ripple = 0.03;
  extras.ripple_period_s = 7.0;
  LumpedSimulator truth(bed(scale), 0.01, 0.5, 120.0, extras);
  return make_recording(truth.run(hidden), seed);
}

TEST(BedRealisation, AGapThePackingExplainsIsNoFalseAlarm) {
  const Recording rec = recording_on_bed(0.88, {}, 31);
  LumpedSimulator sim;
  const Attribution plain = attribute(rec, sim, default_candidate_library());
  // The premise: without the ensemble the gap reads as missing physics.
  EXPECT_EQ(plain.verdict, "missing_physics") << plain.reason;
  EXPECT_EQ(plain.realisation_members, 0);

  const Attribution with = attribute(rec, sim, default_candidate_library(), {}, ensemble());
  EXPECT_EQ(with.verdict, "no_significant_missing_physics") << with.reason;
  EXPECT_TRUE(with.named.empty());
  EXPECT_EQ(with.realisation_members, 5);
  // The realisation term carries the gap: the plain residual's RMSE is the gap's, the
  // adjusted one is near the noise (sd ≈ 0.095 K, quantised to 0.05 K).
  ASSERT_EQ(with.baseline.rmse_adjusted_c.count("bit"), 1u);
  EXPECT_LT(with.baseline.rmse_adjusted_c.at("bit"), 0.5 * with.baseline.rmse_c.at("bit"));
  EXPECT_GT(with.realisation_sd_c.at("bit"), 0.0);
  const core::Json j = with.to_json(rec);
  EXPECT_EQ(j["bed_realisations"]["members"].get<int>(), 5);
  // One random effect per member and one for the contact timing.
  EXPECT_EQ(j["baseline"]["realisation_effects"].size(), 6u);
  EXPECT_EQ(j["bed_realisations"]["member_delays_s"].size(), 5u);
}

TEST(BedRealisation, AHeatTermBeyondThePackingIsStillNamed) {
  const Recording rec =
      recording_on_bed(0.92, with_term("convection", "heat.convection.coefficient", 10.0), 32);
  LumpedSimulator sim;
  const Attribution a = attribute(rec, sim, default_candidate_library(), {}, ensemble());
  ASSERT_EQ(a.verdict, "missing_physics") << a.reason;
  const bool named = a.named == "convection" ||
                     std::find(a.members.begin(), a.members.end(), "convection") != a.members.end();
  EXPECT_TRUE(named) << a.named;
  const CandidateFit* fit = nullptr;
  for (const auto& f : a.ranked) {
    if (f.name == "convection") fit = &f;
  }
  ASSERT_NE(fit, nullptr);
  ASSERT_EQ(fit->estimates.size(), 1u);
  EXPECT_LE(fit->estimates[0].lower95, 10.0) << fit->estimates[0].value;
  EXPECT_GE(fit->estimates[0].upper95, 10.0) << fit->estimates[0].value;
}

TEST(BedRealisation, IdenticalMembersChangeNothing) {
  // An ensemble whose members all equal the primary has no spread: every random effect is
  // zero and the likelihood is the plain one plus ln det(I) = 0.
  const Recording rec =
      recording_on_bed(1.0, with_term("sensor_lag", "heat.sensor_lag.time_constant_s", 8.0), 33);
  LumpedSimulator sim;
  const Attribution plain = attribute(rec, sim, default_candidate_library());
  const Series same = LumpedSimulator().run({});
  const Attribution with = attribute(rec, sim, default_candidate_library(), {}, {same, same});
  EXPECT_EQ(with.verdict, plain.verdict);
  EXPECT_EQ(with.named, plain.named);
  EXPECT_NEAR(with.baseline.minus2loglik, plain.baseline.minus2loglik,
              1e-6 * std::abs(plain.baseline.minus2loglik));
  for (double b : with.baseline.realisation_effects) EXPECT_EQ(b, 0.0);
}

// `s` delayed by `delay` seconds: the value at t is the original's at t − delay (held at the
// first value before the start).
Series delayed(const Series& s, double delay) {
  Series out = s;
  std::vector<double> at(s.time_s.size());
  for (std::size_t i = 0; i < at.size(); ++i) {
    at[i] = std::clamp(s.time_s[i] - delay, s.time_s.front(), s.time_s.back());
  }
  for (auto& [name, v] : out.sensors_c)
    v = interpolate(s.time_s, s.sensors_c.at(name), at, 0.0, name);
  return out;
}

TEST(BedRealisation, TheMembersDelaysAreMeasured) {
  // Members that are the primary delayed: each member's reported delay is its own against the
  // members' mean delay (0.3 s here), up to the members' mean curve being not quite the
  // primary delayed by the mean delay (a mean of shifted curves is blurred).
  const Series primary = LumpedSimulator().run({});
  const std::vector<double> delays = {-1.0, 0.5, 1.5, 0.5};
  std::vector<Series> others;
  for (double d : delays) others.push_back(delayed(primary, d));
  const Recording rec = recording_on_bed(1.0, {}, 34);
  LumpedSimulator sim;
  const Attribution a = attribute(rec, sim, default_candidate_library(), {}, others);
  ASSERT_EQ(a.realisation_delays_s.size(), 5u);
  const double mean = 0.3;
  EXPECT_NEAR(a.realisation_delays_s[0], 0.0 - mean, 0.05);
  for (std::size_t k = 0; k < delays.size(); ++k) {
    EXPECT_NEAR(a.realisation_delays_s[k + 1], delays[k] - mean, 0.05) << k;
  }
  // sd of a new bed's delay: √((1 + 1/M) Σ δ² / (M − 1)) with M = 5.
  double sq = 0.0;
  for (double d : a.realisation_delays_s) sq += d * d;
  EXPECT_NEAR(a.timing_sd_s, std::sqrt(1.2 * sq / 4.0), 1e-12);
  EXPECT_GT(a.timing_sd_s, 0.8);
  // Without the timing term there is no delay to report.
  AttributionOptions off;
  off.realisation_timing = false;
  const Attribution b = attribute(rec, sim, default_candidate_library(), off, others);
  EXPECT_TRUE(b.realisation_delays_s.empty());
  EXPECT_EQ(b.timing_sd_s, 0.0);
}

TEST(BedRealisation, ALateBedIsNoFalseAlarm) {
  // Beds that differ in conductance and in when the bit's contacts come, the two correlated
  // in the members (the less conducting beds are the later ones); the rig's bed conducts as
  // the primary but comes 1.5 s late (1.7 timing sd). Without the timing term a pure delay is
  // improbable under the members' covariance and reads as missing physics; with it, the
  // delay is a bed's.
  const std::vector<std::pair<double, double>> beds = {
      {0.97, 1.0}, {1.03, -1.0}, {0.985, 0.5}, {1.015, -0.5}};
  std::vector<Series> others;
  for (const auto& [scale, delay] : beds) {
    others.push_back(delayed(LumpedSimulator(bed(scale)).run({}), delay));
  }
  LumpedTruthExtras extras;
  extras.ripple = 0.03;
  extras.ripple_period_s = 7.0;
  const Series truth = delayed(LumpedSimulator(bed(1.0), 0.01, 0.5, 120.0, extras).run({}), 1.5);
  const Recording rec = make_recording(truth, 35);
  LumpedSimulator sim;
  AttributionOptions off;
  off.realisation_timing = false;
  const Attribution before = attribute(rec, sim, default_candidate_library(), off, others);
  EXPECT_NE(before.verdict, "no_significant_missing_physics") << before.named;
  const Attribution with = attribute(rec, sim, default_candidate_library(), {}, others);
  EXPECT_EQ(with.verdict, "no_significant_missing_physics") << with.reason;
  // The fitted delay of the rig's bed against the members' mean (0 s): about 1.5 s (the
  // tolerance: first-order delay model, the truth's finer step and ripple, the noise).
  EXPECT_NEAR(with.baseline.timing_shift_s, 1.5, 0.3);
}

// Member simulators on beds of the given conductance scales, with the pointers attribute()
// takes (not copyable: the pointers are into `beds`).
struct MemberBeds {
  explicit MemberBeds(std::initializer_list<double> scales) {
    for (double s : scales) beds.emplace_back(bed(s));
    for (auto& b : beds) members.push_back(&b);
  }
  MemberBeds(const MemberBeds&) = delete;
  MemberBeds& operator=(const MemberBeds&) = delete;
  std::vector<LumpedSimulator> beds;
  std::vector<Simulator*> members;
};

// A recording on a bed of conductance scale `scale` with one parameter hidden.
Recording hidden_on_bed(const std::string& path, double value, double scale, std::uint64_t seed) {
  SimSettings hidden;
  hidden.values[path] = value;
  return recording_on_bed(scale, hidden, seed);
}

// The diagnosis of `rec` on the primary bed with `members`, with the baseline's move for every
// candidate (member replays off) and with member replays (the default).
std::pair<Attribution, Attribution> without_and_with_replays(
    const Recording& rec, const std::string& candidates, const std::vector<Simulator*>& members) {
  LumpedSimulator sim;
  const std::vector<Candidate> lib = select_candidates(default_candidate_library(), candidates);
  AttributionOptions additive;
  additive.member_replays = 0;
  return {attribute(rec, sim, lib, additive, members), attribute(rec, sim, lib, {}, members)};
}

// Member replays (docs/diagnose.md, "Member replays"): a soil conductivity hidden on a bed that
// conducts like the members' mean, while the primary bed conducts more than all of them. The
// beds scale the candidate's effect (conductance s·K_p), so the baseline's move to the
// ensemble mean is not the candidate's; fitted with its own move, replayed on every member,
// the estimate is the truth's.
TEST(BedRealisation, MemberReplaysMeasureTheEffectOnTheBedsMean) {
  const double kp_true = 20.0;
  const Recording rec = hidden_on_bed("materials.soil.thermal_conductivity", kp_true, 0.86, 36);
  const MemberBeds beds{0.84, 0.8, 0.9, 0.76};
  const auto [m, a] = without_and_with_replays(rec, "soil_conductivity", beds.members);
  auto estimate = [&](const Attribution& x) {
    EXPECT_EQ(x.ranked.size(), 1u);
    EXPECT_EQ(x.ranked.front().estimates.size(), 1u);
    return x.ranked.front().estimates.front();
  };
  const ParameterEstimate moved = estimate(m);
  const ParameterEstimate own = estimate(a);
  EXPECT_EQ(a.ranked.front().member_replays, 2);
  EXPECT_FALSE(a.ranked.front().ensemble_shift.empty());
  // The beds' mean scale is 0.86 (primary 1.0): with the baseline's move the primary bed's
  // larger conductance stands in for part of the hidden change.
  EXPECT_GT(std::abs(moved.value - kp_true), 0.1 * kp_true) << moved.value;
  EXPECT_LT(std::abs(own.value - kp_true), 0.5 * std::abs(moved.value - kp_true)) << own.value;
  EXPECT_LE(own.lower95, kp_true) << own.value;
  EXPECT_GE(own.upper95, kp_true) << own.value;
}

TEST(BedRealisation, MemberReplaysOnIdenticalMembersChangeNothing) {
  // Members equal to the primary: every candidate's own move is zero, as the baseline's is.
  const Recording rec =
      recording_on_bed(1.0, with_term("convection", "heat.convection.coefficient", 10.0), 37);
  LumpedSimulator copy1, copy2;
  const auto [before, after] =
      without_and_with_replays(rec, "convection,sensor_lag", {&copy1, &copy2});
  ASSERT_EQ(before.ranked.size(), after.ranked.size());
  for (std::size_t i = 0; i < before.ranked.size(); ++i) {
    EXPECT_EQ(before.ranked[i].name, after.ranked[i].name);
    EXPECT_EQ(before.ranked[i].member_replays, 0);
    EXPECT_EQ(after.ranked[i].member_replays, 2);
    ASSERT_EQ(before.ranked[i].estimates.size(), after.ranked[i].estimates.size());
    for (std::size_t k = 0; k < before.ranked[i].estimates.size(); ++k)
      EXPECT_NEAR(before.ranked[i].estimates[k].value, after.ranked[i].estimates[k].value,
                  1e-9 * std::abs(before.ranked[i].estimates[k].value));
  }
  EXPECT_EQ(before.verdict, after.verdict);
}

TEST(BedRealisation, MemberReplaysScaleTheBedsShareWithTheCandidate) {
  // A lower drill heat capacity makes the bit follow the soil faster, and with it every bed's
  // conductance difference: the members' deviations at the estimate are larger than the
  // baseline's, and so is the bed's share of the interval (bed_se relative to the estimate).
  const Recording rec = hidden_on_bed("materials.drill.specific_heat", 300.0, 0.95, 38);
  const MemberBeds beds{0.9, 1.08, 0.96, 1.06};
  const auto [a0, a2] = without_and_with_replays(rec, "drill_specific_heat", beds.members);
  ASSERT_EQ(a0.ranked.front().estimates.size(), 1u);
  ASSERT_EQ(a2.ranked.front().estimates.size(), 1u);
  const ParameterEstimate& e0 = a0.ranked.front().estimates.front();
  const ParameterEstimate& e2 = a2.ranked.front().estimates.front();
  // (measured: 7.05 with the baseline's deviations, 14.2 with the members' at the estimate)
  EXPECT_GT(e2.bed_se / e2.value, 1.5 * e0.bed_se / e0.value);
}

// The diagnosis of `rec` with one candidate on the primary bed and members of conductance
// scales 0.9, 1.08, 0.96 and 1.06.
Attribution one_candidate_on_four_beds(const Recording& rec, const std::string& candidate,
                                       const AttributionOptions& opt = {}) {
  const MemberBeds beds{0.9, 1.08, 0.96, 1.06};
  LumpedSimulator sim;
  return attribute(rec, sim, select_candidates(default_candidate_library(), candidate), opt,
                   beds.members);
}

TEST(BedRealisation, TheRefitIsJudgedAgainstTheBedsUnderItsOwnPhysics) {
  // A drill heat capacity of 300 (half the baseline's) doubles the bit's change and with it
  // every bed's deviation; the recording's bed conducts 8 % less than the primary. The
  // baseline's member shapes are half the size the beds have under the candidate, so with
  // their N(0, 1) prior they take up less of the recording's bed deviation than the members
  // replayed at the estimate do: the RMSE the verdict checks (rmse_own_beds_c) is below the
  // likelihood's realisation-adjusted RMSE, and both are reported.
  const Recording rec = hidden_on_bed("materials.drill.specific_heat", 300.0, 0.92, 40);
  const Attribution a = one_candidate_on_four_beds(rec, "drill_specific_heat");
  ASSERT_EQ(a.ranked.size(), 1u);
  const CandidateFit& f = a.ranked.front();
  ASSERT_EQ(f.member_replays, 2);
  ASSERT_EQ(f.rmse_own_beds_c.count("bit"), 1u);
  ASSERT_EQ(f.stats.rmse_adjusted_c.count("bit"), 1u);
  EXPECT_GT(f.rmse_own_beds_c.at("bit"), 0.0);
  EXPECT_LT(f.rmse_own_beds_c.at("bit"), f.stats.rmse_adjusted_c.at("bit"));
  const core::Json j = a.to_json(rec);
  EXPECT_TRUE(j["candidates"][0].contains("rmse_own_beds_c"));
  // Without member replays there are no own beds, and the check reads the likelihood's RMSE.
  AttributionOptions additive;
  additive.member_replays = 0;
  const Attribution b = one_candidate_on_four_beds(rec, "drill_specific_heat", additive);
  EXPECT_TRUE(b.ranked.front().rmse_own_beds_c.empty());
}

TEST(BedRealisation, TheBedsShareOfAnEstimateTheBedsCanMimicIsTheirSpread) {
  // In the lumped model a bed's scale s multiplies the bit's conductance exactly as the soil
  // conductivity does (G = 4e-3 s K_p): member k, replayed at the estimate K̂, predicts what
  // the primary bed predicts at K̂ s_k. A new bed moves ln K̂ by its ln s, which no other
  // member's shape can take up (the parameter has no prior, the random effects have), so the
  // bed's share is the members' spread of ln s, scaled to a new bed: to first order
  // bed_se / K̂ = √((1 + 1/M) Σ_k (ln s_k − mean)² / (M − 1)), M = 5 with the primary (s = 1).
  const std::vector<double> scales = {1.0, 0.9, 1.08, 0.96, 1.06};
  const Recording rec = hidden_on_bed("materials.soil.thermal_conductivity", 25.0, 1.0, 39);
  const Attribution a = one_candidate_on_four_beds(rec, "soil_conductivity");
  ASSERT_EQ(a.ranked.size(), 1u);
  ASSERT_EQ(a.ranked.front().estimates.size(), 1u);
  const ParameterEstimate& e = a.ranked.front().estimates.front();
  double mean = 0.0;
  for (double s : scales) mean += std::log(s) / double(scales.size());
  double sq = 0.0;
  for (double s : scales) sq += (std::log(s) - mean) * (std::log(s) - mean);
  const double expected = std::sqrt((1.0 + 1.0 / 5.0) * sq / 4.0);  // 0.080
  // Tolerance: first order in the beds' 7 % spread, and the timing column of the random
  // effects takes up the small part of a scale change that looks like a delay.
  EXPECT_NEAR(e.bed_se / e.value, expected, 0.1 * expected) << e.value;
  // The interval holds the bed's share: at least ±1.96 bed_se in ln K (the profile's
  // half-widths are combined with it in quadrature).
  EXPECT_GE(std::log(e.upper95 / e.lower95), (1.0 - 1e-9) * 2.0 * 1.96 * e.bed_se / e.value);
}

// The lumped model drills from t = 0; a DEM drill starts above the bed and touches it later.
// This one holds the initial state for the first `gap` s (its series is the lumped model's
// delayed by the gap), so that a bed's delay moves the contact's start as in the DEM.
class StartGapSimulator : public Simulator {
 public:
  explicit StartGapSimulator(double gap, ParameterSet bed_params = {}, double dt = 0.05,
                             LumpedTruthExtras extras = {})
      : gap_(gap), inner_(std::move(bed_params), dt, 0.5, 120.0, extras) {}
  Series run(const SimSettings& s) override { return delayed(inner_.run(s), gap_); }
  bool supports(const std::string& p) const override { return inner_.supports(p); }
  bool supports_term(const std::string& t) const override { return inner_.supports_term(t); }
  std::string describe() const override { return "lumped test simulator with a start gap"; }

 private:
  double gap_;
  LumpedSimulator inner_;
};

TEST(BedRealisation, AVeryLateBedIsShiftedExactly) {
  // Beds whose conductance and contact timing differ, correlated (the less conducting beds
  // are the later ones; timing sd of a new bed 0.85 s), the drill touching the bed at 10 s.
  // The rig's bed comes 5 s late, about 6 timing sd: to first order (−δ dp/dt) such a delay
  // misses the bit's sharp turns (the contact's start, the end of drilling at 90 s), and what
  // it leaves there reads as missing physics; shifted exactly (the prediction interpolated at
  // t − δ), the delay is a bed's. The bed null is off in both: the delay model alone decides.
  const double gap = 10.0;
  const std::vector<std::pair<double, double>> beds = {
      {0.97, 1.0}, {1.03, -1.0}, {0.985, 0.5}, {1.015, -0.5}};
  std::vector<Series> others;
  for (const auto& [scale, delay] : beds) {
    others.push_back(StartGapSimulator(gap + delay, bed(scale)).run({}));
  }
  LumpedTruthExtras extras;
  extras.ripple = 0.03;
  extras.ripple_period_s = 7.0;
  const Recording rec =
      make_recording(StartGapSimulator(gap + 5.0, bed(1.0), 0.01, extras).run({}), 35);
  StartGapSimulator sim(gap);
  AttributionOptions linear;
  linear.linear_timing = true;
  linear.bed_null = false;
  const Attribution first_order = attribute(rec, sim, default_candidate_library(), linear, others);
  EXPECT_NE(first_order.verdict, "no_significant_missing_physics") << first_order.named;
  AttributionOptions exact;
  exact.bed_null = false;
  const Attribution a = attribute(rec, sim, default_candidate_library(), exact, others);
  EXPECT_EQ(a.verdict, "no_significant_missing_physics") << a.reason;
  // The fitted delay against the members' mean (0 s), shrunk a little by its N(0, sd²) prior
  // (tolerance as in ALateBedIsNoFalseAlarm); the first-order fit does not get there.
  EXPECT_NEAR(a.baseline.timing_shift_s, 5.0, 0.3);
  EXPECT_LT(first_order.baseline.timing_shift_s, 4.0);
}

// A bed whose power differs by a slow swing over the drilling (amplitude `amp` of a sine of
// `period` s; the lumped model's ripple), conducting `scale` times the nominal: a second way
// in which beds differ, of more shapes than the members can span.
Series swinging_bed(double scale, double amp, double period, double dt = 0.05) {
  LumpedTruthExtras x;
  x.ripple = amp;
  x.ripple_period_s = period;
  return LumpedSimulator(bed(scale), dt, 0.5, 120.0, x).run({});
}

// Six members with swings of up to ±20 % and conductances 0.98–1.02.
std::vector<Series> swinging_members() {
  const double amps[] = {0.2, -0.16, 0.12, -0.2, 0.16, -0.12};
  const double periods[] = {90, 130, 160, 110, 180, 140};
  std::vector<Series> out;
  for (int k = 0; k < 6; ++k)
    out.push_back(swinging_bed(1.0 + 0.02 * (k % 3 - 1), amps[k], periods[k]));
  return out;
}

// The swinging beds' tests take the ΔBIC limit at 5 (a more sensitive setting than the
// default 10), so that the plain answer's false alarm does not hang on the limit's edge.
AttributionOptions swing_options() {
  AttributionOptions o;
  o.delta_bic_min = 5.0;
  return o;
}

TEST(BedRealisation, ABedLikeTheMembersIsNoFalseAlarmUnderTheBedNull) {
  // The rig's bed swings by −12 % over 250 s: a slower swing than any member's, so not in
  // their span, and a heat capacity or conductivity change takes up part of it (ΔBIC above
  // the limit). Played as recordings, the members give the same candidate more than that
  // (each is outside the others' span too: the bed null), so it is a bed's difference, not
  // missing physics.
  const Recording rec = make_recording(swinging_bed(1.0, -0.12, 250.0, 0.01), 44);
  LumpedSimulator sim;
  AttributionOptions plain = swing_options();
  plain.bed_null = false;
  const Attribution without =
      attribute(rec, sim, default_candidate_library(), plain, swinging_members());
  ASSERT_NE(without.verdict, "no_significant_missing_physics") << without.reason;
  EXPECT_TRUE(without.bed_null_delta_bic.empty());
  const Attribution with =
      attribute(rec, sim, default_candidate_library(), swing_options(), swinging_members());
  EXPECT_EQ(with.verdict, "no_significant_missing_physics") << with.reason;
  ASSERT_EQ(with.bed_null_delta_bic.size(), 6u);
  EXPECT_EQ(with.bed_null_threshold,
            *std::max_element(with.bed_null_delta_bic.begin(), with.bed_null_delta_bic.end()));
  ASSERT_NE(with.best(), nullptr);
  EXPECT_GE(with.best()->delta_bic, swing_options().delta_bic_min);
  EXPECT_LE(with.best()->delta_bic, with.bed_null_threshold);
  EXPECT_NE(with.reason.find("bed null"), std::string::npos) << with.reason;
  const core::Json j = with.to_json(rec);
  EXPECT_EQ(j["bed_null"]["candidate"].get<std::string>(), with.closest);
  EXPECT_EQ(j["bed_null"]["delta_bic"].size(), 6u);
}

// Convection (h = 10 W/(m² K)) hidden on a rig bed whose power swings by `amp` over 250 s
// (slower than any member's swing), recorded with noise seed 44.
Recording convection_on_a_slow_swing(double amp) {
  LumpedTruthExtras x;
  x.ripple = amp;
  x.ripple_period_s = 250.0;
  return make_recording(LumpedSimulator(bed(1.0), 0.01, 0.5, 120.0, x)
                            .run(with_term("convection", "heat.convection.coefficient", 10.0)),
                        44);
}

TEST(BedRealisation, AHeatTermOnSuchABedBeatsTheBedNull) {
  // The same bed with convection hidden: the candidate gains far more than any member gives
  // it, and is named.
  const Recording rec = convection_on_a_slow_swing(-0.12);
  LumpedSimulator sim;
  const Attribution a =
      attribute(rec, sim, default_candidate_library(), swing_options(), swinging_members());
  ASSERT_EQ(a.verdict, "missing_physics") << a.reason;
  const bool named = a.named == "convection" ||
                     std::find(a.members.begin(), a.members.end(), "convection") != a.members.end();
  EXPECT_TRUE(named) << a.named;
  ASSERT_EQ(a.bed_null_delta_bic.size(), 6u);
  EXPECT_GT(a.best()->delta_bic, a.bed_null_threshold);
}

// The bed floor (docs/diagnose.md, "The bed floor"). With members identical to the primary bed
// no bed differs, and the floor is what the thermocouple alone leaves: the recording's noise
// sd (0.095 K: AR(1) sd 0.08 with φ 0.9, white 0.05, quantum 0.05), less the little that the
// offset takes from 240 strongly correlated samples.
TEST(BedRealisation, IdenticalMembersGiveTheNoiseAsTheBedFloor) {
  const Recording rec =
      recording_on_bed(1.0, with_term("convection", "heat.convection.coefficient", 10.0), 45);
  LumpedSimulator sim, copy1, copy2, copy3;
  const Attribution a =
      attribute(rec, sim, select_candidates(default_candidate_library(), "convection"), {},
                {&copy1, &copy2, &copy3});
  ASSERT_EQ(a.ranked.size(), 1u);
  const CandidateFit& f = a.ranked.front();
  ASSERT_EQ(f.rmse_bed_floor_c.size(), 2u);
  const double sd = std::sqrt(0.05 * 0.05 + 0.08 * 0.08 + 0.05 * 0.05 / 12.0);
  for (const auto& [sensor, floor] : f.rmse_bed_floor_c) {
    EXPECT_GT(floor, 0.75 * sd) << sensor;
    EXPECT_LT(floor, 1.15 * sd) << sensor;
  }
  EXPECT_TRUE(a.to_json(rec)["candidates"][0].contains("rmse_bed_floor_c"));
  AttributionOptions plain;
  plain.bed_floor_check = false;
  const Attribution b =
      attribute(rec, sim, select_candidates(default_candidate_library(), "convection"), plain,
                {&copy1, &copy2, &copy3});
  EXPECT_TRUE(b.ranked.front().rmse_bed_floor_c.empty());
}

// Convection (h = 10) hidden on a rig bed whose power swings by −30 % over 250 s, slower than
// any of the six members' swings: the right refit leaves the part of the bed that the members
// do not span, and measured against the thermocouple's noise alone the refit is rejected
// ("unexplained"). The members, each playing the rig's bed in turn, leave as much: against
// the bed floor the refit is accepted and convection named.
TEST(BedRealisation, TheRefitIsJudgedAgainstTheBedFloor) {
  const Recording rec = convection_on_a_slow_swing(-0.3);
  LumpedSimulator sim;
  const std::vector<Candidate> lib =
      select_candidates(default_candidate_library(), "convection,soil_conductivity,sensor_lag");
  AttributionOptions plain;
  plain.bed_floor_check = false;
  const Attribution without = attribute(rec, sim, lib, plain, swinging_members());
  EXPECT_EQ(without.verdict, "unexplained") << without.reason;
  EXPECT_EQ(without.closest, "convection");
  EXPECT_NE(without.reason.find("noise sd"), std::string::npos) << without.reason;
  const Attribution with = attribute(rec, sim, lib, {}, swinging_members());
  ASSERT_EQ(with.verdict, "missing_physics") << with.reason;
  EXPECT_EQ(with.named, "convection");
  const CandidateFit& f = *with.best();
  ASSERT_EQ(f.rmse_bed_floor_c.count("bit"), 1u);
  // The floor is what lets it through: above two thirds of the refit's RMSE after the
  // realisation term (the check's factor 1.5; fixed members, so no member replays).
  ASSERT_TRUE(f.rmse_own_beds_c.empty());
  EXPECT_GT(1.5 * f.rmse_bed_floor_c.at("bit"), f.stats.rmse_adjusted_c.at("bit"));
}

// A change no bed makes (docs/diagnose.md, session 19): a short heat pulse at the bit of a rig
// bed like the members (swinging like them), `pulse_w` W for 3 s at 40 s.
Recording pulse_on_a_member_like_bed(double pulse_w) {
  LumpedTruthExtras x;
  x.ripple = -0.12;
  x.ripple_period_s = 250.0;
  x.pulse_w = pulse_w;
  x.pulse_length_s = 3.0;
  return make_recording(LumpedSimulator(bed(1.0), 0.01, 0.5, 120.0, x).run({}), 44);
}

TEST(BedRealisation, AChangeNoBedMakesIsUnexplainedWithTheLocalChangeCheck) {
  // 24.0 W for 3 s warms the bit within a few seconds. No candidate shapes a pulse, and the
  // noise model read from the residual takes it as persistence, so nothing is located: the
  // plain rule says "no significant missing physics". With the check, the recording's change
  // across the pulse exceeds 1.5 × the largest that any member's deviation makes over the same
  // width plus 4 × the statistic's rms on the residual less the realisation term.
  const Recording rec = pulse_on_a_member_like_bed(24.0);
  LumpedSimulator sim;
  AttributionOptions plain = swing_options();
  plain.local_change_check = false;
  const Attribution without =
      attribute(rec, sim, default_candidate_library(), plain, swinging_members());
  EXPECT_EQ(without.verdict, "no_significant_missing_physics") << without.reason;
  AttributionOptions check = swing_options();
  check.local_change_check = true;
  check.local_change_pseudo = false;  // session 19's limit; the pseudo-recordings' below
  const Attribution with =
      attribute(rec, sim, default_candidate_library(), check, swinging_members());
  EXPECT_EQ(with.verdict, "unexplained") << with.reason;
  EXPECT_NE(with.reason.find("faster than any bed"), std::string::npos) << with.reason;
  ASSERT_EQ(with.local_changes.size(), 2u);
  const auto& bit = with.local_changes.front().sensor == "bit" ? with.local_changes.front()
                                                               : with.local_changes.back();
  ASSERT_EQ(bit.sensor, "bit");
  EXPECT_TRUE(bit.beyond);
  EXPECT_GT(bit.change_c, 0.0);  // the pulse warms
  EXPECT_GT(bit.time_s, 39.0);   // across the pulse (40–43 s)
  EXPECT_LT(bit.time_s, 45.0);
  EXPECT_GT(bit.change_c, bit.limit_c);
  EXPECT_GT(bit.limit_c, check.local_change_factor * bit.bed_max_c);
  ASSERT_EQ(with.to_json(rec)["local_change"].size(), 2u);
  // The statistics are the same whether the check decides or not.
  ASSERT_EQ(without.local_changes.size(), 2u);
  EXPECT_DOUBLE_EQ(without.local_changes.front().change_c, with.local_changes.front().change_c);
  // The same bed without the pulse (ABedLikeTheMembersIsNoFalseAlarmUnderTheBedNull's rig bed)
  // stays "no significant missing physics" with the check on: no change beyond its limit.
  const Recording null_rec = pulse_on_a_member_like_bed(0.0);
  const Attribution null_with =
      attribute(null_rec, sim, default_candidate_library(), check, swinging_members());
  EXPECT_EQ(null_with.verdict, "no_significant_missing_physics") << null_with.reason;
  for (const auto& lc : null_with.local_changes) EXPECT_FALSE(lc.beyond) << lc.sensor;
}

TEST(BedRealisation, ThePseudoRecordingsLimitCatchesThePulseAndSparesTheBed) {
  // Session 21's limit (the default): 1.5 × the largest change over the members'
  // pseudo-recordings (each member's deviation plus AR(3) noise scaled to the residual's
  // trimmed rms). The 24-W pulse is beyond it on the bit; the same bed without it is not, on
  // either sensor.
  LumpedSimulator sim;
  AttributionOptions check = swing_options();
  check.local_change_check = true;
  ASSERT_TRUE(check.local_change_pseudo);
  const Recording rec = pulse_on_a_member_like_bed(24.0);
  const Attribution with =
      attribute(rec, sim, default_candidate_library(), check, swinging_members());
  EXPECT_EQ(with.verdict, "unexplained") << with.reason;
  EXPECT_NE(with.reason.find("pseudo-recordings"), std::string::npos) << with.reason;
  ASSERT_EQ(with.local_changes.size(), 2u);
  for (const auto& lc : with.local_changes) {
    EXPECT_GT(lc.pseudo_max_c, 0.0) << lc.sensor;
    EXPECT_NEAR(lc.limit_c, check.local_change_factor * lc.pseudo_max_c, 1e-15) << lc.sensor;
    if (lc.sensor == "bit") {
      EXPECT_TRUE(lc.beyond);
      EXPECT_GT(lc.time_s, 39.0);
      EXPECT_LT(lc.time_s, 45.0);
    }
  }
  const Attribution null_with = attribute(pulse_on_a_member_like_bed(0.0), sim,
                                          default_candidate_library(), check, swinging_members());
  EXPECT_EQ(null_with.verdict, "no_significant_missing_physics") << null_with.reason;
  for (const auto& lc : null_with.local_changes) EXPECT_FALSE(lc.beyond) << lc.sensor;
}

}  // namespace
}  // namespace icedrill::diagnose
