#include "icedrill/surrogate/uq/monte_carlo.h"

#include <gtest/gtest.h>

#include <cmath>

#include "icedrill/core/error.h"

using namespace icedrill;
using namespace icedrill::surrogate::uq;

// y1 = 2 x1 − 3 x2 with x1 ~ U(0, 1), x2 ~ N(1, 0.5): mean 2·0.5 − 3·1 = −2, variance 4/12 + 9·0.25
// = 2.5833; y2 = x1 < 0.3 (as 0/1): its mean is P(x1 < 0.3) = 0.3.
TEST(UqMonteCarlo, LinearModelMomentsAndProbabilities) {
  const std::vector<FactorDistribution> in = {{"x1", Distribution::uniform(0, 1)},
                                              {"x2", Distribution::normal(1, 0.5)}};
  MonteCarloOptions opt;
  opt.samples = 100000;
  const auto r = run_monte_carlo(
      in, {"y", "below"},
      [](const std::vector<double>& x) {
        return std::vector<double>{2 * x[0] - 3 * x[1], x[0] < 0.3 ? 1.0 : 0.0};
      },
      opt);
  ASSERT_EQ(r.samples(), 100000u);
  const auto& y = r.summaries[0];
  const double sd = std::sqrt(4.0 / 12 + 9 * 0.25);
  // Mean within 5 Monte Carlo standard errors; sd within 2 % (its relative SE ≈ 0.3 %).
  EXPECT_NEAR(y.mean, -2.0, 5 * sd / std::sqrt(1e5));
  EXPECT_NEAR(y.mean_se, sd / std::sqrt(1e5), 0.02 * sd / std::sqrt(1e5));
  EXPECT_NEAR(y.sd / sd, 1.0, 0.02);
  // P(x1 < 0.3) two ways: the fraction helper on output 1 and the mean of the indicator.
  const auto p = r.fraction_below(r.output_index("y"), -2.0);
  EXPECT_NEAR(r.summaries[1].mean, 0.3, 5 * std::sqrt(0.3 * 0.7 / 1e5));
  // y is symmetric about its mean −2 (both inputs are symmetric): P(y < −2) = 0.5.
  EXPECT_NEAR(p.value, 0.5, 5 * p.se);
  EXPECT_NEAR(p.se, std::sqrt(0.25 / 1e5), 1e-4);
  // Median of y is −2 by symmetry (x1 symmetric about 0.5, x2 about 1).
  EXPECT_NEAR(y.quantiles[2], -2.0, 0.02);
}

TEST(UqMonteCarlo, SameSeedSameDraws) {
  const std::vector<FactorDistribution> in = {{"a", Distribution::triangular(0, 1, 3)}};
  MonteCarloOptions opt;
  opt.samples = 100;
  auto model = [](const std::vector<double>& x) { return std::vector<double>{x[0] * x[0]}; };
  const auto r1 = run_monte_carlo(in, {"y"}, model, opt);
  const auto r2 = run_monte_carlo(in, {"y"}, model, opt);
  EXPECT_EQ(r1.outputs, r2.outputs);
  opt.seed += 1;
  const auto r3 = run_monte_carlo(in, {"y"}, model, opt);
  EXPECT_NE(r1.outputs, r3.outputs);
}

// numpy.quantile([1, 2, 4, 8], [0, .25, .5, .9, 1]) = 1, 1.75, 3, 6.8, 8.
TEST(UqMonteCarlo, QuantilesMatchNumpyType7) {
  const std::vector<double> v = {1, 2, 4, 8};
  EXPECT_DOUBLE_EQ(sample_quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(sample_quantile(v, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(sample_quantile(v, 0.5), 3.0);
  EXPECT_NEAR(sample_quantile(v, 0.9), 6.8, 1e-12);
  EXPECT_DOUBLE_EQ(sample_quantile(v, 1.0), 8.0);
}

TEST(UqMonteCarlo, RejectsBadOptions) {
  MonteCarloOptions opt;
  opt.samples = 1;
  EXPECT_THROW(opt.validate(), core::InputError);
  EXPECT_THROW(run_monte_carlo(
                   {}, {"y"}, [](const std::vector<double>&) { return std::vector<double>{0.0}; },
                   MonteCarloOptions{}),
               core::InputError);
}
