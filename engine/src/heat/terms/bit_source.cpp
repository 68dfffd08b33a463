// A bit heat source tied to the drive (PHYSICS.md §2): the contact law's frictional power can
// be far below what a real auger draws, most of which ends as heat at the bit. Either
// P = η · torque · ω (mode "drive_power", from the mechanics' mean torque·ω over the step) or
// P = specific cutting energy × volumetric removal rate π r_o² · feed while the bit is below
// the bed surface (mode "specific_energy"). The heat goes into the first `elements` elements.
#include <algorithm>
#include <numbers>

#include "../heat_term.h"

namespace icedrill::engine::heat {
namespace {

class BitSource final : public HeatTerm {
 public:
  explicit BitSource(const TermSetup& s)
      : line_(s.ledger.add("bit_source", Ledger::Kind::kSource)), geom_(s.geom) {
    s.check_keys({"mode", "efficiency", "specific_energy_j_per_m3", "elements"});
    const auto mode = s.text("mode", "drive_power", {"drive_power", "specific_energy"});
    const LaneRow eta = s.number("efficiency", 0.5, 0.0, 1.0);
    const LaneRow sce = s.number("specific_energy_j_per_m3", 0.0, 0.0, 1e12);
    elements_ = s.bit_elements();
    const int L = s.lane_count();
    drive_.resize(L);
    cutting_.resize(L);
    for (int l = 0; l < L; ++l) {
      const bool drive = mode[static_cast<std::size_t>(l)] == "drive_power";
      drive_(l) = drive ? eta(l) * s.on(l) : 0.0;
      cutting_(l) = drive ? 0.0 : sce(l) * s.on(l);
    }
    heat_.resize(L);
  }

  void apply(StepContext& ctx) override {
    const double torque_power = std::max(ctx.in.torque_omega_mean, 0.0);
    const double r = ctx.drill.outer_radius;
    const bool cutting = ctx.drill.tip_z < geom_.mech.bed_top_z;
    const double removal =
        cutting ? std::numbers::pi * r * r * std::max(ctx.drill.feed_speed, 0.0) : 0.0;
    heat_ = (drive_ * torque_power + cutting_ * removal) * ctx.dt_sub;
    add_to_bit(ctx, heat_, elements_);
    ctx.ledger.book(line_, heat_);
  }

 private:
  int line_;
  const BodyGeometry& geom_;
  int elements_ = 1;
  LaneRow drive_, cutting_, heat_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(bit_source) {
  return std::make_unique<BitSource>(setup);
}

}  // namespace icedrill::engine::heat
