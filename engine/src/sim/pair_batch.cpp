#include "pair_batch.h"

#include <cmath>

namespace icedrill::engine::detail {
namespace {

// One loop over the batch; every branch of hertz_mindlin() is a selection here, so the loop
// body is straight-line code that vectorises. Divisions and square roots whose result a
// selection throws away get a harmless argument (no 0/0 even in discarded lanes).
template <bool kArea, bool kPower>
[[gnu::always_inline]] inline void batch_law(PairBatch& b, int m, const PairConstants& pc,
                                             double dt) {
  const double e43 = (4.0 / 3.0) * pc.e_star, g8 = 8.0 * pc.g_star;
  const double damp_n = pc.damp_n, damp_t = pc.damp_t, mu = pc.friction, mur = pc.rolling;
  const bool clamp = pc.clamp_tensile, rolling_on = pc.rolling > 0.0;
  const double h = 0.5 * dt;
#pragma omp simd
  for (int c = 0; c < m; ++c) {
    const double dist = std::sqrt(b.r2[c]);
    const double inv = 1.0 / dist;
    const double nx = b.dx[c] * inv, ny = b.dy[c] * inv, nz = b.dz[c] * inv;
    const double ri = b.ri[c], rj = b.rj[c];
    const double delta = (ri + rj) - dist;
    const double cwx = ri * b.wxi[c] + rj * b.wxj[c], cwy = ri * b.wyi[c] + rj * b.wyj[c],
                 cwz = ri * b.wzi[c] + rj * b.wzj[c];
    const double vrx = b.dvx[c] - (cwy * nz - cwz * ny);
    const double vry = b.dvy[c] - (cwz * nx - cwx * nz);
    const double vrz = b.dvz[c] - (cwx * ny - cwy * nx);
    const double wrx = b.wxi[c] - b.wxj[c], wry = b.wyi[c] - b.wyj[c], wrz = b.wzi[c] - b.wzj[c];
    const double r_eff = b.reff[c], sm = b.sqm[c];

    const double sq = std::sqrt(r_eff * delta);
    const double q = std::sqrt(sq);
    const double kn = e43 * sq;
    const double kt = g8 * sq;
    const double vn = vrx * nx + vry * ny + vrz * nz;
    const double vtx = vrx - vn * nx, vty = vry - vn * ny, vtz = vrz - vn * nz;

    const double fn_el = kn * delta;
    const double gn = damp_n * sm * q;
    const double fn_raw = fn_el + (-gn * vn);
    const bool tensile = clamp && fn_raw < 0.0;
    const double fn_d = tensile ? -fn_el : -gn * vn;
    const double fn = tensile ? 0.0 : fn_raw;

    const double s0 = b.sx[c], s1 = b.sy[c], s2 = b.sz[c];
    const double sn = s0 * nx + s1 * ny + s2 * nz;
    const double sx = s0 - sn * nx + vtx * dt;
    const double sy = s1 - sn * ny + vty * dt;
    const double sz = s2 - sn * nz + vtz * dt;

    const double ftx0 = -kt * sx, fty0 = -kt * sy, ftz0 = -kt * sz;
    const double fs2 = ftx0 * ftx0 + fty0 * fty0 + ftz0 * ftz0;
    const double fmax = mu * std::fabs(fn);
    const double gt = damp_t * sm * q;
    const bool sliding = fs2 > fmax * fmax;
    const double ratio = sliding ? fmax / std::sqrt(sliding ? fs2 : 1.0) : 1.0;
    b.sx[c] = sliding ? sx * ratio : sx;
    b.sy[c] = sliding ? sy * ratio : sy;
    b.sz[c] = sliding ? sz * ratio : sz;
    const double ftx = sliding ? ftx0 * ratio : ftx0 - gt * vtx;
    const double fty = sliding ? fty0 * ratio : fty0 - gt * vty;
    const double ftz = sliding ? ftz0 * ratio : ftz0 - gt * vtz;

    b.fx[c] = fn * nx + ftx;
    b.fy[c] = fn * ny + fty;
    b.fz[c] = fn * nz + ftz;
    const double cx = ny * ftz - nz * fty;
    const double cy = nz * ftx - nx * ftz;
    const double cz = nx * fty - ny * ftx;

    const double wr2 = wrx * wrx + wry * wry + wrz * wrz;
    const bool rolls = rolling_on && wr2 > 0.0;
    const double s = rolls ? -mur * fn_el * r_eff / std::sqrt(rolls ? wr2 : 1.0) : 0.0;
    const double mx0 = s * wrx, my0 = s * wry, mz0 = s * wrz;
    const double mn = mx0 * nx + my0 * ny + mz0 * nz;
    const double mx = rolls ? mx0 - mn * nx : 0.0;
    const double my = rolls ? my0 - mn * ny : 0.0;
    const double mz = rolls ? mz0 - mn * nz : 0.0;

    b.tix[c] = -ri * cx + mx;
    b.tiy[c] = -ri * cy + my;
    b.tiz[c] = -ri * cz + mz;
    b.tjx[c] = -rj * cx - mx;
    b.tjy[c] = -rj * cy - my;
    b.tjz[c] = -rj * cz - mz;
    if constexpr (kArea) b.a[c] = sq;
    if constexpr (kPower) {
      const double vn_full = vn + h * b.mob_n[c] * fn;
      const double ht = h * b.mob_t[c];
      const double vfx = vtx + ht * ftx, vfy = vty + ht * fty, vfz = vtz + ht * ftz;
      b.p_ndamp[c] = -fn_d * vn_full;
      const double ftv = ftx * vfx + fty * vfy + ftz * vfz;
      const double vtv = vtx * vfx + vty * vfy + vtz * vfz;
      b.p_slide[c] = sliding ? -ftv : 0.0;
      b.p_tdamp[c] = sliding ? 0.0 : gt * vtv;
      const double hr = h * b.mob_r[c];
      b.p_roll[c] = -(mx * (wrx + hr * mx) + my * (wry + hr * my) + mz * (wrz + hr * mz));
    }
  }
}

}  // namespace

// Where GCC can build them, clones for AVX2+FMA and AVX-512 CPUs are chosen at load time;
// elsewhere the portable build runs.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(ICEDRILL_NO_CLONES)
#define ICEDRILL_CLONES \
  __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define ICEDRILL_CLONES
#endif

ICEDRILL_CLONES
static void batch_forces(PairBatch& b, int m, const PairConstants& pc, double dt) {
  batch_law<false, false>(b, m, pc, dt);
}

ICEDRILL_CLONES
static void batch_forces_area(PairBatch& b, int m, const PairConstants& pc, double dt) {
  batch_law<true, false>(b, m, pc, dt);
}

ICEDRILL_CLONES
static void batch_forces_power(PairBatch& b, int m, const PairConstants& pc, double dt) {
  batch_law<true, true>(b, m, pc, dt);
}

void pair_batch_forces(PairBatch& b, int m, const PairConstants& pc, double dt,
                       BatchExtras extras) {
  switch (extras) {
    case BatchExtras::kNone:
      batch_forces(b, m, pc, dt);
      break;
    case BatchExtras::kArea:
      batch_forces_area(b, m, pc, dt);
      break;
    case BatchExtras::kAreaAndPower:
      batch_forces_power(b, m, pc, dt);
      break;
  }
}

}  // namespace icedrill::engine::detail
