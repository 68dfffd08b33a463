#include "icedrill/surrogate/desirability.h"

#include <algorithm>
#include <cmath>

#include <gsl/gsl_multimin.h>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"

namespace icedrill::surrogate {
namespace {

struct Problem {
  const std::vector<Desire>* desires;
  const Model* first;
  bool spherical;
  mutable std::vector<double> actual;
};

// Distance outside the region (coded units); 0 inside.
double outside(const Problem& pr, const double* coded) {
  const auto& reg = pr.first->region;
  double out = 0, r2 = 0;
  for (std::size_t j = 0; j < pr.first->factors.size(); ++j) {
    const double lo = j < reg.coded_min.size() ? reg.coded_min[j] : -1.0;
    const double hi = j < reg.coded_max.size() ? reg.coded_max[j] : 1.0;
    out += std::max(0.0, lo - coded[j]) + std::max(0.0, coded[j] - hi);
    r2 += coded[j] * coded[j];
  }
  if (pr.spherical && reg.coded_radius > 0) out += std::max(0.0, std::sqrt(r2) - reg.coded_radius);
  return out;
}

double overall(const Problem& pr, const double* coded, std::vector<double>* ys,
               std::vector<double>* ds) {
  for (std::size_t j = 0; j < pr.first->factors.size(); ++j)
    pr.actual[j] = pr.first->factors[j].to_actual(coded[j]);
  double log_sum = 0, weight = 0;
  bool zero = false;
  for (const auto& d : *pr.desires) {
    const double y = d.model->mean(pr.actual.data());
    const double di = desirability(d, y);
    if (ys) ys->push_back(y);
    if (ds) ds->push_back(di);
    if (di <= 0)
      zero = true;
    else
      log_sum += d.importance * std::log(di);
    weight += d.importance;
  }
  return zero ? 0.0 : std::exp(log_sum / weight);
}

double objective(const gsl_vector* v, void* params) {
  const auto& pr = *static_cast<const Problem*>(params);
  const double* c = gsl_vector_const_ptr(v, 0);
  const double out = outside(pr, c);
  // Outside the region: worse than any inside point, and worse the farther out.
  if (out > 0) return 1.0 + out;
  return -overall(pr, c, nullptr, nullptr);
}

}  // namespace

double desirability(const Desire& d, double y) {
  switch (d.goal) {
    case Goal::minimize:
      if (y <= d.low) return 1.0;
      if (y >= d.high) return 0.0;
      return std::pow((d.high - y) / (d.high - d.low), d.weight_high);
    case Goal::maximize:
      if (y >= d.high) return 1.0;
      if (y <= d.low) return 0.0;
      return std::pow((y - d.low) / (d.high - d.low), d.weight_low);
    case Goal::target:
      if (y < d.low || y > d.high) return 0.0;
      if (y <= d.target) return std::pow((y - d.low) / (d.target - d.low), d.weight_low);
      return std::pow((d.high - y) / (d.high - d.target), d.weight_high);
    case Goal::in_range:
      return (y >= d.low && y <= d.high) ? 1.0 : 0.0;
  }
  return 0.0;
}

std::vector<Optimum> optimise_desirability(const std::vector<Desire>& desires,
                                           const OptimiseOptions& o) {
  if (desires.empty() || !desires[0].model) {
    throw core::InputError("no responses to optimise", "desirability", "give at least one goal");
  }
  const Model& first = *desires[0].model;
  for (std::size_t i = 0; i < desires.size(); ++i) {
    const auto& d = desires[i];
    const std::string w = "desirability goal " + std::to_string(i + 1);
    if (!d.model || d.model->factor_names() != first.factor_names()) {
      throw core::InputError("the models have different factors", w,
                             "optimise models fitted over the same factors");
    }
    if (!(d.high > d.low) || (d.goal == Goal::target && !(d.target > d.low && d.target < d.high))) {
      throw core::InputError("limits must satisfy low < (target <) high", w, "fix the limits");
    }
    if (d.importance < 1 || d.importance > 5) {
      throw core::InputError("importance " + std::to_string(d.importance) + " outside 1..5", w,
                             "give 1 to 5");
    }
  }
  const std::size_t k = first.factors.size();
  Problem pr{&desires, &first, o.spherical, std::vector<double>(k)};
  gsl_multimin_function fn{objective, k, &pr};
  core::Rng rng(o.seed);
  std::vector<Optimum> found;
  gsl_vector* x = gsl_vector_alloc(k);
  gsl_vector* step = gsl_vector_alloc(k);
  gsl_multimin_fminimizer* s = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, k);
  for (int start = 0; start < o.starts; ++start) {
    // Start inside the region: the centre first, then uniform points of the box shrunk
    // towards the centre until they are inside the ball too.
    for (std::size_t j = 0; j < k; ++j) {
      const double lo = j < first.region.coded_min.size() ? first.region.coded_min[j] : -1.0;
      const double hi = j < first.region.coded_max.size() ? first.region.coded_max[j] : 1.0;
      gsl_vector_set(x, j, start == 0 ? 0.5 * (lo + hi) : rng.uniform(lo, hi));
      gsl_vector_set(step, j, 0.1 * (hi - lo));
    }
    while (outside(pr, gsl_vector_const_ptr(x, 0)) > 0) gsl_vector_scale(x, 0.9);
    gsl_multimin_fminimizer_set(s, &fn, x, step);
    for (int it = 0; it < o.max_iterations; ++it) {
      if (gsl_multimin_fminimizer_iterate(s)) break;
      if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s), o.size_tolerance) == GSL_SUCCESS)
        break;
    }
    const double* c = gsl_vector_const_ptr(s->x, 0);
    if (outside(pr, c) > 0) continue;
    Optimum opt;
    opt.desirability = overall(pr, c, &opt.responses, &opt.individual);
    opt.actual = pr.actual;
    // Keep distinct optima only (1e-4 coded units apart).
    bool dup = false;
    for (auto& f : found) {
      double dist = 0;
      for (std::size_t j = 0; j < k; ++j) {
        const double a = first.factors[j].to_coded(f.actual[j]);
        const double b = first.factors[j].to_coded(opt.actual[j]);
        dist = std::max(dist, std::abs(a - b));
      }
      if (dist < 1e-4) {
        dup = true;
        if (opt.desirability > f.desirability) f = opt;
      }
    }
    if (!dup) found.push_back(opt);
  }
  gsl_multimin_fminimizer_free(s);
  gsl_vector_free(step);
  gsl_vector_free(x);
  std::sort(found.begin(), found.end(),
            [](const Optimum& a, const Optimum& b) { return a.desirability > b.desirability; });
  return found;
}

}  // namespace icedrill::surrogate
