// Design-Expert's "fit summary": the polynomial orders mean, linear, 2FI, quadratic, cubic
// fitted in turn, with the sequential F test of each order's added terms, lack of fit and
// summary statistics, and a suggested order (the highest order that is estimable, leaves
// residual df, and whose added terms are significant at 0.05).
#pragma once

#include <string>
#include <vector>

#include "icedrill/surrogate/response_surface.h"

namespace icedrill::surrogate {

struct OrderSummary {
  std::string order;
  bool estimable = false;  // false: aliased or more terms than runs
  std::string why_not;
  int terms = 0;
  double seq_ss = kNaN, seq_df = kNaN, seq_f = kNaN, seq_p = kNaN;  // vs the previous order
  LackOfFit lack_of_fit;
  FitStatistics stats;
};

struct FitSummary {
  std::vector<OrderSummary> orders;
  std::string suggested;
  std::string reason;
};

FitSummary summarize_orders(const RsmData& data, double alpha = 0.05);

}  // namespace icedrill::surrogate
