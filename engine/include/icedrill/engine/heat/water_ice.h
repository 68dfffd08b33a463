// Water-ice physics shared by the engine's sublimation term and by `icedrill predict`:
// vapour pressure (Murphy & Koop 2005), latent heat of sublimation, and the Hertz–Knudsen
// mass flux of a free ice surface into vacuum. Temperatures in kelvin, SI throughout.
#pragma once

namespace icedrill::engine::ice {

inline constexpr double kMolarMass = 0.018015;  // kg/mol, water

// Saturation vapour pressure over hexagonal ice, Pa. Murphy & Koop (2005) Eq. 7, valid above
// 110 K; below it the formula is still evaluated (the values are negligible there).
double saturation_pressure_pa(double t_k);

// Latent heat of sublimation, J/mol. Murphy & Koop (2005) Eq. 5.
double latent_heat_j_per_mol(double t_k);
inline double latent_heat_j_per_kg(double t_k) {
  return latent_heat_j_per_mol(t_k) / kMolarMass;
}

// Hertz–Knudsen sublimation mass flux into vacuum, kg/(m²·s):
// J = α p_sat(T) sqrt(m / (2π k_B T)), m the mass of one molecule, α the sticking
// (evaporation) coefficient, 1 for a clean ice surface.
double hertz_knudsen_flux(double t_k, double alpha = 1.0);

// Heat drawn from the surface by that flux, W/m² (J · L_s per kg).
inline double sublimation_heat_flux(double t_k, double alpha = 1.0) {
  return hertz_knudsen_flux(t_k, alpha) * latent_heat_j_per_kg(t_k);
}

// The temperature (K) at which the Hertz–Knudsen flux equals `flux` kg/(m²·s); found by
// bisection on ln J, which is monotonic in T over 100–400 K. Throws InputError if `flux`
// is not positive or lies outside the flux range of that interval.
double temperature_for_flux(double flux, double alpha = 1.0);

}  // namespace icedrill::engine::ice
