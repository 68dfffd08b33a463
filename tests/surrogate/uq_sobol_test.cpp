#include "icedrill/surrogate/uq/sobol.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "icedrill/core/error.h"

using namespace icedrill;
using namespace icedrill::surrogate::uq;

namespace {

// Ishigami & Homma (1990): f = sin x1 + a sin² x2 + b x3⁴ sin x1, x_i ~ U(−π, π), a = 7, b = 0.1.
// Analytic indices (e.g. Saltelli et al. 2008, Global Sensitivity Analysis, §4.10):
constexpr double kS[3] = {0.3139, 0.4424, 0.0};
constexpr double kST[3] = {0.5576, 0.4424, 0.2437};

std::vector<FactorDistribution> ishigami_inputs() {
  const double pi = std::numbers::pi;
  return {{"x1", Distribution::uniform(-pi, pi)},
          {"x2", Distribution::uniform(-pi, pi)},
          {"x3", Distribution::uniform(-pi, pi)}};
}

std::vector<double> ishigami(const std::vector<double>& x) {
  const double s1 = std::sin(x[0]), s2 = std::sin(x[1]);
  return {s1 + 7.0 * s2 * s2 + 0.1 * std::pow(x[2], 4) * s1};
}

}  // namespace

// Each estimate must lie within 4 of its own standard errors of the analytic value (plus the
// 5e-5 rounding of the published 4-digit values). For a correct, unbiased estimator with a
// correct SE, a 4σ miss has probability 6e-5 per index; the fixed seed makes the test
// deterministic. The SEs themselves must be small (< 0.02), so the check is not vacuous.
TEST(UqSobol, IshigamiIndicesWithinSamplingError) {
  SobolOptions opt;
  opt.base_samples = 1 << 14;
  const auto res = sobol_indices(ishigami_inputs(), {"f"}, ishigami, opt);
  ASSERT_EQ(res.size(), 1u);
  const auto& r = res[0];
  EXPECT_EQ(r.evaluations, (1u << 14) * 5u);
  // Analytic mean a/2 = 3.5 and variance a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2 = 13.8446.
  EXPECT_NEAR(r.mean, 3.5, 0.1);
  EXPECT_NEAR(r.variance, 13.8446, 0.5);
  for (int i = 0; i < 3; ++i) {
    const auto& s = r.indices[static_cast<std::size_t>(i)];
    EXPECT_LT(s.first_se, 0.02) << s.name;
    EXPECT_LT(s.total_se, 0.02) << s.name;
    EXPECT_NEAR(s.first, kS[i], 4 * s.first_se + 5e-5) << s.name;
    EXPECT_NEAR(s.total, kST[i], 4 * s.total_se + 5e-5) << s.name;
  }
}

// The asymptotic standard error must describe the real scatter of the estimator: over 40
// independent seeds at N = 1024 the empirical standard deviation of each index is compared
// with the mean reported SE. With 40 replicates the sample SD has a relative standard error
// of about 1/sqrt(2·39) ≈ 11 %, so a ratio in [0.65, 1.5] allows ~3.5σ either way.
TEST(UqSobol, AsymptoticStandardErrorMatchesReplicateScatter) {
  const int reps = 40;
  std::vector<std::vector<double>> s1(3), st(3);
  std::vector<double> se1(3, 0.0), set(3, 0.0);
  for (int rep = 0; rep < reps; ++rep) {
    SobolOptions opt;
    opt.base_samples = 1024;
    opt.seed = 1000 + static_cast<std::uint64_t>(rep);
    const auto r = sobol_indices(ishigami_inputs(), {"f"}, ishigami, opt)[0];
    for (std::size_t i = 0; i < 3; ++i) {
      s1[i].push_back(r.indices[i].first);
      st[i].push_back(r.indices[i].total);
      se1[i] += r.indices[i].first_se / reps;
      set[i] += r.indices[i].total_se / reps;
    }
  }
  auto sd = [](const std::vector<double>& v) {
    double m = 0, q = 0;
    for (double x : v) m += x / static_cast<double>(v.size());
    for (double x : v) q += (x - m) * (x - m);
    return std::sqrt(q / static_cast<double>(v.size() - 1));
  };
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GT(sd(s1[i]) / se1[i], 0.65) << "S" << i + 1;
    EXPECT_LT(sd(s1[i]) / se1[i], 1.5) << "S" << i + 1;
    EXPECT_GT(sd(st[i]) / set[i], 0.65) << "ST" << i + 1;
    EXPECT_LT(sd(st[i]) / set[i], 1.5) << "ST" << i + 1;
  }
}

// Bootstrap and delta-method SEs estimate the same thing; at N = 4096 with 300 resamples the
// bootstrap SD itself has ~4 % relative error, so they should agree within 25 %.
TEST(UqSobol, BootstrapAgreesWithAsymptotic) {
  SobolOptions opt;
  opt.base_samples = 4096;
  const auto a = sobol_indices(ishigami_inputs(), {"f"}, ishigami, opt)[0];
  opt.error_method = SobolErrorMethod::kBootstrap;
  opt.bootstrap_resamples = 300;
  const auto b = sobol_indices(ishigami_inputs(), {"f"}, ishigami, opt)[0];
  for (std::size_t i = 0; i < 3; ++i) {
    // Same seed, same draws: the point estimates are identical.
    EXPECT_DOUBLE_EQ(a.indices[i].first, b.indices[i].first);
    EXPECT_NEAR(b.indices[i].first_se / a.indices[i].first_se, 1.0, 0.25) << i;
    EXPECT_NEAR(b.indices[i].total_se / a.indices[i].total_se, 1.0, 0.25) << i;
  }
  EXPECT_EQ(b.to_json()["standard_error"], "bootstrap");
}

// An additive linear model y = 2 x1 + x2 with x1, x2 ~ U(0, 1): S = ST = (4/5, 1/5) exactly;
// a second output (x1 only) is computed from the same evaluations.
TEST(UqSobol, AdditiveModelAndSeveralOutputs) {
  SobolOptions opt;
  opt.base_samples = 8192;
  const auto r = sobol_indices(
      {{"x1", Distribution::uniform(0, 1)}, {"x2", Distribution::uniform(0, 1)}}, {"y", "x1"},
      [](const std::vector<double>& x) {
        return std::vector<double>{2 * x[0] + x[1], x[0]};
      },
      opt);
  ASSERT_EQ(r.size(), 2u);
  EXPECT_NEAR(r[0].indices[0].first, 0.8, 4 * r[0].indices[0].first_se);
  EXPECT_NEAR(r[0].indices[1].first, 0.2, 4 * r[0].indices[1].first_se);
  EXPECT_NEAR(r[0].indices[0].total, 0.8, 4 * r[0].indices[0].total_se);
  EXPECT_NEAR(r[0].indices[1].total, 0.2, 4 * r[0].indices[1].total_se);
  // Output x1 depends on x1 alone: its x2 total index is exactly zero (f(A) = f(A_B^(2))).
  EXPECT_DOUBLE_EQ(r[1].indices[1].total, 0.0);
  EXPECT_NEAR(r[1].indices[0].first, 1.0, 4 * r[1].indices[0].first_se);
}

TEST(UqSobol, ConstantOutputIsAnError) {
  EXPECT_THROW(
      sobol_indices(
          {{"x", Distribution::uniform(0, 1)}}, {"c"},
          [](const std::vector<double>&) { return std::vector<double>{1.0}; }, SobolOptions{}),
      core::InputError);
}
