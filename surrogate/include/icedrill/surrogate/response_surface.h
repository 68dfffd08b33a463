// A fitted response surface: least squares in coded units over a set of terms, with ANOVA
// (Type I and III), lack of fit against pure error, fit statistics following Design-Expert's
// conventions, coefficient tables in coded and actual units and per-run influence
// diagnostics. Like statsmodels' results objects, every table is a view of one fit.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "icedrill/surrogate/coding.h"
#include "icedrill/surrogate/least_squares.h"
#include "icedrill/surrogate/term.h"

namespace icedrill::surrogate {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The data of one response: actual factor settings per run, the response, run labels.
struct RsmData {
  std::vector<FactorCoding> factors;
  Eigen::MatrixXd actual;         // n × k actual settings
  Eigen::VectorXd y;              // n responses
  std::vector<std::string> runs;  // n labels (the data's `run` column or 1..n)
  std::string response = "y";
  std::string source = "<memory>";  // file name, for messages and provenance
  std::vector<std::string> factor_names() const;
};

enum class AnovaType { sequential = 1, partial = 3 };

// One ANOVA row. f and p are NaN where they do not apply (Residual, Cor Total, a lack of fit
// without pure error); `note` then says why.
struct AnovaRow {
  std::string source;
  double ss = 0, df = 0, ms = kNaN, f = kNaN, p = kNaN;
  std::string note;
};

struct LackOfFit {
  int groups = 0;  // distinct factor settings
  double ss_lof = 0, df_lof = 0, ss_pe = 0, df_pe = 0;
  double f = kNaN, p = kNaN;
  bool applicable = false;
  std::string reason;  // why not applicable
};

struct FitStatistics {
  int n = 0, p = 0;  // runs, model terms (intercept and curvature included)
  double df_resid = 0;
  double sse = 0, sst = 0;  // residual and corrected total SS
  double ss_curvature = 0;  // removed from the total by Design-Expert's rule
  double std_dev = 0, mean = 0, cv_percent = 0;
  double r2 = 0, adj_r2 = 0;              // Design-Expert (curvature SS removed from total)
  double r2_plain = 0, adj_r2_plain = 0;  // textbook
  double press = kNaN, pred_r2 = kNaN;
  double adeq_precision = kNaN;
  double neg2_log_lik = 0, aicc = kNaN, bic = 0;  // σ² counted as a parameter
};

struct Coefficient {
  std::string term;
  double estimate = 0, se = kNaN, ci_low = kNaN, ci_high = kNaN, t = kNaN, p = kNaN;
  double vif = kNaN;  // NaN for the intercept
};

struct RunDiagnostic {
  std::string run;
  double actual = 0, fitted = 0, residual = 0, leverage = 0;
  double student_internal = kNaN, student_external = kNaN, cooks_d = kNaN, dffits = kNaN;
};

class Model;

class ResponseSurfaceFit {
 public:
  // Fits; InputError for too few runs or aliased terms.
  ResponseSurfaceFit(RsmData data, std::vector<Term> terms);

  const RsmData& data() const { return data_; }
  const std::vector<Term>& terms() const { return terms_; }
  std::vector<std::string> term_names() const;
  const Eigen::MatrixXd& coded() const { return coded_; }
  const Eigen::MatrixXd& model_matrix() const { return X_; }
  const LeastSquares& least_squares() const { return ls_; }
  double sigma2() const;  // residual mean square (NaN with no residual df)
  bool has_curvature() const;

  // Rows: Model, each term (not the intercept), Curvature if present, Residual, Lack of Fit,
  // Pure Error, Cor Total.
  std::vector<AnovaRow> anova(AnovaType type = AnovaType::partial) const;
  LackOfFit lack_of_fit() const;
  FitStatistics statistics() const;
  std::vector<Coefficient> coefficients(double level = 0.95) const;
  // The equation in actual units: (term name, coefficient), parents of every term included.
  std::vector<std::pair<std::string, double>> actual_coefficients() const;
  std::vector<RunDiagnostic> diagnostics() const;
  // Groups of run indices at identical settings (size ≥ 2 only).
  const std::vector<std::vector<int>>& replicate_groups() const { return groups_; }
  // The Type III (partial) p-value of each term, in term order (NaN for the intercept).
  std::vector<double> term_p_values() const;

  Model model() const;

 private:
  RsmData data_;
  std::vector<Term> terms_;
  Eigen::MatrixXd coded_, X_;
  LeastSquares ls_;
  std::vector<std::vector<int>> groups_;
  int n_distinct_ = 0;
};

// Groups rows with identical coded settings (to 1e-9 in coded units); every row appears in
// exactly one group, groups in order of first appearance.
std::vector<std::vector<int>> group_identical_rows(const Eigen::MatrixXd& coded);

// Expands a coded-unit polynomial into actual units; the result holds every monomial of the
// hierarchical closure of `terms` (curvature is kept as is: it is an indicator).
std::vector<std::pair<Term, double>> to_actual_units(const std::vector<Term>& terms,
                                                     const Eigen::VectorXd& coded_beta,
                                                     const std::vector<FactorCoding>& coding);

// Distribution helpers (GSL) shared by the fit, reduction and prediction.
double f_upper_tail(double f, double df1, double df2);
double t_two_sided_p(double t, double df);
double t_quantile(double prob, double df);

}  // namespace icedrill::surrogate
