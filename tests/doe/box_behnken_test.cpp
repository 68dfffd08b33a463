// Box–Behnken designs: the published run counts (VALIDATION.md), the structure of the k = 6
// and k = 7 designs (triples, not all pairs) and estimability of the full quadratic model.
#include "icedrill/doe/box_behnken.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <set>

#include "icedrill/core/error.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> coded_factors(std::size_t k) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back({std::string(1, char('A' + i)), "", -1, 1});
  return f;
}

TEST(BoxBehnken, PublishedRunCounts) {
  const std::size_t non_centre[] = {12, 24, 40, 48, 56};  // k = 3..7
  const std::size_t total[] = {15, 27, 46, 54, 62};       // with the published centres
  for (std::size_t k = 3; k <= 7; ++k) {
    const Design d = box_behnken(coded_factors(k), {});
    EXPECT_EQ(d.count(PointType::kEdge), non_centre[k - 3]) << "k=" << k;
    EXPECT_EQ(d.runs.size(), total[k - 3]) << "k=" << k;
    std::set<std::vector<double>> distinct;
    for (const auto& r : d.runs) {
      if (r.type == PointType::kEdge) distinct.insert(r.coded);
    }
    EXPECT_EQ(distinct.size(), non_centre[k - 3]) << "no repeated points, k=" << k;
  }
}

TEST(BoxBehnken, SixAndSevenAreTriplesNotAllPairs) {
  const auto g6 = box_behnken_groups(6), g7 = box_behnken_groups(7);
  ASSERT_EQ(g6.size(), 6U);
  ASSERT_EQ(g7.size(), 7U);
  for (const auto& g : g6) EXPECT_EQ(g.size(), 3U);
  // k = 6: every factor in exactly 3 triples.
  int uses[6] = {};
  for (const auto& g : g6) {
    for (int i : g) ++uses[i];
  }
  for (int u : uses) EXPECT_EQ(u, 3);
  // k = 7: a balanced incomplete block design, every pair of factors together exactly once.
  int pairs[7][7] = {};
  for (const auto& g : g7) {
    ASSERT_EQ(g.size(), 3U);
    for (int a : g) {
      for (int b : g) {
        if (a < b) ++pairs[a][b];
      }
    }
  }
  for (int a = 0; a < 7; ++a) {
    for (int b = a + 1; b < 7; ++b) EXPECT_EQ(pairs[a][b], 1) << a << "," << b;
  }
}

TEST(BoxBehnken, FullQuadraticIsEstimable) {
  for (std::size_t k = 3; k <= 7; ++k) {
    const Design d = box_behnken(coded_factors(k), {});
    const std::size_t p = 1 + 2 * k + k * (k - 1) / 2;
    Eigen::MatrixXd X(static_cast<Eigen::Index>(d.runs.size()), static_cast<Eigen::Index>(p));
    for (std::size_t r = 0; r < d.runs.size(); ++r) {
      const auto& x = d.runs[r].coded;
      Eigen::Index c = 0;
      const auto i = static_cast<Eigen::Index>(r);
      X(i, c++) = 1;
      for (std::size_t a = 0; a < k; ++a) X(i, c++) = x[a];
      for (std::size_t a = 0; a < k; ++a) X(i, c++) = x[a] * x[a];
      for (std::size_t a = 0; a < k; ++a) {
        for (std::size_t b = a + 1; b < k; ++b) X(i, c++) = x[a] * x[b];
      }
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(X);
    EXPECT_EQ(static_cast<std::size_t>(lu.rank()), p) << "k=" << k;
  }
}

TEST(BoxBehnken, Errors) {
  EXPECT_THROW(box_behnken(coded_factors(2), {}), icedrill::core::InputError);
  EXPECT_THROW(box_behnken(coded_factors(8), {}), icedrill::core::InputError);
  BoxBehnkenOptions o;
  o.center = -2;
  EXPECT_THROW(box_behnken(coded_factors(3), o), icedrill::core::InputError);
}

}  // namespace
