#include "icedrill/engine/heat/water_ice.h"

#include <gtest/gtest.h>

#include <cmath>

#include "icedrill/core/error.h"

using namespace icedrill::engine::ice;

// Murphy & Koop (2005) tabulate p_ice(273.16 K) = 611.657 Pa (the triple point); their
// Eq. 7 reproduces it to about 0.05 %.
TEST(WaterIce, VapourPressureAtTriplePoint) {
  EXPECT_NEAR(saturation_pressure_pa(273.16), 611.657, 611.657 * 5e-4);
}

// Eq. 5 at 273.16 K gives 51059 J/mol (≈ 2.834 MJ/kg, the textbook sublimation enthalpy).
TEST(WaterIce, LatentHeatNearTriplePoint) {
  EXPECT_NEAR(latent_heat_j_per_mol(273.16), 51059.0, 10.0);
}

// J = p sqrt(m/(2π k T)) at 200 K, with p from Eq. 7 evaluated independently (Python,
// math.exp of the published coefficients): 0.162691 Pa.
TEST(WaterIce, HertzKnudsenAt200K) {
  const double p = saturation_pressure_pa(200.0);
  const double m = kMolarMass / 6.02214076e23;
  const double expected = p * std::sqrt(m / (2 * M_PI * 1.380649e-23 * 200.0));
  EXPECT_NEAR(hertz_knudsen_flux(200.0), expected, expected * 1e-12);
  EXPECT_NEAR(p, 0.162691, 1e-6);
}

TEST(WaterIce, InverseFluxRoundTrips) {
  for (double t : {150.0, 180.0, 203.15, 250.0}) {
    EXPECT_NEAR(temperature_for_flux(hertz_knudsen_flux(t)), t, 1e-8);
  }
  EXPECT_THROW(temperature_for_flux(-1.0), icedrill::core::InputError);
}
