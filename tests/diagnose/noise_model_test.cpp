// Noise model: Yule–Walker and Ljung–Box against statsmodels (independent implementation),
// AR(1) effective sample size formula, and the honesty of the mean's standard error on
// simulated AR(1) noise.
#include "icedrill/diagnose/noise_model.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numeric>

#include <gtest/gtest.h>

#include "icedrill/core/rng.h"

namespace icedrill::diagnose {
namespace {

// The same deterministic series that the statsmodels reference was computed on: an LCG
// (exact in double) drives y_t = 0.6 y_{t-1} - 0.2 y_{t-2} + u_t.
std::vector<double> lcg_ar2_series() {
  const int n = 400;
  std::uint64_t x = 12345;
  std::vector<double> y(n, 0.0);
  for (int t = 0; t < n; ++t) {
    x = (1664525ULL * x + 1013904223ULL) % (1ULL << 32);
    const double u = static_cast<double>(x) / 4294967296.0 - 0.5;
    y[t] = u + (t >= 1 ? 0.6 * y[t - 1] : 0.0) + (t >= 2 ? -0.2 * y[t - 2] : 0.0);
  }
  return y;
}

double mean_of(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

TEST(NoiseModel, YuleWalkerMatchesStatsmodels) {
  // statsmodels 0.13 yule_walker(y, order=p, method="mle", demean=True): (rho, sigma**2).
  const std::vector<double> y = lcg_ar2_series();
  EXPECT_NEAR(y[0], -0.47959731, 1e-8);
  double s2 = 0.0;
  auto phi = yule_walker(y, 1, mean_of(y), s2);
  // Both are exact Levinson recursions in double: agreement to ~1e-12 is expected; 1e-9
  // leaves room for the 8-17 digit printout of the reference.
  EXPECT_NEAR(phi[0], 0.40000957, 1e-8);
  EXPECT_NEAR(s2, 0.07941380226559269, 1e-9);
  phi = yule_walker(y, 2, mean_of(y), s2);
  EXPECT_NEAR(phi[0], 0.45296311, 1e-8);
  EXPECT_NEAR(phi[1], -0.13238069, 1e-8);
  EXPECT_NEAR(s2, 0.07802210344942272, 1e-9);
  phi = yule_walker(y, 3, mean_of(y), s2);
  EXPECT_NEAR(phi[2], 0.03270085, 1e-8);
  EXPECT_NEAR(s2, 0.07793867087774314, 1e-9);
}

TEST(NoiseModel, LjungBoxMatchesStatsmodels) {
  // statsmodels acorr_ljungbox(y, lags=[10], model_df=0 / 2).
  const std::vector<double> y = lcg_ar2_series();
  const LjungBox lb = ljung_box(y, 10);
  EXPECT_NEAR(lb.q, 69.547269, 1e-5);
  EXPECT_EQ(lb.df, 10);
  EXPECT_NEAR(lb.p_value / 5.421916e-11, 1.0, 1e-5);
  EXPECT_NEAR(ljung_box(y, 10, 2).p_value / 6.047505e-12, 1.0, 1e-5);
}

TEST(NoiseModel, Ar1EffectiveSampleSizeFormula) {
  NoiseModel m;
  m.phi = {0.8};
  m.innovation_variance = 1.0 - 0.64;  // marginal variance 1
  m.variance = 1.0;
  // n_eff = n (1 - ρ)/(1 + ρ) = 900 · 0.2/1.8 = 100 exactly for AR(1).
  EXPECT_NEAR(m.effective_sample_size(900), 100.0, 1e-9);
  EXPECT_NEAR(m.mean_standard_error(900), std::sqrt(1.0 / 100.0), 1e-12);
}

std::vector<double> ar1(core::Rng& rng, int n, double phi, double sigma) {
  std::vector<double> x(static_cast<std::size_t>(n));
  double v = rng.normal() * sigma / std::sqrt(1 - phi * phi);
  for (auto& xi : x) {
    v = phi * v + sigma * rng.normal();
    xi = v;
  }
  return x;
}

TEST(NoiseModel, RecoversAr1AndPicksOrderOne) {
  core::Rng rng(7);
  const auto x = ar1(rng, 4000, 0.7, 0.5);
  const NoiseModel m = fit_noise(x);
  ASSERT_GE(m.order(), 1);
  // Standard error of φ̂ ≈ sqrt((1 − φ²)/n) = 0.011; 4 of them.
  EXPECT_NEAR(m.phi[0], 0.7, 0.045);
  EXPECT_NEAR(m.rho1, 0.7, 0.045);
  // σ_ε² has relative standard error sqrt(2/n) = 2.2 %; allow 4 of them.
  EXPECT_NEAR(m.innovation_variance / 0.25, 1.0, 0.09);
}

TEST(NoiseModel, WhiteNoiseIsOrderZeroMostOfTheTime) {
  core::Rng rng(11);
  int zero = 0;
  for (int rep = 0; rep < 100; ++rep) {
    std::vector<double> x(500);
    for (auto& v : x) v = rng.normal();
    zero += fit_noise(x).order() == 0;
  }
  // AIC overfits white noise with probability ≈ 0.16 per added lag pair (χ²₁ > 2 has
  // p = 0.157, over 5 orders ≈ 0.3 in all); at least half must come out order 0.
  EXPECT_GE(zero, 50);
}

TEST(NoiseModel, MeanStandardErrorIsHonestForAutocorrelatedNoise) {
  // White + AR(1) noise (what a thermocouple gives): the z-score of the sample mean with the
  // model's standard error must be significant at 5 % in about 5 % of series (binomial sd of
  // the count of 400: 4.4). Measured: 3.5 % at φ 0.5, 8 % at φ 0.9 and 7.5 % at φ 0.95 with
  // n_eff ≈ 20: persistence estimated from a short series stays a little low even after the
  // Kendall correction, so the test is mildly liberal there (docs/diagnose.md says so).
  // Accept 7..36 (1.75 %..9 %): more than 9 % would no longer be an honest 5 % test.
  struct Regime {
    double phi, sigma, white;
    int n;
  };
  const Regime regimes[] = {{0.5, 0.2, 0.1, 200}, {0.9, 0.1, 0.15, 300}, {0.95, 0.05, 0.05, 600}};
  core::Rng rng(2024);
  for (const Regime& g : regimes) {
    int exceed = 0, exceed_naive = 0;
    const int reps = 400;
    for (int rep = 0; rep < reps; ++rep) {
      auto x = ar1(rng, g.n, g.phi, g.sigma);
      for (auto& v : x) v += g.white * rng.normal();
      const NoiseModel m = fit_noise(x);
      exceed += m.mean_p_value(mean_of(x), x.size()) < 0.05;
      exceed_naive += std::abs(mean_of(x) / std::sqrt(m.variance / x.size())) > 1.96;
    }
    SCOPED_TRACE("phi " + std::to_string(g.phi));
    EXPECT_GE(exceed, 7);
    EXPECT_LE(exceed, 36);
    // The naive iid standard error is far too small here, which is why the model matters.
    EXPECT_GT(exceed_naive, 60);
    std::printf("phi %.2f: %d/%d significant at 5 %% (naive %d)\n", g.phi, exceed, reps,
                exceed_naive);
  }
}

TEST(NoiseModel, PrewhiteningAr1GivesItsInnovations) {
  const std::vector<double> x = {1.0, 2.0, 0.5, -1.0};
  const auto e = prewhiten(x, {0.5});
  ASSERT_EQ(e.size(), 3u);
  EXPECT_DOUBLE_EQ(e[0], 1.5);
  EXPECT_DOUBLE_EQ(e[1], -0.5);
  EXPECT_DOUBLE_EQ(e[2], -1.25);
}

TEST(NoiseModel, PooledFitIgnoresJumpsBetweenPieces) {
  core::Rng rng(5);
  auto a = ar1(rng, 1000, 0.5, 1.0), b = ar1(rng, 1000, 0.5, 1.0);
  for (auto& v : b) v += 20.0;  // a level shift between the pieces
  const NoiseModel pooled = fit_noise_pooled({a, b});
  EXPECT_NEAR(pooled.phi.at(0), 0.5, 0.1);
  std::vector<double> joined = a;
  joined.insert(joined.end(), b.begin(), b.end());
  EXPECT_GT(fit_noise(joined).rho1, 0.95);  // the shift dominates a joint fit
}

}  // namespace
}  // namespace icedrill::diagnose
