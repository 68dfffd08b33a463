#include "icedrill/surrogate/uq/margin_ranking.h"

#include <gtest/gtest.h>

using namespace icedrill::surrogate::uq;

// A synthetic model whose temperature rises with x[0] and falls with x[1], with a constant
// error model: a constructed case whose order is known in advance.
TEST(UqMarginRanking, RanksByMarginAndNeverRanksExtrapolations) {
  auto model = [](const std::vector<double>& x) {
    return PredictiveDistribution::from_regression(-150 + 10 * x[0] - 5 * x[1], 1.0, 3.0, 20);
  };
  const std::vector<Alternative> alts = {
      {"warm", {1.0, 0.0}, {}},    // mean −140
      {"cold", {-1.0, 1.0}, {}},   // mean −165 (largest margin)
      {"middle", {0.0, 0.0}, {}},  // mean −150
      {"coldest-but-outside", {-3.0, 2.0}, {"x0 = -3 below the model's -2"}},  // mean −190
  };
  const auto r = rank_by_margin(alts, model, -70.0, 0.95, BoundSide::kTwoSided);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].name, "cold");
  EXPECT_EQ(r[0].rank, 1);
  EXPECT_EQ(r[1].name, "middle");
  EXPECT_EQ(r[1].rank, 2);
  EXPECT_EQ(r[2].name, "warm");
  EXPECT_EQ(r[2].rank, 3);
  // The extrapolation has the best margin of all but is listed last and unranked.
  EXPECT_EQ(r[3].name, "coldest-but-outside");
  EXPECT_EQ(r[3].rank, 0);
  EXPECT_TRUE(r[3].extrapolation());
  EXPECT_GT(r[3].margin.margin, r[0].margin.margin);
  // Margins equal threshold minus the model's own upper bound.
  for (const auto& a : r) {
    EXPECT_DOUBLE_EQ(a.margin.margin,
                     -70.0 - upper_prediction_bound(a.prediction, 0.95, BoundSide::kTwoSided));
  }
}
