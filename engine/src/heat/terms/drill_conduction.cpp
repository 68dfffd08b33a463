// Particle–drill contact conduction: Eq. 1 with the harmonic mean of the particle's and the
// drill's conductivities, 2 k_p k_d / (k_p + k_d), and the contact radius from the
// particle–steel E*, corrected for the particle's reduced stiffness like particle contacts.
#include <vector>

#include "../heat_term.h"
#include "contact_moduli.h"

namespace icedrill::engine::heat {
namespace {

class DrillConduction final : public HeatTerm {
 public:
  explicit DrillConduction(const TermSetup& s)
      : exchange_(s.ledger.add("particles_to_drill", Ledger::Kind::kInfo)) {
    s.check_keys({"area_correction", "real_shear_modulus", "real_poisson",
                  "real_drill_shear_modulus", "real_drill_poisson"});
    const int L = s.lane_count();
    const LaneRow correct = s.flag("area_correction", true);
    const LaneRow g_real = s.number("real_shear_modulus", 3e9, 1e3, 1e13);
    const LaneRow nu_real = s.number("real_poisson", 0.25, 0.0, 0.5);
    const LaneRow gd_real = s.number("real_drill_shear_modulus", 8e10, 1e3, 1e13);
    const LaneRow nud_real = s.number("real_drill_poisson", 0.25, 0.0, 0.5);
    const auto& m = s.geom.mech;
    coef_.resize(L);
    k_.resize(L);
    varying_.resize(L);
    for (int l = 0; l < L; ++l) {
      double corr = 1.0;
      if (correct(l) > 0.0) {
        const double e_sim =
            effective_modulus(m.soil_youngs_sim, m.soil_poisson, m.drill_youngs, m.drill_poisson);
        const double e_real =
            effective_modulus(youngs_from_shear(g_real(l), nu_real(l)), nu_real(l),
                              youngs_from_shear(gd_real(l), nud_real(l)), nud_real(l));
        corr = radius_correction(e_sim, e_real);
      }
      coef_(l) = 2.0 * corr * s.on(l);
      const auto& lane = s.lanes[static_cast<std::size_t>(l)];
      const double kp = lane.soil.conductivity, kd = lane.drill.conductivity;
      k_(l) = 2.0 * kp * kd / (kp + kd);
      varying_(l) = (lane.soil.k.is_constant() && lane.drill.k.is_constant()) ? 0.0 : 1.0;
    }
    any_varying_ = (varying_ * s.on).maxCoeff() > 0.0;
    tmp_.resize(L);
    keff_.resize(L);
    acc_.resize(L);
  }

  void add_rate(const StepContext& ctx, LaneRow& rate) override {
    const auto& st = ctx.state;
    // Only the particles at the drill matter: sum_p_ is kept zero between steps and only
    // their entries are touched (no pass over all particles for a few hundred contacts).
    sum_p_.resize(static_cast<std::size_t>(st.n), 0.0);
    sum_d_.assign(static_cast<std::size_t>(st.elements), 0.0);
    for (const auto& c : ctx.in.drill) {
      const double a = c.radius_time / ctx.dt;
      sum_p_[static_cast<std::size_t>(c.particle)] += a;
      sum_d_[static_cast<std::size_t>(c.element)] += a;
    }
    LaneRow kmax = k_;
    if (any_varying_) {
      const LaneRow kp = st.conductivity.colwise().maxCoeff();
      const LaneRow kd = st.drill_conductivity.colwise().maxCoeff();
      // The harmonic mean is below the larger of the two, so 2·max bounds it.
      kmax = (varying_ > 0.0).select(2.0 * kp.max(kd), k_);
    }
    LaneRow worst = LaneRow::Zero(st.lanes);
    for (const auto& c : ctx.in.drill) {  // a particle listed twice gives the same maximum
      const double s = sum_p_[static_cast<std::size_t>(c.particle)];
      if (s > 0.0) worst = worst.max(s / st.capacity.row(c.particle));
    }
    for (const auto& c : ctx.in.drill) sum_p_[static_cast<std::size_t>(c.particle)] = 0.0;
    for (int e = 0; e < st.elements; ++e) {
      const double s = sum_d_[static_cast<std::size_t>(e)];
      if (s > 0.0) worst = worst.max(s / st.drill_capacity.row(e));
    }
    rate += coef_ * kmax * worst;
  }

  void apply(StepContext& ctx) override {
    const auto& st = ctx.state;
    const auto& T = st.temperature;
    const auto& Td = st.drill_temperature;
    const LaneRow c = coef_ * ctx.dt_sub;
    acc_.setZero();
    for (const auto& x : ctx.in.drill) {
      const double a = x.radius_time / ctx.dt;
      if (!(a > 0.0)) continue;
      if (any_varying_) {
        const auto kp = st.conductivity.row(x.particle);
        const auto kd = st.drill_conductivity.row(x.element);
        keff_ = (varying_ > 0.0).select(2.0 * kp * kd / (kp + kd), k_);
        tmp_ = (a * c) * keff_ * (Td.row(x.element) - T.row(x.particle));
      } else {
        tmp_ = (a * c) * k_ * (Td.row(x.element) - T.row(x.particle));
      }
      ctx.d_energy.row(x.particle) += tmp_;
      ctx.d_drill_energy.row(x.element) -= tmp_;
      acc_ += tmp_;
    }
    ctx.ledger.book(exchange_, -acc_);
  }

 private:
  int exchange_;
  LaneRow coef_, k_, varying_, tmp_, keff_, acc_;
  bool any_varying_ = false;
  std::vector<double> sum_p_, sum_d_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(drill_conduction) {
  return std::make_unique<DrillConduction>(setup);
}

}  // namespace icedrill::engine::heat
