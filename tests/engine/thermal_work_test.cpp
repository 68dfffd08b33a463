// Frictional heat against the mechanics (issue 5): the heat booked from the dissipated energy
// the contact law reports equals the drill's mechanical work minus the change of the
// particles' kinetic and potential energy, each computed independently — the work from the
// drive (torque·ω + force·feed, integrated by the mechanics), the kinetic energy from the
// particles' velocities, the heat from the heat model's own ledger.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "icedrill/engine/auger.h"
#include "icedrill/engine/dem.h"
#include "icedrill/engine/heat/heat_model.h"

namespace icedrill::engine {
namespace {

// Grains at rest under the bit, in zero gravity and without a container: the turning,
// feeding auger strikes them and flings them off, then stops; every joule the drive put in
// ends as kinetic energy (translation and spin) or as contact dissipation. The grains start
// clear of the drill and of each other, so no elastic energy is stored at the start, and
// the run goes on until every contact has opened, so none is stored at the end.
struct Balance {
  double heat = 0, work = 0, gained = 0, ledger = 0, mech_work = 0;
  int contacts_left = -1;
  bool touched = false;
};

Balance run_balance(double dt_fraction, bool friction) {
  const Material soil{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};
  const Material steel{7850.0, 8e10, 0.25, friction ? 0.5 : 0.0, 0.1, 0.3};
  AugerGeometry g;
  g.length = 0.05;
  DrillSettings d;
  d.enabled = true;
  d.mesh = make_auger(g);
  d.outer_radius = g.outer_radius;
  d.shaft_radius = g.shaft_radius;
  d.length = g.length;
  d.elements = 10;
  const double w = 200.0 * 2 * std::numbers::pi / 60.0;
  // Drilling down at 100 mm/s for 15 ms, then standing still so that the grains fly clear.
  d.motion = DrillMotion(0.0, {{MotionPhase::Kind::kDrill, 0.015, w, 0.1},
                               {MotionPhase::Kind::kDwell, 10.0, 0.0, 0.0}});
  const double r = 1e-3;
  Particles p;
  const int n = 6;
  for (int k = 0; k < n; ++k) {
    const double phi = 2 * std::numbers::pi * (k + 0.3) / n, rr = 0.004 + 0.0012 * (k % 3);
    p.add(rr * std::cos(phi), rr * std::sin(phi), -r - 2e-4 - 1e-4 * k, r, soil.density);
  }
  ContainerSettings c;
  c.cylinder = c.floor = false;
  DemSettings s;
  s.dt = dt_fraction * rayleigh_time(r, soil);
  s.gravity = 0.0;  // no potential energy to track
  s.accumulate_heat = true;
  Dem dem(p, soil, steel, DampingModel::kCalibrated, s, c, d);

  heat::MechanicalContext ctx;
  ctx.soil_youngs_sim = soil.youngs();
  ctx.soil_poisson = soil.poisson;
  ctx.drill_youngs = steel.youngs();
  ctx.drill_poisson = steel.poisson;
  ctx.mechanical_dt = s.dt;
  ctx.drill = dem.drill_view();
  ctx.bed_top_z = 1.0;
  ctx.bucket_radius = 0.05;
  ctx.radius = dem.particles().radius;
  ctx.mass = dem.particles().mass;
  core::Json sc;
  sc["heat"]["terms"] = {"friction"};
  sc["heat"]["friction"] = {{"particle_particle", true}};
  auto model = heat::make_heat_model(sc, "test", ctx);
  auto view = [&] {
    const Particles& q = dem.particles();
    return ParticleView{q.x, q.y, q.z, q.radius, q.mass, q.material};
  };
  dem.set_permute_listener([&](std::span<const std::int32_t> m) { model->permute(m); });
  model->begin(view(), dem.drill_view());
  const double ke0 = dem.particles().kinetic_energy();
  ThermalStepInput in;
  double channel[4] = {0, 0, 0, 0};  // sliding, normal damping, tangential damping, rolling
  auto tally = [&] {
    for (const auto& x : in.drill) {
      channel[0] += x.sliding;
      channel[1] += x.normal_damping;
      channel[2] += x.tangential_damping;
      channel[3] += x.rolling;
    }
  };
  bool touched = false;
  int k = 0;
  for (; k < 300000; ++k) {
    dem.step();
    const auto& t = dem.totals();
    if (t.drill_contacts + t.pair_contacts > 0) touched = true;
    if ((k + 1) % 50 == 0) {
      dem.take_thermal(in);
      tally();
      model->advance(in, view(), dem.drill_view());
      if (touched && dem.time() > 0.016 && t.drill_contacts + t.pair_contacts == 0) break;
    }
  }
  dem.take_thermal(in);
  tally();
  if (in.dt > 0) model->advance(in, view(), dem.drill_view());
  model->finish(dem.time());
  const auto res = model->results()[0];
  std::printf(
      "dt = %.3g x Rayleigh: drill-contact dissipation by channel [J]: sliding %.4g, normal "
      "damping %.4g, tangential damping %.4g, rolling %.4g; drive work %.4g, KE gained %.4g\n",
      dt_fraction, channel[0], channel[1], channel[2], channel[3], res.drive_work_j,
      dem.particles().kinetic_energy() - ke0);
  Balance b;
  b.touched = touched;
  b.contacts_left = static_cast<int>(dem.totals().drill_contacts + dem.totals().pair_contacts);
  b.heat = res.frictional_heat_j;
  b.work = res.drive_work_j;
  b.gained = dem.particles().kinetic_energy() - ke0;
  b.ledger = res.stored_particles_j + res.stored_drill_j;
  b.mech_work = dem.work();
  return b;
}

TEST(ThermalWork, FrictionalHeatEqualsWorkMinusKineticEnergy) {
  const Balance smooth = run_balance(0.04, false), coarse = run_balance(0.04, true),
                fine = run_balance(0.01, true);
  for (const Balance& b : {smooth, coarse, fine}) {
    ASSERT_TRUE(b.touched);
    // Every contact has opened: no elastic energy is left in the balance.
    ASSERT_EQ(b.contacts_left, 0);
    ASSERT_GT(b.work, 0.0);
    ASSERT_GT(b.heat, 0.0);
    // The heat side's ledger is consistent with what it booked.
    EXPECT_NEAR(b.ledger, b.heat, 1e-9 * b.heat);
    // And the drive work it recorded is the mechanics' own work integral.
    EXPECT_NEAR(b.work, b.mech_work, 1e-6 * b.mech_work);
  }
  auto miss = [](const Balance& b) { return std::fabs(b.heat - (b.work - b.gained)) / b.work; };
  std::printf(
      "balance mismatch / drive work: frictionless %.3g; with friction %.3g at 0.04, "
      "%.3g at 0.01 x Rayleigh\n",
      miss(smooth), miss(coarse), miss(fine));
  // Frictionless (normal damping and rolling couples only): the balance closes to round-off
  // and the step's O(dt²) error (measured 4.5e-5 of the work).
  EXPECT_LT(miss(smooth), 1e-3);
  // With friction the heat side books the tangential channels from the contact law's power.
  // The Hertz–Mindlin spring (kt ∝ √δ acting on the whole stored displacement ξ, as in
  // LIGGGHTS) is not exactly conservative: a contact loaded while ξ is held gains ½Δkt|ξ|²
  // that no force paid for. That leaves a step-independent residual (measured 0.87 % of
  // the work at 0.04 and 0.76 % at 0.01 x Rayleigh), bounded here by 1 %; a missing or
  // double-counted channel would show as tens of per cent (the dissipation is 42 % of the
  // work in this case).
  EXPECT_GT(fine.heat, 0.3 * fine.work);
  EXPECT_LT(miss(fine), 0.01);
  EXPECT_LT(miss(coarse), 0.012);
}

// A sphere held between the floor and a turning flat plate (the drill) rolls and slides
// under both; in zero gravity, once its motion is steady, every joule the drive puts in is
// dissipated at the two contacts. Booked at the full-step velocities of the whole kick, the
// dissipation equals the drive work; booked with each contact's own kick it would not, since
// the two large opposing contact forces hold the sphere and their own kicks never happen.
struct Squeeze {
  double work = 0, dissipated = 0, kinetic = 0;
};

Squeeze run_squeeze(double dt_fraction) {
  const Material soil{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25};
  const Material steel{7850.0, 8e10, 0.25, 0.5, 0.1, 0.3};
  const double r = 1e-3, L = 0.02;
  DrillSettings d;
  d.enabled = true;
  d.mesh.add({-L, -L, 0}, {L, -L, 0}, {L, L, 0});
  d.mesh.add({-L, -L, 0}, {L, L, 0}, {-L, L, 0});
  d.outer_radius = 1.5 * L;
  d.length = 1e-3;
  d.elements = 1;
  d.element_length = 1e-3;
  // The plate's underside 40 µm lower than the sphere's top: both contacts loaded.
  d.motion = DrillMotion(2 * r - 4e-5, {{MotionPhase::Kind::kDwell, 10.0, 20.0, 0.0}});
  Particles p;
  p.add(0.005, 0.0, r - 2e-5, r, soil.density);
  ContainerSettings c;
  c.cylinder = false;
  c.floor = true;
  DemSettings s;
  s.dt = dt_fraction * rayleigh_time(r, soil);
  s.gravity = 0.0;
  s.accumulate_heat = true;
  Dem dem(p, soil, steel, DampingModel::kCalibrated, s, c, d);
  const auto steps = static_cast<std::int64_t>(std::ceil(0.05 / s.dt));
  dem.run(steps);  // the start: the sphere takes up its steady rolling
  Squeeze q;
  const double w0 = dem.work(), k0 = dem.particles().kinetic_energy();
  for (std::int64_t k = 0; k < steps; ++k) {
    dem.step();
    EXPECT_EQ(dem.totals().drill_contacts, 1);
    EXPECT_EQ(dem.totals().wall_contacts, 1);
    q.dissipated += dem.totals().dissipated_power * s.dt;
  }
  q.work = dem.work() - w0;
  q.kinetic = dem.particles().kinetic_energy() - k0;
  std::printf("dt = %.2g x Rayleigh: drive work %.6g J, dissipated %.6g J, KE change %.3g J\n",
              dt_fraction, q.work, q.dissipated, q.kinetic);
  return q;
}

TEST(ThermalWork, ASphereHeldBetweenBitAndFloorDissipatesTheDriveWork) {
  for (const double f : {0.2, 0.1}) {
    const Squeeze q = run_squeeze(f);
    ASSERT_GT(q.work, 0.0);
    // The window's elastic energy change is bounded by the springs' energy at these loads
    // (below 1e-3 of the work here); the booking's own step error is O(dt²).
    EXPECT_NEAR(q.dissipated, q.work - q.kinetic, 0.01 * q.work) << "dt fraction " << f;
  }
}

}  // namespace
}  // namespace icedrill::engine
