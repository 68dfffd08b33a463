// Mechanical material parameters of the bodies in a simulation (soil particles, the drill,
// the container) and the pair constants that the contact law needs, mixed once per pair
// of materials so that the contact loop only multiplies.
#pragma once

#include <string>

namespace icedrill::engine {

// A body's mechanical material (SI). friction/restitution/rolling_friction are the values
// for contact with the soil (for soil itself: soil–soil; for the drill: particle–steel).
struct Material {
  double density = 3000.0;        // kg/m³
  double shear_modulus = 4e7;     // Pa
  double poisson = 0.25;          // –
  double friction = 0.8;          // Coulomb coefficient, –
  double rolling_friction = 0.6;  // rolling-resistance coefficient, –
  double restitution = 0.25;      // normal coefficient of restitution, –
  double youngs() const { return 2.0 * shear_modulus * (1.0 + poisson); }
};

// How the normal viscous damping is tied to the coefficient of restitution.
//  kCalibrated: the damping factor is solved (once, numerically) so that an isolated
//    Hertz impact rebounds with exactly the given restitution; the total normal force is
//    clamped at zero (no tension: a damped contact never pulls, which is what a dry
//    granular contact does and keeps the contact radius from a non-negative load).
//  kLiggghts: LIGGGHTS 3.8 `model hertz` exactly: β = ln e / sqrt(ln² e + π²), no clamp
//    (the damped force may turn slightly tensile before separation), for peer comparison.
enum class DampingModel { kCalibrated, kLiggghts };

// Constants of the Hertz–Mindlin law for one pair of materials.
struct PairConstants {
  double e_star = 0.0;    // effective Young's modulus 1/E* = Σ(1-ν²)/E  [Pa]
  double g_star = 0.0;    // effective shear modulus 1/G* = Σ 2(2-ν)(1+ν)/E [Pa]
  double friction = 0.0;  // μ
  double rolling = 0.0;   // μ_r
  double damping = 0.0;   // 2 sqrt(5/6) |β| (multiplies sqrt(S m*))
  double damp_n = 0.0;  // d sqrt(2 E*): γn = damp_n sqrt(m*) (R* δ)^(1/4)
  double damp_t = 0.0;  // d sqrt(8 G*): γt = damp_t sqrt(m*) (R* δ)^(1/4)
  bool clamp_tensile = true;
};

// β·sqrt(5/6)-style factor for restitution e under `model`: returns 2 sqrt(5/6)|β|.
double damping_factor(double restitution, DampingModel model);
// Restitution of an isolated Hertz impact with damping factor d (2 sqrt(5/6)|β|) under the
// model's tensile handling; used to calibrate and to test.
double hertz_restitution(double damping, bool clamp_tensile);

PairConstants mix(const Material& a, const Material& b, double friction, double rolling,
                  double restitution, DampingModel model);

// Rayleigh time of a sphere of radius r of material m: π r sqrt(ρ/G) / (0.1631 ν + 0.8766).
double rayleigh_time(double radius, const Material& m);
// Hertz collision duration t_c = 2.87 (m*² / (R* E*² v))^(1/5).
double hertz_contact_time(double m_eff, double r_eff, double e_star, double speed);

}  // namespace icedrill::engine
