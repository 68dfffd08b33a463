#include "icedrill/surrogate/reduction.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "icedrill/core/error.h"

namespace icedrill::surrogate {
namespace {

bool in(const std::vector<Term>& v, const Term& t) {
  return std::find(v.begin(), v.end(), t) != v.end();
}

// Keeps the full model's order so that Type I tables and names stay stable.
std::vector<Term> ordered(const std::vector<Term>& full, const std::vector<Term>& set) {
  std::vector<Term> out;
  for (const auto& t : full)
    if (in(set, t)) out.push_back(t);
  return out;
}

std::optional<ResponseSurfaceFit> try_fit(const RsmData& d, const std::vector<Term>& terms) {
  try {
    return ResponseSurfaceFit(d, terms);
  } catch (const core::InputError&) {
    return std::nullopt;  // aliased or too many terms: not a candidate
  }
}

double criterion_value(const ResponseSurfaceFit& f, ReductionCriterion c) {
  const auto s = f.statistics();
  const double v = c == ReductionCriterion::aicc ? s.aicc : s.bic;
  return std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
}

bool removable(const Term& t, const std::vector<Term>& model, const ReductionOptions& o) {
  if (t.is_intercept() || in(o.forced, t)) return false;
  if (o.hierarchy) {
    for (const auto& u : model)
      if (!(u == t) && u.contains(t)) return false;
  }
  return true;
}

bool addable(const Term& t, const std::vector<Term>& model, const std::vector<Term>& full,
             const ReductionOptions& o) {
  if (in(model, t)) return false;
  if (o.hierarchy) {
    for (const auto& u : full)
      if (!(u == t) && t.contains(u) && !in(model, u)) return false;
  }
  return true;
}

// One backward step; true if a term left.
bool backward_step(const RsmData& d, const std::vector<Term>& full, std::vector<Term>& model,
                   const ReductionOptions& o, ReductionResult& r) {
  const auto names = d.factor_names();
  if (o.criterion == ReductionCriterion::p_value) {
    ResponseSurfaceFit f(d, model);
    const auto p = f.term_p_values();
    int worst = -1;
    for (std::size_t j = 0; j < model.size(); ++j) {
      if (!removable(model[j], model, o) || !std::isfinite(p[j])) continue;
      if (worst < 0 || p[j] > p[worst]) worst = static_cast<int>(j);
    }
    if (worst < 0 || p[worst] <= o.alpha_out) return false;
    r.steps.push_back({"remove", model[worst].name(names), p[worst]});
    model.erase(model.begin() + worst);
    return true;
  }
  const double current = criterion_value(ResponseSurfaceFit(d, model), o.criterion);
  double best = current;
  int which = -1;
  for (std::size_t j = 0; j < model.size(); ++j) {
    if (!removable(model[j], model, o)) continue;
    auto m = model;
    m.erase(m.begin() + static_cast<long>(j));
    if (auto f = try_fit(d, m)) {
      const double v = criterion_value(*f, o.criterion);
      if (v < best) best = v, which = static_cast<int>(j);
    }
  }
  if (which < 0) return false;
  r.steps.push_back({"remove", model[which].name(names), best});
  model.erase(model.begin() + which);
  model = ordered(full, model);
  return true;
}

bool forward_step(const RsmData& d, const std::vector<Term>& full, std::vector<Term>& model,
                  const ReductionOptions& o, ReductionResult& r) {
  const auto names = d.factor_names();
  double best = o.criterion == ReductionCriterion::p_value
                    ? o.alpha_in
                    : criterion_value(ResponseSurfaceFit(d, model), o.criterion);
  std::optional<Term> pick;
  for (const auto& t : full) {
    if (!addable(t, model, full, o)) continue;
    auto m = model;
    m.push_back(t);
    m = ordered(full, m);
    auto f = try_fit(d, m);
    if (!f || f->least_squares().df_resid() <= 0) continue;
    double v;
    if (o.criterion == ReductionCriterion::p_value) {
      const auto p = f->term_p_values();
      const auto pos = std::find(m.begin(), m.end(), t) - m.begin();
      v = p[pos];
    } else {
      v = criterion_value(*f, o.criterion);
    }
    if (std::isfinite(v) && v < best) best = v, pick = t;
  }
  if (!pick) return false;
  r.steps.push_back({"add", pick->name(names), best});
  model.push_back(*pick);
  model = ordered(full, model);
  return true;
}

}  // namespace

ReductionMethod parse_reduction_method(const std::string& s, const std::string& where) {
  if (s == "none") return ReductionMethod::none;
  if (s == "backward") return ReductionMethod::backward;
  if (s == "forward") return ReductionMethod::forward;
  if (s == "stepwise") return ReductionMethod::stepwise;
  throw core::InputError("unknown reduction '" + s + "'", where,
                         "use none, backward, forward or stepwise");
}

ReductionCriterion parse_reduction_criterion(const std::string& s, const std::string& where) {
  if (s == "p") return ReductionCriterion::p_value;
  if (s == "aicc") return ReductionCriterion::aicc;
  if (s == "bic") return ReductionCriterion::bic;
  throw core::InputError("unknown criterion '" + s + "'", where, "use p, aicc or bic");
}

ReductionResult reduce_model(const RsmData& d, const std::vector<Term>& full_in,
                             const ReductionOptions& o) {
  for (double a : {o.alpha_in, o.alpha_out}) {
    if (!(a > 0 && a < 1)) {
      throw core::InputError("alpha " + std::to_string(a) + " is outside (0, 1)",
                             "--alpha-in/--alpha-out", "give e.g. 0.1");
    }
  }
  if (o.method == ReductionMethod::stepwise && o.criterion == ReductionCriterion::p_value &&
      o.alpha_in > o.alpha_out) {
    throw core::InputError("stepwise selection with alpha_in > alpha_out can cycle",
                           "--alpha-in/--alpha-out", "make alpha_in <= alpha_out");
  }
  std::vector<Term> full = full_in;
  for (const auto& t : o.forced)
    if (!in(full, t)) full.push_back(t);
  ReductionResult r;
  if (o.method == ReductionMethod::none) {
    r.terms = full;
    return r;
  }
  std::vector<Term> model;
  if (o.method == ReductionMethod::backward) {
    model = full;
    (void)ResponseSurfaceFit(d, model);  // the full model must be estimable
    while (backward_step(d, full, model, o, r)) {
    }
  } else {
    for (const auto& t : full)
      if (t.is_intercept() || in(o.forced, t)) model.push_back(t);
    if (o.hierarchy) model = ordered(full, hierarchical_closure(model));
    const std::size_t limit = 4 * full.size() + 8;  // stepwise can revisit terms; bound it
    for (std::size_t it = 0; it < limit; ++it) {
      if (!forward_step(d, full, model, o, r)) break;
      if (o.method == ReductionMethod::stepwise) {
        while (backward_step(d, full, model, o, r)) {
        }
      }
    }
  }
  r.terms = ordered(full, model);
  return r;
}

}  // namespace icedrill::surrogate
