// Desirability optimisation against the analytic optimum and against a brute-force search of
// the design region on a fine grid.
#include <gtest/gtest.h>

#include <cmath>

#include "icedrill/core/error.h"
#include "icedrill/surrogate/desirability.h"
#include "test_data.h"

namespace icedrill::surrogate {
namespace {

// Exact data from a known quadratic on Montgomery's k = 2 CCD (region: ball of radius √2).
Model exact_model(double (*f)(double, double)) {
  RsmData d = testdata::montgomery_11_2();
  for (Eigen::Index i = 0; i < d.y.size(); ++i) d.y(i) = f(d.actual(i, 0), d.actual(i, 1));
  return ResponseSurfaceFit(d, terms_of_order("quadratic", 2)).model();
}

double peak(double a, double b) {
  return 10 - (a - 0.3) * (a - 0.3) - 2 * (b + 0.2) * (b + 0.2);
}
double plane(double a, double b) {
  return a + 2 * b;
}

// Best overall desirability over a 601 × 601 grid of the region.
double grid_best(const std::vector<Desire>& ds) {
  double best = 0;
  const double r = std::sqrt(2.0);
  for (int i = 0; i <= 600; ++i) {
    for (int j = 0; j <= 600; ++j) {
      const double x[2] = {-r + 2 * r * i / 600, -r + 2 * r * j / 600};
      if (x[0] * x[0] + x[1] * x[1] > 2.0) continue;
      double ls = 0, w = 0;
      bool zero = false;
      for (const auto& d : ds) {
        const double di = desirability(d, d.model->mean(x));
        if (di <= 0)
          zero = true;
        else
          ls += d.importance * std::log(di);
        w += d.importance;
      }
      if (!zero) best = std::max(best, std::exp(ls / w));
    }
  }
  return best;
}

TEST(Desirability, FindsTheAnalyticMaximum) {
  const Model m = exact_model(peak);
  Desire d;
  d.model = &m;
  d.goal = Goal::maximize;
  d.low = 0;
  d.high = 10;
  const auto opt = optimise_desirability({d});
  ASSERT_FALSE(opt.empty());
  // Nelder–Mead stops at a simplex of 1e-9 coded units; the peak is smooth, so the point is
  // found to ~1e-5 (the objective is flat to second order around it).
  EXPECT_NEAR(opt[0].actual[0], 0.3, 1e-4);
  EXPECT_NEAR(opt[0].actual[1], -0.2, 1e-4);
  EXPECT_NEAR(opt[0].desirability, 1.0, 1e-8);
}

TEST(Desirability, BoundaryMinimumAndTwoGoalsMatchBruteForce) {
  const Model a = exact_model(peak), b = exact_model(plane);
  Desire lo;
  lo.model = &a;
  lo.goal = Goal::minimize;
  lo.low = 5;
  lo.high = 10;
  Desire tg;
  tg.model = &b;
  tg.goal = Goal::target;
  tg.low = -1;
  tg.high = 1;
  tg.target = 0.5;
  tg.importance = 5;
  for (const auto& ds : {std::vector<Desire>{lo}, std::vector<Desire>{lo, tg}}) {
    const auto opt = optimise_desirability(ds);
    ASSERT_FALSE(opt.empty());
    const double best = grid_best(ds);
    // The optimiser must do at least as well as the grid, up to the grid's own resolution
    // (spacing 0.0047: D changes by < 1e-2 between neighbours here), and stay in the ball.
    EXPECT_GE(opt[0].desirability, best - 1e-9);
    EXPECT_LE(opt[0].actual[0] * opt[0].actual[0] + opt[0].actual[1] * opt[0].actual[1],
              2.0 + 1e-9);
  }
}

TEST(Desirability, RejectsInconsistentGoals) {
  const Model a = exact_model(peak);
  Desire d;
  d.model = &a;
  d.goal = Goal::target;
  d.low = 0;
  d.high = 1;
  d.target = 2;
  EXPECT_THROW(optimise_desirability({d}), core::InputError);
}

}  // namespace
}  // namespace icedrill::surrogate
