#include "icedrill/engine/heat/ice_loss.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "icedrill/core/error.h"
#include "icedrill/engine/heat/water_ice.h"

namespace icedrill::engine::ice {

namespace {

void check(bool ok, const std::string& what, double value, const std::string& range) {
  if (!ok) {
    throw core::InputError(what + " " + std::to_string(value) + " is out of range", "ice grain",
                           "give a value in " + range);
  }
}

}  // namespace

void IceGrain::validate() const {
  check(radius > 1e-7 && radius < 0.1, "grain radius (m)", radius, "1e-7 to 0.1 m");
  check(density > 100 && density < 20000, "grain density (kg/m³)", density, "100 to 20000 kg/m³");
  check(ice_mass_fraction > 0 && ice_mass_fraction <= 1, "ice mass fraction", ice_mass_fraction,
        "(0, 1]");
  check(alpha > 0 && alpha <= 1, "evaporation coefficient", alpha, "(0, 1]");
}

core::Json IceGrain::to_json() const {
  return {{"radius_m", radius},
          {"density_kg_m3", density},
          {"ice_mass_fraction", ice_mass_fraction},
          {"evaporation_coefficient", alpha},
          {"geometry", "sphere, whole surface sublimating into vacuum (Hertz-Knudsen)"}};
}

double ice_loss_rate(double t_k, const IceGrain& grain) {
  grain.validate();
  if (!(t_k > 0) || !std::isfinite(t_k)) {
    throw core::InputError("temperature " + std::to_string(t_k) + " K is not positive", "ice loss",
                           "give a temperature above absolute zero");
  }
  // Ice mass w ρ (4/3)π r³ losing J · 4π r² per second.
  return 3.0 * hertz_knudsen_flux(t_k, grain.alpha) /
         (grain.ice_mass_fraction * grain.density * grain.radius);
}

double ice_loss_fraction(double t_k, double seconds, const IceGrain& grain) {
  if (!(seconds >= 0) || !std::isfinite(seconds)) {
    throw core::InputError("exposure time " + std::to_string(seconds) + " s is negative",
                           "ice loss", "give a non-negative time");
  }
  return std::min(1.0, ice_loss_rate(t_k, grain) * seconds);
}

double ice_loss_fraction(const std::vector<double>& times_s, const std::vector<double>& temps_k,
                         const IceGrain& grain) {
  if (times_s.size() != temps_k.size()) {
    throw core::InputError("temperature history has " + std::to_string(times_s.size()) +
                               " times but " + std::to_string(temps_k.size()) + " temperatures",
                           "ice loss", "give one temperature per time");
  }
  double loss = 0.0;
  for (std::size_t i = 1; i < times_s.size(); ++i) {
    const double dt = times_s[i] - times_s[i - 1];
    if (!(dt >= 0)) {
      throw core::InputError("times are not ascending at index " + std::to_string(i), "ice loss",
                             "sort the history by time");
    }
    loss += 0.5 * dt * (ice_loss_rate(temps_k[i - 1], grain) + ice_loss_rate(temps_k[i], grain));
    if (loss >= 1.0) return 1.0;
  }
  return loss;
}

double threshold_for_ice_loss(double fraction, double seconds, const IceGrain& grain) {
  grain.validate();
  if (!(fraction > 0 && fraction <= 1)) {
    throw core::InputError(
        "acceptable ice loss " + std::to_string(fraction * 100) + " % is out of range",
        "ice-loss threshold", "give a loss above 0 and at most 100 %");
  }
  if (!(seconds > 0) || !std::isfinite(seconds)) {
    throw core::InputError("exposure time " + std::to_string(seconds) + " s is not positive",
                           "ice-loss threshold", "give a positive exposure time");
  }
  // The loss is linear in J, so the acceptable loss fixes the flux: J = f w ρ r / (3 t).
  const double flux =
      fraction * grain.ice_mass_fraction * grain.density * grain.radius / (3.0 * seconds);
  return temperature_for_flux(flux, grain.alpha);
}

}  // namespace icedrill::engine::ice
