#include "icedrill/doe/augment.h"

#include <algorithm>
#include <cmath>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"
#include "icedrill/doe/factorial.h"
#include "icedrill/doe/fractional.h"

namespace icedrill::doe {

using core::InputError;

namespace {

// Coded values read back from a file carry 12 significant digits.
constexpr double kLevelTol = 1e-9;

bool is_two_level(const std::vector<double>& x) {
  return std::all_of(x.begin(), x.end(),
                     [](double v) { return std::abs(std::abs(v) - 1.0) < kLevelTol; });
}

std::vector<std::vector<double>> factorial_points(const Design& d) {
  std::vector<std::vector<double>> pts;
  for (const auto& r : d.runs) {
    if (r.type == PointType::kFactorial) pts.push_back(r.coded);
  }
  return pts;
}

void require_two_level_factorial(const Design& d, const std::string& action) {
  const auto pts = factorial_points(d);
  if (pts.empty()) {
    throw InputError("the design has no factorial runs", "design file (" + action + ")",
                     "augment a factorial or fractional factorial design");
  }
  for (const auto& p : pts) {
    if (!is_two_level(p)) {
      throw InputError("the design's factorial runs are not all at coded -1/+1",
                       "design file (" + action + ")",
                       "augment a two-level (fractional) factorial with its factors file");
    }
  }
}

// Appends runs: std_order after the last, block new or last, run order after the existing
// runs (shuffled among themselves when randomising).
Design append(const Design& d, std::vector<Run> added, const AugmentOptions& o) {
  Design out = d;
  int max_std = 0, max_run = 0, max_block = 1;
  for (const auto& r : d.runs) {
    max_std = std::max(max_std, r.std_order);
    max_run = std::max(max_run, r.run_order);
    max_block = std::max(max_block, r.block);
  }
  std::vector<int> orders(added.size());
  for (std::size_t i = 0; i < added.size(); ++i) orders[i] = max_run + static_cast<int>(i) + 1;
  if (o.randomize) {
    core::Rng rng(o.seed);
    rng.shuffle(orders);
  }
  for (std::size_t i = 0; i < added.size(); ++i) {
    added[i].std_order = max_std + static_cast<int>(i) + 1;
    added[i].run_order = orders[i];
    added[i].block = o.new_block ? max_block + 1 : max_block;
    out.runs.push_back(added[i]);
  }
  if (o.randomize) {
    out.randomized = true;
    out.seed = o.seed;
  }
  return out;
}

}  // namespace

void infer_kind(Design& d) {
  const bool axial = d.count(PointType::kAxial) > 0, edge = d.count(PointType::kEdge) > 0,
             lhs = d.count(PointType::kLhs) > 0;
  d.alias.reset();
  d.alpha.reset();
  d.alpha_rule.clear();
  d.ccd_type.clear();
  if (axial) {
    d.kind = "ccd";
    double a = 0, c = 0;
    for (const auto& r : d.runs) {
      for (double v : r.coded) {
        if (r.type == PointType::kAxial) a = std::max(a, std::abs(v));
        if (r.type == PointType::kFactorial) c = std::max(c, std::abs(v));
      }
    }
    if (c > 0) {
      d.alpha = tidy(a / c);
      d.alpha_rule = "value";
      d.ccd_type = std::abs(a / c - 1) < kLevelTol ? "face"
                   : std::abs(c - 1) < kLevelTol   ? "circumscribed"
                   : std::abs(a - 1) < kLevelTol   ? "inscribed"
                                                   : "circumscribed";
    }
    return;
  }
  if (edge) {
    d.kind = "bbd";
    return;
  }
  if (lhs) {
    d.kind = "lhs";
    return;
  }
  const auto pts = factorial_points(d);
  bool two_level = !pts.empty() && d.factors.size() <= 20;
  for (const auto& p : pts) two_level = two_level && is_two_level(p);
  d.kind = "factorial";
  if (two_level) {
    auto a = alias_structure_of_points(pts, d.factors.size());
    if (!a.defining_relation.empty()) {
      d.kind = "fractional";
      d.alias = a;
    }
  }
}

Design add_center_points(const Design& d, int n, const AugmentOptions& o) {
  check_count(n, "--add-center", 1);
  std::vector<Run> added(static_cast<std::size_t>(n));
  for (auto& r : added) {
    r.type = PointType::kCenter;
    r.coded.assign(d.factors.size(), 0.0);
  }
  Design out = append(d, std::move(added), o);
  const auto keep_alpha = d.alpha;
  const auto keep_rule = d.alpha_rule;
  infer_kind(out);
  if (keep_alpha && out.kind == "ccd") {
    out.alpha = keep_alpha;
    out.alpha_rule = keep_rule;
  }
  return out;
}

Design add_star(const Design& d, const StarOptions& s, const AugmentOptions& o) {
  const std::size_t k = d.factors.size();
  if (k < 2) {
    throw InputError("a star needs at least 2 factors, the factors file has " + std::to_string(k),
                     "design augment --add-star", "add factors to the factors file");
  }
  if (d.count(PointType::kAxial) > 0) {
    throw InputError("the design already has axial runs", "design file (--add-star)",
                     "add the star to a factorial design only once");
  }
  check_count(s.center, "--center", 0);
  check_count(s.axial_replicates, "--axial-replicates", 1);
  require_two_level_factorial(d, "--add-star");
  const auto pts = factorial_points(d);
  if (k <= 20) {
    const auto a = alias_structure_of_points(pts, k);
    if (a.resolution > 0 && a.resolution < 5) {
      throw InputError(
          "the factorial runs form a resolution " + std::to_string(a.resolution) +
              " fraction, which aliases two-factor interactions of the quadratic model",
          "design file (--add-star)",
          "fold it over first (--foldover) or start from a resolution V fraction");
    }
  }
  CcdCounts c;
  c.k = static_cast<int>(k);
  c.cube = static_cast<int>(pts.size());
  c.axial_replicates = s.axial_replicates;
  c.center_cube = static_cast<int>(d.count(PointType::kCenter));
  c.center_star = s.center;
  const double alpha = ccd_alpha(s.alpha, c);
  std::vector<Run> added;
  for (int rep = 0; rep < s.axial_replicates; ++rep) {
    for (std::size_t f = 0; f < k; ++f) {
      for (double sign : {-1.0, 1.0}) {
        Run r;
        r.type = PointType::kAxial;
        r.coded.assign(k, 0.0);
        r.coded[f] = sign * alpha;
        added.push_back(r);
      }
    }
  }
  for (int i = 0; i < s.center; ++i) {
    Run r;
    r.type = PointType::kCenter;
    r.coded.assign(k, 0.0);
    added.push_back(r);
  }
  Design out = append(d, std::move(added), o);
  out.kind = "ccd";
  out.alias.reset();
  out.alpha = alpha;
  out.alpha_rule = to_string(s.alpha.rule);
  out.ccd_type = std::abs(alpha - 1) < 1e-12 ? "face" : "circumscribed";
  out.details = {{"cube_runs", c.cube},
                 {"center_cube", c.center_cube},
                 {"center_star", c.center_star},
                 {"axial_replicates", c.axial_replicates}};
  return out;
}

Design fold_over(const Design& d, std::optional<std::size_t> factor, const AugmentOptions& o) {
  require_two_level_factorial(d, "--foldover");
  if (factor && *factor >= d.factors.size()) {
    throw InputError("fold-over factor index out of range", "design augment --foldover",
                     "name a factor of the factors file");
  }
  const auto pts = factorial_points(d);
  if (d.factors.size() <= 20) {
    // A fold-over only helps if it flips the sign of some defining word; otherwise it
    // repeats the same fraction (e.g. all signs switched in a resolution IV design).
    const auto a = alias_structure_of_points(pts, d.factors.size());
    bool flips = a.defining_relation.empty();
    for (const auto& w : a.defining_relation) {
      const std::string letters = w[0] == '-' ? w.substr(1) : w;
      const bool odd = letters.size() % 2 == 1;
      const bool has = factor && letters.find(factor_letter(*factor)) != std::string::npos;
      flips = flips || (factor ? has : odd);
    }
    if (!flips) {
      throw InputError(
          "this fold-over repeats the same runs: no word of the defining relation changes sign",
          "design augment --foldover",
          factor ? "fold over on a factor that appears in the defining relation"
                 : "fold over on one factor instead (--foldover-factor NAME)");
    }
  }
  std::vector<Run> added;
  for (const auto& r : d.runs) {
    if (r.type != PointType::kFactorial) continue;
    Run n;
    n.type = PointType::kFactorial;
    n.coded = r.coded;
    for (std::size_t f = 0; f < n.coded.size(); ++f) {
      if (!factor || *factor == f) n.coded[f] = -n.coded[f];
    }
    added.push_back(n);
  }
  Design out = append(d, std::move(added), o);
  infer_kind(out);
  if (out.kind == "factorial" && d.factors.size() <= 20) {
    out.alias = alias_structure_of_points(factorial_points(out), d.factors.size());
  }
  return out;
}

}  // namespace icedrill::doe
