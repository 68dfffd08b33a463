// A cheap surrogate simulator for testing the diagnose framework before the DEM engine exists.
// It is NOT the engine: a lumped thermal model of a drilling bit (one node), the rest of the
// drill (one node), the sample (one node) and the bit thermocouple, with each optional heat
// term of PHYSICS.md §3 addressed by the same dotted paths as the candidate library. Its only
// job is to give the attribution machinery effects with realistic, distinct signatures.
//
//   C_b dT_b/dt = β P_f(t) + η P_d(t) − G_bs (T_b − T_s) − G_br (T_b − T_r) − losses_b
//   C_r dT_r/dt = G_br (T_b − T_r) − K_sink (T_r − T_drive) − losses_r
//   C_s dT_s/dt = (1 − β) P_f(t) + G_bs (T_b − T_s) − G_sf (T_s − T_far) − sublimation
//   τ dT_m/dt = T_b − T_m            (sensor lag; T_m = T_b when the sensor term is off)
//
// P_f = 25 W while drilling (0–80 s), 0 in the dwell; P_d = 40 W drive power (same profile);
// G_bs = 4e-3·s·K_p, G_sf = 2e-3·s·K_p (s = (3e9 Pa / G_real)^(1/3), the contact-radius
// correction: s and K_p are exactly collinear here, as they are in Eq. 1); G_br = 7e-3·K_g; losses
// = h A (T − T_gas) + ε σ A (T⁴ − T_env⁴); C = m c, with c(T) from Hayne 2017 (soil) and a fit
// through PHYSICS.md's 304 steel values when temperature-dependent properties are on.
#pragma once

#include <cmath>
#include <set>
#include <string>

#include "icedrill/core/units.h"
#include "icedrill/diagnose/simulator.h"
#include "icedrill/engine/heat/water_ice.h"

namespace icedrill::diagnose::testing {

struct LumpedTruthExtras {
  // Out-of-library disturbances, only for making truth recordings.
  double pulse_w = 0.0, pulse_start_s = 40.0, pulse_length_s = 3.0;  // short heat pulse at the bit
  double friction_drift_per_s = 0.0;  // relative drift of the frictional power, 1/s
  double ripple = 0.0;                // relative ripple of the power (a different "bed seed")
  double ripple_period_s = 7.0;
};

class LumpedSimulator : public Simulator {
 public:
  explicit LumpedSimulator(ParameterSet base = {}, double dt = 0.05, double output_step = 0.5,
                           double duration = 120.0, LumpedTruthExtras extras = {})
      : base_(std::move(base)), dt_(dt), out_(output_step), duration_(duration), x_(extras) {}

  bool supports(const std::string& path) const override { return known().count(path) > 0; }
  bool supports_term(const std::string& term) const override {
    static const std::set<std::string> t = {"convection", "radiation", "drill_string",
                                            "bit_source", "ice",       "sensor_lag"};
    return t.count(term) > 0;
  }
  std::string describe() const override { return "lumped test simulator (tests/diagnose)"; }
  int runs = 0;

