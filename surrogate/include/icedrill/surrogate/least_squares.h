// Ordinary least squares by QR for the response-surface fits: rank is checked with a
// column-pivoting (rank-revealing) QR first; a rank-deficient model is an InputError naming
// the aliased terms. The results hold what ANOVA, intervals and diagnostics need, so those
// are views of one fit, never re-fits.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace icedrill::surrogate {

struct LeastSquares {
  Eigen::VectorXd beta;       // p coefficients
  Eigen::MatrixXd xtx_inv;    // (X'X)^-1, p × p (unscaled covariance)
  Eigen::VectorXd fitted;     // n
  Eigen::VectorXd residuals;  // n
  Eigen::VectorXd leverage;   // n, diagonal of the hat matrix
  Eigen::VectorXd effects;    // p, Q'y in column order: effects_j² is the Type I SS of column j
  double sse = 0.0;           // residual sum of squares
  int n = 0, p = 0;
  int df_resid() const { return n - p; }
};

// Relative pivot size below which a column counts as linearly dependent on the others.
// Exact aliasing gives pivots at rounding level (~1e-16); genuine designs have pivots of
// order 1e-3 or more in coded units, so 1e-10 separates the two with a wide margin.
inline constexpr double kRankThreshold = 1e-10;

// Fits y on X. `names` names the columns for the error message. Throws InputError when
// n < p (too few runs) or X is rank deficient (lists each dependent term and what it is
// aliased with).
LeastSquares fit_least_squares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                               const std::vector<std::string>& names, const std::string& where);

}  // namespace icedrill::surrogate
