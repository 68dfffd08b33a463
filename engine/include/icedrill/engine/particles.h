// Particle state in structure-of-arrays storage: one contiguous double array per component,
// so that the integrator and the contact loop stream through memory. Re-ordering (along a
// space-filling curve) permutes every array together.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace icedrill::engine {

struct Particles {
  std::vector<double> x, y, z;     // position [m]
  std::vector<double> vx, vy, vz;  // velocity [m/s]
  std::vector<double> wx, wy, wz;  // angular velocity [rad/s]
  std::vector<double> fx, fy, fz;  // force [N]
  std::vector<double> tx, ty, tz;  // torque [N·m]
  std::vector<double> radius, mass, inv_mass, inv_inertia;
  std::vector<std::int32_t> material;  // 0 = soil
  std::vector<std::int32_t> id;        // original index (stable across re-ordering)
  std::vector<std::uint8_t> frozen;    // 1: held still (far field), still a contact partner

  std::size_t size() const { return x.size(); }
  void resize(std::size_t n);
  // Appends a resting sphere of the given radius and density.
  void add(double px, double py, double pz, double r, double density, std::int32_t mat = 0);
  // New index k holds old index new_to_old[k], for every array.
  void permute(std::span<const std::int32_t> new_to_old);
  double kinetic_energy() const;  // translational + rotational [J]
};

}  // namespace icedrill::engine
