#include "icedrill/engine/heat/properties.h"

#include <algorithm>
#include <cmath>

#include "icedrill/core/error.h"

namespace icedrill::engine::heat {
namespace {

constexpr double kNistLow = 4.0, kNistHigh = 300.0;
constexpr double kTableStep = 0.25;  // K; the table's linear interpolation error in h is
                                     // below 1e-5 relative, far under the fit's own accuracy
constexpr double kTableMax = 2000.0;

double nist_fit(const double (&a)[9], double t_k) {
  const double x = std::log10(std::clamp(t_k, kNistLow, kNistHigh));
  double p = 0.0, xi = 1.0;
  for (double c : a) {
    p += c * xi;
    xi *= x;
  }
  return std::pow(10.0, p);
}

// h(T) of the NIST 304 fit on a uniform grid from 0 K; Simpson's rule on each cell (below
// 4 K the fit is held at its 4 K value, a negligible amount of enthalpy).
const std::vector<double>& nist304_table() {
  static const std::vector<double> table = [] {
    const int n = static_cast<int>(kTableMax / kTableStep) + 1;
    std::vector<double> h(n, 0.0);
    for (int i = 1; i < n; ++i) {
      const double a = (i - 1) * kTableStep, b = i * kTableStep;
      h[i] = h[i - 1] + (b - a) / 6.0 *
                            (nist304_specific_heat(a) + 4.0 * nist304_specific_heat(0.5 * (a + b)) +
                             nist304_specific_heat(b));
    }
    return h;
  }();
  return table;
}

// Hayne et al. (2017) polynomial coefficients, c = Σ a_k T^k.
constexpr double kHayne[5] = {-3.6125, 2.7431, 2.3616e-3, -1.2340e-5, 8.9093e-9};

}  // namespace

double nist304_specific_heat(double t_k) {
  static constexpr double a[9] = {22.0061,   -127.5528, 303.647,   -381.0098, 274.0328,
                                  -112.9212, 24.7593,   -2.239153, 0.0};
  return nist_fit(a, t_k);
}

double nist304_conductivity(double t_k) {
  static constexpr double a[9] = {-1.4087, 1.3982,  0.2543, -0.6260, 0.2334,
                                  0.4256,  -0.4658, 0.1650, -0.0199};
  return nist_fit(a, t_k);
}

double hayne_specific_heat(double t_k) {
  const double t = t_k;
  return (((kHayne[4] * t + kHayne[3]) * t + kHayne[2]) * t + kHayne[1]) * t + kHayne[0];
}

double ice_specific_heat(double t_k) {
  return 185.0 + 6.89 * t_k;
}
double ice_enthalpy(double t_k) {
  return (185.0 + 0.5 * 6.89 * t_k) * t_k;
}

SpecificHeat::SpecificHeat(Kind kind, double constant_value) : kind_(kind), c0_(constant_value) {
  if (kind_ == Kind::kNist304) table_ = &nist304_table();
}

SpecificHeat SpecificHeat::from_name(const std::string& name, double constant_value,
                                     const std::string& where) {
  if (name == "constant") return {Kind::kConstant, constant_value};
  if (name == "hayne2017") return {Kind::kHayne2017, constant_value};
  if (name == "nist304") return {Kind::kNist304, constant_value};
  throw core::InputError("unknown specific-heat model '" + name + "'", where,
                         "use one of constant, hayne2017, nist304");
}

double SpecificHeat::c(double t) const {
  switch (kind_) {
    case Kind::kConstant:
      return c0_;
    case Kind::kHayne2017:
      return hayne_specific_heat(t);
    case Kind::kNist304: {
      const double x = std::clamp(t / kTableStep, 0.0, double(table_->size() - 2));
      const auto i = static_cast<std::size_t>(x);
      return ((*table_)[i + 1] - (*table_)[i]) / kTableStep;
    }
  }
  return c0_;
}

double SpecificHeat::h(double t) const {
  switch (kind_) {
    case Kind::kConstant:
      return c0_ * t;
    case Kind::kHayne2017: {
      double p = 0.0;
      for (int k = 4; k >= 0; --k) p = p * t + kHayne[k] / (k + 1);
      return p * t;
    }
    case Kind::kNist304: {
      const auto& tab = *table_;
      const double x = t / kTableStep;
      const double top = double(tab.size() - 1);
      if (x >= top) return tab.back() + (x - top) * (tab.back() - tab[tab.size() - 2]);
      const double xc = std::max(x, 0.0);
      const auto i = std::min(static_cast<std::size_t>(xc), tab.size() - 2);
      return tab[i] + (xc - double(i)) * (tab[i + 1] - tab[i]);
    }
  }
  return c0_ * t;
}

double SpecificHeat::temperature(double hv, double guess) const {
  switch (kind_) {
    case Kind::kConstant:
      return hv / c0_;
    case Kind::kHayne2017: {
      // Newton from the previous temperature; h is smooth and c > 0 above a few kelvin.
      double t = guess > 5.0 ? guess : 100.0;
      for (int it = 0; it < 50; ++it) {
        const double dt = (hv - h(t)) / std::max(c(t), 1e-3);
        t += dt;
        if (std::abs(dt) <= 1e-13 * t) break;
      }
      return t;
    }
    case Kind::kNist304: {
      const auto& tab = *table_;
      if (hv >= tab.back()) {
        const double slope = (tab.back() - tab[tab.size() - 2]) / kTableStep;
        return double(tab.size() - 1) * kTableStep + (hv - tab.back()) / slope;
      }
      if (hv <= 0.0) return 0.0;
      const auto it = std::upper_bound(tab.begin(), tab.end(), hv);
      const auto i = static_cast<std::size_t>(it - tab.begin()) - 1;
      return (double(i) + (hv - tab[i]) / (tab[i + 1] - tab[i])) * kTableStep;
    }
  }
  return hv / c0_;
}

Conductivity Conductivity::from_name(const std::string& name, double constant_value,
                                     const std::string& where) {
  if (name == "constant") return {Kind::kConstant, constant_value};
  if (name == "hayne2017") return {Kind::kHayne2017, constant_value};
  if (name == "nist304") return {Kind::kNist304, constant_value};
  throw core::InputError("unknown conductivity model '" + name + "'", where,
                         "use one of constant, hayne2017, nist304");
}

double Conductivity::k(double t) const {
  switch (kind_) {
    case Kind::kConstant:
      return k0_;
    case Kind::kHayne2017: {
      const double u = t / 350.0;
      return k0_ * (1.0 + 2.7 * u * u * u);
    }
    case Kind::kNist304:
      return nist304_conductivity(t);
  }
  return k0_;
}

}  // namespace icedrill::engine::heat
