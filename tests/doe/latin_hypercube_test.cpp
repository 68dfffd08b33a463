// Latin hypercubes: the Latin property (each stratum once per column) and that the maximin
// search really spreads points out compared with a random hypercube.
#include "icedrill/doe/latin_hypercube.h"

#include <gtest/gtest.h>

#include <cmath>

#include "icedrill/core/error.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> coded_factors(std::size_t k) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back({std::string(1, char('A' + i)), "", -1, 1});
  return f;
}

std::vector<std::vector<double>> points(const Design& d) {
  std::vector<std::vector<double>> p;
  for (const auto& r : d.runs) p.push_back(r.coded);
  return p;
}

void expect_latin(const Design& d, std::size_t n, std::size_t k) {
  ASSERT_EQ(d.runs.size(), n);
  for (std::size_t f = 0; f < k; ++f) {
    std::vector<int> hits(n, 0);
    for (const auto& r : d.runs) {
      const double u = (r.coded[f] + 1) / 2 * static_cast<double>(n);  // stratum units
      ASSERT_GE(u, 0.0);
      ASSERT_LT(u, static_cast<double>(n));
      ++hits[static_cast<std::size_t>(std::floor(u))];
    }
    for (std::size_t s = 0; s < n; ++s) EXPECT_EQ(hits[s], 1) << "factor " << f << " stratum " << s;
  }
}

TEST(LatinHypercube, EveryStratumOnce) {
  for (auto method : {LhsMethod::kRandom, LhsMethod::kMaximin}) {
    for (std::size_t n : {2U, 7U, 30U, 101U}) {
      for (std::size_t k : {1U, 4U, 9U}) {
        LhsOptions o;
        o.runs = static_cast<int>(n);
        o.method = method;
        o.seed = 1000 + n + k;
        o.iterations = 2000;  // the Latin property holds after any number of swaps
        expect_latin(latin_hypercube(coded_factors(k), o), n, k);
        o.centered = true;
        expect_latin(latin_hypercube(coded_factors(k), o), n, k);
      }
    }
  }
}

TEST(LatinHypercube, SameSeedSameDesign) {
  LhsOptions o;
  o.runs = 20;
  o.seed = 42;
  EXPECT_EQ(points(latin_hypercube(coded_factors(3), o)),
            points(latin_hypercube(coded_factors(3), o)));
  LhsOptions other = o;
  other.seed = 43;
  EXPECT_NE(points(latin_hypercube(coded_factors(3), o)),
            points(latin_hypercube(coded_factors(3), other)));
}

TEST(LatinHypercube, MaximinBeatsRandomInAtLeast95Of100Seeds) {
  int wins = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    LhsOptions o;
    o.runs = 12;
    o.seed = seed;
    o.method = LhsMethod::kRandom;
    const double random = min_pairwise_distance(points(latin_hypercube(coded_factors(3), o)));
    o.method = LhsMethod::kMaximin;
    const Design m = latin_hypercube(coded_factors(3), o);
    const double maximin = min_pairwise_distance(points(m));
    ASSERT_TRUE(m.lhs_min_distance);
    EXPECT_DOUBLE_EQ(*m.lhs_min_distance, maximin);
    wins += maximin > random;
  }
  EXPECT_GE(wins, 95);
  RecordProperty("maximin_wins", wins);
}

TEST(LatinHypercube, Errors) {
  LhsOptions o;
  o.runs = 1;
  EXPECT_THROW(latin_hypercube(coded_factors(2), o), icedrill::core::InputError);
  EXPECT_THROW(parse_lhs_method("sobol", "--method"), icedrill::core::InputError);
}

}  // namespace
