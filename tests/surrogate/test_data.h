// Shared datasets for the surrogate tests: Montgomery's textbook examples (VALIDATION.md), a
// generated 4-factor CCD, and helpers to build RsmData from coded columns.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "icedrill/surrogate/response_surface.h"

namespace icedrill::surrogate::testdata {

// Coded data with identity coding (centre 0, half-range 1).
inline RsmData coded_data(const std::vector<std::vector<double>>& x, const std::vector<double>& y,
                          const std::vector<std::string>& names) {
  RsmData d;
  const auto n = static_cast<Eigen::Index>(y.size());
  const auto k = static_cast<Eigen::Index>(names.size());
  d.actual.resize(n, k);
  d.y.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) d.actual(i, j) = x[i][j];
    d.y(i) = y[i];
    d.runs.push_back(std::to_string(i + 1));
  }
  for (const auto& nm : names) d.factors.push_back({nm, "", 0.0, 1.0});
  return d;
}

// Montgomery Example 11.2, in the run order VALIDATION.md lists.
inline RsmData montgomery_11_2() {
  const double a = std::sqrt(2.0);
  return coded_data({{-1, -1},
                     {-1, 1},
                     {1, -1},
                     {1, 1},
                     {0, 0},
                     {0, 0},
                     {0, 0},
                     {0, 0},
                     {0, 0},
                     {a, 0},
                     {-a, 0},
                     {0, a},
                     {0, -a}},
                    {76.5, 77.0, 78.0, 79.5, 79.9, 80.3, 80.0, 79.7, 79.8, 78.4, 75.6, 78.5, 77.0},
                    {"x1", "x2"});
}

// Montgomery Problem 11.1 (2² factorial + 4 centres, A fastest).
inline RsmData montgomery_11_1() {
  return coded_data({{-1, -1}, {1, -1}, {-1, 1}, {1, 1}, {0, 0}, {0, 0}, {0, 0}, {0, 0}},
                    {82.8, 83.5, 84.7, 85.0, 84.1, 84.5, 83.9, 84.3}, {"A", "B"});
}

// Coded points of a rotatable 4-factor CCD: 16 cube points, 8 axial at ±2, `centres` centres.
inline std::vector<std::vector<double>> ccd4(int centres = 6) {
  std::vector<std::vector<double>> x;
  for (int i = 0; i < 16; ++i)
    x.push_back({i & 1 ? 1.0 : -1.0, i & 2 ? 1.0 : -1.0, i & 4 ? 1.0 : -1.0, i & 8 ? 1.0 : -1.0});
  for (int j = 0; j < 4; ++j) {
    for (double s : {-2.0, 2.0}) {
      std::vector<double> p(4, 0.0);
      p[j] = s;
      x.push_back(p);
    }
  }
  for (int c = 0; c < centres; ++c) x.push_back({0, 0, 0, 0});
  return x;
}

}  // namespace icedrill::surrogate::testdata
