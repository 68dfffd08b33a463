// Contact-law tests against theory: Hertz impact duration and restitution, tangential
// history under load reversal, and the incline threshold between rest, rolling and sliding.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "icedrill/engine/contact_law.h"
#include "icedrill/engine/dem.h"
#include "icedrill/engine/material.h"

namespace icedrill::engine {
namespace {

Material soil() {
  return Material{3000.0, 4e7, 0.25, 0.8, 0.0, 0.25};
}

DemSettings settings(double dt, double g = 0.0) {
  DemSettings s;
  s.dt = dt;
  s.gravity = g;
  s.skin = 0.0002;
  return s;
}

ContainerSettings no_walls() {
  ContainerSettings c;
  c.cylinder = false;
  c.floor = false;
  return c;
}

struct Impact {
  double duration, restitution;
};

Impact head_on(double v, DampingModel model, double e) {
  Material m = soil();
  m.restitution = e;
  const double r = 0.001;
  Particles p;
  p.add(-r - 1e-6, 0, 0, r, m.density);
  p.add(r + 1e-6, 0, 0, r, m.density);
  p.vx[0] = 0.5 * v;
  p.vx[1] = -0.5 * v;
  const double dt = 0.002 * rayleigh_time(r, m);
  Dem dem(p, m, m, model, settings(dt), no_walls(), DrillSettings{});
  std::int64_t in_contact = 0;
  bool touched = false;
  for (int k = 0; k < 2000000; ++k) {
    dem.step();
    const bool c = dem.totals().pair_contacts > 0;
    if (c) {
      ++in_contact;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  const Particles& q = dem.particles();
  return {static_cast<double>(in_contact) * dt, (q.vx[1] - q.vx[0]) / v};
}

TEST(HertzImpact, DurationMatchesTheoryAndRestitutionIsExact) {
  const Material m = soil();
  const double r = 0.001, v = 0.5;
  const double mass = m.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const PairConstants pc = mix(m, m, 0.8, 0, 1.0, DampingModel::kCalibrated);
  // Elastic: t_c = 2.87 (m*²/(R* E*² v))^(1/5) with m* = m/2, R* = r/2.
  const double tc = hertz_contact_time(0.5 * mass, 0.5 * r, pc.e_star, v);
  const Impact el = head_on(v, DampingModel::kCalibrated, 1.0);
  // 2.87 is the rounded constant of the exact 2.868...; the step is t_c/1000: 0.5 % covers both.
  EXPECT_NEAR(el.duration, tc, 0.005 * tc);
  EXPECT_NEAR(el.restitution, 1.0, 1e-3);
  for (double e : {0.25, 0.5, 0.9}) {
    const Impact im = head_on(v, DampingModel::kCalibrated, e);
    // The calibrated damping reproduces e exactly up to the step error (~0.1 %); 2 % is the
    // requirement of the issue and VALIDATION.md asks 1 %, which this meets as well.
    EXPECT_NEAR(im.restitution, e, 0.01 * e) << "e = " << e;
  }
  // The restitution of this damping form does not depend on the impact speed.
  EXPECT_NEAR(head_on(0.05, DampingModel::kCalibrated, 0.25).restitution, 0.25, 0.0025);
}

TEST(HertzImpact, LiggghtsDampingAllowsTensionCalibratedClampsIt) {
  // LIGGGHTS' β = ln e / sqrt(ln² e + π²) with the 2 sqrt(5/6) factor reproduces e for the
  // Hertz law when the force may turn tensile before separation. Clamping the force at zero
  // removes that late (tensile) dissipation, so the calibrated model needs more damping.
  const Impact lig = head_on(0.5, DampingModel::kLiggghts, 0.25);
  EXPECT_NEAR(lig.restitution, 0.25, 0.01 * 0.25);
  const double d_lig = damping_factor(0.25, DampingModel::kLiggghts);
  const double d_cal = damping_factor(0.25, DampingModel::kCalibrated);
  EXPECT_GT(hertz_restitution(d_lig, true), 0.25 * 1.02);  // clamping alone would miss e
  EXPECT_GT(d_cal, d_lig);
}

TEST(TangentialHistory, LoadReversalFollowsMindlinIncrementalLaw) {
  // A fixed overlap and a tangential slip velocity that reverses: the force grows with slope
  // kt until the Coulomb limit, then on reversal it unloads with slope kt again (history
  // remembered), passing zero and reaching the opposite limit after 2 μFn/kt of travel.
  const Material m = soil();
  const PairConstants pc = mix(m, m, 0.5, 0.0, 1.0, DampingModel::kCalibrated);  // e=1: no damping
  const double r_eff = 0.0005, delta = 1e-5, dt = 1e-7, v = 0.01;
  const double kt = 8 * pc.g_star * std::sqrt(r_eff * delta);
  const double fn = 4.0 / 3.0 * pc.e_star * std::sqrt(r_eff) * std::pow(delta, 1.5);
  const double fmax = 0.5 * fn;
  double shear[3] = {0, 0, 0};
  ContactForce cf;
  auto push = [&](double vy) {
    hertz_mindlin<true>(pc, 1, 0, 0, delta, r_eff, 1e-5, 0, vy, 0, 0, 0, 0, dt, shear, cf);
    return cf.fy;
  };
  const int n_stick = static_cast<int>(std::floor(fmax / (kt * v * dt)));
  double f = 0;
  for (int k = 1; k <= n_stick; ++k) {
    f = push(v);
    ASSERT_NEAR(f, -kt * v * dt * k, 1e-9 * fmax) << "step " << k;
    EXPECT_EQ(cf.power.sliding, 0.0);
  }
  for (int k = 0; k < 50; ++k) f = push(v);
  EXPECT_NEAR(f, -fmax, 1e-12 * fmax);  // at the Coulomb limit
  EXPECT_GT(cf.power.sliding, 0.0);
  // Reverse: one step back unloads by kt v dt, not a jump to the other limit.
  f = push(-v);
  EXPECT_NEAR(f, -fmax + kt * v * dt, 1e-9 * fmax);
  const int n_back = static_cast<int>(std::floor(2 * fmax / (kt * v * dt)));
  for (int k = 1; k < n_back - 1; ++k) f = push(-v);
  EXPECT_LT(f, fmax);
  EXPECT_GT(f, fmax - 3 * kt * v * dt);
  for (int k = 0; k < 10; ++k) f = push(-v);
  EXPECT_NEAR(f, fmax, 1e-12 * fmax);
}

// A sphere on a plane tilted by θ (gravity tilted instead of the plane: the floor).
struct Incline {
  double accel, slip_ratio, omega;  // slip_ratio = (v − ωr)/v
};

Incline on_incline(double theta_deg, double mu, double mu_r) {
  const double th = theta_deg * std::numbers::pi / 180.0, g = 9.81, r = 0.001;
  Material m = soil();
  Material wall = m;
  wall.friction = mu;
  wall.rolling_friction = mu_r;
  wall.restitution = 0.3;
  Particles p;
  const double fn = m.density * 4.0 / 3.0 * std::numbers::pi * r * r * r * g * std::cos(th);
  const PairConstants pc = mix(m, wall, mu, mu_r, 0.3, DampingModel::kCalibrated);
  // Start at the static overlap of the normal load so that the sphere does not bounce.
  const double delta = std::pow(fn / (4.0 / 3.0 * pc.e_star * std::sqrt(r)), 2.0 / 3.0);
  p.add(0, 0, r - delta, r, m.density);
  ContainerSettings c;
  c.cylinder = false;
  const double dt = 0.1 * rayleigh_time(r, m);
  DemSettings s = settings(dt, g * std::cos(th));
  Dem dem(p, m, wall, DampingModel::kCalibrated, s, c, DrillSettings{});
  // Tangential gravity component along +x as an external push: add it to the velocity each
  // step (exactly what a tilted gravity does).
  const double gt = g * std::sin(th);
  const double T = 0.02;
  const int steps = static_cast<int>(T / dt);
  for (int k = 0; k < steps; ++k) {
    dem.mutable_particles().vx[0] += gt * dt;
    dem.step();
  }
  const Particles& q = dem.particles();
  const double v = q.vx[0];
  return {v / T, v != 0 ? (v - q.wy[0] * r) / v : 0.0, q.wy[0]};
}

TEST(Incline, RestRollingAndSlidingThresholds) {
  const double g = 9.81;
  // Below tan θ = μr (CDT rolling resistance) the sphere stays put.
  const Incline rest = on_incline(4.0, 0.5, 0.1);  // tan 4° = 0.070 < 0.1
  EXPECT_LT(std::fabs(rest.accel), 0.01 * g * std::sin(4.0 * std::numbers::pi / 180));
  // Above it and with enough friction (μ > 2/7 tan θ) it rolls without slipping:
  // a = 5/7 g (sin θ − μr cos θ).
  const double th = 10.0 * std::numbers::pi / 180;
  const Incline roll = on_incline(10.0, 0.5, 0.1);
  const double a_roll = 5.0 / 7.0 * g * (std::sin(th) - 0.1 * std::cos(th));
  // 3 %: the start-up transient (tangential spring loading) over 0.02 s.
  EXPECT_NEAR(roll.accel, a_roll, 0.03 * a_roll);
  EXPECT_LT(std::fabs(roll.slip_ratio), 0.01);
  // With μ < 2/7 tan θ it slides: a = g (sin θ − μ cos θ), and it spins slower than v/r.
  const double th2 = 30.0 * std::numbers::pi / 180;
  const Incline slide = on_incline(30.0, 0.1, 0.0);  // 2/7 tan 30° = 0.165 > 0.1
  const double a_slide = g * (std::sin(th2) - 0.1 * std::cos(th2));
  EXPECT_NEAR(slide.accel, a_slide, 0.02 * a_slide);
  EXPECT_GT(slide.slip_ratio, 0.1);
}

}  // namespace
}  // namespace icedrill::engine
