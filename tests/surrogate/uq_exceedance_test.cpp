#include "icedrill/surrogate/uq/exceedance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "icedrill/core/error.h"

using namespace icedrill;
using namespace icedrill::surrogate::uq;

// Hand computation (scipy.stats.t, independent of GSL) for a prediction of −140 °C with
// se_fit 2, residual sigma 5, 15 df and the threshold −130 °C:
//   scale = sqrt(25 + 4) = 5.385164807134504
//   P(T > −130) = t.sf(10/5.38516, 15) = 0.04153197398856608
//   two-sided 95 % upper bound = −140 + 5.38516 · t.ppf(0.975, 15) = −128.52179291907112
//   one-sided 95 % upper bound = −140 + 5.38516 · t.ppf(0.95, 15)  = −130.55953491938982
// GSL's t quantile and CDF are accurate to ~1e-10 relative here; we assert 1e-9.
TEST(UqExceedance, MarginAndExceedanceAgainstHandComputation) {
  const auto pd = PredictiveDistribution::from_regression(-140, 2, 5, 15);
  EXPECT_NEAR(pd.scale, 5.385164807134504, 1e-14);
  const auto two = phase_margin(pd, -130, 0.95, BoundSide::kTwoSided);
  EXPECT_NEAR(two.exceedance, 0.04153197398856608, 1e-11);
  EXPECT_NEAR(two.upper_bound, -128.52179291907112, 1e-9);
  EXPECT_NEAR(two.margin, -130 - (-128.52179291907112), 1e-9);
  EXPECT_FALSE(two.safe());
  const auto one = phase_margin(pd, -130, 0.95, BoundSide::kOneSided);
  EXPECT_NEAR(one.upper_bound, -130.55953491938982, 1e-9);
  EXPECT_NEAR(one.margin, 0.55953491938982, 1e-9);
  EXPECT_TRUE(one.safe());
  // The exceedance is the same whichever bound is reported.
  EXPECT_DOUBLE_EQ(one.exceedance, two.exceedance);
}

// scipy: t.ppf(0.975, 15) = 2.131449545559323, t.cdf(−2.5, 7) = 0.020496109292876437,
// norm.sf(1.5) = 0.06680720126885807.
TEST(UqExceedance, StudentTAndNormalLimits) {
  EXPECT_NEAR(student_t_quantile(0.975, 15), 2.131449545559323, 1e-10);
  EXPECT_NEAR(student_t_cdf(-2.5, 7), 0.020496109292876437, 1e-12);
  const PredictiveDistribution normal{0, 1, std::numeric_limits<double>::infinity()};
  EXPECT_NEAR(exceedance_probability(normal, 1.5), 0.06680720126885807, 1e-14);
  // A huge df approaches the normal.
  EXPECT_NEAR(student_t_cdf(1.5, 1e7), 1 - 0.06680720126885807, 1e-7);
}

TEST(UqExceedance, RejectsUnusablePredictions) {
  EXPECT_THROW(PredictiveDistribution::from_regression(0, 0, 0, 10), core::InputError);
  EXPECT_THROW(PredictiveDistribution::from_regression(0, 1, 1, 0), core::InputError);
  const auto pd = PredictiveDistribution::from_regression(0, 1, 1, 10);
  EXPECT_THROW(upper_prediction_bound(pd, 1.0, BoundSide::kTwoSided), core::InputError);
  EXPECT_THROW(parse_bound_side("upper", "--bound"), core::InputError);
}
