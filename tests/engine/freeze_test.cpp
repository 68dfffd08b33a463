// Far-field freezing in the DEM core: frozen particles move to the end of the arrays, never
// move, still hold up the free particles that rest on them, and their mutual and container
// contacts still reach the heat side with the contact radius they have.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "icedrill/engine/dem.h"

namespace icedrill::engine {
namespace {

// A column of spheres on the floor, overlapping slightly so that they touch from the start.
Particles column(int n, double r) {
  Particles p;
  for (int k = 0; k < n; ++k) p.add(0.0, 0.0, r + k * (2 * r - 1e-6) - 1e-6, r, 3000.0);
  return p;
}

// Four spheres of radius r standing on the floor under gravity, the two lowest (ids 0 and 1)
// frozen.
constexpr double r = 0.001;
Dem column_on_two_frozen() {
  const Material m{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};
  DemSettings s;
  s.dt = 0.1 * rayleigh_time(r, m);
  s.gravity = 9.81;
  ContainerSettings c;
  c.cylinder = false;
  Dem dem(column(4, r), m, m, DampingModel::kCalibrated, s, c, DrillSettings{});
  std::vector<std::uint8_t> mask(4, 0);
  mask[0] = mask[1] = 1;
  dem.set_frozen(mask);
  return dem;
}

TEST(Freeze, FrozenParticlesGoLastStayPutAndCarryTheFreeOnes) {
  Dem dem = column_on_two_frozen();
  const Particles& p = dem.particles();
  // Free particles first, frozen ones last.
  ASSERT_EQ(p.frozen[0] + p.frozen[1], 0);
  ASSERT_EQ(p.frozen[2] + p.frozen[3], 2);
  std::vector<double> z_frozen;
  for (std::size_t i = 2; i < 4; ++i) z_frozen.push_back(p.z[i]);
  dem.run(20000);
  for (std::size_t i = 0; i < 4; ++i) {
    if (p.frozen[i]) {
      EXPECT_EQ(p.z[i], z_frozen[i - 2]);  // bit for bit: a frozen particle never moves
      EXPECT_EQ(p.vz[i], 0.0);
    }
  }
  // The free spheres rest on the frozen ones: the lowest free sphere sits one diameter
  // (less a Hertz overlap far below 1 % of r) above the top frozen one.
  double top_frozen = -1.0, low_free = 1e9;
  for (std::size_t i = 0; i < 4; ++i)
    if (p.frozen[i])
      top_frozen = std::max(top_frozen, p.z[i]);
    else
      low_free = std::min(low_free, p.z[i]);
  EXPECT_NEAR(low_free - top_frozen, 2 * r, 0.01 * r);
  EXPECT_GT(dem.totals().pair_contacts, 0);
}

// Thawing: the upper frozen sphere is freed (and goes before the frozen one), the lower stays
// put, and the column keeps standing on it.
TEST(Freeze, ThawFreesOnlyWhatIsAboveTheLimit) {
  Dem dem = column_on_two_frozen();
  dem.run(2000);
  const Particles& p = dem.particles();
  EXPECT_EQ(dem.thaw(1e9, 1e9), 0u);  // nothing is that high: no change
  // The second sphere's centre is at ≈ 3r, the first's at ≈ r.
  ASSERT_EQ(dem.thaw(2.0 * r, 1.0), 1u);
  std::size_t frozen = 0;
  for (std::size_t i = 0; i < 4; ++i) frozen += p.frozen[i];
  ASSERT_EQ(frozen, 1u);
  EXPECT_EQ(p.frozen[3], 1);  // the frozen one is last
  EXPECT_LT(p.z[3], 2.0 * r);
  const double z_low = p.z[3];
  dem.run(20000);
  EXPECT_EQ(p.z[3], z_low);
  double low_free = 1e9;
  for (std::size_t i = 0; i < 3; ++i) low_free = std::min(low_free, p.z[i]);
  EXPECT_NEAR(low_free - z_low, 2 * r, 0.01 * r);
}

TEST(Freeze, FrozenContactsStillReachTheHeatSide) {
  const Material m{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};
  DemSettings s;
  s.dt = 0.1 * rayleigh_time(r, m);
  s.gravity = 0.0;
  s.accumulate_heat = true;
  ContainerSettings c;
  c.cylinder = false;
  Dem dem(column(3, r), m, m, DampingModel::kCalibrated, s, c, DrillSettings{});
  dem.set_frozen(std::vector<std::uint8_t>(3, 1));  // everything frozen
  const int steps = 40;
  dem.run(steps);
  ThermalStepInput in;
  dem.take_thermal(in);
  // Two sphere–sphere contacts (overlap 1e-6 m) and one floor contact (overlap 1e-6 m),
  // each with ∫a dt = sqrt(R* δ) · steps · dt.
  const double span = steps * s.dt;
  ASSERT_EQ(in.pairs.size(), 2u);
  for (const PairExchange& e : in.pairs)
    EXPECT_NEAR(e.radius_time, std::sqrt(0.5 * r * 1e-6) * span, 1e-9 * span * r);
  ASSERT_EQ(in.walls.size(), 1u);
  EXPECT_EQ(in.walls[0].wall, 1);
  EXPECT_NEAR(in.walls[0].radius_time, std::sqrt(r * 1e-6) * span, 1e-9 * span * r);
  EXPECT_EQ(dem.totals().pair_contacts, 0);  // the mechanics never visits them
}

}  // namespace
}  // namespace icedrill::engine
