#include "icedrill/surrogate/coding.h"

#include <cmath>

#include "icedrill/core/error.h"

namespace icedrill::surrogate {

std::vector<FactorCoding> coding_from_data(const std::vector<std::string>& names,
                                           const Eigen::MatrixXd& actual,
                                           const std::string& source) {
  std::vector<FactorCoding> out;
  for (Eigen::Index j = 0; j < actual.cols(); ++j) {
    const double lo = actual.col(j).minCoeff(), hi = actual.col(j).maxCoeff();
    if (!(hi > lo)) {
      throw core::InputError("factor '" + names[j] + "' takes the single value " +
                                 std::to_string(lo) + " in every run",
                             source, "vary it in the design or leave it out of the factors");
    }
    FactorCoding c;
    c.name = names[j];
    c.center = 0.5 * (lo + hi);
    c.half_range = 0.5 * (hi - lo);
    out.push_back(c);
  }
  return out;
}

Eigen::MatrixXd to_coded(const std::vector<FactorCoding>& coding, const Eigen::MatrixXd& actual) {
  Eigen::MatrixXd coded(actual.rows(), actual.cols());
  for (Eigen::Index j = 0; j < actual.cols(); ++j) {
    for (Eigen::Index i = 0; i < actual.rows(); ++i) coded(i, j) = coding[j].to_coded(actual(i, j));
  }
  return coded;
}

}  // namespace icedrill::surrogate
