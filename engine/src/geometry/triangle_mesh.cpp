#include "icedrill/engine/triangle_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"

namespace icedrill::engine {

using core::InputError;

void TriangleMesh::append(const TriangleMesh& other) {
  triangles.insert(triangles.end(), other.triangles.begin(), other.triangles.end());
}

namespace {

void check_triangle(const Triangle& t, const std::string& source, std::size_t k) {
  for (const Vec3& v : {t.a, t.b, t.c})
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw InputError("STL triangle " + std::to_string(k) + " has a NaN or infinite vertex",
                       source, "repair or re-export the mesh");
  const Vec3 n = cross(t.b - t.a, t.c - t.a);
  const double scale = std::max({norm(t.b - t.a), norm(t.c - t.a), norm(t.c - t.b)});
  if (!(norm(n) > 1e-12 * scale * scale) || scale == 0.0)
    throw InputError("STL triangle " + std::to_string(k) + " is degenerate (zero area)", source,
                     "remove degenerate faces from the mesh");
}

float read_f32(const char* p) {
  float f;
  std::memcpy(&f, p, 4);
  return f;
}

TriangleMesh parse_binary(const std::string& s, const std::string& source, double scale) {
  if (s.size() < 84)
    throw InputError(
        "binary STL is truncated (" + std::to_string(s.size()) + " bytes, the header alone is 84)",
        source, "re-export the mesh");
  std::uint32_t count;
  std::memcpy(&count, s.data() + 80, 4);
  const std::size_t need = 84 + 50ull * count;
  if (s.size() != need)
    throw InputError("binary STL declares " + std::to_string(count) + " triangles (" +
                         std::to_string(need) + " bytes) but the file has " +
                         std::to_string(s.size()) + " bytes",
                     source, "the file is truncated or the triangle count is wrong; re-export it");
  if (count == 0) throw InputError("STL has no triangles", source, "give a non-empty mesh");
  TriangleMesh m;
  m.triangles.reserve(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    const char* p = s.data() + 84 + 50ull * k + 12;  // skip the stored normal
    Vec3 v[3];
    for (int q = 0; q < 3; ++q)
      v[q] = {scale * read_f32(p + 12 * q), scale * read_f32(p + 12 * q + 4),
              scale * read_f32(p + 12 * q + 8)};
    Triangle t{v[0], v[1], v[2]};
    check_triangle(t, source, k);
    m.triangles.push_back(t);
  }
  return m;
}

TriangleMesh parse_ascii(const std::string& s, const std::string& source, double scale) {
  std::istringstream in(s);
  std::string line;
  TriangleMesh m;
  std::vector<Vec3> verts;
  int lineno = 0;
  bool in_facet = false, ended = false;
  auto where = [&] { return source + ":" + std::to_string(lineno); };
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    if (word == "solid" || word == "outer" || word == "endloop") continue;
    if (word == "endsolid") {
      ended = true;
      break;
    }
    if (word == "facet") {
      if (in_facet) throw InputError("STL 'facet' inside a facet", where(), "fix the file");
      in_facet = true;
      verts.clear();
    } else if (word == "vertex") {
      std::string a, b, c;
      if (!(ls >> a >> b >> c))
        throw InputError("STL vertex line needs three numbers", where(), "fix the file");
      Vec3 v;
      try {
        v = {scale * std::stod(a), scale * std::stod(b), scale * std::stod(c)};
      } catch (const std::exception&) {
        throw InputError("STL vertex '" + a + " " + b + " " + c + "' is not three numbers", where(),
                         "fix the file");
      }
      verts.push_back(v);
    } else if (word == "endfacet") {
      if (verts.size() != 3)
        throw InputError("STL facet has " + std::to_string(verts.size()) + " vertices instead of 3",
                         where(), "fix the file");
      Triangle t{verts[0], verts[1], verts[2]};
      check_triangle(t, where(), m.triangles.size());
      m.triangles.push_back(t);
      in_facet = false;
    } else {
      throw InputError("unexpected word '" + word + "' in ASCII STL", where(), "fix the file");
    }
  }
  if (in_facet || !ended)
    throw InputError("ASCII STL is truncated (no closing 'endsolid')", source,
                     "re-export the mesh");
  if (m.triangles.empty())
    throw InputError("STL has no triangles", source, "give a non-empty mesh");
  return m;
}

}  // namespace

TriangleMesh parse_stl(const std::string& content, const std::string& source, double scale) {
  // ASCII files start with "solid" and contain "facet"; some binary exporters also write
  // "solid" in the header, so the size test decides for those.
  bool ascii = content.rfind("solid", 0) == 0 && content.find("facet") != std::string::npos;
  if (ascii && content.size() >= 84) {
    std::uint32_t count;
    std::memcpy(&count, content.data() + 80, 4);
    if (84 + 50ull * count == content.size()) ascii = false;
  }
  return ascii ? parse_ascii(content, source, scale) : parse_binary(content, source, scale);
}

double max_radius_about_z(const TriangleMesh& mesh) {
  double rmax = 0.0;
  for (const Triangle& t : mesh.triangles)
    for (const Vec3& v : {t.a, t.b, t.c}) rmax = std::max(rmax, std::hypot(v.x, v.y));
  return rmax;
}

TriangleMesh read_stl(const std::string& path, double scale) {
  return parse_stl(core::read_text_file(path), path, scale);
}

