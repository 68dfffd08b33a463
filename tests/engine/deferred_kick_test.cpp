// The deferred closing half kick (Dem::step(true)): a step that leaves its closing half kick
// to the next step gives, bit for bit, the trajectory of steps that each finish their own, and
// nothing can read or change the particles while a kick is left undone.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include "icedrill/core/error.h"
#include "icedrill/engine/dem.h"

namespace icedrill::engine {
namespace {

const Material kSoil{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};
constexpr double kR = 0.001;

// A 4 × 4 × 4 lattice of spheres in a cylinder, neighbours touching or just apart, shaken
// (random-looking velocities and spins) and under gravity, the lowest layer frozen:
// collisions, rolling, wall and floor contacts, list rebuilds and frozen particles within a
// few thousand steps.
Dem heap(int threads) {
  Particles p;
  constexpr double kGap = 1.999e-3;
  for (int k = 0; k < 64; ++k) {
    const double x = kGap * (k % 4 - 1.5), y = kGap * (k / 4 % 4 - 1.5), z = kR + kGap * (k / 16);
    p.add(x, y, z, kR * (1.0 - 0.001 * (k % 3)), kSoil.density);
  }
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double u = static_cast<double>(i);
    p.vx[i] = 0.2 * std::sin(1.3 * u);
    p.vy[i] = 0.2 * std::cos(2.1 * u);
    p.vz[i] = -0.03 * std::sin(0.9 * u);
    p.wy[i] = 30.0 * std::cos(0.7 * u);
  }
  DemSettings s;
  s.dt = 0.1 * rayleigh_time(0.99 * kR, kSoil);
  s.gravity = 9.81;
  s.skin = 0.0001;
  s.threads = threads;
  ContainerSettings c;
  c.radius = 0.0052;  // the corner columns touch the wall
  Dem dem(p, kSoil, kSoil, DampingModel::kCalibrated, s, c, DrillSettings{});
  std::vector<std::uint8_t> mask(dem.particles().size(), 0);
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = dem.particles().z[i] < 1.5 * kR;
  dem.set_frozen(mask);
  return dem;
}

void expect_same_state(const Dem& a, const Dem& b) {
  const Particles &p = a.particles(), &q = b.particles();
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    SCOPED_TRACE(i);
    ASSERT_EQ(p.id[i], q.id[i]);
    EXPECT_EQ(p.x[i], q.x[i]);
    EXPECT_EQ(p.y[i], q.y[i]);
    EXPECT_EQ(p.z[i], q.z[i]);
    EXPECT_EQ(p.vx[i], q.vx[i]);
    EXPECT_EQ(p.vy[i], q.vy[i]);
    EXPECT_EQ(p.vz[i], q.vz[i]);
    EXPECT_EQ(p.wx[i], q.wx[i]);
    EXPECT_EQ(p.wy[i], q.wy[i]);
    EXPECT_EQ(p.wz[i], q.wz[i]);
  }
  EXPECT_EQ(a.totals().pair_contacts, b.totals().pair_contacts);
  EXPECT_EQ(a.totals().wall_contacts, b.totals().wall_contacts);
  EXPECT_EQ(a.rebuilds(), b.rebuilds());
}

TEST(DeferredKick, GivesTheTrajectoryOfStepsThatFinishTheirOwnKick) {
  // Two threads split the fused pass by owned ranges; fewer steps there (a parallel region
  // costs a scheduler slice on a loaded machine), enough for contacts and the split.
  for (const auto& [threads, steps] : {std::pair{1, 2500}, std::pair{2, 400}}) {
    SCOPED_TRACE(threads);
    Dem a = heap(threads), b = heap(threads);
    for (int k = 0; k < steps; ++k) a.step();
    // Every step but each 97th leaves its kick to the next one; run() defers all but the last.
    for (int k = 0; k < steps / 2; ++k) b.step(k % 97 != 0);
    b.run(steps - steps / 2);
    EXPECT_FALSE(b.kick_pending());
    if (threads == 1) {
      ASSERT_GT(a.rebuilds(), 2);  // the particles moved: rebuilds, re-ordering
    }
    ASSERT_GT(a.totals().pair_contacts, 20);
    ASSERT_GT(a.totals().wall_contacts, 0);
    expect_same_state(a, b);
  }
}

TEST(DeferredKick, MethodsThatChangeTheParticlesFinishTheKickFirst) {
  Dem a = heap(1), b = heap(1);
  for (int k = 0; k < 500; ++k) a.step();
  for (int k = 0; k < 500; ++k) b.step(true);
  ASSERT_TRUE(b.kick_pending());
  // A checkpoint between the halves of a kick would store a state no run has: refused.
  std::ostringstream ckpt;
  EXPECT_THROW(b.save(ckpt), core::InternalError);
  // Thawing reads and changes the particles: the kick is applied before it.
  a.thaw(-1.0, 1.0);
  b.thaw(-1.0, 1.0);
  EXPECT_FALSE(b.kick_pending());
  expect_same_state(a, b);
  for (int k = 0; k < 300; ++k) a.step();
  for (int k = 0; k < 300; ++k) b.step(true);
  b.mutable_particles();  // hands out the state: the kick is applied first
  EXPECT_FALSE(b.kick_pending());
  expect_same_state(a, b);
}

}  // namespace
}  // namespace icedrill::engine
