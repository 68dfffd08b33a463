// Full factorials: counts, level values, standard order (first factor fastest).
#include "icedrill/doe/factorial.h"

#include <gtest/gtest.h>

#include <set>

#include "icedrill/core/error.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> coded_factors(std::size_t k) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back({std::string(1, char('A' + i)), "", -1, 1});
  return f;
}

TEST(Factorial, MixedLevels) {
  FactorialOptions o;
  o.levels = {3, 2, 4};
  o.center = 2;
  const Design d = full_factorial(coded_factors(3), o);
  EXPECT_EQ(d.runs.size(), 3U * 2U * 4U + 2U);
  EXPECT_EQ(d.count(PointType::kCenter), 2U);
  std::set<std::vector<double>> distinct;
  for (const auto& r : d.runs) {
    if (r.type == PointType::kFactorial) distinct.insert(r.coded);
  }
  EXPECT_EQ(distinct.size(), 24U);
  EXPECT_EQ(coded_levels(3), (std::vector<double>{-1, 0, 1}));
  EXPECT_NEAR(coded_levels(4)[1], -1.0 / 3.0, 1e-15);
  // First factor fastest.
  EXPECT_EQ(d.runs[0].coded, (std::vector<double>{-1, -1, -1}));
  EXPECT_EQ(d.runs[1].coded, (std::vector<double>{0, -1, -1}));
  EXPECT_EQ(d.runs[3].coded, (std::vector<double>{-1, 1, -1}));
  EXPECT_EQ(d.runs[0].std_order, 1);
  EXPECT_EQ(d.runs.back().std_order, 26);
}

TEST(Factorial, ReplicatesAndErrors) {
  FactorialOptions o;
  o.replicates = 3;
  EXPECT_EQ(full_factorial(coded_factors(2), o).runs.size(), 12U);
  o.levels = {1};
  EXPECT_THROW(full_factorial(coded_factors(2), o), icedrill::core::InputError);
  o.levels = {2, 2, 2};
  EXPECT_THROW(full_factorial(coded_factors(2), o), icedrill::core::InputError);
  o.levels = {2};
  o.center = -1;
  EXPECT_THROW(full_factorial(coded_factors(2), o), icedrill::core::InputError);
}

}  // namespace
