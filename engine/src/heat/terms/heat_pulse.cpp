// A short burst of heat into the bit: a chip wedged between bit and borehole wall, a brief
// stall of the auger, anything that dumps energy at the bit for a moment and stops. Constant
// power P into the first `elements` elements over [start_s, start_s + duration_s]; each
// sub-step gets P times its overlap with that window, so the pulse's energy P · duration is
// exact whatever the step. Not a candidate of the diagnosis's library: the concealed
// benchmark hides it as an effect outside the library (docs/diagnose.md).
#include <algorithm>

#include "../heat_term.h"

namespace icedrill::engine::heat {
namespace {

class HeatPulse final : public HeatTerm {
 public:
  explicit HeatPulse(const TermSetup& s)
      : line_(s.ledger.add("heat_pulse", Ledger::Kind::kSource)) {
    s.check_keys({"power_w", "start_s", "duration_s", "elements"});
    power_ = s.on * s.number("power_w", 0.0, 0.0, 1e6);
    start_ = s.number("start_s", 0.0, 0.0, 1e7);
    end_ = start_ + s.number("duration_s", 0.0, 0.0, 1e7);
    elements_ = s.bit_elements();
    heat_.resize(s.lane_count());
  }

  void apply(StepContext& ctx) override {
    for (int l = 0; l < ctx.state.lanes; ++l) {
      const double a = ctx.sub_t0(l), b = a + ctx.dt_sub(l);
      heat_(l) = power_(l) * std::max(0.0, std::min(b, end_(l)) - std::max(a, start_(l)));
    }
    add_to_bit(ctx, heat_, elements_);
    ctx.ledger.book(line_, heat_);
  }

 private:
  int line_;
  int elements_ = 1;
  LaneRow power_, start_, end_, heat_;
};

}  // namespace

ICEDRILL_HEAT_TERM_FACTORY(heat_pulse) {
  return std::make_unique<HeatPulse>(setup);
}

}  // namespace icedrill::engine::heat
