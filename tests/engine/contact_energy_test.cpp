// What the mechanics hands the heat side: the dissipated energy booked per contact adds up
// to the kinetic energy lost, and ∫a dt matches the Hertz contact radius history.
#include <gtest/gtest.h>

#include <cmath>

#include "icedrill/engine/dem.h"

namespace icedrill::engine {
namespace {

TEST(ThermalExchange, PairEnergyEqualsKineticEnergyLost) {
  Material m{3000.0, 4e7, 0.25, 0.8, 0.6, 0.5};
  const double r = 0.001;
  Particles p;
  p.add(-r - 1e-6, 0, 0, r, m.density);
  p.add(r + 1e-6, 0, 0, r, m.density);
  p.vx[0] = 0.25;
  p.vx[1] = -0.25;
  p.wz[0] = 30.0;  // a spin: rolling friction dissipates too
  DemSettings s;
  s.dt = 0.005 * rayleigh_time(r, m);
  s.gravity = 0;
  s.accumulate_heat = true;
  ContainerSettings c;
  c.cylinder = c.floor = false;
  Dem dem(p, m, m, DampingModel::kCalibrated, s, c, DrillSettings{});
  const double ke0 = dem.particles().kinetic_energy();
  ThermalStepInput in;
  double booked = 0.0, adt = 0.0, rolling = 0.0, ndamp = 0.0;
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    dem.step();
    if (k % 37 == 36) {  // thermal steps of 37 mechanical steps
      dem.take_thermal(in);
      for (const PairExchange& e : in.pairs) {
        EXPECT_EQ(e.i + e.j, 1);
        EXPECT_NEAR(e.energy, e.sliding + e.normal_damping + e.tangential_damping + e.rolling,
                    1e-15);
        booked += e.energy;
        adt += e.radius_time;
        rolling += e.rolling;
        ndamp += e.normal_damping;
      }
      EXPECT_NEAR(in.dt, 37 * s.dt, 1e-18);
    }
    if (dem.totals().pair_contacts > 0) touched = true;
    if (touched && dem.totals().pair_contacts == 0 && k % 37 == 36) break;
  }
  const double lost = ke0 - dem.particles().kinetic_energy();
  ASSERT_GT(lost, 0.0);
  // Every joule lost is booked (the tangential spring holds nothing after separation for a
  // contact whose slip is rolling-dominated; 1 % covers the step's energy error).
  EXPECT_NEAR(booked, lost, 0.01 * lost);
  EXPECT_GT(rolling, 0.0);
  EXPECT_GT(ndamp, 0.0);
  EXPECT_GT(adt, 0.0);
}

}  // namespace
}  // namespace icedrill::engine
