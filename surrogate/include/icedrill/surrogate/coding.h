// Factor coding for response surfaces: models are fitted in coded units (−1/+1 at the low and
// high settings of a factorial) and reported in both coded and actual units. A plain struct so
// that the surrogate library needs nothing from doe; callers convert their own factor types.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

namespace icedrill::surrogate {

struct FactorCoding {
  std::string name;
  std::string unit;
  double center = 0.0;      // actual value at coded 0
  double half_range = 1.0;  // actual distance from coded 0 to coded +1 (> 0)

  double to_coded(double actual) const { return (actual - center) / half_range; }
  double to_actual(double coded) const { return center + coded * half_range; }
};

// Coding from the data alone: centre = midpoint and half_range = half the range of each
// column's values. InputError when a factor takes a single value (it cannot be coded).
std::vector<FactorCoding> coding_from_data(const std::vector<std::string>& names,
                                           const Eigen::MatrixXd& actual,
                                           const std::string& source);

// Applies the coding column by column (n × k actual → n × k coded).
Eigen::MatrixXd to_coded(const std::vector<FactorCoding>& coding, const Eigen::MatrixXd& actual);

}  // namespace icedrill::surrogate
