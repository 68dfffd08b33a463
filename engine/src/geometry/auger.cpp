#include "icedrill/engine/auger.h"

#include <cmath>
#include <numbers>

namespace icedrill::engine {

namespace {
constexpr double kPi = std::numbers::pi;
Vec3 polar(double r, double th, double z) {
  return {r * std::cos(th), r * std::sin(th), z};
}
void quad(TriangleMesh& m, Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
  m.add(a, b, c);
  m.add(a, c, d);
}
// An axis-aligned box in a frame turned by `th` about z: radial extent r0..r1, half width w,
// height z0..z1.
void radial_box(TriangleMesh& m, double th, double r0, double r1, double w, double z0, double z1) {
  const double c = std::cos(th), s = std::sin(th);
  auto P = [&](double r, double t, double z) { return Vec3{r * c - t * s, r * s + t * c, z}; };
  Vec3 v[8] = {P(r0, -w, z0), P(r1, -w, z0), P(r1, w, z0), P(r0, w, z0),
               P(r0, -w, z1), P(r1, -w, z1), P(r1, w, z1), P(r0, w, z1)};
  quad(m, v[0], v[3], v[2], v[1]);  // bottom
  quad(m, v[4], v[5], v[6], v[7]);  // top
  quad(m, v[0], v[1], v[5], v[4]);
  quad(m, v[1], v[2], v[6], v[5]);
  quad(m, v[2], v[3], v[7], v[6]);
  quad(m, v[3], v[0], v[4], v[7]);
}
}  // namespace

TriangleMesh make_auger(const AugerGeometry& g) {
  TriangleMesh m;
  const int nt = g.segments_per_turn;
  const double zb = g.teeth > 0 ? g.tooth_height : 0.0;  // underside of the bit disc
  const double zt = g.bit_height;                        // top of the bit
  // Bit: bottom disc, side wall, top annulus out to the flight radius.
  for (int i = 0; i < nt; ++i) {
    const double a = 2 * kPi * i / nt, b = 2 * kPi * (i + 1) / nt;
    m.add(Vec3{0, 0, zb}, polar(g.outer_radius, b, zb), polar(g.outer_radius, a, zb));
    quad(m, polar(g.outer_radius, a, zb), polar(g.outer_radius, b, zb),
         polar(g.outer_radius, b, zt), polar(g.outer_radius, a, zt));
    quad(m, polar(g.shaft_radius, a, zt), polar(g.outer_radius, a, zt),
         polar(g.outer_radius, b, zt), polar(g.shaft_radius, b, zt));
  }
  for (int k = 0; k < g.teeth; ++k)
    radial_box(m, 2 * kPi * k / g.teeth, 0.25 * g.outer_radius,
               std::sqrt(g.outer_radius * g.outer_radius - 0.25 * g.tooth_width * g.tooth_width),
               0.5 * g.tooth_width, 0.0, zb + 1e-4);
  // Shaft: 5 mm slices (a fine axial resolution is not needed on a cylinder).
  const int nz = std::max(1, int(std::round((g.length - zt) / 0.005)));
  for (int k = 0; k < nz; ++k) {
    const double za = zt + (g.length - zt) * k / nz, zc = zt + (g.length - zt) * (k + 1) / nz;
    for (int i = 0; i < nt; ++i) {
      const double a = 2 * kPi * i / nt, b = 2 * kPi * (i + 1) / nt;
      quad(m, polar(g.shaft_radius, a, za), polar(g.shaft_radius, b, za),
           polar(g.shaft_radius, b, zc), polar(g.shaft_radius, a, zc));
    }
  }
  for (int i = 0; i < nt; ++i) {
    const double a = 2 * kPi * i / nt, b = 2 * kPi * (i + 1) / nt;
    m.add(Vec3{0, 0, g.length}, polar(g.shaft_radius, a, g.length),
          polar(g.shaft_radius, b, g.length));
  }
  // Helical flight from the top of the bit to just below the top: two helicoids and a rim.
  const double z0 = zt, z1 = g.length - g.flight_thickness;
  if (z1 > z0 && g.outer_radius > g.shaft_radius) {
    const double turns = (z1 - z0) / g.pitch;
    const int nseg = std::max(1, int(std::round(turns * nt)));
    const double dth = 2 * kPi * turns / nseg;
    const double h = g.flight_thickness;
    for (int j = 0; j < nseg; ++j) {
      const double a = j * dth, b = (j + 1) * dth;
      const double za = z0 + g.pitch * a / (2 * kPi), zc = z0 + g.pitch * b / (2 * kPi);
      quad(m, polar(g.shaft_radius, a, za), polar(g.shaft_radius, b, zc),
           polar(g.outer_radius, b, zc), polar(g.outer_radius, a, za));  // lower face
      quad(m, polar(g.shaft_radius, a, za + h), polar(g.outer_radius, a, za + h),
           polar(g.outer_radius, b, zc + h), polar(g.shaft_radius, b, zc + h));  // upper face
      quad(m, polar(g.outer_radius, a, za), polar(g.outer_radius, b, zc),
           polar(g.outer_radius, b, zc + h), polar(g.outer_radius, a, za + h));  // rim
    }
  }
  return m;
}

}  // namespace icedrill::engine
