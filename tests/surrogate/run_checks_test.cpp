// Run checks on planted faults — swapped responses, a response copied to another setting, a
// single outlier, a drifting replicate — and silence on clean data, on generated 4-factor
// CCDs (30 runs, full quadratic truth, Gaussian noise from the project's seeded RNG).
#include <gtest/gtest.h>

#include <iostream>
#include <set>

#include "icedrill/core/rng.h"
#include "icedrill/surrogate/run_checks.h"
#include "test_data.h"

namespace icedrill::surrogate {
namespace {

constexpr double kSigma = 1.0;

struct Case {
  RsmData data;
  Eigen::VectorXd truth;  // noise-free response
};

Case clean_ccd(std::uint64_t seed, double sigma = kSigma) {
  core::Rng rng(seed);
  const auto x = testdata::ccd4(6);
  const auto terms = terms_of_order("quadratic", 4);
  std::vector<double> beta;
  for (std::size_t t = 0; t < terms.size(); ++t) beta.push_back(rng.normal(0.0, 5.0));
  std::vector<double> y;
  Eigen::VectorXd truth(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    double m = -100.0;
    for (std::size_t t = 0; t < terms.size(); ++t) m += beta[t] * terms[t].eval(x[i].data());
    truth(static_cast<Eigen::Index>(i)) = m;
    y.push_back(m + rng.normal(0.0, sigma));
  }
  return {testdata::coded_data(x, y, {"A", "B", "C", "D"}), truth};
}

std::vector<RunFlag> check(const RsmData& d, RunCheckOptions o = {}) {
  ResponseSurfaceFit fit(d, terms_of_order("quadratic", 4));
  return check_runs(fit, o);
}

std::string describe(const std::vector<RunFlag>& flags) {
  std::string s;
  for (const auto& f : flags) s += "run " + f.run + " [" + f.kind + "] " + f.message + "\n";
  return s;
}

// The first cube point (runs 1–16 of ccd4) and axial point (17–24) whose true responses
// differ by more than `gap`; {-1, -1} if none do.
std::pair<int, int> far_cube_axial_pair(const Eigen::VectorXd& truth, double gap) {
  for (int i = 0; i < 16; ++i)
    for (int j = 16; j < 24; ++j)
      if (std::abs(truth(i) - truth(j)) > gap) return {i, j};
  return {-1, -1};
}

bool has(const std::vector<RunFlag>& flags, const std::string& run, const std::string& kind) {
  for (const auto& f : flags)
    if (f.run == run && f.kind == kind) return true;
  return false;
}

constexpr int kDatasets = 200;

// The statistical checks run at family-wise alpha 0.01 each (outliers, replicates, swaps;
// Bonferroni, so at most 0.01 each): on clean data at most ~3 % of datasets may carry a
// flag. Allow 3 % + 3 binomial standard deviations of 200 datasets (≈ 6 + 7 = 13) — the
// observed count is far lower because Bonferroni is conservative; a broken rule (flagging
// designed points, a wrong limit) flags most datasets.
TEST(RunChecks, SilentOnCleanData) {
  int flagged = 0;
  std::string first;
  for (int s = 0; s < kDatasets; ++s) {
    const auto flags = check(clean_ccd(1000 + s).data);
    if (!flags.empty()) {
      ++flagged;
      if (first.empty()) first = describe(flags);
    }
  }
  std::cout << "clean datasets with a flag: " << flagged << " of " << kDatasets << "\n";
  EXPECT_LE(flagged, 13) << first;
  // Montgomery's real data is clean too.
  RsmData m = testdata::montgomery_11_2();
  ResponseSurfaceFit fit(m, terms_of_order("quadratic", 2));
  EXPECT_TRUE(check_runs(fit, {}).empty()) << describe(check_runs(fit, {}));
}

TEST(RunChecks, SilentOnCleanDeterministicData) {
  // A deterministic but chaotic simulator (like DEM): the same settings give exactly the same
  // result, different settings give noise-like deviations. The deviation is drawn from a
  // stream seeded by the settings, so replicates agree to the last bit.
  for (int s = 0; s < 20; ++s) {
    Case c = clean_ccd(2000 + s, 0.0);
    for (Eigen::Index i = 0; i < c.data.y.size(); ++i) {
      std::uint64_t key = 0;
      for (Eigen::Index j = 0; j < 4; ++j)
        key = key * 31 + static_cast<std::uint64_t>(c.data.actual(i, j) * 4 + 8);
      core::Rng setting_rng = core::Rng::substream(static_cast<std::uint64_t>(s), key);
      c.data.y(i) += setting_rng.normal(0.0, kSigma);
    }
    RunCheckOptions o;
    o.deterministic = true;
    const auto flags = check(c.data, o);
    EXPECT_TRUE(flags.empty()) << describe(flags);
  }
}

TEST(RunChecks, SwappedResponses) {
  int found = 0;
  for (int s = 0; s < 20; ++s) {
    Case c = clean_ccd(3000 + s);
    // Swap a cube point and an axial point whose true responses differ by at least 15 σ.
    const auto [a, b] = far_cube_axial_pair(c.truth, 15 * kSigma);
    ASSERT_GE(a, 0);
    std::swap(c.data.y(a), c.data.y(b));
    const auto flags = check(c.data);
    if (has(flags, c.data.runs[a], "swapped_responses") &&
        has(flags, c.data.runs[b], "swapped_responses"))
      ++found;
    else
      ADD_FAILURE() << "seed " << s << " swap " << a + 1 << "<->" << b + 1 << " not found:\n"
                    << describe(flags);
  }
  EXPECT_EQ(found, 20);
}

TEST(RunChecks, ResponseCopiedToAnotherSetting) {
  for (int s = 0; s < 20; ++s) {
    Case c = clean_ccd(4000 + s);
    c.data.y(7) = c.data.y(20);  // run 8 (cube) carries run 21's (axial) result
    const auto flags = check(c.data);
    EXPECT_TRUE(has(flags, "8", "identical_response")) << describe(flags);
    for (const auto& f : flags) {
      // Nothing else is wrong with the data; the copy is flagged on the two runs involved,
      // and (like any bad value) may also show as an outlier or swap partner on run 8.
      EXPECT_TRUE(f.run == "8" || f.run == "21") << describe(flags);
    }
  }
}

TEST(RunChecks, SingleOutlier) {
  for (int s = 0; s < 20; ++s) {
    Case c = clean_ccd(5000 + s);
    // 12 σ on a cube point (leverage 0.58): the deleted residual is ≈ 12·sqrt(0.42) ≈ 7.8 σ,
    // well beyond the Bonferroni limit (≈ 4.6 for 30 runs, 14 df).
    c.data.y(4) += 12 * kSigma;
    const auto flags = check(c.data);
    EXPECT_TRUE(has(flags, "5", "outlier")) << describe(flags);
    for (const auto& f : flags) EXPECT_EQ(f.run, "5") << describe(flags);
  }
}

TEST(RunChecks, DriftingReplicateInDeterministicData) {
  Case c = clean_ccd(6000, 0.0);
  c.data.y(27) += 0.01;  // one centre replicate drifted by a little
  const auto flags = check(c.data);
  EXPECT_TRUE(has(flags, "28", "replicate_mismatch")) << describe(flags);
  for (const auto& f : flags) EXPECT_EQ(f.run, "28") << describe(flags);
}

TEST(RunChecks, DriftingReplicateInNoisyData) {
  int found = 0;
  for (int s = 0; s < 20; ++s) {
    Case c = clean_ccd(7000 + s);
    c.data.y(26) += 20 * kSigma;  // centre replicate, run 27
    const auto flags = check(c.data);
    found += has(flags, "27", "replicate_mismatch");
    for (const auto& f : flags) EXPECT_EQ(f.run, "27") << describe(flags);
  }
  // Pure error from the 4 other replicates has 4 df, so its estimate is noisy and the limit
  // (Bonferroni over 6 replicates) is t ≈ 7.5: a 20 σ drift is found in most but not every
  // dataset.
  EXPECT_GE(found, 17);
}

}  // namespace
}  // namespace icedrill::surrogate

