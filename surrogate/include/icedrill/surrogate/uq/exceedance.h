// The phase-change margin and the exceedance probability of a predicted temperature under the
// surrogate's own error model: a new observation at x is mean + scale · t_df with
// scale = sqrt(σ² + se_fit²) (the usual regression prediction distribution). Both numbers are
// conditional on that error model being right; they say nothing about model-form error.
#pragma once

#include <limits>
#include <string>

#include "icedrill/core/json_io.h"

namespace icedrill::surrogate::uq {

// Student-t CDF and quantile; df = +infinity gives the standard normal.
double student_t_cdf(double x, double df);
double student_t_quantile(double p, double df);

// A location-scale Student-t: value = mean + scale · T_df.
struct PredictiveDistribution {
  double mean = 0;
  double scale = 0;  // > 0
  double df = std::numeric_limits<double>::infinity();

  // From a regression prediction: se_fit of the mean, residual sigma and its df.
  static PredictiveDistribution from_regression(double mean, double se_fit, double sigma,
                                                double df);
  double cdf(double value) const;
  double quantile(double p) const;
};

enum class BoundSide {
  kTwoSided,  // upper end of the two-sided interval at `level`: quantile (1 + level) / 2
  kOneSided,  // one-sided upper bound at `level`: quantile level
};

BoundSide parse_bound_side(const std::string& text, const std::string& where);
std::string to_string(BoundSide side);

// Upper prediction bound at `level` in (0, 1).
double upper_prediction_bound(const PredictiveDistribution& pd, double level, BoundSide side);

// P(value > threshold) under pd.
double exceedance_probability(const PredictiveDistribution& pd, double threshold);

struct PhaseMargin {
  double threshold = 0;    // same unit as the prediction
  double upper_bound = 0;  // upper prediction bound
  double margin = 0;       // threshold − upper_bound: positive means the bound stays below
  double exceedance = 0;   // P(T > threshold)
  double level = 0.95;
  BoundSide side = BoundSide::kTwoSided;
  bool safe() const { return margin > 0.0; }
  core::Json to_json() const;
};

PhaseMargin phase_margin(const PredictiveDistribution& pd, double threshold, double level,
                         BoundSide side);

}  // namespace icedrill::surrogate::uq
