// Thermal property models of the engine's bodies: specific heat c(T), the specific enthalpy
// h(T) = ∫ c dT that the heat side stores as state when c depends on T, and conductivity
// k(T). Selected by the names users write (materials.soil.cp_model, ...), PHYSICS.md §3.
#pragma once

#include <string>
#include <vector>

namespace icedrill::engine::heat {

// Specific heat model. Enthalpy is referenced to 0 K (h(0) = 0 for the constant model), so
// that a body's stored energy is m·h(T) and a change of model never changes the ledger's form.
class SpecificHeat {
 public:
  enum class Kind { kConstant, kHayne2017, kNist304 };
  SpecificHeat() = default;
  SpecificHeat(Kind kind, double constant_value);
  // Names accepted in a scenario: "constant", "hayne2017" (regolith), "nist304" (steel).
  static SpecificHeat from_name(const std::string& name, double constant_value,
                                const std::string& where);

  Kind kind() const { return kind_; }
  bool is_constant() const { return kind_ == Kind::kConstant; }
  double c(double t_k) const;  // J/(kg·K)
  double h(double t_k) const;  // J/kg
  // The temperature whose enthalpy is h; `guess` speeds up the search.
  double temperature(double h, double guess) const;

 private:
  Kind kind_ = Kind::kConstant;
  double c0_ = 600.0;
  // nist304: h tabulated on a uniform grid and interpolated linearly, so that h and its
  // inverse are exactly consistent; c is then the slope of the table.
  const std::vector<double>* table_ = nullptr;
};

// Conductivity model: "constant" (k = k0), "hayne2017" (k = k0 (1 + 2.7 (T/350)³), k0 the
// contact conductivity), "nist304" (absolute NIST fit for 304 stainless; k0 ignored).
class Conductivity {
 public:
  enum class Kind { kConstant, kHayne2017, kNist304 };
  Conductivity() = default;
  Conductivity(Kind kind, double constant_value) : kind_(kind), k0_(constant_value) {}
  static Conductivity from_name(const std::string& name, double constant_value,
                                const std::string& where);
  Kind kind() const { return kind_; }
  bool is_constant() const { return kind_ == Kind::kConstant; }
  double k(double t_k) const;  // W/(m·K)

 private:
  Kind kind_ = Kind::kConstant;
  double k0_ = 1.0;
};

// Water ice: c ≈ 185 + 6.89 T J/(kg·K), a linear fit to Giauque & Stout (1936) within a few
// per cent over 90–273 K; enthalpy from 0 K.
double ice_specific_heat(double t_k);
double ice_enthalpy(double t_k);

// The NIST cryogenic-material fits for 304 stainless steel (log10 polynomial in log10 T),
// valid 4–300 K; held at the end values outside that range.
double nist304_specific_heat(double t_k);
double nist304_conductivity(double t_k);

// Hayne et al. (2017) regolith specific heat polynomial, J/(kg·K).
double hayne_specific_heat(double t_k);

}  // namespace icedrill::engine::heat
