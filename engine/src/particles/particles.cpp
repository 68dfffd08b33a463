#include "icedrill/engine/particles.h"

#include <numbers>

namespace icedrill::engine {

namespace {
template <class T>
void apply(std::vector<T>& v, std::span<const std::int32_t> new_to_old, std::vector<T>& tmp) {
  tmp.resize(new_to_old.size());
  for (std::size_t k = 0; k < new_to_old.size(); ++k)
    tmp[k] = v[static_cast<std::size_t>(new_to_old[k])];
  v.swap(tmp);
}
}  // namespace

void Particles::resize(std::size_t n) {
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &mass, &inv_mass, &inv_inertia})
    v->resize(n, 0.0);
  material.resize(n, 0);
  id.resize(n, 0);
  frozen.resize(n, 0);
}

void Particles::add(double px, double py, double pz, double r, double density, std::int32_t mat) {
  const std::size_t n = size();
  resize(n + 1);
  x[n] = px;
  y[n] = py;
  z[n] = pz;
  radius[n] = r;
  mass[n] = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  inv_mass[n] = 1.0 / mass[n];
  inv_inertia[n] = 1.0 / (0.4 * mass[n] * r * r);
  material[n] = mat;
  id[n] = static_cast<std::int32_t>(n);
}

void Particles::permute(std::span<const std::int32_t> new_to_old) {
  std::vector<double> tmp;
  for (auto* v : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &radius,
                  &mass, &inv_mass, &inv_inertia})
    apply(*v, new_to_old, tmp);
  std::vector<std::int32_t> ti;
  apply(material, new_to_old, ti);
  apply(id, new_to_old, ti);
  std::vector<std::uint8_t> tu;
  apply(frozen, new_to_old, tu);
}

double Particles::kinetic_energy() const {
  double ke = 0.0;
  for (std::size_t i = 0; i < size(); ++i) {
    ke += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]);
    ke += 0.5 / inv_inertia[i] * (wx[i] * wx[i] + wy[i] * wy[i] + wz[i] * wz[i]);
  }
  return ke;
}

}  // namespace icedrill::engine
