// The particle–particle contact law evaluated on a batch of touching pairs at once.
//
// Dem::pair_forces walks the neighbour list, keeps the entries whose spheres overlap and
// copies what the law needs into a PairBatch (structure of arrays); pair_batch_forces then
// evaluates the Hertz–Mindlin law of contact_law.h for the whole batch in one loop without
// branches, so that the compiler runs it on vector registers (2, 4 or 8 contacts per
// instruction, chosen at run time for the CPU at hand); the caller scatters the forces,
// torques and new tangential histories back. The arithmetic is that of hertz_mindlin(),
// operation for operation, with its branches turned into selections.
#pragma once

#include <cstdint>

#include "icedrill/engine/material.h"

namespace icedrill::engine::detail {

inline constexpr int kPairBatch = 64;

struct alignas(64) PairBatch {
  static constexpr int N = kPairBatch;
  // Filled by the caller for each touching pair b (i < j in the list).
  std::int32_t k[N], i[N], j[N];                          // list entry and the two particles
  double dx[N], dy[N], dz[N];                             // x_i − x_j
  double r2[N];                                           // |x_i − x_j|²
  double ri[N], rj[N];                                    // radii
  double dvx[N], dvy[N], dvz[N];                          // v_i − v_j
  double wxi[N], wyi[N], wzi[N], wxj[N], wyj[N], wzj[N];  // spins
  double reff[N], sqm[N];                                 // R* and sqrt(m*)
  double sx[N], sy[N], sz[N];                             // tangential history in; the new one out
  double mob_n[N], mob_t[N], mob_r[N];                    // mobilities (read only with power)
  // Results.
  double fx[N], fy[N], fz[N];                            // force on i (j gets −f)
  double tix[N], tiy[N], tiz[N];                         // torque on i
  double tjx[N], tjy[N], tjz[N];                         // torque on j
  double a[N];                                           // elastic contact radius sqrt(R* δ)
  double p_slide[N], p_ndamp[N], p_tdamp[N], p_roll[N];  // dissipated power by channel
};

// What a batch evaluation computes beyond forces, torques and histories.
enum class BatchExtras { kNone, kArea, kAreaAndPower };

// Evaluates contacts [0, m) of b: kArea adds the contact radius a, kAreaAndPower also the
// dissipated power by channel (which reads the mobilities).
void pair_batch_forces(PairBatch& b, int m, const PairConstants& pc, double dt, BatchExtras extras);

}  // namespace icedrill::engine::detail
