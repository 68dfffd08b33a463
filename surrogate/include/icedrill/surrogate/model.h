// A response-surface model ready to predict: terms, coded coefficients, their covariance,
// residual variance and degrees of freedom, factor coding and design region. Built from a
// fit or loaded from a model file (docs/model.md); prediction needs nothing else, so other
// modules (margins, exceedance, mission) call this API with actual factor values.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "icedrill/core/json_io.h"
#include "icedrill/surrogate/coding.h"
#include "icedrill/surrogate/term.h"

namespace icedrill::surrogate {

enum class IntervalSides { two_sided, upper, lower };

// Parses "two-sided", "upper", "lower"; InputError otherwise.
IntervalSides parse_sides(std::string_view text, const std::string& where);
std::string sides_name(IntervalSides s);

// Where the model was fitted, in coded units: a box (per-factor min/max over the runs) and a
// ball (largest distance of a run from the centre), which for a CCD is the sphere through
// its axial points. A point outside either is an extrapolation.
struct DesignRegion {
  std::vector<double> coded_min, coded_max;
  double coded_radius = 0.0;
};

struct Prediction {
  double mean = 0.0;
  double se_fit = 0.0;  // standard error of the mean response at the point
  double sigma = 0.0;   // residual standard deviation of the model
  double df = 0.0;      // residual degrees of freedom
  double level = 0.95;
  IntervalSides sides = IntervalSides::two_sided;
  // Confidence (mean) and prediction (new observation) intervals; a one-sided upper interval
  // has low = -inf, a lower one has high = +inf.
  double ci_low = 0, ci_high = 0, pi_low = 0, pi_high = 0;
  bool outside_region = false;
  std::string outside_reason;
};

class Model {
 public:
  std::string response;
  std::vector<FactorCoding> factors;
  std::vector<Term> terms;
  Eigen::VectorXd coefficients;  // coded units, in term order
  Eigen::MatrixXd covariance;    // σ² (X'X)^-1 of the coded coefficients
  double sigma2 = 0.0;
  double df_resid = 0.0;
  DesignRegion region;
  core::Json provenance = core::Json::object();  // data file, its hash, icedrill version, ...
  core::Json summary = core::Json::object();     // fit statistics, for people reading the file
  // Per-run fit data (run, actual, fitted, residual, leverage, student_external), so that
  // predicted-vs-actual and residual plots can be drawn from the model file alone.
  core::Json runs = core::Json::array();

  std::vector<std::string> factor_names() const;
  std::vector<std::string> term_names() const;

  // Mean response at actual factor values (k values, in factor order).
  double mean(const double* actual) const;
  // Mean, se_fit, intervals at `level` and the design-region flag.
  Prediction predict(const std::vector<double>& actual, double level = 0.95,
                     IntervalSides sides = IntervalSides::two_sided) const;
  // Many points (rows of actual values): mean and, if asked, se_fit. No allocation per point.
  void predict_batch(const Eigen::MatrixXd& actual, Eigen::VectorXd& mean,
                     Eigen::VectorXd* se_fit = nullptr) const;
  // True if the actual point is outside the design region; `why` says which limit.
  bool outside_region(const double* actual, std::string* why = nullptr) const;

  // Orders named values into factor order. InputError for a missing or unknown factor.
  std::vector<double> point_from(const std::vector<std::pair<std::string, double>>& named,
                                 const std::string& where) const;
  // Parses "Kp=40,Cp=700,Kg=20,Cg=500"; InputError for a missing factor or a non-number.
  std::vector<double> parse_point(std::string_view text, const std::string& where) const;

  core::Json to_json() const;
  // InputError for a wrong schema_version or a malformed file (names the field).
  static Model from_json(const core::Json& doc, const std::string& source);
  static Model load(const std::string& path);

 private:
  void term_row(const double* coded, double* out) const;
};

}  // namespace icedrill::surrogate
