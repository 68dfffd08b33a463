#include "icedrill/engine/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/schema.h"
#include "icedrill/core/units.h"

namespace icedrill::engine {

using core::InputError;
using core::Json;

namespace {

std::string show(const Json& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

// One JSON object of the scenario with its dotted path; every accessor validates.
class Section {
 public:
  Section(const Json* obj, std::string path, const std::string& source)
      : obj_(obj), path_(std::move(path)), source_(source) {
    if (obj_ && !obj_->is_object())
      throw InputError(key_of("") + " = " + show(*obj_) + " is not an object", source_,
                       "give a JSON object {...}");
  }
  bool has(const std::string& k) const { return obj_ && obj_->contains(k); }
  std::string key_of(const std::string& k) const {
    return path_.empty() ? k : (k.empty() ? path_ : path_ + "." + k);
  }
  double number(const std::string& k, double def, double lo, double hi) const {
    if (!has(k)) return def;
    const Json& v = (*obj_)[k];
    if (!v.is_number())
      throw InputError(key_of(k) + " = " + show(v) + " is not a number", source_,
                       "give a number in [" + fmt(lo) + ", " + fmt(hi) + "]");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      throw InputError(key_of(k) + " = " + show(v) + " is out of range", source_,
                       "give a value in [" + fmt(lo) + ", " + fmt(hi) + "]");
    return x;
  }
  long long integer(const std::string& k, long long def, long long lo, long long hi) const {
    if (!has(k)) return def;
    const Json& v = (*obj_)[k];
    if (!v.is_number_integer() &&
        !(v.is_number() && v.get<double>() == std::floor(v.get<double>())))
      throw InputError(
          key_of(k) + " = " + show(v) + " is not an integer", source_,
          "give a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    const long long x = v.get<long long>();
    if (x < lo || x > hi)
      throw InputError(
          key_of(k) + " = " + show(v) + " is out of range", source_,
          "give a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return x;
  }
  bool boolean(const std::string& k, bool def) const {
    if (!has(k)) return def;
    const Json& v = (*obj_)[k];
    if (!v.is_boolean())
      throw InputError(key_of(k) + " = " + show(v) + " is not true or false", source_,
                       "give true or false");
    return v.get<bool>();
  }
  std::string text(const std::string& k, const std::string& def,
                   std::initializer_list<std::string_view> allowed = {}) const {
    if (!has(k)) return def;
    const Json& v = (*obj_)[k];
    if (!v.is_string())
      throw InputError(key_of(k) + " = " + show(v) + " is not a string", source_, "give a string");
    const std::string s = v.get<std::string>();
    if (allowed.size() > 0 &&
        std::find(allowed.begin(), allowed.end(), std::string_view(s)) == allowed.end()) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError(key_of(k) + " = \"" + s + "\" is not a known choice", source_,
                       "use one of: " + list);
    }
    return s;
  }
  Section child(const std::string& k) const {
    return Section(has(k) ? &(*obj_)[k] : nullptr, key_of(k), source_);
  }
  const Json* raw(const std::string& k) const { return has(k) ? &(*obj_)[k] : nullptr; }
  void known(std::initializer_list<std::string_view> keys,
             std::span<const std::string_view> extra = {}) const {
    if (!obj_) return;
    for (auto it = obj_->begin(); it != obj_->end(); ++it) {
      const std::string& k = it.key();
      if (std::find(keys.begin(), keys.end(), std::string_view(k)) != keys.end()) continue;
      if (std::find(extra.begin(), extra.end(), std::string_view(k)) != extra.end()) continue;
      std::string list;
      for (auto a : keys) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError("unknown key " + key_of(k) + " = " + show(it.value()), source_,
                       "the keys allowed here are: " + list);
    }
  }

 private:
  static std::string fmt(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  const Json* obj_;
  std::string path_;
  const std::string& source_;
};

constexpr double kMm = 1e-3;

Material parse_material(const Section& s, Material def) {
  s.known(
      {"density", "shear_modulus", "poisson_ratio", "friction", "rolling_friction", "restitution"},
      kThermalMaterialKeys);
  Material m;
  m.density = s.number("density", def.density, 100.0, 50000.0);
  m.shear_modulus = s.number("shear_modulus", def.shear_modulus, 1e5, 1e12);
  m.poisson = s.number("poisson_ratio", def.poisson, 0.0, 0.49);
  m.friction = s.number("friction", def.friction, 0.0, 10.0);
  m.rolling_friction = s.number("rolling_friction", def.rolling_friction, 0.0, 10.0);
  m.restitution = s.number("restitution", def.restitution, 0.01, 1.0);
  return m;
}

}  // namespace

double Scenario::duration() const {
  double t = 0.0;
  for (const MotionPhase& p : phases) t += p.duration;
  return t;
}

double Scenario::min_radius() const {
  double r = 1e300;
  for (const BedZone& z : bed.zones) r = std::min(r, z.radius_min);
  return r;
}

double Scenario::max_radius() const {
  double r = 0.0;
  for (const BedZone& z : bed.zones) r = std::max(r, z.radius_max);
  return r;
}

double Scenario::rayleigh_dt() const {
  return rayleigh_time(min_radius(), soil);
}

double Scenario::dt() const {
  return solver.timestep > 0 ? solver.timestep : solver.timestep_fraction * rayleigh_dt();
}

Scenario parse_scenario(const Json& doc, const std::string& source) {
  Scenario sc;
  sc.doc = doc;
  sc.source = source;
  if (!doc.is_object())
    throw InputError("scenario is not a JSON object", source, "see docs/scenario.md");
  core::check_schema_version(doc, core::schema::kScenario, source);
  const Section root(&doc, "", source);
  root.known({"schema_version", "name", "description", "bed", "materials", "drill", "protocol",
              "solver", "heat", "environment", "output"});
  sc.name = root.text("name", "scenario");

  // --- materials
  const Section mats = root.child("materials");
  mats.known({"soil", "drill"});
  sc.soil = parse_material(mats.child("soil"), Material{3000.0, 4e7, 0.25, 0.8, 0.6, 0.25});
  sc.drill_material =
      parse_material(mats.child("drill"), Material{7850.0, 8e10, 0.25, 0.5, 0.1, 0.3});

  // --- bed
  const Section bed = root.child("bed");
  bed.known({"bucket_diameter_mm", "depth_mm", "packing_fraction", "particles", "seed", "zones",
             "settle", "cache", "cache_dir", "freeze", "start_at_rest"});
  sc.bed.bucket_radius = 0.5 * kMm * bed.number("bucket_diameter_mm", 45.0, 1.0, 2000.0);
  sc.bed.depth = kMm * bed.number("depth_mm", 90.0, 1.0, 2000.0);
  sc.bed.packing_fraction = bed.number("packing_fraction", 0.56, 0.2, 0.74);
  sc.bed.particles = bed.integer("particles", 0, 0, 50'000'000);
  sc.bed.seed = static_cast<std::uint64_t>(bed.integer("seed", 1, 0, 1'000'000'000'000LL));
  if (const Json* zones = bed.raw("zones")) {
    if (!zones->is_array() || zones->empty())
      throw InputError("bed.zones = " + show(*zones) + " is not a non-empty list", source,
                       "give [{\"outer_radius_mm\": ..., \"radius_min_mm\": ..., "
                       "\"radius_max_mm\": ...}, ...]");
    double prev = 0.0;
    for (std::size_t k = 0; k < zones->size(); ++k) {
      const Section z(&(*zones)[k], "bed.zones[" + std::to_string(k) + "]", source);
      z.known({"outer_radius_mm", "radius_min_mm", "radius_max_mm"});
      BedZone bz;
      const double last = 1000.0 * sc.bed.bucket_radius;
      bz.outer_radius = kMm * z.number("outer_radius_mm", last, 0.01, 1e6);
      bz.radius_min = kMm * z.number("radius_min_mm", 1.0, 0.001, 100.0);
      bz.radius_max = kMm * z.number("radius_max_mm", bz.radius_min / kMm, 0.001, 100.0);
      if (bz.radius_max < bz.radius_min)
        throw InputError(z.key_of("radius_max_mm") + " = " + std::to_string(bz.radius_max / kMm) +
                             " is below radius_min_mm",
                         source, "give radius_min_mm <= radius_max_mm");
      if (bz.outer_radius <= prev)
        throw InputError(z.key_of("outer_radius_mm") + " = " +
                             std::to_string(bz.outer_radius / kMm) +
                             " does not grow outward from the previous zone",
                         source, "list zones from the axis outward");
      prev = bz.outer_radius;
      sc.bed.zones.push_back(bz);
    }
    if (sc.bed.zones.back().outer_radius < sc.bed.bucket_radius - 1e-12)
      sc.bed.zones.back().outer_radius = sc.bed.bucket_radius;
  } else {
    sc.bed.zones = {{0.0175, 0.0008, 0.0010}, {sc.bed.bucket_radius, 0.0012, 0.0015}};
    if (sc.bed.bucket_radius <= 0.0175) sc.bed.zones = {{sc.bed.bucket_radius, 0.0008, 0.0010}};
  }
  for (std::size_t k = 0; k < sc.bed.zones.size(); ++k)
    if (2.0 * sc.bed.zones[k].radius_max > sc.bed.bucket_radius)
      throw InputError("bed.zones[" + std::to_string(k) +
                           "].radius_max_mm = " + std::to_string(sc.bed.zones[k].radius_max / kMm) +
                           " is too large for the bucket",
                       source, "give particles smaller than half the bucket radius");
  const Section settle = bed.child("settle");
  settle.known({"gravity_m_s2", "ke_per_particle_j", "max_time_s", "relax_time_s"});
  sc.bed.settle_gravity = settle.number("gravity_m_s2", 9.81, 0.01, 100.0);
  sc.bed.settle_ke_per_particle = settle.number("ke_per_particle_j", 1e-10, 1e-20, 1.0);
  sc.bed.settle_max_time = settle.number("max_time_s", 2.0, 0.001, 100.0);
  sc.bed.relax_time = settle.number("relax_time_s", 0.02, 0.0, 10.0);
  sc.bed.cache = bed.boolean("cache", true);
  sc.bed.start_at_rest = bed.boolean("start_at_rest", false);
  sc.bed.cache_dir = bed.text("cache_dir", ".icedrill-cache");
  const Section fr = bed.child("freeze");
  fr.known({"enabled", "radius_mm", "below_mm", "follow_drill", "thaw_step_mm"});
  sc.bed.freeze = fr.boolean("enabled", false);
  // Defaults from bench/README.md: a frozen ring around a 25 mm auger in the 45 mm bucket
  // acts as a rigid rough wall and multiplies the torque; 35 mm of free bed under the
  // deepest bit position keeps it within the noise of the unfrozen run.
  sc.bed.freeze_radius = kMm * fr.number("radius_mm", 1000.0, 0.0, 1e6);
  sc.bed.freeze_below = kMm * fr.number("below_mm", 35.0, 0.0, 1e6);
  // Frozen particles thaw as the bit comes within below_mm of them (issue 4: the far field
  // below the bit is most of a deep bed early in a run).
  sc.bed.freeze_follow = fr.boolean("follow_drill", false);
  // The followed limit moves in whole steps of bit travel, each a re-ordering of the
  // particles; 0.1 mm is a few steps per second at 40 mm/min.
  sc.bed.freeze_thaw_step = kMm * fr.number("thaw_step_mm", 0.1, 1e-3, 1e3);

  // --- drill
  const Section dr = root.child("drill");
  dr.known({"geometry", "outer_diameter_mm", "shaft_diameter_mm", "pitch_mm", "flight_thickness_mm",
            "length_mm", "bit_height_mm", "teeth", "tooth_height_mm", "tooth_width_mm",
            "segments_per_turn", "elements", "stl_file", "stl_scale", "start_gap_mm",
            "start_trim"});
  sc.drill.geometry = dr.text("geometry", "auger", {"auger", "stl", "none"});
  AugerGeometry& a = sc.drill.auger;
  a.outer_radius = 0.5 * kMm * dr.number("outer_diameter_mm", 25.0, 1.0, 1000.0);
  a.shaft_radius = 0.5 * kMm * dr.number("shaft_diameter_mm", 15.0, 0.5, 1000.0);
  if (a.shaft_radius >= a.outer_radius)
    throw InputError("drill.shaft_diameter_mm = " + std::to_string(2000 * a.shaft_radius) +
                         " is not below drill.outer_diameter_mm",
                     source, "give a shaft thinner than the flight");
  a.pitch = kMm * dr.number("pitch_mm", 10.0, 0.5, 1000.0);
  a.flight_thickness = kMm * dr.number("flight_thickness_mm", 1.5, 0.05, 100.0);
  a.length = kMm * dr.number("length_mm", 150.0, 5.0, 5000.0);
  a.bit_height = kMm * dr.number("bit_height_mm", 5.0, 0.1, 100.0);
  a.teeth = static_cast<int>(dr.integer("teeth", 4, 0, 32));
  a.tooth_height = kMm * dr.number("tooth_height_mm", 1.0, 0.0, 20.0);
  a.tooth_width = kMm * dr.number("tooth_width_mm", 2.0, 0.1, 50.0);
  a.segments_per_turn = static_cast<int>(dr.integer("segments_per_turn", 36, 6, 720));
  sc.drill.elements = static_cast<int>(dr.integer("elements", 30, 1, 10000));
  sc.drill.start_gap = kMm * dr.number("start_gap_mm", 0.0, 0.0, 1000.0);
  sc.drill.start_trim = static_cast<int>(dr.integer("start_trim", 0, 0, 1000));
  if (sc.drill.geometry == "stl") {
    std::string f = dr.text("stl_file", "");
    if (f.empty())
      throw InputError("drill.stl_file is missing", source,
                       "give the STL file (relative to the scenario) for drill.geometry \"stl\"");
    std::filesystem::path p(f);
    if (p.is_relative()) p = std::filesystem::path(source).parent_path() / p;
    sc.drill.stl_file = p.string();
    sc.drill.stl_scale = dr.number("stl_scale", 1.0, 1e-9, 1e9);
  }
  if (2.0 * (a.outer_radius + sc.max_radius()) > 2.0 * sc.bed.bucket_radius)
    throw InputError("drill.outer_diameter_mm = " + std::to_string(2000 * a.outer_radius) +
                         " does not fit in the bucket",
                     source, "give a bucket wider than the drill by two particle diameters");

  // --- protocol
  const Section pr = root.child("protocol");
  pr.known({"rpm", "feed_mm_per_min", "phases"});
  sc.rpm = pr.number("rpm", 200.0, 0.0, 100000.0);
  sc.feed = core::units::mm_per_min_to_m_per_s(pr.number("feed_mm_per_min", 40.0, 0.0, 1e6));
  if (const Json* phases = pr.raw("phases")) {
    if (!phases->is_array() || phases->empty())
      throw InputError("protocol.phases = " + show(*phases) + " is not a non-empty list", source,
                       "give [{\"type\": \"drill\", \"depth_mm\": ...}, ...]");
    for (std::size_t k = 0; k < phases->size(); ++k) {
      const Section ph(&(*phases)[k], "protocol.phases[" + std::to_string(k) + "]", source);
      ph.known({"type", "depth_mm", "duration_s", "rpm", "feed_mm_per_min", "height_mm",
                "speed_mm_per_min"});
      MotionPhase m;
      const std::string type = ph.text("type", "", {"drill", "dwell", "lift"});
      if (type.empty())
        throw InputError(ph.key_of("type") + " is missing", source,
                         "give \"drill\", \"dwell\" or \"lift\"");
      m.omega = core::units::rpm_to_rad_per_s(ph.number("rpm", sc.rpm, 0.0, 100000.0));
      if (type == "drill") {
        m.kind = MotionPhase::Kind::kDrill;
        m.feed_speed = core::units::mm_per_min_to_m_per_s(
            ph.number("feed_mm_per_min", sc.feed * 60000.0, 1e-6, 1e6));
        if (ph.has("depth_mm") == ph.has("duration_s"))
          throw InputError(ph.key_of("") + " needs exactly one of depth_mm and duration_s", source,
                           "drill to a depth or for a time");
        m.duration = ph.has("depth_mm") ? kMm * ph.number("depth_mm", 0, 1e-6, 1e6) / m.feed_speed
                                        : ph.number("duration_s", 0, 1e-9, 1e6);
      } else if (type == "dwell") {
        m.kind = MotionPhase::Kind::kDwell;
        m.duration = ph.number("duration_s", 0, 1e-9, 1e6);
        if (!ph.has("duration_s"))
          throw InputError(ph.key_of("duration_s") + " is missing", source,
                           "give the dwell time in s");
      } else {
        m.kind = MotionPhase::Kind::kLift;
        const double sp = core::units::mm_per_min_to_m_per_s(
            ph.number("speed_mm_per_min", sc.feed * 60000.0, 1e-6, 1e6));
        m.feed_speed = -sp;
        if (ph.has("height_mm") == ph.has("duration_s"))
          throw InputError(ph.key_of("") + " needs exactly one of height_mm and duration_s", source,
                           "lift by a height or for a time");
        m.duration = ph.has("height_mm") ? kMm * ph.number("height_mm", 0, 1e-6, 1e6) / sp
                                         : ph.number("duration_s", 0, 1e-9, 1e6);
      }
      sc.phases.push_back(m);
    }
  } else {
    sc.phases.push_back(
        {MotionPhase::Kind::kDrill, 80.0, core::units::rpm_to_rad_per_s(sc.rpm), sc.feed});
  }

  // --- solver
  const Section so = root.child("solver");
  so.known({"timestep_s", "timestep_fraction", "skin_mm", "gravity_m_s2", "reorder_every",
            "damping_model", "max_speed_m_s", "drill_rolling"});
  sc.solver.timestep_fraction = so.number("timestep_fraction", 0.2, 0.01, 0.3);
  sc.solver.skin = kMm * so.number("skin_mm", 0.4, 0.001, 100.0);
  sc.solver.gravity = so.number("gravity_m_s2", core::units::kLunarGravity, 0.0, 100.0);
  sc.solver.reorder_every = static_cast<int>(so.integer("reorder_every", 25, 0, 1000000));
  sc.solver.damping =
      so.text("damping_model", "calibrated", {"calibrated", "liggghts"}) == "liggghts"
          ? DampingModel::kLiggghts
          : DampingModel::kCalibrated;
  sc.solver.max_speed = so.number("max_speed_m_s", 5.0, 1e-3, 1e4);
  sc.solver.drill_rolling_relative =
      so.text("drill_rolling", "relative", {"relative", "particle_spin"}) == "relative";
  if (so.has("timestep_s")) {
    sc.solver.timestep = so.number("timestep_s", 0.0, 1e-12, 1.0);
    if (sc.solver.timestep > sc.safe_dt()) {
      std::ostringstream o;
      o << "solver.timestep_s = " << sc.solver.timestep << " is above the stable bound "
        << sc.safe_dt() << " s (0.3 x the Rayleigh time " << sc.rayleigh_dt()
        << " s of the smallest particle, r = " << sc.min_radius() * 1e3 << " mm)";
      throw InputError(o.str(), source, "give a step at or below the bound, or leave it out");
    }
  }

  // --- output
  const Section out = root.child("output");
  out.known({"series_interval_s", "snapshot_interval_s", "checkpoint_interval_s", "xdmf"});
  sc.output.series_interval = out.number("series_interval_s", 0.01, 1e-9, 1e6);
  sc.output.snapshot_interval = out.number("snapshot_interval_s", 1.0, 0.0, 1e6);
  sc.output.checkpoint_interval = out.number("checkpoint_interval_s", 0.0, 0.0, 1e6);
  sc.output.xdmf = out.boolean("xdmf", true);

  // heat and environment: the heat side validates them; they only need to be objects.
  for (const char* k : {"heat", "environment"})
    if (root.has(k) && !doc[k].is_object())
      throw InputError(std::string(k) + " = " + show(doc[k]) + " is not an object", source,
                       "give a JSON object (see docs/scenario.md)");
  return sc;
}

Scenario read_scenario(const std::string& path) {
  return parse_scenario(core::read_json_file(path), path);
}

void set_dotted(Json& doc, const std::string& path, const Json& value) {
  Json* cur = &doc;
  std::size_t pos = 0;
  while (true) {
    const std::size_t dot = path.find('.', pos);
    const std::string part =
        path.substr(pos, dot == std::string::npos ? std::string::npos : dot - pos);
    if (part.empty())
      throw InputError("dotted path '" + path + "' has an empty part", "",
                       "write it like materials.soil.friction");
    if (dot == std::string::npos) {
      (*cur)[part] = value;
      return;
    }
    if (!cur->contains(part)) (*cur)[part] = Json::object();
    cur = &(*cur)[part];
    if (!cur->is_object())
      throw InputError(
          "dotted path '" + path + "' goes through '" + part + "', which is not an object", "",
          "check the path");
    pos = dot + 1;
  }
}

}  // namespace icedrill::engine
