#include "icedrill/surrogate/least_squares.h"

#include <cmath>
#include <cstdio>

#include "icedrill/core/error.h"

namespace icedrill::surrogate {
namespace {

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

LeastSquares fit_least_squares(const Eigen::MatrixXd& X, const Eigen::VectorXd& y,
                               const std::vector<std::string>& names, const std::string& where) {
  const int n = static_cast<int>(X.rows()), p = static_cast<int>(X.cols());
  if (n < p) {
    throw core::InputError("the model has " + std::to_string(p) + " terms but the data has only " +
                               std::to_string(n) + " runs",
                           where, "use a smaller model (--model linear or a formula) or more runs");
  }
  // Rank check with scaled columns, so that the threshold does not depend on units.
  Eigen::VectorXd scale = X.colwise().norm().transpose();
  for (int j = 0; j < p; ++j) {
    if (scale(j) == 0.0) {
      throw core::InputError("model term '" + names[j] + "' is zero at every run", where,
                             "drop the term (the design does not estimate it)");
    }
  }
  Eigen::MatrixXd Xs = X * scale.cwiseInverse().asDiagonal();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> cqr(Xs);
  cqr.setThreshold(kRankThreshold);
  const int rank = static_cast<int>(cqr.rank());
  if (rank < p) {
    // Columns beyond the rank in pivot order are linear combinations of the first `rank`.
    const auto& perm = cqr.colsPermutation().indices();
    Eigen::MatrixXd R =
        cqr.matrixR().topLeftCorner(rank, p).template triangularView<Eigen::Upper>();
    Eigen::MatrixXd R11 = R.leftCols(rank);
    std::string msg;
    for (int c = rank; c < p; ++c) {
      Eigen::VectorXd coef = R11.triangularView<Eigen::Upper>().solve(R.col(c).head(rank).eval());
      std::string combo;
      for (int i = 0; i < rank; ++i) {
        // coef is in scaled units; convert to the original columns' units.
        const double a = coef(i) * scale(perm(c)) / scale(perm(i));
        if (std::abs(coef(i)) < 1e-8) continue;
        std::string sign = combo.empty() ? (a < 0 ? "-" : "") : (a < 0 ? " - " : " + ");
        combo += sign + fmt(std::abs(a)) + "*" + names[perm(i)];
      }
      if (!msg.empty()) msg += "; ";
      msg += names[perm(c)] + " = " + (combo.empty() ? "0" : combo);
    }
    throw core::InputError("singular design: the model's terms are aliased (" + msg + ")", where,
                           "drop an aliased term from --model or add runs that separate them");
  }
  // Full rank: an unpivoted QR keeps the column order, so Q'y gives the sequential (Type I)
  // sums of squares in the order the terms were given.
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(X);
  LeastSquares r;
  r.n = n;
  r.p = p;
  Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, p);
  Eigen::MatrixXd R = qr.matrixQR().topLeftCorner(p, p).template triangularView<Eigen::Upper>();
  r.effects = Q.transpose() * y;
  r.beta = R.triangularView<Eigen::Upper>().solve(r.effects);
  Eigen::MatrixXd Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::MatrixXd::Identity(p, p));
  r.xtx_inv = Rinv * Rinv.transpose();
  r.fitted = X * r.beta;
  r.residuals = y - r.fitted;
  r.sse = r.residuals.squaredNorm();
  r.leverage = Q.rowwise().squaredNorm().transpose();
  return r;
}

}  // namespace icedrill::surrogate
