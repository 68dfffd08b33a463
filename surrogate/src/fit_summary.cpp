#include "icedrill/surrogate/fit_summary.h"

#include <cmath>
#include <optional>

#include "icedrill/core/error.h"

namespace icedrill::surrogate {

FitSummary summarize_orders(const RsmData& data, double alpha) {
  FitSummary s;
  const int k = static_cast<int>(data.factors.size());
  std::optional<ResponseSurfaceFit> prev;
  for (const std::string order : {"mean", "linear", "2fi", "quadratic", "cubic"}) {
    OrderSummary o;
    o.order = order;
    const auto terms = terms_of_order(order, k);
    o.terms = static_cast<int>(terms.size());
    try {
      ResponseSurfaceFit fit(data, terms);
      o.estimable = fit.least_squares().df_resid() > 0;
      if (!o.estimable) o.why_not = "no residual degrees of freedom";
      o.stats = fit.statistics();
      o.lack_of_fit = fit.lack_of_fit();
      if (prev && o.estimable && fit.least_squares().p > prev->least_squares().p) {
        o.seq_ss = prev->least_squares().sse - fit.least_squares().sse;
        o.seq_df = fit.least_squares().p - prev->least_squares().p;
        o.seq_f = (o.seq_ss / o.seq_df) / fit.sigma2();
        o.seq_p = f_upper_tail(o.seq_f, o.seq_df, fit.least_squares().df_resid());
      }
      if (o.estimable) prev.emplace(fit);
    } catch (const core::InputError& e) {
      o.why_not = std::string("aliased: ") + e.what();
    }
    s.orders.push_back(o);
    if (!o.estimable) break;  // higher orders are aliased too
  }
  s.suggested = "mean";
  s.reason = "no order adds significant terms";
  for (const auto& o : s.orders) {
    if (o.estimable && std::isfinite(o.seq_p) && o.seq_p < alpha) {
      s.suggested = o.order;
      s.reason = "highest estimable order whose added terms are significant (sequential p " +
                 std::to_string(o.seq_p) + " < " + std::to_string(alpha) + ")";
    }
  }
  return s;
}

}  // namespace icedrill::surrogate
