// The one-way coupling between the engine's mechanics and its heat side. Mechanics never
// reads temperature; every thermal step it hands the heat side what happened at the
// contacts over that step (contact radius and dissipated energy integrated in time), and
// the heat side advances all of its lanes. This header is the whole contract between the
// two halves of the engine: neither includes the other's internals.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace icedrill::engine {

// A particle–particle contact over one thermal step. Integrals run over the mechanical
// steps of the thermal step during which the contact was closed.
struct PairExchange {
  std::int32_t i = 0;
  std::int32_t j = 0;
  double radius_time = 0.0;  // ∫ a dt, a = elastic contact radius sqrt(r* δ)   [m·s]
  double energy = 0.0;       // mechanical energy dissipated at the contact, all channels [J]
  // The same energy by channel (energy is their sum) [J]. Added by the mechanics side.
  double sliding = 0.0, normal_damping = 0.0, tangential_damping = 0.0, rolling = 0.0;
};

// A particle–drill contact: the drill element is the one whose axial slice holds the
// contact point (element 0 is the bit at the tip).
struct DrillExchange {
  std::int32_t particle = 0;
  std::int32_t element = 0;
  double radius_time = 0.0;  // ∫ a dt with the particle–steel E* and r* = particle radius
  double energy = 0.0;       // dissipated energy at this contact [J]
  // The same energy by channel (energy is their sum) [J]. Added by the mechanics side.
  double sliding = 0.0, normal_damping = 0.0, tangential_damping = 0.0, rolling = 0.0;
};

// A particle–container contact (cylinder wall id 0, floor id 1).
struct WallExchange {
  std::int32_t particle = 0;
  std::int32_t wall = 0;
  double radius_time = 0.0;
};

// What the heat side is told about one thermal step of length dt, from t0 to t0 + dt.
struct ThermalStepInput {
  double t0 = 0.0;
  double dt = 0.0;
  std::vector<PairExchange> pairs;
  std::vector<DrillExchange> drill;
  std::vector<WallExchange> walls;
  double drive_work = 0.0;  // ∫ (torque·ω + axial force·feed speed) dt over the step [J]
  double torque_omega_mean = 0.0;  // mean drive power over the step, torque·ω [W]
  double mean_omega = 0.0;         // rad/s over the step
};

// Read-only views of the particle state at the end of the thermal step (SI units).
struct ParticleView {
  std::span<const double> x, y, z;
  std::span<const double> radius;
  std::span<const double> mass;
  std::span<const std::int32_t> material;  // 0 = soil (the only particle material for now)
};

// The drill's placement at the end of the thermal step: axis along z through (axis_x,
// axis_y); the bit's lowest point at tip_z; element e covers tip_z + [e, e+1)·element_length.
struct DrillView {
  double axis_x = 0.0, axis_y = 0.0;
  double tip_z = 0.0;
  double angle = 0.0;       // rotation angle, rad
  double omega = 0.0;       // rad/s
  double feed_speed = 0.0;  // m/s, positive downwards
  int elements = 30;
  double element_length = 0.005;
  double outer_radius = 0.0125;
  double shaft_radius = 0.0075;
};

// Implemented by the heat side. The simulation driver calls begin() once, advance() after
// every thermal step, permute() when it re-orders particles (new index n held old index
// new_to_old[n]), and finish() at the end.
class ThermalCoupling {
 public:
  virtual ~ThermalCoupling() = default;
  virtual void begin(const ParticleView& particles, const DrillView& drill) = 0;
  virtual void advance(const ThermalStepInput& step, const ParticleView& particles,
                       const DrillView& drill) = 0;
  virtual void permute(std::span<const std::int32_t> new_to_old) = 0;
  virtual void finish(double t) = 0;
};

}  // namespace icedrill::engine
