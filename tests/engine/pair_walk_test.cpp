// The pair loop's walk over the neighbour list (Dem::pair_forces): every touching entry is
// evaluated once, however the entries fall into batches, entries that do not touch give no
// force, a contact that opens forgets its tangential spring, and the heat sums it keeps per
// entry survive a checkpoint taken in the middle of a thermal step.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "icedrill/engine/dem.h"

namespace icedrill::engine {
namespace {

const Material kSoil{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};

ContainerSettings no_container() {
  ContainerSettings c;
  c.cylinder = false;
  c.floor = false;
  return c;
}

DemSettings still(double r_min) {
  DemSettings s;
  s.dt = 0.1 * rayleigh_time(r_min, kSoil);
  s.gravity = 0.0;
  s.skin = 0.0005;
  return s;
}

// Hertz's elastic normal force for two spheres of the soil: 4/3 E* sqrt(R*) δ^(3/2), with
// 1/E* = 2 (1 − ν²)/E.
double hertz_force(double r1, double r2, double overlap) {
  const double e_star = kSoil.youngs() / (2.0 * (1.0 - kSoil.poisson * kSoil.poisson));
  const double r_star = r1 * r2 / (r1 + r2);
  return 4.0 / 3.0 * e_star * std::sqrt(r_star) * std::pow(overlap, 1.5);
}

// A large sphere with 150 small ones around it on a Fibonacci lattice: every other one
// pressed into it by its own overlap, the rest 0.1 mm off (inside the skin, so listed but not
// touching). The large sphere's list row has 150 entries, more than two batches, and the small
// spheres' mutual entries (neighbours ≈ 1.6 mm apart centre to centre, within 2 r + skin)
// never touch. At rest, each force must be Hertz's for that overlap alone.
TEST(PairWalk, EveryTouchingEntryIsEvaluatedOnceAcrossBatches) {
  constexpr double kBig = 0.005, kSmall = 0.0005;
  constexpr int kCount = 150;
  Particles p;
  p.add(0.0, 0.0, 0.0, kBig, kSoil.density);
  std::vector<double> overlap(kCount + 1, 0.0), nx(kCount + 1), ny(kCount + 1), nz(kCount + 1);
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < kCount; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / kCount, rho = std::sqrt(1.0 - z * z);
    const int id = k + 1;
    nx[id] = rho * std::cos(golden * k);
    ny[id] = rho * std::sin(golden * k);
    nz[id] = z;
    overlap[id] = k % 2 == 0 ? 1e-6 * (1.0 + 0.01 * k) : -1e-4;
    const double d = kBig + kSmall - overlap[id];
    p.add(d * nx[id], d * ny[id], d * nz[id], kSmall, kSoil.density);
  }
  const Dem dem(p, kSoil, kSoil, DampingModel::kCalibrated, still(kSmall), no_container(),
                DrillSettings{});
  const Particles& q = dem.particles();
  double sum[3] = {0.0, 0.0, 0.0};
  int touching = 0;
  std::size_t big = q.size();
  for (std::size_t i = 0; i < q.size(); ++i) {
    const int id = q.id[i];
    if (id == 0) {
      big = i;
      continue;
    }
    const double f = overlap[id] > 0 ? hertz_force(kBig, kSmall, overlap[id]) : 0.0;
    touching += overlap[id] > 0;
    SCOPED_TRACE(id);
    // The small sphere is pushed outward along its normal.
    EXPECT_NEAR(q.fx[i], f * nx[id], 1e-9 * hertz_force(kBig, kSmall, 1e-6));
    EXPECT_NEAR(q.fy[i], f * ny[id], 1e-9 * hertz_force(kBig, kSmall, 1e-6));
    EXPECT_NEAR(q.fz[i], f * nz[id], 1e-9 * hertz_force(kBig, kSmall, 1e-6));
    sum[0] += f * nx[id];
    sum[1] += f * ny[id];
    sum[2] += f * nz[id];
  }
  ASSERT_LT(big, q.size());
  EXPECT_EQ(touching, kCount / 2);
  EXPECT_EQ(dem.totals().pair_contacts, kCount / 2);
  const double tol = 1e-9 * kCount * hertz_force(kBig, kSmall, 1e-6);
  EXPECT_NEAR(q.fx[big], -sum[0], tol);
  EXPECT_NEAR(q.fy[big], -sum[1], tol);
  EXPECT_NEAR(q.fz[big], -sum[2], tol);
}

// A contact that is pulled apart while its tangential spring is loaded (a sphere pressed on
// another and dragged sideways, then lifted off by 0.1 mm between two steps) must forget the
// spring: put back in contact head on and at rest, the pair pushes along the line of centres
// only. (A contact that ends by itself does not test this: its normal force reaches zero
// first, and the Coulomb limit has already scaled the spring to zero.)
TEST(PairWalk, AContactThatOpensForgetsItsTangentialSpring) {
  constexpr double kR = 0.001, kOverlap = 1e-6;
  Particles p;
  p.add(0.0, 0.0, 0.0, kR, kSoil.density);
  p.add(2.0 * kR - kOverlap, 0.0, 0.0, kR, kSoil.density);
  Dem dem(p, kSoil, kSoil, DampingModel::kCalibrated, still(kR), no_container(), DrillSettings{});
  auto find = [&](int id) {
    const Particles& q = dem.particles();
    for (std::size_t i = 0; i < q.size(); ++i)
      if (q.id[i] == id) return i;
    return q.size();
  };
  auto place = [&](double dx, double vy) {  // sphere 1 at x(0) + dx on the x axis, all at rest
    Particles& q = dem.mutable_particles();
    const std::size_t a = find(0), b = find(1);
    for (auto* v : {&q.vx, &q.vy, &q.vz, &q.wx, &q.wy, &q.wz}) std::fill(v->begin(), v->end(), 0.0);
    q.x[b] = q.x[a] + dx;
    q.y[b] = q.y[a];
    q.z[b] = q.z[a];
    q.vy[b] = vy;
  };
  place(2.0 * kR - kOverlap, 0.01);
  double side = 0.0;
  for (int s = 0; s < 20; ++s) {
    dem.step();
    side = std::max(side, std::fabs(dem.particles().fy[find(1)]));
  }
  ASSERT_EQ(dem.totals().pair_contacts, 1);
  ASSERT_GT(side, 0.0);  // the spring is loaded
  place(2.0 * kR + 1e-4, 0.0);
  dem.step();
  ASSERT_EQ(dem.totals().pair_contacts, 0);
  place(2.0 * kR - kOverlap, 0.0);
  dem.step();
  ASSERT_EQ(dem.totals().pair_contacts, 1);
  const Particles& q = dem.particles();
  const std::size_t b = find(1);
  EXPECT_GT(q.fx[b], 0.0);
  EXPECT_EQ(q.fy[b], 0.0);
  EXPECT_EQ(q.fz[b], 0.0);
}

// The per-entry heat sums (∫a dt and the four power channels, kept in separate arrays and
// stored interleaved in a checkpoint) of a sliding contact, saved half-way through a thermal
// step: the Dem loaded from the checkpoint hands over, at the end of the step, exactly what
// the one that ran on hands over.
TEST(PairWalk, HeatSumsSurviveACheckpointInsideAThermalStep) {
  constexpr double kR = 0.001, kOverlap = 1e-6;
  Particles p;
  p.add(0.0, 0.0, 0.0, kR, kSoil.density);
  p.add(2.0 * kR - kOverlap, 0.0, 0.0, kR, kSoil.density);
  p.vy[1] = 0.01;
  DemSettings s = still(kR);
  s.accumulate_heat = true;
  s.accumulate_power = true;
  auto make = [&] {
    return Dem(p, kSoil, kSoil, DampingModel::kCalibrated, s, no_container(), DrillSettings{});
  };
  Dem ran = make();
  ran.run(10);
  std::stringstream checkpoint;
  ran.save(checkpoint);
  Dem loaded = make();
  loaded.load(checkpoint);
  ran.run(10);
  loaded.run(10);
  ThermalStepInput a, b;
  ran.take_thermal(a);
  loaded.take_thermal(b);
  ASSERT_EQ(a.pairs.size(), 1u);
  ASSERT_EQ(b.pairs.size(), 1u);
  const PairExchange &x = a.pairs[0], &y = b.pairs[0];
  // The contact slid and was damped: every sum the test compares is not zero.
  ASSERT_GT(x.radius_time, 0.0);
  ASSERT_GT(x.sliding + x.tangential_damping, 0.0);
  ASSERT_GT(x.normal_damping, 0.0);
  EXPECT_EQ(x.radius_time, y.radius_time);
  EXPECT_EQ(x.energy, y.energy);
  EXPECT_EQ(x.sliding, y.sliding);
  EXPECT_EQ(x.normal_damping, y.normal_damping);
  EXPECT_EQ(x.tangential_damping, y.tangential_damping);
  EXPECT_EQ(x.rolling, y.rolling);
}

}  // namespace
}  // namespace icedrill::engine
