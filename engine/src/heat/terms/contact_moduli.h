// Effective contact moduli for the contact-radius correction of the conduction terms:
// a_eff = a (E*_sim / E*_real)^(1/3) (PHYSICS.md §1), with 1/E* = Σ (1 − ν²)/E.
#pragma once

#include <cmath>

#include "icedrill/core/error.h"

namespace icedrill::engine::heat {

inline double youngs_from_shear(double shear, double poisson) {
  return 2.0 * shear * (1.0 + poisson);
}

inline double effective_modulus(double e1, double nu1, double e2, double nu2) {
  return 1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2);
}

// (E*_sim / E*_real)^(1/3): how much smaller the real contact radius is than the simulated one
// at the same load.
inline double radius_correction(double e_star_sim, double e_star_real) {
  if (!(e_star_sim > 0.0) || !(e_star_real > 0.0))
    throw core::InternalError(
        "contact-radius correction needs positive moduli (mechanical "
        "context E* " +
        std::to_string(e_star_sim) + ")");
  return std::cbrt(e_star_sim / e_star_real);
}

}  // namespace icedrill::engine::heat
