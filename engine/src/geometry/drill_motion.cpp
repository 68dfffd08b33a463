#include "icedrill/engine/drill_motion.h"

#include <algorithm>

namespace icedrill::engine {

DrillMotion::DrillMotion(double tip_z0, std::vector<MotionPhase> phases)
    : tip_z0_(tip_z0), phases_(std::move(phases)) {
  starts_.push_back(0.0);
  z_at_.push_back(tip_z0_);
  angle_at_.push_back(0.0);
  for (const MotionPhase& p : phases_) {
    starts_.push_back(starts_.back() + p.duration);
    z_at_.push_back(z_at_.back() - p.feed_speed * p.duration);
    angle_at_.push_back(angle_at_.back() + p.omega * p.duration);
  }
}

DrillState DrillMotion::at(double t) const {
  DrillState s;
  s.tip_z = tip_z0_;
  if (starts_.empty()) return s;  // default-constructed: no motion
  const std::size_t n = phases_.size();
  std::size_t k = 0;
  while (k < n && t >= starts_[k + 1]) ++k;
  if (k == n) {
    s.tip_z = z_at_[n];
    s.angle = angle_at_[n];
    s.phase = static_cast<int>(n);
    return s;
  }
  const double tau = t - starts_[k];
  const MotionPhase& p = phases_[k];
  s.tip_z = z_at_[k] - p.feed_speed * tau;
  s.angle = angle_at_[k] + p.omega * tau;
  s.omega = p.omega;
  s.feed_speed = p.feed_speed;
  s.phase = static_cast<int>(k);
  return s;
}

double DrillMotion::deepest_until(double t) const {
  double z = tip_z0_;
  for (std::size_t k = 0; k < phases_.size() && t > starts_[k]; ++k) z = std::min(z, z_at_[k]);
  return std::min(z, at(t).tip_z);
}

}  // namespace icedrill::engine
