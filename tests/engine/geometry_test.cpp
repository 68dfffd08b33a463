// Drill geometry: particle–triangle contacts (face, edge, vertex) against the equivalent
// flat-wall contact, STL import and its validation, the auger generator and the motion.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <utility>

#include "icedrill/core/error.h"
#include "icedrill/engine/auger.h"
#include "icedrill/engine/bed.h"
#include "icedrill/engine/dem.h"
#include "icedrill/engine/drill_motion.h"
#include "icedrill/engine/triangle_mesh.h"

namespace icedrill::engine {
namespace {

constexpr double kR = 0.001;

Material soil() {
  return Material{3000.0, 4e7, 0.25, 0.8, 0.3, 0.5};
}

// The particles `p` against the drill `d` alone (no container, no gravity, a tiny step): the
// construction evaluates the forces once.
Dem drill_only(Particles p, DrillSettings d) {
  ContainerSettings c;
  c.cylinder = c.floor = false;
  DemSettings s;
  s.dt = 1e-7;
  s.gravity = 0;
  return Dem(std::move(p), soil(), soil(), DampingModel::kCalibrated, s, c, std::move(d));
}

// Force on one particle resting at `pos` with velocity `vel`, touching only `mesh` (static).
Vec3 mesh_force(const TriangleMesh& mesh, Vec3 pos, Vec3 vel, std::int64_t* contacts) {
  Particles p;
  p.add(pos.x, pos.y, pos.z, kR, 3000.0);
  p.vx[0] = vel.x;
  p.vy[0] = vel.y;
  p.vz[0] = vel.z;
  DrillSettings d;
  d.enabled = true;
  d.mesh = mesh;
  d.outer_radius = 1.0;
  d.length = 1.0;
  d.motion = DrillMotion(-0.5, {});  // the body frame's z = 0 at world z = −0.5
  const Dem dem = drill_only(p, d);
  *contacts = dem.totals().drill_contacts;
  return {dem.particles().fx[0], dem.particles().fy[0], dem.particles().fz[0]};
}

// Force from the floor at the same overlap and velocity, in the floor's frame (+z normal).
Vec3 floor_force(double delta, Vec3 vel) {
  Particles p;
  p.add(0, 0, kR - delta, kR, 3000.0);
  p.vx[0] = vel.x;
  p.vy[0] = vel.y;
  p.vz[0] = vel.z;
  ContainerSettings c;
  c.cylinder = false;
  DemSettings s;
  s.dt = 1e-7;
  s.gravity = 0;
  Dem dem(p, soil(), soil(), DampingModel::kCalibrated, s, c, DrillSettings{});
  return {dem.particles().fx[0], dem.particles().fy[0], dem.particles().fz[0]};
}

TriangleMesh square(double half) {
  // Two triangles sharing the diagonal, in the body plane z = 0.5 (world z = 0).
  TriangleMesh m;
  const double z = 0.5;
  m.add({-half, -half, z}, {half, -half, z}, {half, half, z});
  m.add({-half, -half, z}, {half, half, z}, {-half, half, z});
  return m;
}

TEST(TriangleContact, FaceAndSharedDiagonalEqualFlatWall) {
  const double delta = 2e-5;
  const Vec3 vel{0.01, -0.02, -0.03};
  std::int64_t n = 0;
  const Vec3 ref = floor_force(delta, vel);
  // Over a face, and exactly over the diagonal that both triangles share (counted once).
  for (Vec3 at : {Vec3{0.003, -0.002, 0}, Vec3{0.002, 0.002, 0}}) {
    const Vec3 f = mesh_force(square(0.01), {at.x, at.y, kR - delta}, vel, &n);
    EXPECT_EQ(n, 1);
    // Same law, same inputs: equal to round-off. The mesh sits 0.5 m from the body origin,
    // so the overlap (2e-5 m) carries ~1e-16·0.5/2e-5 ≈ 3e-12 relative error: allow 1e-10.
    EXPECT_NEAR(f.x, ref.x, 1e-10 * norm(ref));
    EXPECT_NEAR(f.y, ref.y, 1e-10 * norm(ref));
    EXPECT_NEAR(f.z, ref.z, 1e-10 * norm(ref));
  }
}

TEST(TriangleContact, EdgeAndVertexEqualFlatWallAlongTheirNormal) {
  const double delta = 2e-5, h = 0.005;
  const TriangleMesh m = square(h);
  const Vec3 ref = floor_force(delta, {0, 0, 0});
  const double fn = norm(ref);
  std::int64_t n = 0;
  // Edge x = h: sphere centre beyond the edge, 45° down onto it.
  const double s = (kR - delta) / std::sqrt(2.0);
  Vec3 f = mesh_force(m, {h + s, 0.0, s}, {0, 0, 0}, &n);
  EXPECT_EQ(n, 1);  // one edge, not the face beside it
  EXPECT_NEAR(norm(f), fn, 1e-9 * fn);
  EXPECT_NEAR(f.x, f.z, 1e-9 * fn);  // along the edge normal (1, 0, 1)/√2
  EXPECT_NEAR(f.y, 0.0, 1e-9 * fn);
  // Vertex (h, h): the corner shared by both triangles, approached along (1, 1, 1)/√3.
  const double q = (kR - delta) / std::sqrt(3.0);
  f = mesh_force(m, {h + q, h + q, q}, {0, 0, 0}, &n);
  EXPECT_EQ(n, 1);
  EXPECT_NEAR(norm(f), fn, 1e-9 * fn);
  EXPECT_NEAR(f.x, f.z, 1e-9 * fn);
  EXPECT_NEAR(f.y, f.z, 1e-9 * fn);
  // Vertex (−h, −h) is shared by both triangles as well (the diagonal's end).
  f = mesh_force(m, {-h - q, -h - q, q}, {0, 0, 0}, &n);
  EXPECT_EQ(n, 1);
  EXPECT_NEAR(norm(f), fn, 1e-9 * fn);
}

TEST(Stl, BinaryAndAsciiRoundTrip) {
  AugerGeometry g;
  g.length = 0.03;
  const TriangleMesh m = make_auger(g);
  ASSERT_GT(m.triangles.size(), 500u);
  const TriangleMesh b = parse_stl(to_binary_stl(m), "mem.stl", 1.0);
  const TriangleMesh a = parse_stl(to_ascii_stl(m), "mem.stl", 1.0);
  ASSERT_EQ(b.triangles.size(), m.triangles.size());
  ASSERT_EQ(a.triangles.size(), m.triangles.size());
  // float storage in binary STL: 1e-7 relative of 12.5 mm.
  EXPECT_NEAR(b.triangles[7].b.x, m.triangles[7].b.x, 1e-8);
  EXPECT_NEAR(a.triangles[9].c.z, m.triangles[9].c.z, 1e-9);
}

std::string error_of(const std::string& content) {
  try {
    parse_stl(content, "bad.stl", 1.0);
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Stl, BadFilesGiveClearErrors) {
  TriangleMesh m;
  m.add({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  m.add({0, 0, 1}, {1, 0, 1}, {0, 1, 1});
  const std::string good = to_binary_stl(m);
  EXPECT_NE(error_of(good.substr(0, good.size() - 10)).find("declares 2 triangles"),
            std::string::npos);
  EXPECT_NE(error_of(good.substr(0, 50)).find("truncated"), std::string::npos);
  std::string wrong = good;
  const std::uint32_t five = 5;
  std::memcpy(wrong.data() + 80, &five, 4);
  EXPECT_NE(error_of(wrong).find("declares 5 triangles"), std::string::npos);
  std::string nan = good;
  const float q = std::nanf("");
  std::memcpy(nan.data() + 84 + 50 + 12 + 4, &q, 4);
  EXPECT_NE(error_of(nan).find("triangle 1 has a NaN"), std::string::npos);
  TriangleMesh d;
  d.add({0, 0, 0}, {1, 0, 0}, {2, 0, 0});
  EXPECT_NE(error_of(to_binary_stl(d)).find("degenerate"), std::string::npos);
  const std::string ascii = to_ascii_stl(m);
  EXPECT_NE(error_of(ascii.substr(0, ascii.size() / 2)).find("truncated"), std::string::npos);
  std::string junk = ascii;
  junk.replace(junk.find("vertex 0 0 0"), 12, "vertex 0 zz 0");
  EXPECT_NE(error_of(junk).find("not three numbers"), std::string::npos);
  EXPECT_NE(error_of(junk).find("bad.stl:"), std::string::npos);  // names the line
}

TEST(Auger, FlightIsRightHandedWithThePitch) {
  AugerGeometry g;
  const TriangleMesh m = make_auger(g);
  // Every vertex lies within the outer radius and the length.
  for (const Triangle& t : m.triangles)
    for (const Vec3& v : {t.a, t.b, t.c}) {
      EXPECT_LE(std::hypot(v.x, v.y), g.outer_radius * (1 + 1e-12));
      EXPECT_GE(v.z, 0.0);
      EXPECT_LE(v.z, g.length + 1e-12);
    }
  // A point on the flight's lower face at angle θ sits at z = bit + pitch θ / 2π.
  const Vec3 probe = {
      0.01 * std::cos(1.0), 0.01 * std::sin(1.0),
      g.bit_height + g.pitch * (1.0 + 2 * std::numbers::pi) / (2 * std::numbers::pi)};
  double best = 1e9;
  for (const Triangle& t : m.triangles)
    best = std::min(best, norm(closest_point(t, probe).point - probe));
  EXPECT_LT(best, 2e-4);  // faceted at 10° per segment: chord error below 0.2 mm
}

TEST(DrillMotion, RotationAndFeedKinematics) {
  const double w = 200 * 2 * std::numbers::pi / 60, v = 40e-3 / 60;
  DrillMotion m(0.1, {{MotionPhase::Kind::kDrill, 80.0, w, v},
                      {MotionPhase::Kind::kDwell, 5.0, w, 0.0},
                      {MotionPhase::Kind::kLift, 10.0, 0.0, -2 * v}});
  EXPECT_DOUBLE_EQ(m.total_duration(), 95.0);
  DrillState s = m.at(40.0);
  EXPECT_NEAR(s.tip_z, 0.1 - v * 40, 1e-15);
  EXPECT_NEAR(s.angle, w * 40, 1e-12);
  EXPECT_EQ(s.phase, 0);
  s = m.at(80.0);  // end of drilling: 53.33 mm deep, 266.7 turns
  EXPECT_NEAR(0.1 - s.tip_z, 0.0533333333333, 1e-12);
  EXPECT_NEAR(s.angle / (2 * std::numbers::pi), 266.6666666667, 1e-9);
  s = m.at(83.0);
  EXPECT_EQ(s.phase, 1);
  EXPECT_DOUBLE_EQ(s.feed_speed, 0.0);
  EXPECT_NEAR(s.tip_z, 0.1 - v * 80, 1e-15);
  s = m.at(90.0);
  EXPECT_EQ(s.phase, 2);
  EXPECT_NEAR(s.tip_z, 0.1 - v * 80 + 2 * v * 5, 1e-15);
  EXPECT_DOUBLE_EQ(s.omega, 0.0);
  s = m.at(100.0);  // after the last phase the drill holds still
  EXPECT_NEAR(s.tip_z, 0.1 - v * 80 + 2 * v * 10, 1e-15);
  EXPECT_EQ(s.phase, 3);
}

TEST(DrillMotion, DeepestPositionSoFarIgnoresTheLift) {
  const double v = 1e-3;
  DrillMotion m(0.1, {{MotionPhase::Kind::kDrill, 10.0, 1.0, v},
                      {MotionPhase::Kind::kDwell, 5.0, 1.0, 0.0},
                      {MotionPhase::Kind::kLift, 10.0, 0.0, -v}});
  EXPECT_DOUBLE_EQ(m.start_tip_z(), 0.1);
  EXPECT_DOUBLE_EQ(m.deepest_until(0.0), 0.1);
  EXPECT_NEAR(m.deepest_until(4.0), 0.1 - 4 * v, 1e-15);
  EXPECT_NEAR(m.deepest_until(12.0), 0.1 - 10 * v, 1e-15);  // dwell
  EXPECT_NEAR(m.deepest_until(20.0), 0.1 - 10 * v, 1e-15);  // lifting: still the bottom
  EXPECT_NEAR(m.at(20.0).tip_z, 0.1 - 5 * v, 1e-15);
  EXPECT_NEAR(m.deepest_until(99.0), 0.1 - 10 * v, 1e-15);  // after the last phase
}

TEST(DrillMotion, TurningAugerDrivesParticleTangentially) {
  // A particle pressed against the shaft of a turning auger is pushed along the surface
  // velocity of clockwise rotation (seen from above): −y at +x for ω about −z.
  AugerGeometry g;
  g.length = 0.05;
  DrillSettings d;
  d.enabled = true;
  d.mesh = make_auger(g);
  d.outer_radius = g.outer_radius;
  d.length = g.length;
  const double w = 20.0;
  d.motion = DrillMotion(0.0, {{MotionPhase::Kind::kDwell, 1.0, w, 0.0}});
  // Between two flight turns, touching the shaft: r = shaft + R − δ.
  Particles p;
  const double z = g.bit_height + 0.5 * g.pitch + 0.25 * g.pitch;
  p.add(g.shaft_radius + kR - 2e-5, 0.0, z, kR, 3000.0);
  ContainerSettings c;
  c.cylinder = c.floor = false;
  DemSettings s;
  s.dt = 1e-7;
  s.gravity = 0;
  Dem dem(p, soil(), soil(), DampingModel::kCalibrated, s, c, d);
  ASSERT_GE(dem.totals().drill_contacts, 1);
  EXPECT_GT(dem.particles().fx[0], 0.0);      // pushed out radially
  EXPECT_LT(dem.particles().fy[0], 0.0);      // dragged along −y
  EXPECT_GT(dem.totals().drill_torque, 0.0);  // the drill works against the particle
  EXPECT_GT(dem.totals().drill_power, 0.0);
}

// Drill contacts of an auger whose tip starts at `tip` above the particles `p` (at rest).
std::int64_t start_contacts(const Particles& p, const AugerGeometry& g, double tip) {
  DrillSettings d;
  d.enabled = true;
  d.mesh = make_auger(g);
  d.outer_radius = g.outer_radius;
  d.length = g.length;
  d.motion = DrillMotion(tip, {{MotionPhase::Kind::kDrill, 1.0, 20.0, 1e-3}});
  return drill_only(p, d).totals().drill_contacts;
}

TEST(DrillStart, TheDrillStartsClearOfEverySphere) {
  // A sphere under the bit, and a taller one whose centre lies just outside the footprint
  // (0.2 mm beyond the bit's radius) while its body reaches 0.8 mm into it: the bit's side
  // would start inside it if the start height counted centres only. A third, taller still
  // but wholly outside the footprint, does not count.
  AugerGeometry g;
  g.length = 0.03;
  Particles p;
  p.add(0.0, 0.0, 0.010, kR, 3000.0);
  p.add(g.outer_radius + 0.2e-3, 0.0, 0.0105, kR, 3000.0);
  p.add(g.outer_radius + 1.5e-3, 0.0, 0.013, kR, 3000.0);
  const double top = drill_start_top(p, g.outer_radius);
  EXPECT_DOUBLE_EQ(top, 0.0105 + kR);
  EXPECT_EQ(start_contacts(p, g, top), 0);
  // The centres-only height (the first sphere's top) starts the bit inside the second one.
  EXPECT_GT(start_contacts(p, g, 0.010 + kR), 0);
}

// The particles the drill can touch are selected once per list build, and only down to a
// little below the deepest tip position so far; a sphere far below the bit, which never moves
// (so the list is never rebuilt), must still be met when the bit gets there: the contact
// starts at the step where a drill set up afresh at that tip position touches it.
TEST(DrillCandidates, ASphereFarBelowTheBitIsMetWhenTheBitGetsThere) {
  AugerGeometry g;
  g.length = 0.03;
  Particles p;
  p.add(0.0, 0.0, kR, kR, 3000.0);
  const double feed = 10.0, omega = 20.0, tip0 = 0.05;  // 48 mm above the sphere's top
  auto drill_at = [&](double tip, double speed) {
    DrillSettings d;
    d.enabled = true;
    d.mesh = make_auger(g);
    d.outer_radius = g.outer_radius;
    d.length = g.length;
    d.motion = DrillMotion(tip, {{MotionPhase::Kind::kDrill, 1.0, omega, speed}});
    return d;
  };
  ContainerSettings c;
  c.cylinder = c.floor = false;
  DemSettings s;
  s.dt = 0.1 * rayleigh_time(kR, soil());
  s.gravity = 0;
  Dem dem(p, soil(), soil(), DampingModel::kCalibrated, s, c, drill_at(tip0, feed));
  std::int64_t first = -1;
  for (std::int64_t k = 1; k <= 10000 && first < 0; ++k) {
    dem.step();
    if (dem.totals().drill_contacts > 0) first = k;
  }
  ASSERT_GT(first, 0) << "the bit passed the sphere without touching it";
  EXPECT_EQ(dem.rebuilds(), 1);  // the sphere never moved before: no list build selected it
  // A drill set up at the tip position (and angle) of step `first` touches the sphere, one
  // set up at that of the step before does not.
  const DrillMotion run(tip0, {{MotionPhase::Kind::kDrill, 1.0, omega, feed}});
  auto touches_at = [&](std::int64_t k) {
    const DrillState st = run.at(static_cast<double>(k) * s.dt);
    DrillSettings d = drill_at(st.tip_z, 0.0);
    // The same angle: a dwell-free start turned by the run's angle at that step.
    d.motion = DrillMotion(st.tip_z, {{MotionPhase::Kind::kDrill, 1.0, omega, 0.0}});
    DemSettings s0 = s;
    s0.dt = st.angle / omega;  // the construction evaluates the forces at t = dt
    return Dem(p, soil(), soil(), DampingModel::kCalibrated, s0, c, d).totals().drill_contacts;
  };
  EXPECT_GT(touches_at(first), 0);
  EXPECT_EQ(touches_at(first - 1), 0);
}

}  // namespace
}  // namespace icedrill::engine
