#include "icedrill/doe/latin_hypercube.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"

namespace icedrill::doe {

using core::InputError;

LhsMethod parse_lhs_method(const std::string& text, const std::string& where) {
  if (text == "random") return LhsMethod::kRandom;
  if (text == "maximin") return LhsMethod::kMaximin;
  throw InputError("unknown Latin hypercube method \"" + text + "\"", where,
                   "use random or maximin");
}

double min_pairwise_distance(const std::vector<std::vector<double>>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < points.size(); ++a) {
    for (std::size_t b = a + 1; b < points.size(); ++b) {
      double s = 0;
      for (std::size_t f = 0; f < points[a].size(); ++f) {
        const double d = points[a][f] - points[b][f];
        s += d * d;
      }
      best = std::min(best, s);
    }
  }
  return std::sqrt(best);
}

namespace {

// One random Latin hypercube in stratum units: column f of row i lies in stratum perm_f[i],
// i.e. in [s, s + 1).
std::vector<std::vector<double>> random_lhs(std::size_t n, std::size_t k, bool centered,
                                            core::Rng& rng) {
  std::vector<std::vector<double>> x(n, std::vector<double>(k));
  std::vector<std::size_t> perm(n);
  for (std::size_t f = 0; f < k; ++f) {
    std::iota(perm.begin(), perm.end(), 0);
    rng.shuffle(perm);
    for (std::size_t i = 0; i < n; ++i) {
      x[i][f] = static_cast<double>(perm[i]) + (centered ? 0.5 : rng.uniform());
    }
  }
  return x;
}

double sq_dist(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t f = 0; f < a.size(); ++f) {
    const double d = a[f] - b[f];
    s += d * d;
  }
  return s;
}

// Morris & Mitchell (1995): minimising phi_p = sum d^-p over pairs approaches maximin as p
// grows while staying smooth enough for a local search. p = 20 on stratum-unit distances.
// d^-20 = (d^2)^-10, by repeated squaring (std::pow dominates the search otherwise).
double term(double d2) {
  const double x2 = d2 * d2, x4 = x2 * x2, x8 = x4 * x4;
  return 1.0 / (x8 * x2);
}

// Greedy search over column swaps (which keep the Latin property): propose swapping column c
// of rows i and j, keep the swap when phi_p falls. Only pairs involving i or j change.
void maximin_search(std::vector<std::vector<double>>& x, int iterations, core::Rng& rng) {
  const std::size_t n = x.size(), k = x.empty() ? 0 : x[0].size();
  if (n < 3 || k == 0) return;
  for (int it = 0; it < iterations; ++it) {
    const std::size_t i = static_cast<std::size_t>(rng.below(n));
    std::size_t j = static_cast<std::size_t>(rng.below(n - 1));
    if (j >= i) ++j;
    const std::size_t c = static_cast<std::size_t>(rng.below(k));
    double before = 0, after = 0;
    for (std::size_t m = 0; m < n; ++m) {
      if (m == i || m == j) continue;
      before += term(sq_dist(x[i], x[m])) + term(sq_dist(x[j], x[m]));
    }
    std::swap(x[i][c], x[j][c]);
    for (std::size_t m = 0; m < n; ++m) {
      if (m == i || m == j) continue;
      after += term(sq_dist(x[i], x[m])) + term(sq_dist(x[j], x[m]));
    }
    if (!(after < before)) std::swap(x[i][c], x[j][c]);  // undo
  }
}

}  // namespace

Design latin_hypercube(const std::vector<Factor>& factors, const LhsOptions& o) {
  const std::size_t k = factors.size();
  if (k < 1) {
    throw InputError("a Latin hypercube needs at least 1 factor", "design lhs",
                     "list factors in the factors file");
  }
  if (o.runs < 2) {
    throw InputError("--runs must be 2 or more, got " + std::to_string(o.runs),
                     "command line --runs", "give the number of runs (strata per factor)");
  }
  if (o.runs > 1000000) {
    throw InputError("--runs " + std::to_string(o.runs) + " is too many", "command line --runs",
                     "give at most 1000000 runs");
  }
  if (o.iterations < 0) {
    throw InputError(
        "--iterations must be 0 (automatic) or more, got " + std::to_string(o.iterations),
        "command line --iterations", "give a count >= 0");
  }
  const std::size_t n = static_cast<std::size_t>(o.runs);
  std::vector<std::vector<double>> x;
  int iterations = 0;
  if (o.method == LhsMethod::kRandom) {
    // A substream, not Rng(seed): the run order is shuffled with Rng(seed), and the same
    // stream would tie the run order to the first factor's strata.
    core::Rng rng = core::Rng::substream(o.seed, 0);
    x = random_lhs(n, k, o.centered, rng);
  } else {
    // Its own stream, so that "maximin beats random" compares two independent draws.
    core::Rng rng = core::Rng::substream(o.seed, 1);
    x = random_lhs(n, k, o.centered, rng);
    // Automatic budget: ~100 proposals per cell, capped so that one design costs at most
    // ~5e7 distance evaluations.
    const double cells = static_cast<double>(n * k);
    iterations = o.iterations > 0
                     ? o.iterations
                     : static_cast<int>(std::max(1000.0, std::min(100.0 * cells, 5e7 / cells)));
    maximin_search(x, iterations, rng);
  }
  Design d;
  d.kind = "lhs";
  d.factors = factors;
  d.lhs_method = o.method == LhsMethod::kRandom ? "random" : "maximin";
  d.seed = o.seed;
  int order = 1;
  for (auto& row : x) {
    for (auto& v : row) v = -1.0 + 2.0 * v / static_cast<double>(n);  // strata -> coded
    d.runs.push_back({order++, 0, 1, PointType::kLhs, row});
  }
  if (n <= 5000) d.lhs_min_distance = min_pairwise_distance(x);
  d.details = {{"strata", n}, {"centered", o.centered}};
  if (iterations > 0) d.details["iterations"] = iterations;
  return d;
}

}  // namespace icedrill::doe
