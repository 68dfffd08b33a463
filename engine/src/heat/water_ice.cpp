#include "icedrill/engine/heat/water_ice.h"

#include <cmath>
#include <numbers>
#include <string>

#include "icedrill/core/error.h"
#include "icedrill/core/units.h"

namespace icedrill::engine::ice {

double saturation_pressure_pa(double t) {
  return std::exp(9.550426 - 5723.265 / t + 3.53068 * std::log(t) - 0.00728332 * t);
}

double latent_heat_j_per_mol(double t) {
  const double u = t / 123.75;
  return 46782.5 + 35.8925 * t - 0.07414 * t * t + 541.5 * std::exp(-u * u);
}

double hertz_knudsen_flux(double t, double alpha) {
  const double molecule = kMolarMass / core::units::kAvogadro;
  return alpha * saturation_pressure_pa(t) *
         std::sqrt(molecule / (2.0 * std::numbers::pi * core::units::kBoltzmann * t));
}

double temperature_for_flux(double flux, double alpha) {
  double lo = 100.0, hi = 400.0;
  if (!(flux > 0.0) || !(alpha > 0.0)) {
    throw core::InputError(
        "sublimation flux and coefficient must be positive (flux " + std::to_string(flux) + ")",
        "ice-loss threshold", "give a positive acceptable loss and time");
  }
  const double target = std::log(flux);
  if (target < std::log(hertz_knudsen_flux(lo, alpha)) ||
      target > std::log(hertz_knudsen_flux(hi, alpha))) {
    throw core::InputError("sublimation flux " + std::to_string(flux) +
                               " kg/(m²·s) is outside what ice gives between 100 and 400 K",
                           "ice-loss threshold", "give an acceptable loss within that range");
  }
  for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (std::log(hertz_knudsen_flux(mid, alpha)) < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace icedrill::engine::ice
