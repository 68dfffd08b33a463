// Model reduction: backward elimination, forward selection and stepwise selection, by the
// terms' Type III p-values (alpha_out / alpha_in) or by AICc or BIC, optionally keeping the
// model hierarchical and always keeping forced terms. Each step is recorded for the report.
#pragma once

#include <string>
#include <vector>

#include "icedrill/surrogate/response_surface.h"
#include "icedrill/surrogate/term.h"

namespace icedrill::surrogate {

enum class ReductionMethod { none, backward, forward, stepwise };
enum class ReductionCriterion { p_value, aicc, bic };

ReductionMethod parse_reduction_method(const std::string& s, const std::string& where);
ReductionCriterion parse_reduction_criterion(const std::string& s, const std::string& where);

struct ReductionOptions {
  ReductionMethod method = ReductionMethod::none;
  ReductionCriterion criterion = ReductionCriterion::p_value;
  double alpha_out = 0.10;  // a term with p > alpha_out may leave
  double alpha_in = 0.10;   // a term with p < alpha_in may enter
  // Keep every parent of a kept term (Kp stays while Kp^2 or Kp:Cp is in the model).
  bool hierarchy = false;
  std::vector<Term> forced;  // never removed, always in
};

struct ReductionStep {
  std::string action;  // "remove" or "add"
  std::string term;
  double value = 0;  // the term's p-value, or the criterion after the step
};

struct ReductionResult {
  std::vector<Term> terms;  // the reduced model, in the full model's order
  std::vector<ReductionStep> steps;
};

// `full` is the starting (backward) or largest (forward) model; InputError if the options
// are inconsistent (alpha outside (0,1), stepwise with alpha_in > alpha_out, which can cycle).
ReductionResult reduce_model(const RsmData& data, const std::vector<Term>& full,
                             const ReductionOptions& options);

}  // namespace icedrill::surrogate
