#include "icedrill/engine/heat/ice_loss.h"

#include <gtest/gtest.h>

#include "icedrill/core/error.h"
#include "icedrill/engine/heat/water_ice.h"

using namespace icedrill;
using namespace icedrill::engine::ice;

// Hand computation (Python/scipy, from the Murphy & Koop formula and the Hertz–Knudsen flux
// written out independently) for the default grain: r = 1 mm, ρ = 3000 kg/m³, w = 0.05.
//   J(190 K) = 4.361919312089777e-05 kg/(m²·s)
//   rate = 3 J / (w ρ r) = 8.723838624179554e-04 1/s; loss in 80 s = 0.06979070899343644
// The formulas are the same closed forms, so agreement is to round-off (1e-12 relative).
TEST(IceLoss, LossAtATemperatureMatchesHandComputation) {
  const IceGrain g;
  EXPECT_NEAR(hertz_knudsen_flux(190.0), 4.361919312089777e-05, 4.4e-17);
  EXPECT_NEAR(ice_loss_rate(190.0, g), 8.723838624179554e-04, 1e-15);
  EXPECT_NEAR(ice_loss_fraction(190.0, 80.0, g), 0.06979070899343644, 1e-13);
  // PHYSICS.md: "an exposed 1 mm grain with 5 wt% ice loses several % of its ice in 80 s at
  // 190 K" — 7 % here.
  EXPECT_GT(ice_loss_fraction(190.0, 80.0, g), 0.02);
  EXPECT_LT(ice_loss_fraction(190.0, 80.0, g), 0.10);
  // At −70 °C the whole ice content goes within the hour: capped at 1.
  EXPECT_DOUBLE_EQ(ice_loss_fraction(203.15, 3600.0, g), 1.0);
}

// ≤ 1 % in 1 h: J = 0.01 · 0.05 · 3000 · 1e-3 / (3 · 3600) = 1.3888888888888888e-07 kg/(m²·s),
// reached at 160.85778068359772 K = −112.2922 °C (scipy brentq on ln J, xtol 1e-13). The
// library bisects to 1e-12 K; we allow 1e-9 K.
TEST(IceLoss, ThresholdFromAcceptableLossMatchesHandComputation) {
  const IceGrain g;
  const double t = threshold_for_ice_loss(0.01, 3600.0, g);
  EXPECT_NEAR(t, 160.85778068359772, 1e-9);
  // Round trip: at the threshold the loss over the exposure is exactly the acceptable loss.
  EXPECT_NEAR(ice_loss_fraction(t, 3600.0, g), 0.01, 1e-10);
  // 5 % in 80 s for a 0.5 mm grain: −89.09849105187487 °C.
  IceGrain small;
  small.radius = 0.5e-3;
  EXPECT_NEAR(threshold_for_ice_loss(0.05, 80.0, small) - 273.15, -89.09849105187487, 1e-9);
}

// Ramp 150 → 175 → 200 K at 0, 50, 100 s, trapezoidal rule on the rate:
// 0.10968695188514999 (same Python computation).
TEST(IceLoss, LossAlongAHistory) {
  const IceGrain g;
  EXPECT_NEAR(ice_loss_fraction({0, 50, 100}, {150, 175, 200}, g), 0.10968695188514999, 1e-13);
  EXPECT_DOUBLE_EQ(ice_loss_fraction({0, 1e5}, {250, 250}, g), 1.0);
  EXPECT_THROW(ice_loss_fraction({0, 1}, {150}, g), core::InputError);
  EXPECT_THROW(ice_loss_fraction({1, 0}, {150, 150}, g), core::InputError);
}

TEST(IceLoss, RejectsBadInput) {
  const IceGrain g;
  EXPECT_THROW(threshold_for_ice_loss(0.0, 3600.0, g), core::InputError);
  EXPECT_THROW(threshold_for_ice_loss(1.5, 3600.0, g), core::InputError);
  EXPECT_THROW(threshold_for_ice_loss(0.01, 0.0, g), core::InputError);
  IceGrain bad;
  bad.ice_mass_fraction = 0.0;
  EXPECT_THROW(ice_loss_rate(190.0, bad), core::InputError);
  bad = IceGrain{};
  bad.radius = -1;
  EXPECT_THROW(threshold_for_ice_loss(0.01, 3600.0, bad), core::InputError);
  EXPECT_THROW(ice_loss_rate(-5.0, g), core::InputError);
}