namespace icedrill::surrogate {
namespace {

// Integer-rounded noisy replicates agree exactly by chance (four of six at 80): the ones
// that differ by a unit or two are noise, not inconsistent replicates of a deterministic run.
TEST(RunChecks, ChanceAgreementOfRoundedReplicatesIsNotFlagged) {
  Case c = clean_ccd(8000, 2.0);
  for (Eigen::Index i = 0; i < c.data.y.size(); ++i) c.data.y(i) = std::round(c.data.y(i));
  const double centre[6] = {80, 80, 80, 80, 81, 79};
  for (int i = 0; i < 6; ++i) c.data.y(24 + i) = centre[i] - 180;
  const auto flags = check(c.data);
  for (const auto& f : flags) EXPECT_NE(f.kind, "replicate_mismatch") << describe(flags);
}

}  // namespace
}  // namespace icedrill::surrogate

namespace icedrill::surrogate {
namespace {

// A deterministic simulator whose response is smooth but not quadratic (like the lanes of one
// mechanical run, where a temperature goes as 1/C_p): the replicates agree exactly, and the
// quadratic's lack of fit is curvature, largest at the axial points. Coded x2 ∈ [−2, 2] maps
// to a heat capacity 600·(1 + x2/3) J/(kg K), 200 to 1000, and the response carries its
// inverse, 1/(1 + x2/3).
Case smooth_deterministic_ccd() {
  const auto x = testdata::ccd4(6);
  std::vector<double> y;
  Eigen::VectorXd truth(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double* v = x[i].data();
    const double m =
        -150.0 + 1.2 * v[0] + 0.9 * v[2] + 0.1 * v[3] + 0.3 * v[0] * v[2] +
        1.5 * (1.0 + 0.1 * v[0] - 0.05 * v[2] + 0.03 * v[0] * v[2] * v[3]) / (1.0 + v[1] / 3.0) +
        0.3 * std::exp(0.4 * v[0]) * (1.0 + 0.1 * v[3]);
    truth(static_cast<Eigen::Index>(i)) = m;
    y.push_back(m);
  }
  return {testdata::coded_data(x, y, {"A", "B", "C", "D"}), truth};
}

std::vector<RunFlag> check_with_notes(const RsmData& d, std::vector<RunFlag>& notes,
                                      RunCheckOptions o = {}) {
  ResponseSurfaceFit fit(d, terms_of_order("quadratic", 4));
  return check_runs(fit, o, Eigen::MatrixXd(), {}, &notes);
}

TEST(RunChecks, SmoothCurvatureOfDeterministicDataIsANoteNotAFlag) {
  const Case c = smooth_deterministic_ccd();
  // Without the smooth-misfit check the quadratic's curvature error reads as bad runs.
  RunCheckOptions plain;
  plain.smooth_misfit_check = false;
  std::vector<RunFlag> unused;
  const auto before = check_with_notes(c.data, unused, plain);
  EXPECT_FALSE(before.empty()) << "the case must provoke the plain checks";
  EXPECT_TRUE(unused.empty());
  // With it (the default) the same findings are notes of kind lack_of_fit.
  std::vector<RunFlag> notes;
  const auto flags = check_with_notes(c.data, notes);
  EXPECT_TRUE(flags.empty()) << describe(flags);
  EXPECT_EQ(notes.size(), before.size()) << describe(notes);
  for (const auto& n : notes) {
    EXPECT_EQ(n.kind, "lack_of_fit");
    EXPECT_NE(n.message.find("the smooth terms"), std::string::npos) << n.message;
  }
}

TEST(RunChecks, PlantedFaultsInSmoothDeterministicDataAreStillFlagged) {
  const Case clean = smooth_deterministic_ccd();
  const double range = clean.data.y.maxCoeff() - clean.data.y.minCoeff();
  {
    // A cube point off by half the response's range: the cube of a factor equals the
    // factor at ±1, so the extension cannot take it up.
    Case c = clean;
    c.data.y(4) += 0.5 * range;
    std::vector<RunFlag> notes;
    const auto flags = check_with_notes(c.data, notes);
    EXPECT_TRUE(has(flags, "5", "outlier")) << describe(flags) << describe(notes);
  }
  {
    // A cube point and an axial point exchanged (their responses far apart).
    Case c = clean;
    const auto [a, b] = far_cube_axial_pair(c.truth, 0.3 * range);
    ASSERT_GE(a, 0);
    std::swap(c.data.y(a), c.data.y(b));
    std::vector<RunFlag> notes;
    const auto flags = check_with_notes(c.data, notes);
    EXPECT_TRUE(has(flags, c.data.runs[a], "swapped_responses") &&
                has(flags, c.data.runs[b], "swapped_responses"))
        << describe(flags) << describe(notes);
  }
}

}  // namespace
}  // namespace icedrill::surrogate
