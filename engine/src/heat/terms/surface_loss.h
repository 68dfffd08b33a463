// Heat lost from the exposed surfaces (the top layer of the bed, the drill above it), shared by
// the convection and radiation terms: per unit exposed area, a per-lane coefficient of the bed
// or of the drill times a driving difference of the surface's lane temperatures.
#pragma once

#include "../heat_term.h"

namespace icedrill::engine::heat {

// Books the loss of one sub-step on ledger line `line`; drive(T) gives the driving difference
// for a row of lane temperatures (an Eigen expression); q and acc are the caller's scratch rows.
template <class Drive>
void apply_surface_loss(StepContext& ctx, int line, const LaneRow& bed, const LaneRow& drill,
                        LaneRow& q, LaneRow& acc, Drive drive) {
  const auto& st = ctx.state;
  acc.setZero();
  for (int i = 0; i < st.n; ++i) {
    const double a = st.exposed_area[static_cast<std::size_t>(i)];
    if (!(a > 0.0)) continue;
    q = (a * bed) * drive(st.temperature.row(i)) * ctx.dt_sub;
    ctx.d_energy.row(i) -= q;
    acc += q;
  }
  for (int e = 0; e < st.elements; ++e) {
    const double a = st.drill_exposed_area[static_cast<std::size_t>(e)];
    if (!(a > 0.0)) continue;
    q = (a * drill) * drive(st.drill_temperature.row(e)) * ctx.dt_sub;
    ctx.d_drill_energy.row(e) -= q;
    acc += q;
  }
  ctx.ledger.book(line, acc);
}

}  // namespace icedrill::engine::heat