  Series run(const SimSettings& settings) override {
    ++runs;
    ParameterSet p = base_;
    for (const auto& [k, v] : settings.values) p[k] = v;
    std::set<std::string> terms(settings.enable_terms.begin(), settings.enable_terms.end());
    auto num = [&](const std::string& k, double d) {
      auto it = p.find(k);
      return it == p.end() ? d : it->second.get<double>();
    };
    auto on = [&](const std::string& term) { return terms.count(term) > 0; };
    auto str = [&](const std::string& k) {
      auto it = p.find(k);
      return it != p.end() && it->second.is_string() ? it->second.get<std::string>() : "";
    };
    const double kp = num("materials.soil.thermal_conductivity", 50.5);
    const double cs = num("materials.soil.specific_heat", 600.0);
    const double kg = num("materials.drill.thermal_conductivity", 27.5);
    const double cd = num("materials.drill.specific_heat", 600.0);
    // Contact-radius correction a ∝ G_real^(-1/3): conductance relative to the default 3e9 Pa.
    const double scale = std::cbrt(3e9 / num("heat.contact_conduction.real_shear_modulus", 3e9));
    const double beta =
        str("heat.friction.partition") == "fixed" ? num("heat.friction.drill_fraction", 0.5) : 0.6;
    const double eta = on("bit_source") ? num("heat.bit_source.efficiency", 0.5) : 0.0;
    const double h = on("convection") ? num("heat.convection.coefficient", 5.0) : 0.0;
    const double eps = on("radiation") ? num("materials.drill.emissivity", 0.4) : 0.0;
    const double ksink =
        on("drill_string") ? num("heat.drill_string.conductance_w_per_k", 0.05) : 0.0;
    const double alpha_s = on("ice") ? num("heat.ice.alpha", 1.0) : 0.0;
    const double tau = on("sensor_lag") ? num("heat.sensor_lag.time_constant_s", 5.0) : 0.0;
    const bool soil_t = str("materials.soil.cp_model") == "hayne2017";
    const bool steel_t = str("materials.drill.cp_model") == "nist304";

    const double K0 = core::units::kZeroCelsius;
    const double m_b = 0.1, m_r = 0.3, m_s = 0.05;
    const double a_b = 2e-3, a_r = 5e-2, a_s = 5e-4;  // exposed areas, m²
    const double t_gas = K0 - 196.0, t_env = K0 - 196.0, t_drive = K0 - 196.0, t_far = K0 - 180.0;
    const double g_bs = 4e-3 * scale * kp, g_sf = 2e-3 * scale * kp, g_br = 7e-3 * kg;
    const double ice_fraction = 0.05;  // 5 wt% moisture: exposed ice area share of the sample

    auto cp_soil = [&](double t) {
      if (!soil_t) return cs;
      // Hayne et al. 2017, scaled so that it equals the scenario's c_p at 150 K: the
      // temperature dependence is what the candidate adds, not a different mean value.
      auto hay = [](double tk) {
        return 8.9093e-9 * std::pow(tk, 4) - 1.2340e-5 * std::pow(tk, 3) + 2.3616e-3 * tk * tk +
               2.7431 * tk - 3.6125;
      };
      return cs * hay(t) / hay(150.0);
    };
    auto cp_steel = [&](double t) {
      if (!steel_t) return cd;
      // Quadratic through 205/362/469 J/(kg K) at 77/150/300 K, scaled to c_d at 150 K.
      const double v = 205.0 + (t - 77.0) * (2.1507 - 0.0053 * (t - 77.0));
      return cd * v / 362.0;
    };
    auto losses = [&](double t, double area) {
      const double t4 = t * t * t * t, e4 = t_env * t_env * t_env * t_env;
      return h * area * (t - t_gas) + eps * core::units::kStefanBoltzmann * area * (t4 - e4);
    };
    auto power = [&](double t, double& pf, double& pd) {
      const bool drilling = t < 80.0;
      const double ripple = 1.0 + x_.ripple * std::sin(2.0 * M_PI * t / x_.ripple_period_s);
      pf = drilling ? 25.0 * ripple * (1.0 + x_.friction_drift_per_s * t) : 0.0;
      pd = drilling ? 40.0 * ripple : 0.0;
    };
    // State: T_b, T_r, T_s, T_m (K).
    struct S {
      double b, r, s, m;
    };
    auto deriv = [&](double t, const S& y) {
      double pf = 0, pd = 0;
      power(t, pf, pd);
      double pulse =
          (t >= x_.pulse_start_s && t < x_.pulse_start_s + x_.pulse_length_s) ? x_.pulse_w : 0.0;
      const double qbs = g_bs * (y.b - y.s), qbr = g_br * (y.b - y.r);
      const double subl =
          alpha_s > 0 ? ice_fraction * a_s * engine::ice::sublimation_heat_flux(y.s, alpha_s) : 0.0;
      S d;
      d.b = (beta * pf + eta * pd + pulse - qbs - qbr - losses(y.b, a_b)) / (m_b * cp_steel(y.b));
      d.r = (qbr - ksink * (y.r - t_drive) - losses(y.r, a_r)) / (m_r * cp_steel(y.r));
      d.s = ((1 - beta) * pf + qbs - g_sf * (y.s - t_far) - subl) / (m_s * cp_soil(y.s));
      d.m = tau > 0 ? (y.b - y.m) / tau : 0.0;
      return d;
    };
    S y{K0 - 115.0, K0 - 115.0, K0 - 180.0, K0 - 115.0};
    Series out;
    auto emit = [&](double t) {
      out.time_s.push_back(t);
      out.sensors_c["bit"].push_back((tau > 0 ? y.m : y.b) - K0);
      out.sensors_c["bit_element"].push_back(y.b - K0);
      out.sensors_c["sample"].push_back(y.s - K0);
    };
    const long steps = std::lround(duration_ / dt_);
    const long every = std::max(1L, std::lround(out_ / dt_));
    emit(0.0);
    for (long k = 0; k < steps; ++k) {
      const double t = k * dt_;
      auto add = [](const S& a, const S& b, double f) {
        return S{a.b + f * b.b, a.r + f * b.r, a.s + f * b.s, a.m + f * b.m};
      };
      const S k1 = deriv(t, y);
      const S k2 = deriv(t + dt_ / 2, add(y, k1, dt_ / 2));
      const S k3 = deriv(t + dt_ / 2, add(y, k2, dt_ / 2));
      const S k4 = deriv(t + dt_, add(y, k3, dt_));
      y.b += dt_ / 6 * (k1.b + 2 * k2.b + 2 * k3.b + k4.b);
      y.r += dt_ / 6 * (k1.r + 2 * k2.r + 2 * k3.r + k4.r);
      y.s += dt_ / 6 * (k1.s + 2 * k2.s + 2 * k3.s + k4.s);
      y.m += dt_ / 6 * (k1.m + 2 * k2.m + 2 * k3.m + k4.m);
      if (tau <= 0) y.m = y.b;
      if ((k + 1) % every == 0) emit((k + 1) * dt_);
    }
    return out;
  }

 private:
  static const std::set<std::string>& known() {
    static const std::set<std::string> k = {"materials.soil.thermal_conductivity",
                                            "materials.soil.specific_heat",
                                            "materials.drill.thermal_conductivity",
                                            "materials.drill.specific_heat",
                                            "heat.contact_conduction.real_shear_modulus",
                                            "heat.friction.partition",
                                            "heat.friction.drill_fraction",
                                            "heat.bit_source.mode",
                                            "heat.bit_source.efficiency",
                                            "heat.convection.coefficient",
                                            "materials.drill.emissivity",
                                            "heat.drill_string.mode",
                                            "heat.drill_string.conductance_w_per_k",
                                            "heat.ice.alpha",
                                            "heat.sensor_lag.time_constant_s",
                                            "materials.soil.cp_model",
                                            "materials.soil.k_model",
                                            "materials.drill.cp_model",
                                            "materials.drill.k_model"};
    return k;
  }
  ParameterSet base_;
  double dt_, out_, duration_;
  LumpedTruthExtras x_;
};

}  // namespace icedrill::diagnose::testing
