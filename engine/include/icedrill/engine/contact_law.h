// The Hertz–Mindlin contact law with Coulomb friction, viscous damping from the coefficient
// of restitution and constant-directional-torque rolling friction, written on plain doubles
// so that the pair, wall and mesh loops all inline the same arithmetic.
//
// Model (the LIGGGHTS 3.8 `hertz tangential history rolling_friction cdt` family):
//   kn = 4/3 E* sqrt(R* δ), Fn = kn δ − γn vn,  γn = d sqrt(2 E* sqrt(R* δ) m*)
//   kt = 8 G* sqrt(R* δ),   ξ += vt dt (projected onto the tangent plane each step),
//   Ft = −kt ξ − γt vt,     γt = d sqrt(kt m*),  |kt ξ| ≤ μ|Fn| (ξ rescaled when sliding)
//   Mr = −μr (kn δ) R* ω_rel/|ω_rel| with its twisting part removed  (CDT rolling model)
// d = 2 sqrt(5/6)|β| (see material.h for how β follows from the restitution and how
// tensile normal force is handled).
#pragma once

#include <cmath>

#include "icedrill/engine/material.h"

namespace icedrill::engine {

// Power dissipated at one contact, by channel [W].
struct ContactPower {
  double sliding = 0.0, normal_damping = 0.0, tangential_damping = 0.0, rolling = 0.0;
};

struct ContactForce {
  double fx, fy, fz;  // force on body i [N]
  double cx, cy, cz;  // n × Ft: torque on a body of radius r is −r (n × Ft)
  double mx, my, mz;  // rolling torque on body i (body j gets −M) [N·m]
  double a;           // elastic contact radius sqrt(R* δ) [m]
  double fn;          // normal force magnitude (after clamping) [N]
  ContactPower power;
};

// What the whole step's kick (every force and torque on the bodies, not this contact's alone)
// adds over half a step to the relative velocity at the contact point (dv) and to the
// relative spin (dw): the dissipated power is booked at these full-step velocities.
struct FullStepKick {
  double dvx = 0.0, dvy = 0.0, dvz = 0.0, dwx = 0.0, dwy = 0.0, dwz = 0.0;
};

// n: unit normal pointing from body j to body i; vr = velocity of i's surface point minus
// j's at the contact; wr = ω_i − ω_j; shear: the tangential history ξ (in/out);
// sqrt_m_eff = sqrt(m*) (precomputed per pair by the callers); full: read only when kPower
// asks for the dissipated power.
//
// Dissipated power and the time step. The forces of a step are evaluated with the half-step
// velocities of velocity Verlet, but the energy a force exchanges over the step is F·v at
// the full step, v + (dt/2) F/m with F the body's whole force. Booked with the half-step
// velocity, the dissipation is off by a first-order term; for the CDT rolling torque, whose
// direction follows the sign of ω_rel, it is worse: at rest ω_rel chatters about zero, and
// −M·ω_rel at the half step books |M|·|ω_rel| every step although the spin energy only
// oscillates. Each channel's power is therefore evaluated at the full step with `full`, the
// kick of every force on the bodies (exact: the booked heat is the energy the step's kicks
// take out; zero by default, the half-step velocities). The particle–particle kernel
// (pair_batch.cpp) estimates it with each contact's own kick instead, e.g. rolling
// −M·(ω_rel + dt/2 · M·Σ 1/I): exact for a body with one contact, wrong for a body held
// between several, whose large opposing forces' own kicks do not happen (docs/engine.md).
template <bool kPower>
inline void hertz_mindlin(const PairConstants& pc, double nx, double ny, double nz, double delta,
                          double r_eff, double sqrt_m_eff, double vrx, double vry, double vrz,
                          double wrx, double wry, double wrz, double dt, double* shear,
                          ContactForce& out, const FullStepKick& full = FullStepKick{}) {
  const double sq = std::sqrt(r_eff * delta);
  const double q = std::sqrt(sq);  // (R* δ)^(1/4): both damping coefficients scale with it
  const double sm = sqrt_m_eff;
  const double kn = (4.0 / 3.0) * pc.e_star * sq;
  const double kt = 8.0 * pc.g_star * sq;
  const double vn = vrx * nx + vry * ny + vrz * nz;
  const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;

  const double fn_el = kn * delta;
  const double gn = pc.damp_n * sm * q;  // d sqrt(2 E* sqrt(R*δ) m*)
  double fn_d = -gn * vn;
  double fn = fn_el + fn_d;
  if (pc.clamp_tensile && fn < 0.0) {
    fn = 0.0;
    fn_d = -fn_el;
  }

  // Keep ξ in the current tangent plane (the contact frame turns): remove its normal part,
  // as LIGGGHTS and LAMMPS do.
  const double sn = shear[0] * nx + shear[1] * ny + shear[2] * nz;
  const double sx = shear[0] - sn * nx + vtx * dt;
  const double sy = shear[1] - sn * ny + vty * dt;
  const double sz = shear[2] - sn * nz + vtz * dt;

  double ftx = -kt * sx, fty = -kt * sy, ftz = -kt * sz;
  const double fs2 = ftx * ftx + fty * fty + ftz * ftz;
  const double fmax = pc.friction * std::fabs(fn);
  const double gt = pc.damp_t * sm * q;  // d sqrt(kt m*)
  bool sliding = false;
  if (fs2 > fmax * fmax) {
    const double ratio = fmax / std::sqrt(fs2);
    shear[0] = sx * ratio;
    shear[1] = sy * ratio;
    shear[2] = sz * ratio;
    ftx *= ratio;
    fty *= ratio;
    ftz *= ratio;
    sliding = true;
  } else {
    shear[0] = sx;
    shear[1] = sy;
    shear[2] = sz;
    ftx -= gt * vtx;
    fty -= gt * vty;
    ftz -= gt * vtz;
  }

  out.fx = fn * nx + ftx;
  out.fy = fn * ny + fty;
  out.fz = fn * nz + ftz;
  out.cx = ny * ftz - nz * fty;
  out.cy = nz * ftx - nx * ftz;
  out.cz = nx * fty - ny * ftx;
  out.a = sq;
  out.fn = fn;

  out.mx = out.my = out.mz = 0.0;
  const double wr2 = wrx * wrx + wry * wry + wrz * wrz;
  if (pc.rolling > 0.0 && wr2 > 0.0) {
    const double s = -pc.rolling * fn_el * r_eff / std::sqrt(wr2);
    double mx = s * wrx, my = s * wry, mz = s * wrz;
    const double mn = mx * nx + my * ny + mz * nz;
    mx -= mn * nx;
    my -= mn * ny;
    mz -= mn * nz;
    out.mx = mx;
    out.my = my;
    out.mz = mz;
  }
  if constexpr (kPower) {
    // Full-step relative velocities (see above).
    const double ux = vrx + full.dvx, uy = vry + full.dvy, uz = vrz + full.dvz;
    const double vn_full = ux * nx + uy * ny + uz * nz;
    const double vfx = ux - vn_full * nx, vfy = uy - vn_full * ny, vfz = uz - vn_full * nz;
    out.power.normal_damping = -fn_d * vn_full;
    if (sliding) {
      out.power.sliding = -(ftx * vfx + fty * vfy + ftz * vfz);
      out.power.tangential_damping = 0.0;
    } else {
      out.power.sliding = 0.0;
      out.power.tangential_damping = gt * (vtx * vfx + vty * vfy + vtz * vfz);
    }
    out.power.rolling =
        -(out.mx * (wrx + full.dwx) + out.my * (wry + full.dwy) + out.mz * (wrz + full.dwz));
  }
}

}  // namespace icedrill::engine
