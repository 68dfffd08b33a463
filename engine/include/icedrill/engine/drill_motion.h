// The drill's rigid motion: rotation about its axis and axial feed, staged by phases (drill
// to a depth or for a time, dwell, lift). Each phase has constant rate, so the placement at
// any time is exact (no integration error accumulates over millions of steps).
#pragma once

#include <string>
#include <vector>

namespace icedrill::engine {

struct MotionPhase {
  enum class Kind { kDrill, kDwell, kLift } kind = Kind::kDrill;
  double duration = 0.0;    // s (for a drill-to-depth phase: depth / feed)
  double omega = 0.0;       // rad/s, positive = clockwise seen from above (screws in)
  double feed_speed = 0.0;  // m/s, positive downward (lift phases are negative)
};

struct DrillState {
  double tip_z = 0.0;       // z of the bit's lowest point [m]
  double angle = 0.0;       // turned angle, same sense as omega [rad]
  double omega = 0.0;       // rad/s
  double feed_speed = 0.0;  // m/s, positive downward
  int phase = 0;            // index of the current phase (phases.size() after the last)
};

class DrillMotion {
 public:
  DrillMotion() = default;
  DrillMotion(double tip_z0, std::vector<MotionPhase> phases);
  // Placement at time t (after the last phase the drill holds still).
  DrillState at(double t) const;
  // The lowest tip position reached at or before time t (lift phases do not raise it).
  double deepest_until(double t) const;
  double start_tip_z() const { return tip_z0_; }
  double total_duration() const { return starts_.empty() ? 0.0 : starts_.back(); }
  const std::vector<MotionPhase>& phases() const { return phases_; }

 private:
  double tip_z0_ = 0.0;
  std::vector<MotionPhase> phases_;
  std::vector<double> starts_, z_at_, angle_at_;  // at each phase start; size phases+1
};

}  // namespace icedrill::engine
