#include "icedrill/surrogate/uq/exceedance.h"

#include <cmath>

#include <gsl/gsl_cdf.h>

#include "icedrill/core/error.h"

namespace icedrill::surrogate::uq {

double student_t_cdf(double x, double df) {
  if (std::isinf(df)) return gsl_cdf_ugaussian_P(x);
  return gsl_cdf_tdist_P(x, df);
}

double student_t_quantile(double p, double df) {
  if (std::isinf(df)) return gsl_cdf_ugaussian_Pinv(p);
  return gsl_cdf_tdist_Pinv(p, df);
}

PredictiveDistribution PredictiveDistribution::from_regression(double mean, double se_fit,
                                                               double sigma, double df) {
  if (!std::isfinite(mean) || !(se_fit >= 0) || !(sigma >= 0) || !(df > 0)) {
    throw core::InputError("prediction (mean " + std::to_string(mean) + ", se_fit " +
                               std::to_string(se_fit) + ", sigma " + std::to_string(sigma) +
                               ", df " + std::to_string(df) + ") is not a usable distribution",
                           "predictive distribution",
                           "the model needs a finite mean, non-negative errors and df > 0");
  }
  const double scale = std::sqrt(sigma * sigma + se_fit * se_fit);
  if (!(scale > 0)) {
    throw core::InputError("the model has zero residual error (sigma 0, se_fit 0)",
                           "predictive distribution",
                           "an exact fit has no error model; exceedance is undefined for it");
  }
  return {mean, scale, df};
}

double PredictiveDistribution::cdf(double value) const {
  return student_t_cdf((value - mean) / scale, df);
}

double PredictiveDistribution::quantile(double p) const {
  return mean + scale * student_t_quantile(p, df);
}

BoundSide parse_bound_side(const std::string& text, const std::string& where) {
  if (text == "two-sided") return BoundSide::kTwoSided;
  if (text == "one-sided") return BoundSide::kOneSided;
  throw core::InputError("unknown bound '" + text + "'", where, "use two-sided or one-sided");
}

std::string to_string(BoundSide side) {
  return side == BoundSide::kTwoSided ? "two-sided" : "one-sided";
}

double upper_prediction_bound(const PredictiveDistribution& pd, double level, BoundSide side) {
  if (!(level > 0.0 && level < 1.0)) {
    throw core::InputError("confidence level " + std::to_string(level) + " is outside (0, 1)",
                           "prediction bound", "give a level such as 0.95");
  }
  return pd.quantile(side == BoundSide::kTwoSided ? 0.5 * (1.0 + level) : level);
}

double exceedance_probability(const PredictiveDistribution& pd, double threshold) {
  // Upper tail computed directly (not 1 − cdf) so that small probabilities keep their digits.
  const double z = (threshold - pd.mean) / pd.scale;
  if (std::isinf(pd.df)) return gsl_cdf_ugaussian_Q(z);
  return gsl_cdf_tdist_Q(z, pd.df);
}

core::Json PhaseMargin::to_json() const {
  return {{"threshold", threshold},
          {"upper_bound", upper_bound},
          {"margin", margin},
          {"exceedance_probability", exceedance},
          {"survival_probability", 1.0 - exceedance},
          {"level", level},
          {"bound", to_string(side)},
          {"safe", safe()}};
}

PhaseMargin phase_margin(const PredictiveDistribution& pd, double threshold, double level,
                         BoundSide side) {
  PhaseMargin m;
  m.threshold = threshold;
  m.level = level;
  m.side = side;
  m.upper_bound = upper_prediction_bound(pd, level, side);
  m.margin = threshold - m.upper_bound;
  m.exceedance = exceedance_probability(pd, threshold);
  return m;
}

}  // namespace icedrill::surrogate::uq
