// Ice loss of a regolith sample by sublimation, and the threshold temperature that an
// acceptable loss implies (e.g. ≤ 1 % of the ice in 1 h), from the Hertz–Knudsen flux of
// water_ice.h. Used by `icedrill predict` / `select` for the loss-derived threshold.
//
// Geometry assumption (docs/predict.md): an icy grain is a sphere of radius r and bulk density
// ρ holding a mass fraction w of ice, and its whole outer surface 4πr² sublimates freely into
// vacuum at the Hertz–Knudsen rate J(T). The ice lost per unit time, as a fraction of the
// grain's ice, is then 3 J / (w ρ r). This is the vacuum upper bound: inside a bed or under
// gas the vapour diffuses away more slowly and less ice is lost, so a threshold derived here
// is conservative (colder than needed). The rate is held constant while ice remains (loss is
// capped at 100 %); for losses of a few per cent the shrinking of the ice is negligible.
#pragma once

#include <vector>

#include "icedrill/core/json_io.h"

namespace icedrill::engine::ice {

struct IceGrain {
  double radius = 1.0e-3;           // m; the reference scenario's fine particles are 0.8–1.0 mm
  double density = 3000.0;          // kg/m³, bulk grain density (PHYSICS.md Table 3)
  double ice_mass_fraction = 0.05;  // kg ice per kg grain (5 wt %, the paper's moisture)
  double alpha = 1.0;               // evaporation coefficient of the ice surface
  void validate() const;            // InputError naming the bad field and its range
  core::Json to_json() const;
};

// Fraction of the grain's ice lost per second at temperature t_k (1/s).
double ice_loss_rate(double t_k, const IceGrain& grain);
// Fraction of the ice lost after `seconds` at a constant t_k, capped at 1.
double ice_loss_fraction(double t_k, double seconds, const IceGrain& grain);
// Fraction lost along a temperature history (times ascending, s; temperatures in K), by the
// trapezoidal rule on the loss rate, capped at 1.
double ice_loss_fraction(const std::vector<double>& times_s, const std::vector<double>& temps_k,
                         const IceGrain& grain);
// Temperature (K) at which the grain loses exactly `fraction` (0 < fraction ≤ 1) of its ice in
// `seconds`. InputError for a fraction or time out of range, or a loss rate that no
// temperature in 100–400 K gives.
double threshold_for_ice_loss(double fraction, double seconds, const IceGrain& grain);

}  // namespace icedrill::engine::ice