std::string to_binary_stl(const TriangleMesh& mesh) {
  std::string s(84 + 50 * mesh.triangles.size(), '\0');
  std::memcpy(s.data(), "icedrill binary STL", 19);
  const auto count = static_cast<std::uint32_t>(mesh.triangles.size());
  std::memcpy(s.data() + 80, &count, 4);
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const Triangle& t = mesh.triangles[k];
    Vec3 n = cross(t.b - t.a, t.c - t.a);
    const double l = norm(n);
    if (l > 0) n = (1.0 / l) * n;
    float f[12] = {float(n.x),   float(n.y),   float(n.z),   float(t.a.x),
                   float(t.a.y), float(t.a.z), float(t.b.x), float(t.b.y),
                   float(t.b.z), float(t.c.x), float(t.c.y), float(t.c.z)};
    std::memcpy(s.data() + 84 + 50 * k, f, 48);
  }
  return s;
}

std::string to_ascii_stl(const TriangleMesh& mesh, const std::string& name) {
  std::ostringstream o;
  o.precision(9);
  o << "solid " << name << "\n";
  for (const Triangle& t : mesh.triangles) {
    Vec3 n = cross(t.b - t.a, t.c - t.a);
    const double l = norm(n);
    if (l > 0) n = (1.0 / l) * n;
    o << " facet normal " << n.x << ' ' << n.y << ' ' << n.z << "\n  outer loop\n";
    for (const Vec3& v : {t.a, t.b, t.c})
      o << "   vertex " << v.x << ' ' << v.y << ' ' << v.z << "\n";
    o << "  endloop\n endfacet\n";
  }
  o << "endsolid " << name << "\n";
  return o.str();
}

ClosestPoint closest_point(const Triangle& t, Vec3 p) {
  const Vec3 ab = t.b - t.a, ac = t.c - t.a, ap = p - t.a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return {t.a, Feature::kVertex};
  const Vec3 bp = p - t.b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return {t.b, Feature::kVertex};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return {t.a + (d1 / (d1 - d3)) * ab, Feature::kEdge};
  const Vec3 cp = p - t.c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return {t.c, Feature::kVertex};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return {t.a + (d2 / (d2 - d6)) * ac, Feature::kEdge};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return {t.b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (t.c - t.b), Feature::kEdge};
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {t.a + v * ab + w * ac, Feature::kFace};
}

MeshGrid::MeshGrid(const TriangleMesh& mesh, double cell, double reach) {
  lo_ = {1e300, 1e300, 1e300};
  hi_ = {-1e300, -1e300, -1e300};
  for (const Triangle& t : mesh.triangles)
    for (const Vec3& v : {t.a, t.b, t.c}) {
      lo_ = {std::min(lo_.x, v.x), std::min(lo_.y, v.y), std::min(lo_.z, v.z)};
      hi_ = {std::max(hi_.x, v.x), std::max(hi_.y, v.y), std::max(hi_.z, v.z)};
    }
  lo_ = lo_ - Vec3{reach, reach, reach};
  hi_ = hi_ + Vec3{reach, reach, reach};
  inv_cell_ = 1.0 / cell;
  nx_ = std::max(1, int(std::ceil((hi_.x - lo_.x) * inv_cell_)));
  ny_ = std::max(1, int(std::ceil((hi_.y - lo_.y) * inv_cell_)));
  nz_ = std::max(1, int(std::ceil((hi_.z - lo_.z) * inv_cell_)));
  const std::size_t ncell = std::size_t(nx_) * ny_ * nz_;
  std::vector<std::vector<std::int32_t>> bins(ncell);
  for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
    const Triangle& t = mesh.triangles[k];
    Vec3 a{std::min({t.a.x, t.b.x, t.c.x}) - reach, std::min({t.a.y, t.b.y, t.c.y}) - reach,
           std::min({t.a.z, t.b.z, t.c.z}) - reach};
    Vec3 b{std::max({t.a.x, t.b.x, t.c.x}) + reach, std::max({t.a.y, t.b.y, t.c.y}) + reach,
           std::max({t.a.z, t.b.z, t.c.z}) + reach};
    auto cl = [](int v, int n) { return std::clamp(v, 0, n - 1); };
    const int x0 = cl(int((a.x - lo_.x) * inv_cell_), nx_),
              x1 = cl(int((b.x - lo_.x) * inv_cell_), nx_);
    const int y0 = cl(int((a.y - lo_.y) * inv_cell_), ny_),
              y1 = cl(int((b.y - lo_.y) * inv_cell_), ny_);
    const int z0 = cl(int((a.z - lo_.z) * inv_cell_), nz_),
              z1 = cl(int((b.z - lo_.z) * inv_cell_), nz_);
    for (int iz = z0; iz <= z1; ++iz)
      for (int iy = y0; iy <= y1; ++iy)
        for (int ix = x0; ix <= x1; ++ix)
          bins[(std::size_t(iz) * ny_ + iy) * nx_ + ix].push_back(static_cast<std::int32_t>(k));
  }
  start_.assign(ncell + 1, 0);
  for (std::size_t c = 0; c < ncell; ++c)
    start_[c + 1] = start_[c] + static_cast<std::int32_t>(bins[c].size());
  items_.reserve(static_cast<std::size_t>(start_[ncell]));
  for (auto& b : bins) items_.insert(items_.end(), b.begin(), b.end());
}

const std::int32_t* MeshGrid::candidates(Vec3 p, std::int32_t& count) const {
  count = 0;
  if (p.x < lo_.x || p.y < lo_.y || p.z < lo_.z || p.x >= hi_.x || p.y >= hi_.y || p.z >= hi_.z)
    return nullptr;
  const int ix = std::min(int((p.x - lo_.x) * inv_cell_), nx_ - 1);
  const int iy = std::min(int((p.y - lo_.y) * inv_cell_), ny_ - 1);
  const int iz = std::min(int((p.z - lo_.z) * inv_cell_), nz_ - 1);
  const std::size_t c = (std::size_t(iz) * ny_ + iy) * nx_ + ix;
  count = start_[c + 1] - start_[c];
  return items_.data() + start_[c];
}

}  // namespace icedrill::engine
