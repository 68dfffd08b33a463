#include "icedrill/engine/material.h"

#include <cmath>
#include <map>
#include <mutex>
#include <numbers>

namespace icedrill::engine {

namespace {

// Dimensionless Hertz impact with δ^(1/4)-type damping (the LIGGGHTS/Tsuji form):
// s'' = -s^(3/2) - c s^(1/4) s', s(0) = 0, s'(0) = 1, c = sqrt(5)·|β| = damping·sqrt(3/2).
// The restitution does not depend on the impact speed in this form, so one integration
// per material pair calibrates it.
double integrate_rebound(double c, bool clamp) {
  double s = 0.0, v = 1.0;
  const double h = 5e-4;  // τ step; the contact lasts ≈ 3.2 τ, so ~6k RK4 steps (error ~1e-9)
  auto acc = [c](double ss, double vv) {
    const double sp = ss > 0 ? ss : 0.0;
    return -std::pow(sp, 1.5) - c * std::pow(sp, 0.25) * vv;
  };
  for (int k = 0; k < 200000; ++k) {
    const double a1 = acc(s, v);
    const double s2 = s + 0.5 * h * v, v2 = v + 0.5 * h * a1;
    const double a2 = acc(s2, v2);
    const double s3 = s + 0.5 * h * v2, v3 = v + 0.5 * h * a2;
    const double a3 = acc(s3, v3);
    const double s4 = s + h * v3, v4 = v + h * a3;
    const double a4 = acc(s4, v4);
    s += h / 6.0 * (v + 2 * v2 + 2 * v3 + v4);
    v += h / 6.0 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (s <= 0.0 && v < 0.0) return -v;
    // Clamped: once the total force would pull, it is zero and the spheres part at the
    // speed they have (the force stays tensile as s shrinks, so this is the rebound speed).
    if (clamp && v < 0.0 && acc(s, v) > 0.0) return -v;
  }
  return 0.0;
}

}  // namespace

double hertz_restitution(double damping, bool clamp_tensile) {
  return integrate_rebound(damping * std::sqrt(1.5), clamp_tensile);
}

double damping_factor(double e, DampingModel model) {
  if (e >= 1.0) return 0.0;
  if (e <= 0.0) e = 1e-6;
  if (model == DampingModel::kLiggghts) {
    const double le = std::log(e);
    const double beta = le / std::sqrt(le * le + std::numbers::pi * std::numbers::pi);
    return 2.0 * std::sqrt(5.0 / 6.0) * std::fabs(beta);
  }
  // Bisection on the damping factor: restitution falls monotonically with damping. Results
  // are memoised (every Dem mixes its pairs; the calibration costs a few milliseconds).
  static std::mutex mu;
  static std::map<double, double> memo;
  {
    std::lock_guard<std::mutex> lock(mu);
    if (auto it = memo.find(e); it != memo.end()) return it->second;
  }
  double lo = 0.0, hi = 20.0;
  for (int it = 0; it < 36; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (hertz_restitution(mid, true) > e)
      lo = mid;
    else
      hi = mid;
  }
  std::lock_guard<std::mutex> lock(mu);
  memo[e] = 0.5 * (lo + hi);
  return 0.5 * (lo + hi);
}

PairConstants mix(const Material& a, const Material& b, double friction, double rolling,
                  double restitution, DampingModel model) {
  PairConstants p;
  const double ea = a.youngs(), eb = b.youngs();
  p.e_star = 1.0 / ((1 - a.poisson * a.poisson) / ea + (1 - b.poisson * b.poisson) / eb);
  p.g_star = 1.0 / (2 * (2 - a.poisson) * (1 + a.poisson) / ea +
                    2 * (2 - b.poisson) * (1 + b.poisson) / eb);
  p.friction = friction;
  p.rolling = rolling;
  p.damping = damping_factor(restitution, model);
  p.damp_n = p.damping * std::sqrt(2.0 * p.e_star);
  p.damp_t = p.damping * std::sqrt(8.0 * p.g_star);
  p.clamp_tensile = model == DampingModel::kCalibrated;
  return p;
}

double rayleigh_time(double radius, const Material& m) {
  return std::numbers::pi * radius * std::sqrt(m.density / m.shear_modulus) /
         (0.1631 * m.poisson + 0.8766);
}

double hertz_contact_time(double m_eff, double r_eff, double e_star, double speed) {
  return 2.87 * std::pow(m_eff * m_eff / (r_eff * e_star * e_star * speed), 0.2);
}

}  // namespace icedrill::engine
