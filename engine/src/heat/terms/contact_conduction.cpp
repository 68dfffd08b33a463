// Particle–particle contact conduction, the paper's Eq. 1: Q = 2 k (T_j − T_i) a, with the
// elastic contact radius a from the mechanics (its time integral over the step) and the
// contact-radius correction for reduced stiffness (on by default).
#include <algorithm>
#include <vector>

#include "../heat_term.h"
#include "contact_moduli.h"
#include "icedrill/core/error.h"

namespace icedrill::engine::heat {
namespace {

class ContactConduction final : public HeatTerm {
 public:
  explicit ContactConduction(const TermSetup& s) {
    s.check_keys({"area_correction", "real_shear_modulus", "real_poisson"});
    const int L = s.lane_count();
    const LaneRow correct = s.flag("area_correction", true);
    const LaneRow g_real = s.number("real_shear_modulus", 3e9, 1e3, 1e13);
    const LaneRow nu_real = s.number("real_poisson", 0.25, 0.0, 0.5);
    const auto& m = s.geom.mech;
    coef_.resize(L);
    k_.resize(L);
    varying_.resize(L);
    for (int l = 0; l < L; ++l) {
      double corr = 1.0;
      if (correct(l) > 0.0) {
        const double e_sim =
            effective_modulus(m.soil_youngs_sim, m.soil_poisson, m.soil_youngs_sim, m.soil_poisson);
        const double e_real_1 = youngs_from_shear(g_real(l), nu_real(l));
        corr =
            radius_correction(e_sim, effective_modulus(e_real_1, nu_real(l), e_real_1, nu_real(l)));
      }
      coef_(l) = 2.0 * corr * s.on(l);
      const auto& soil = s.lanes[static_cast<std::size_t>(l)].soil;
      k_(l) = soil.conductivity;
      varying_(l) = soil.k.is_constant() ? 0.0 : 1.0;
    }
    any_varying_ = (varying_ * s.on).maxCoeff() > 0.0;
    c_.resize(L);
    worst_.resize(L);
  }

  // Also stores each contact's mean radius over the step (a = ∫a dt / dt), which apply()
  // reuses in every sub-step (the model calls add_rate() once per thermal step, before them).
  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    const auto& st = ctx.state;
    const auto& pairs = ctx.in.pairs;
    const std::size_t m = pairs.size();
    radius_.resize(m);
    sum_a_.assign(static_cast<std::size_t>(st.n), 0.0);
    double* __restrict sum = sum_a_.data();
    for (std::size_t q = 0; q < m; ++q) {
      const double a = pairs[q].radius_time / ctx.dt;
      radius_[q] = a;
      sum[pairs[q].i] += a;
      sum[pairs[q].j] += a;
    }
    LaneRow kmax = k_;
    if (any_varying_) kmax = (varying_ > 0.0).select(st.conductivity.colwise().maxCoeff(), k_);
    const int L = st.lanes;
    worst_.setZero(L);
    double* __restrict worst = worst_.data();
    const double* __restrict cap = st.capacity.data();
    for (int i = 0; i < st.n; ++i) {
      const double s = sum[i];
      if (!(s > 0.0)) continue;
      const double* ci = cap + std::size_t(i) * std::size_t(L);
      for (int l = 0; l < L; ++l) worst[l] = std::max(worst[l], s / ci[l]);
    }
    rate += coef_ * kmax * worst_;
  }

  void apply(StepContext& ctx) override {
    const auto& st = ctx.state;
    if (radius_.size() != ctx.in.pairs.size())
      throw core::InternalError("heat: contact_conduction applied before add_rate()");
    c_ = coef_ * ctx.dt_sub;
    if (any_varying_)
      flux<true>(ctx, st);
    else if (st.lanes == 1)
      flux<false, 1>(ctx, st);
    else
      flux<false>(ctx, st);
  }

 private:
  // Q = ((a c) k) (T_j − T_i) per lane and contact, c = 2 · correction · dt_sub (the same
  // operations in the same order as a one-lane run, so lanes match separate runs to the bit).
  // kFixedLanes > 0: the lane count known at compile time (one lane: no inner loop).
  template <bool kVarying, int kFixedLanes = 0>
  void flux(StepContext& ctx, const ThermalState& st) {
    const int L = kFixedLanes > 0 ? kFixedLanes : st.lanes;
    const auto& pairs = ctx.in.pairs;
    const std::size_t m = pairs.size();
    const double* __restrict T = st.temperature.data();
    const double* __restrict K = st.conductivity.data();
    double* __restrict dE = ctx.d_energy.data();
    const double* __restrict c = c_.data();
    const double* __restrict k = k_.data();
    const double* __restrict var = varying_.data();
    const double* __restrict rad = radius_.data();
    for (std::size_t q = 0; q < m; ++q) {
      const double a = rad[q];
      if (!(a > 0.0)) continue;
      const std::size_t i = std::size_t(pairs[q].i) * std::size_t(L),
                        j = std::size_t(pairs[q].j) * std::size_t(L);
      if constexpr (kVarying) {
        for (int l = 0; l < L; ++l) {
          double keff = k[l];
          if (var[l] > 0.0) keff = 2.0 * K[i + l] * K[j + l] / (K[i + l] + K[j + l]);
          const double flow = (a * c[l]) * keff * (T[j + l] - T[i + l]);
          dE[i + l] += flow;
          dE[j + l] -= flow;
        }
      } else {
        lanes_flux(L, a, c, k, T + i, T + j, dE + i, dE + j);
      }
    }
  }

  // One contact, all lanes. i ≠ j, so the two particles' rows do not overlap (restrict lets
  // the lane loop vectorise).
  static void lanes_flux(int L, double a, const double* __restrict c, const double* __restrict k,
                         const double* __restrict ti, const double* __restrict tj,
                         double* __restrict di, double* __restrict dj) {
    for (int l = 0; l < L; ++l) {
      const double flow = (a * c[l]) * k[l] * (tj[l] - ti[l]);
      di[l] += flow;
      dj[l] -= flow;
    }
  }

  LaneRow coef_, k_, varying_, c_, worst_;
  bool any_varying_ = false;
  std::vector<double> sum_a_, radius_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(contact_conduction) {
  return std::make_unique<ContactConduction>(setup);
}

}  // namespace icedrill::engine::heat
