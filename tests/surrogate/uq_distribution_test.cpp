#include "icedrill/surrogate/uq/distribution.h"

#include <gtest/gtest.h>

#include <cmath>

#include "icedrill/core/error.h"

using namespace icedrill;
using surrogate::uq::Distribution;

TEST(UqDistribution, ParsesTheCommandLineForms) {
  const auto f = surrogate::uq::parse_factor_distribution("Kp=uniform(25,75)", "--dist");
  EXPECT_EQ(f.name, "Kp");
  EXPECT_EQ(f.dist.kind(), Distribution::Kind::kUniform);
  EXPECT_DOUBLE_EQ(f.dist.lower(), 25);
  EXPECT_DOUBLE_EQ(f.dist.upper(), 75);
  const auto g = surrogate::uq::parse_factor_distribution(" Cp = normal( 600 , 50 ) ", "--dist");
  EXPECT_EQ(g.name, "Cp");
  EXPECT_DOUBLE_EQ(g.dist.mean(), 600);
  EXPECT_DOUBLE_EQ(g.dist.variance(), 2500);
  const auto t = Distribution::parse("triangular(1,2,5)", "x");
  EXPECT_EQ(Distribution::parse(t.to_string(), "x").to_string(), t.to_string());
}

TEST(UqDistribution, RejectsBadSpecifications) {
  for (const char* bad :
       {"Kp=uniform(75,25)", "Kp=normal(1,0)", "Kp=normal(1,-2)", "Kp=triangular(1,6,5)",
        "Kp=beta(1,2)", "Kp=uniform(1)", "uniform(1,2)", "Kp=uniform(a,2)", "Kp=uniform(1,2"}) {
    EXPECT_THROW(surrogate::uq::parse_factor_distribution(bad, "--dist"), core::InputError) << bad;
  }
}

// Triangular quantiles against scipy.stats.triang(c=0.25, loc=1, scale=4).ppf([.1,.5,.9]):
// 1.63245553, 2.55051026, 3.90455488.
TEST(UqDistribution, TriangularQuantilesMatchScipy) {
  const auto t = Distribution::triangular(1, 2, 5);
  EXPECT_NEAR(t.quantile(0.1), 1.63245553, 1e-8);
  EXPECT_NEAR(t.quantile(0.5), 2.55051026, 1e-8);
  EXPECT_NEAR(t.quantile(0.9), 3.90455488, 1e-8);
  EXPECT_NEAR(t.mean(), 8.0 / 3.0, 1e-15);
}

// Sample moments of 200 000 draws: the mean's standard error is sd/sqrt(n) (≈ 0.0022 sd), so
// 5 standard errors bound it; the variance's relative SE for these shapes is ≤ sqrt(2/n)
// ≈ 0.0032, bounded at 2 %.
TEST(UqDistribution, SampleMomentsMatchTheory) {
  core::Rng rng(7);
  for (const auto& d : {Distribution::uniform(25, 75), Distribution::normal(600, 50),
                        Distribution::triangular(5, 10, 50)}) {
    const int n = 200000;
    double s = 0, s2 = 0, lo = 1e300, hi = -1e300;
    for (int i = 0; i < n; ++i) {
      const double x = d.sample(rng);
      s += x;
      s2 += x * x;
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
    const double mean = s / n, var = s2 / n - mean * mean;
    EXPECT_NEAR(mean, d.mean(), 5 * std::sqrt(d.variance() / n)) << d.to_string();
    EXPECT_NEAR(var / d.variance(), 1.0, 0.02) << d.to_string();
    EXPECT_GE(lo, d.lower());
    EXPECT_LE(hi, d.upper());
  }
}
