// Removing particles from a Dem (drill.start_trim takes the strays off a settled bed): the
// others keep their contact histories, order and ids; the removed ones take their contacts
// with them.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "icedrill/engine/dem.h"

namespace icedrill::engine {
namespace {

constexpr double kR = 0.001;
const Material kSoil{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};

DemSettings settings() {
  DemSettings s;
  s.dt = 0.1 * rayleigh_time(kR, kSoil);
  s.gravity = 9.81;
  return s;
}

ContainerSettings floor_only() {
  ContainerSettings c;
  c.cylinder = false;
  return c;
}

// One sphere far off in the air that touches nothing (id 0; at the low corner, so that it
// comes first in the space-filling-curve order and the others' indices shift when it goes),
// a 3 × 3 layer on the floor and four spheres in its hollows.
Particles pile() {
  Particles p;
  p.add(-0.05, -0.05, 0.03, kR, 3000.0);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) p.add((a - 1) * 2.0 * kR, (b - 1) * 2.0 * kR, kR, kR, 3000.0);
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      p.add((a - 0.5) * 2.0 * kR, (b - 0.5) * 2.0 * kR, kR * (1.0 + std::sqrt(2.0)) - 2e-6, kR,
            3000.0);
  return p;
}

Dem from_state(const std::string& state) {
  Dem dem(Particles{}, kSoil, kSoil, DampingModel::kCalibrated, settings(), floor_only(),
          DrillSettings{});
  std::istringstream in(state);
  dem.load(in);
  return dem;
}

TEST(Remove, TheOthersKeepTheirHistoriesOrderAndIds) {
  Dem settling(pile(), kSoil, kSoil, DampingModel::kCalibrated, settings(), floor_only(),
               DrillSettings{});
  settling.run(3000);  // the upper spheres slide into their hollows: tangential springs load
  std::ostringstream st;
  settling.save(st);
  Dem kept = from_state(st.str()), trimmed = from_state(st.str());
  std::vector<std::uint8_t> drop(trimmed.particles().size(), 0);
  ASSERT_EQ(trimmed.particles().id[0], 0);  // the far sphere
  drop[0] = 1;
  ASSERT_EQ(trimmed.remove(drop), 1u);
  const Particles& q = trimmed.particles();
  ASSERT_EQ(q.size(), 13u);
  std::vector<int> seen(13, 0);
  for (std::int32_t id : q.id) ++seen[static_cast<std::size_t>(id)];
  for (int s : seen) EXPECT_EQ(s, 1);  // ids 0..12, each once: kept's 1..13
  // The far sphere touched nothing, so the pile goes on as if it had never been there. The
  // forces for the next kick are those the last step computed, within 4e-6 N (3 % of a
  // sphere's weight; measured 8e-7 N: a contact that slid at its Coulomb limit may count as
  // sticking when evaluated again, and gains its tangential damping). With the tangential
  // springs forgotten they are 4e-5 N off.
  const Particles& p = kept.particles();
  auto kept_index = [&](std::int32_t id) {
    for (std::size_t k = 0; k < p.size(); ++k)
      if (p.id[k] == id + 1) return k;
    return p.size();
  };
  for (std::size_t i = 0; i < q.size(); ++i) {
    const std::size_t k = kept_index(q.id[i]);
    ASSERT_LT(k, p.size());
    EXPECT_NEAR(q.fx[i], p.fx[k], 4e-6);
    EXPECT_NEAR(q.fy[i], p.fy[k], 4e-6);
    EXPECT_NEAR(q.fz[i], p.fz[k], 4e-6);
  }
  // And so do the trajectories: after 100 steps within 1e-10 m (measured 3e-12 m; 1.3e-8 m
  // with the springs forgotten).
  kept.run(100);
  trimmed.run(100);
  for (std::size_t i = 0; i < q.size(); ++i) {
    const std::size_t k = kept_index(q.id[i]);
    EXPECT_NEAR(q.x[i], p.x[k], 1e-10);
    EXPECT_NEAR(q.y[i], p.y[k], 1e-10);
    EXPECT_NEAR(q.z[i], p.z[k], 1e-10);
  }
}

TEST(Remove, ARemovedSphereTakesItsContactsWithIt) {
  // Two spheres at rest, one on the other on the floor; without the lower one the upper one
  // falls freely: nothing of the lower one's contact may hold it up.
  Particles two;
  two.add(0.0, 0.0, kR, kR, 3000.0);
  two.add(0.0, 0.0, 3.0 * kR, kR, 3000.0);
  Dem dem(two, kSoil, kSoil, DampingModel::kCalibrated, settings(), floor_only(), DrillSettings{});
  dem.run(20000);
  ASSERT_NEAR(dem.particles().vz[0] + dem.particles().vz[1], 0.0, 1e-4);  // at rest
  std::vector<std::uint8_t> drop(2, 0);
  for (std::size_t i = 0; i < 2; ++i) drop[i] = dem.particles().id[i] == 0;
  ASSERT_EQ(dem.remove(drop), 1u);
  const Particles& p = dem.particles();
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p.id[0], 0);
  EXPECT_EQ(p.fz[0], 0.0);  // no contact force (gravity is applied in the kick)
  const double z0 = p.z[0], v0 = p.vz[0];
  const int steps = 2000;
  dem.run(steps);
  const double t = steps * settings().dt;
  // Velocity Verlet is exact for constant force; the tolerance is rounding over 2000 steps.
  EXPECT_NEAR(p.vz[0], v0 - 9.81 * t, 1e-12);
  EXPECT_NEAR(p.z[0], z0 + v0 * t - 0.5 * 9.81 * t * t, 1e-12);
}

}  // namespace
}  // namespace icedrill::engine
