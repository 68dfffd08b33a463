// Particle–particle contact conduction, the paper's Eq. 1: Q = 2 k (T_j − T_i) a, with the
// elastic contact radius a from the mechanics (its time integral over the step) and the
// contact-radius correction for reduced stiffness (on by default).
#include <algorithm>
#include <vector>

#include "../heat_term.h"
#include "contact_moduli.h"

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
    tmp_.resize(L);
    keff_.resize(L);
  }

  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    const auto& st = ctx.state;
    sum_a_.assign(static_cast<std::size_t>(st.n), 0.0);
    for (const auto& p : ctx.in.pairs) {
      const double a = p.radius_time / ctx.dt;
      sum_a_[static_cast<std::size_t>(p.i)] += a;
      sum_a_[static_cast<std::size_t>(p.j)] += a;
    }
    LaneRow kmax = k_;
    if (any_varying_) kmax = (varying_ > 0.0).select(st.conductivity.colwise().maxCoeff(), k_);
    LaneRow worst = LaneRow::Zero(st.lanes);
    for (int i = 0; i < st.n; ++i) {
      const double s = sum_a_[static_cast<std::size_t>(i)];
      if (s > 0.0) worst = worst.max(s / st.capacity.row(i));
    }
    rate += coef_ * kmax * worst;
  }

  void apply(StepContext& ctx) override {
    const auto& st = ctx.state;
    const auto& T = st.temperature;
    const auto& K = st.conductivity;
    const LaneRow c = coef_ * ctx.dt_sub;
    for (const auto& p : ctx.in.pairs) {
      const double a = p.radius_time / ctx.dt;
      if (!(a > 0.0)) continue;
      if (any_varying_) {
        keff_ =
            (varying_ > 0.0).select(2.0 * K.row(p.i) * K.row(p.j) / (K.row(p.i) + K.row(p.j)), k_);
        tmp_ = (a * c) * keff_ * (T.row(p.j) - T.row(p.i));
      } else {
        tmp_ = (a * c) * k_ * (T.row(p.j) - T.row(p.i));
      }
      ctx.d_energy.row(p.i) += tmp_;
      ctx.d_energy.row(p.j) -= tmp_;
    }
  }

 private:
  LaneRow coef_, k_, varying_, tmp_, keff_;
  bool any_varying_ = false;
  std::vector<double> sum_a_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(contact_conduction) {
  return std::make_unique<ContactConduction>(setup);
}

}  // namespace icedrill::engine::heat
