// Triangle meshes for rigid bodies (the drill): STL import (ASCII and binary, validated),
// the closest point of a triangle to a sphere centre (face, edge or vertex), and a uniform
// grid of triangles in the body's own frame so that a particle tests only nearby faces.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace icedrill::engine {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
inline Vec3 operator+(Vec3 a, Vec3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
inline Vec3 operator-(Vec3 a, Vec3 b) {
  return {a.x - b.x, a.y - b.y, a.z - b.z};
}
inline Vec3 operator*(double s, Vec3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
inline double dot(Vec3 a, Vec3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(Vec3 a) {
  return std::sqrt(dot(a, a));
}

struct Triangle {
  Vec3 a, b, c;
};

struct TriangleMesh {
  std::vector<Triangle> triangles;
  void add(Vec3 a, Vec3 b, Vec3 c) { triangles.push_back({a, b, c}); }
  void append(const TriangleMesh& other);
};

// Reads an STL file (binary or ASCII, detected from the content). Throws core::InputError
// naming the file and the triangle for: unreadable or truncated files, a binary triangle
// count that does not match the size, malformed ASCII, NaN/infinite vertices and
// degenerate (zero-area) triangles. `scale` multiplies every coordinate (e.g. 1e-3 for mm).
TriangleMesh read_stl(const std::string& path, double scale = 1.0);
// Parses STL content already in memory (same checks; `source` names it in errors).
TriangleMesh parse_stl(const std::string& content, const std::string& source, double scale);
// The largest distance of a vertex from the z axis [m] (0 for an empty mesh).
double max_radius_about_z(const TriangleMesh& mesh);
// Writes a mesh as binary STL (for inspection and for the LIGGGHTS benchmark).
std::string to_binary_stl(const TriangleMesh& mesh);
std::string to_ascii_stl(const TriangleMesh& mesh, const std::string& name = "icedrill");

// Where on a triangle the closest point lies.
enum class Feature : std::uint8_t { kFace = 0, kEdge = 1, kVertex = 2 };
struct ClosestPoint {
  Vec3 point;
  Feature feature;
};
// Closest point of triangle t to p (Ericson, Real-Time Collision Detection, §5.1.5).
ClosestPoint closest_point(const Triangle& t, Vec3 p);

// Triangles binned on a uniform grid in the body frame. Each cell lists every triangle whose
// box, grown by `reach`, overlaps the cell, so one cell lookup finds every triangle within
// `reach` of any point in it.
class MeshGrid {
 public:
  MeshGrid() = default;
  MeshGrid(const TriangleMesh& mesh, double cell, double reach);
  // Triangles near p (body frame); empty when p is outside the grid.
  const std::int32_t* candidates(Vec3 p, std::int32_t& count) const;
  const Vec3& lo() const { return lo_; }
  const Vec3& hi() const { return hi_; }

 private:
  Vec3 lo_, hi_;
  double inv_cell_ = 1.0;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<std::int32_t> start_, items_;
};

}  // namespace icedrill::engine
