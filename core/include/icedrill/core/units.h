// Unit conversion at the edges: the engine works in SI (K, m, s, rad/s); users write °C, mm,
// rpm and mm/min. Every conversion lives here so that it is done in one place.
#pragma once

#include <numbers>

namespace icedrill::core::units {

inline constexpr double kZeroCelsius = 273.15;
inline constexpr double kLunarGravity = 1.62;               // m/s²
inline constexpr double kStefanBoltzmann = 5.670374419e-8;  // W/(m²·K⁴)
inline constexpr double kBoltzmann = 1.380649e-23;          // J/K
inline constexpr double kAvogadro = 6.02214076e23;          // 1/mol
inline constexpr double kGasConstant = 8.314462618;         // J/(mol·K)

constexpr double celsius_to_kelvin(double c) {
  return c + kZeroCelsius;
}
constexpr double kelvin_to_celsius(double k) {
  return k - kZeroCelsius;
}
constexpr double mm_to_m(double mm) {
  return mm * 1e-3;
}
constexpr double m_to_mm(double m) {
  return m * 1e3;
}
constexpr double rpm_to_rad_per_s(double rpm) {
  return rpm * 2.0 * std::numbers::pi / 60.0;
}
constexpr double rad_per_s_to_rpm(double w) {
  return w * 60.0 / (2.0 * std::numbers::pi);
}
constexpr double mm_per_min_to_m_per_s(double v) {
  return v * 1e-3 / 60.0;
}
constexpr double m_per_s_to_mm_per_min(double v) {
  return v * 60.0 * 1e3;
}

}  // namespace icedrill::core::units
