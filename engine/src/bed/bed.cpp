#include "icedrill/engine/bed.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <unordered_map>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/progress.h"
#include "icedrill/core/rng.h"
#include "icedrill/engine/triangle_mesh.h"

namespace icedrill::engine {

namespace {

double zone_inner(const Scenario& sc, std::size_t k) {
  return k == 0 ? 0.0 : sc.bed.zones[k - 1].outer_radius;
}

double mean_volume(const BedZone& z) {
  const double a = z.radius_min, b = z.radius_max;
  const double r3 = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  return 4.0 / 3.0 * std::numbers::pi * r3;
}

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

Material mech(const Material& m) {
  return m;
}

core::Json material_json(const Material& m) {
  return {{"density", m.density},          {"shear_modulus", m.shear_modulus},
          {"poisson", m.poisson},          {"friction", m.friction},
          {"rolling", m.rolling_friction}, {"restitution", m.restitution}};
}

}  // namespace

ContainerSettings container_of(const Scenario& sc) {
  ContainerSettings c;
  c.radius = sc.bed.bucket_radius;
  c.floor_z = 0.0;
  return c;
}

std::vector<long long> zone_counts(const Scenario& sc) {
  const std::size_t nz = sc.bed.zones.size();
  std::vector<double> est(nz);
  double total = 0.0;
  for (std::size_t k = 0; k < nz; ++k) {
    const double ro = std::min(sc.bed.zones[k].outer_radius, sc.bed.bucket_radius);
    const double ri = zone_inner(sc, k);
    const double area = std::numbers::pi * (ro * ro - ri * ri);
    est[k] =
        std::max(0.0, sc.bed.packing_fraction * area * sc.bed.depth / mean_volume(sc.bed.zones[k]));
    total += est[k];
  }
  std::vector<long long> n(nz);
  for (std::size_t k = 0; k < nz; ++k)
    n[k] = sc.bed.particles > 0
               ? std::llround(static_cast<double>(sc.bed.particles) * est[k] / total)
               : std::llround(est[k]);
  return n;
}

Particles insert_bed(const Scenario& sc) {
  core::Rng rng(sc.bed.seed);
  const std::vector<long long> quota = zone_counts(sc);
  const double rmax_all = sc.max_radius();
  struct Cand {
    double x, y, z;
    std::size_t zone;
  };
  std::vector<Cand> cand;
  for (std::size_t k = 0; k < sc.bed.zones.size(); ++k) {
    const BedZone& z = sc.bed.zones[k];
    // Loose body-centred layers (alternate layers shifted by half a spacing) with jitter:
    // a plain cubic column would land as a metastable simple-cubic stack under friction.
    const double s = 2.5 * z.radius_max;
    const double ri = zone_inner(sc, k);
    const double ro = std::min(z.outer_radius, sc.bed.bucket_radius - z.radius_max * 1.02);
    const int nxy = int(std::ceil(ro / s)) + 1;
    std::vector<std::pair<double, double>> layer[2];
    for (int q = 0; q < 2; ++q)
      for (int a = -nxy; a <= nxy; ++a)
        for (int b = -nxy; b <= nxy; ++b) {
          const double x = (a + 0.5 * q) * s, y = (b + 0.5 * q) * s, r = std::hypot(x, y);
          if (r >= ri && r < ro) layer[q].push_back({x, y});
        }
    const std::size_t per = std::min(layer[0].size(), layer[1].size());
    if (per == 0 && quota[k] > 0)
      throw core::InputError("bed.zones[" + std::to_string(k) + "] is too narrow for its particles",
                             sc.source, "widen the zone or use smaller particles");
    // Enough layers for the quota with room for the overlap rejections at zone borders.
    const long long layers = per == 0 ? 0 : quota[k] * 5 / (4 * (long long)per) + 3;
    for (long long m = 0; m < layers; ++m)
      for (const auto& [x, y] : layer[m % 2])
        cand.push_back({x + 0.2 * s * (rng.uniform() - 0.5), y + 0.2 * s * (rng.uniform() - 0.5),
                        z.radius_max * 1.02 + 0.5 * s * static_cast<double>(m), k});
  }
  std::stable_sort(cand.begin(), cand.end(),
                   [](const Cand& a, const Cand& b) { return a.z < b.z; });
  // Accept in height order, rejecting overlaps (only possible across zone borders).
  const double cell = 2.0 * rmax_all * 1.001;
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> hash;
  auto key = [cell](double x, double y, double z) {
    const auto ix = static_cast<std::int64_t>(std::floor(x / cell)) + 4096;
    const auto iy = static_cast<std::int64_t>(std::floor(y / cell)) + 4096;
    const auto iz = static_cast<std::int64_t>(std::floor(z / cell));
    return (iz * 8192 + iy) * 8192 + ix;
  };
  Particles p;
  std::vector<long long> got(quota.size(), 0);
  for (const Cand& c : cand) {
    if (got[c.zone] >= quota[c.zone]) continue;
    const BedZone& z = sc.bed.zones[c.zone];
    const double r = z.radius_min + (z.radius_max - z.radius_min) * rng.uniform();
    bool clash = false;
    for (int dz = -1; dz <= 1 && !clash; ++dz)
      for (int dy = -1; dy <= 1 && !clash; ++dy)
        for (int dx = -1; dx <= 1 && !clash; ++dx) {
          auto it = hash.find(key(c.x + dx * cell, c.y + dy * cell, c.z + dz * cell));
          if (it == hash.end()) continue;
          for (std::int32_t j : it->second) {
            const double ddx = c.x - p.x[j], ddy = c.y - p.y[j], ddz = c.z - p.z[j];
            const double rr = r + p.radius[j];
            if (ddx * ddx + ddy * ddy + ddz * ddz < rr * rr * 1.0001) {
              clash = true;
              break;
            }
          }
        }
    if (clash) continue;
    hash[key(c.x, c.y, c.z)].push_back(static_cast<std::int32_t>(p.size()));
    p.add(c.x, c.y, c.z, r, sc.soil.density);
    const std::size_t i = p.size() - 1;
    p.vx[i] = 0.05 * (rng.uniform() - 0.5);
    p.vy[i] = 0.05 * (rng.uniform() - 0.5);
    ++got[c.zone];
  }
  for (std::size_t k = 0; k < quota.size(); ++k)
    if (got[k] < quota[k])
      throw core::InternalError("bed insertion placed " + std::to_string(got[k]) + " of " +
                                std::to_string(quota[k]) + " particles in zone " +
                                std::to_string(k));
  return p;
}

std::string bed_cache_key(const Scenario& sc) {
  core::Json zones = core::Json::array();
  for (const BedZone& z : sc.bed.zones)
    zones.push_back({z.outer_radius, z.radius_min, z.radius_max});
  core::Json k = {
      {"format", "icedrill-bed-1"},
      {"bucket_radius", sc.bed.bucket_radius},
      {"depth", sc.bed.depth},
      {"packing_fraction", sc.bed.packing_fraction},
      {"particles", sc.bed.particles},
      {"seed", sc.bed.seed},
      {"zones", zones},
      {"settle",
       {sc.bed.settle_gravity, sc.bed.settle_ke_per_particle, sc.bed.settle_max_time,
        sc.bed.relax_time}},
      {"soil", material_json(mech(sc.soil))},
      {"wall", material_json(mech(sc.drill_material))},
      {"dt", sc.dt()},
      {"skin", sc.solver.skin},
      {"gravity", sc.solver.gravity},
      {"damping", sc.solver.damping == DampingModel::kLiggghts ? "liggghts" : "calibrated"}};
  return k.dump();
}

Dem make_dem(const Scenario& sc, const std::string& state, int threads, DrillSettings drill,
             bool accumulate_heat, bool accumulate_power) {
  DemSettings ds;
  ds.dt = sc.dt();
  ds.skin = sc.solver.skin;
  ds.gravity = sc.solver.gravity;
  ds.reorder_every = sc.solver.reorder_every;
  ds.threads = threads;
  ds.accumulate_heat = accumulate_heat;
  ds.accumulate_power = accumulate_power;
  ds.drill_rolling_relative = sc.solver.drill_rolling_relative;
  Dem dem(Particles{}, sc.soil, sc.drill_material, sc.solver.damping, ds, container_of(sc),
          std::move(drill));
  std::istringstream in(state);
  dem.load(in);
  return dem;
}

namespace {
// Particle i reaches into the cylinder of radius `footprint` about the z axis.
bool reaches_footprint(const Particles& p, std::size_t i, double footprint) {
  return std::hypot(p.x[i], p.y[i]) < footprint + p.radius[i];
}
double top_of(const Particles& p, std::size_t i) {
  return p.z[i] + p.radius[i];
}
}  // namespace

double drill_start_top(const Particles& p, double footprint) {
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (reaches_footprint(p, i, footprint)) top = std::max(top, top_of(p, i));
  return top;
}

std::vector<std::uint8_t> drill_start_strays(const Particles& p, double footprint, int count) {
  std::vector<std::size_t> reach;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (reaches_footprint(p, i, footprint)) reach.push_back(i);
  const std::size_t k = std::min(reach.size(), static_cast<std::size_t>(std::max(count, 0)));
  auto top = [&](std::size_t i) { return top_of(p, i); };
  std::partial_sort(reach.begin(), reach.begin() + static_cast<std::ptrdiff_t>(k), reach.end(),
                    [&](std::size_t a, std::size_t b) { return top(a) > top(b); });
  std::vector<std::uint8_t> drop(p.size(), 0);
  for (std::size_t q = 0; q < k; ++q) drop[reach[q]] = 1;
  return drop;
}

double drill_footprint(const Scenario& sc) {
  if (sc.drill.geometry != "stl") return sc.drill.auger.outer_radius;
  return max_radius_about_z(read_stl(sc.drill.stl_file, sc.drill.stl_scale));
}

namespace {
void measure_top(const Particles& p, double footprint, PreparedBed& out) {
  std::vector<double> tops;
  out.top_z = drill_start_top(p, footprint);
  for (std::size_t i = 0; i < p.size(); ++i) tops.push_back(top_of(p, i));
  std::sort(tops.begin(), tops.end());
  const std::size_t k0 = tops.size() - std::max<std::size_t>(1, tops.size() / 50);
  double s = 0.0;
  for (std::size_t k = k0; k < tops.size(); ++k) s += tops[k];
  out.surface_z = s / static_cast<double>(tops.size() - k0);
}

// drill.start_trim: the settled bed (as cached) less its highest spheres in the footprint.
void trim_strays(const Scenario& sc, PreparedBed& bed) {
  if (sc.drill.start_trim <= 0) return;
  Dem dem = make_dem(sc, bed.state, 1, DrillSettings{}, false);
  const double footprint = drill_footprint(sc);
  bed.trimmed = dem.remove(drill_start_strays(dem.particles(), footprint, sc.drill.start_trim));
  std::ostringstream st;
  dem.save(st);
  bed.state = st.str();
  bed.particles = dem.particles().size();
  bed.kinetic_energy = dem.particles().kinetic_energy();
  measure_top(dem.particles(), footprint, bed);
}
}  // namespace

PreparedBed prepare_bed(const Scenario& sc, int threads, bool progress) {
  PreparedBed out = prepare_settled_bed(sc, threads, progress);
  trim_strays(sc, out);
  return out;
}

PreparedBed prepare_settled_bed(const Scenario& sc, int threads, bool progress) {
  PreparedBed out;
  const std::string key = bed_cache_key(sc);
  std::ostringstream name;
  name << "bed-" << std::hex << fnv1a(key) << ".bin";
  const std::filesystem::path file = std::filesystem::path(sc.bed.cache_dir) / name.str();
  const std::string magic = "icedrill-bed 1\n";
  if (sc.bed.cache && std::filesystem::exists(file)) {
    const std::string blob = core::read_text_file(file);
    std::uint64_t klen = 0;
    if (blob.size() > magic.size() + 8 && blob.compare(0, magic.size(), magic) == 0) {
      std::memcpy(&klen, blob.data() + magic.size(), 8);
      const std::size_t off = magic.size() + 8;
      if (blob.size() >= off + klen + 16 && blob.compare(off, klen, key) == 0) {
        out.state = blob.substr(off + klen + 16);
        out.from_cache = true;
        out.cache_file = file.string();
        Dem dem = make_dem(sc, out.state, 1, DrillSettings{}, false);
        // The heights stored beside the state are not read back: measured again, so that a
        // bed cached before a change of the rule starts the drill where the rule says.
        measure_top(dem.particles(), drill_footprint(sc), out);
        out.particles = dem.particles().size();
        out.kinetic_energy = dem.particles().kinetic_energy();
        return out;
      }
    }
    // A file with another key under this name (hash collision) or damaged: settle anew.
  }
  const auto t0 = std::chrono::steady_clock::now();
  Particles p = insert_bed(sc);
  const std::size_t n = p.size();
  DemSettings ds;
  ds.dt = sc.dt();
  ds.skin = sc.solver.skin;
  ds.gravity = sc.bed.settle_gravity;
  ds.reorder_every = sc.solver.reorder_every;
  ds.threads = threads;
  Dem dem(std::move(p), sc.soil, sc.drill_material, sc.solver.damping, ds, container_of(sc),
          DrillSettings{});
  // Fall time of the tallest column sets a floor on the settling time.
  double zmax = 0.0;
  for (double z : dem.particles().z) zmax = std::max(zmax, z);
  const double t_fall = std::sqrt(2.0 * zmax / sc.bed.settle_gravity);
  const std::int64_t chunk = 500;
  const double max_steps = sc.bed.settle_max_time / ds.dt;
  core::Progress bar("settling bed", max_steps, "steps",
                     progress && core::Progress::stderr_is_terminal());
  while (true) {
    dem.run(chunk);
    const double ke = dem.particles().kinetic_energy();
    bar.update(static_cast<double>(dem.step_count()));
    if (dem.time() > t_fall && ke / static_cast<double>(n) < sc.bed.settle_ke_per_particle) break;
    if (static_cast<double>(dem.step_count()) > max_steps) {
      std::ostringstream o;
      o << "the bed did not come to rest within bed.settle.max_time_s = " << sc.bed.settle_max_time
        << " s (mean kinetic energy " << ke / static_cast<double>(n) << " J per particle, "
        << "threshold bed.settle.ke_per_particle_j = " << sc.bed.settle_ke_per_particle << ")";
      throw core::InputError(o.str(), sc.source, "raise max_time_s or the threshold");
    }
  }
  dem.set_gravity(sc.solver.gravity);
  dem.run(static_cast<std::int64_t>(std::ceil(sc.bed.relax_time / ds.dt)));
  bar.finish();
  out.settle_steps = dem.step_count();
  out.kinetic_energy = dem.particles().kinetic_energy();
  dem.reset_clock();
  std::ostringstream st;
  dem.save(st);
  out.state = st.str();
  out.particles = n;
  measure_top(dem.particles(), drill_footprint(sc), out);
  out.settle_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sc.bed.cache) {
    std::string blob = magic;
    const std::uint64_t klen = key.size();
    blob.append(reinterpret_cast<const char*>(&klen), 8);
    blob += key;
    blob.append(reinterpret_cast<const char*>(&out.top_z), 8);
    blob.append(reinterpret_cast<const char*>(&out.surface_z), 8);
    blob += out.state;
    std::error_code ec;
    std::filesystem::create_directories(sc.bed.cache_dir, ec);
    core::write_file_atomic(file, blob);
    out.cache_file = file.string();
  }
  return out;
}

}  // namespace icedrill::engine
