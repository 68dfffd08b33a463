// The parametric auger: a flat bit with radial cutting teeth, a shaft and a helical flight,
// generated as a triangle mesh in the drill's own frame (axis z, the bit's lowest point at
// z = 0). Defaults are the reference scenario's assumptions (PHYSICS.md).
#pragma once

#include "icedrill/engine/triangle_mesh.h"

namespace icedrill::engine {

struct AugerGeometry {
  double outer_radius = 0.0125;      // flight and bit radius [m]
  double shaft_radius = 0.0075;      // [m]
  double pitch = 0.010;              // axial advance of the flight per turn [m]
  double flight_thickness = 0.0015;  // [m]
  double length = 0.150;             // from the tip to the top of the shaft [m]
  double bit_height = 0.005;         // flat bit, teeth included [m]
  int teeth = 4;                     // radial cutting teeth under the bit
  double tooth_height = 0.001;       // [m]
  double tooth_width = 0.002;        // [m]
  int segments_per_turn = 36;        // angular resolution of the mesh
};

// Right-handed flight (z grows with the angle about +z): turned clockwise seen from above,
// it screws in and conveys cuttings upward.
TriangleMesh make_auger(const AugerGeometry& g);

}  // namespace icedrill::engine
