#include "heat_config.h"

#include <algorithm>
#include <set>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/units.h"

namespace icedrill::engine::heat {
namespace {

using core::Json;
constexpr double kNoOffset = -1e300;
using core::units::celsius_to_kelvin;

constexpr const char* kSoilThermal[] = {"thermal_conductivity",
                                        "specific_heat",
                                        "initial_temperature_c",
                                        "moisture_content",
                                        "emissivity",
                                        "k_model",
                                        "cp_model"};
// Keys of `heat` shared by all lanes (a lane may not set them) ...
constexpr const char* kCommonHeat[] = {
    "enabled", "lanes", "thermal_dt_s", "probe_interval_s", "stability_safety", "sample", "drill"};
// ... and the other known keys besides the terms' own objects.
constexpr const char* kLaneHeat[] = {"terms", "initial_regions"};

double ranged(const Json& obj, const std::string& key, double fallback, double lo, double hi,
              const std::string& where, const std::string& path) {
  const double v = core::number_or(obj, key, fallback, where);
  if (!(v >= lo && v <= hi)) {
    std::ostringstream what, todo;
    what << path << " = " << v << " is out of range";
    todo << "give a value in [" << lo << ", " << hi << "]";
    throw core::InputError(what.str(), where, todo.str());
  }
  return v;
}

const Json& object_or_empty(const Json& doc, const std::string& key, const std::string& where) {
  static const Json empty = Json::object();
  const auto it = doc.find(key);
  if (it == doc.end()) return empty;
  if (!it->is_object())
    throw core::InputError("\"" + key + "\" must be an object", where, "write {\"key\": value}");
  return *it;
}

SoilSettings parse_soil(const Json& doc, const std::string& where) {
  const Json& materials = object_or_empty(doc, "materials", where);
  const Json& s = object_or_empty(materials, "soil", where + ": materials");
  const std::string w = where + ": materials.soil";
  SoilSettings out;
  out.conductivity =
      ranged(s, "thermal_conductivity", 50.5, 1e-6, 1e5, w, "materials.soil.thermal_conductivity");
  out.specific_heat =
      ranged(s, "specific_heat", 600.0, 1e-3, 1e6, w, "materials.soil.specific_heat");
  out.initial_k = celsius_to_kelvin(ranged(s, "initial_temperature_c", -180.0, -273.0, 2000.0, w,
                                           "materials.soil.initial_temperature_c"));
  out.moisture =
      ranged(s, "moisture_content", 0.05, 0.0, 0.9, w, "materials.soil.moisture_content");
  out.emissivity = ranged(s, "emissivity", 0.4, 0.0, 1.0, w, "materials.soil.emissivity");
  const std::string cp = core::string_or(s, "cp_model", "constant", w);
  const std::string k = core::string_or(s, "k_model", "constant", w);
  if (cp == "nist304" || k == "nist304")
    throw core::InputError("materials.soil: the nist304 models are for the steel drill", w,
                           "use constant or hayne2017 for the soil");
  out.cp = SpecificHeat::from_name(cp, out.specific_heat, w + ".cp_model");
  out.k = Conductivity::from_name(k, out.conductivity, w + ".k_model");
  return out;
}

DrillSettings parse_drill(const Json& doc, const std::string& where) {
  const Json& materials = object_or_empty(doc, "materials", where);
  const Json& s = object_or_empty(materials, "drill", where + ": materials");
  const std::string w = where + ": materials.drill";
  DrillSettings out;
  out.conductivity =
      ranged(s, "thermal_conductivity", 27.5, 1e-6, 1e5, w, "materials.drill.thermal_conductivity");
  out.specific_heat =
      ranged(s, "specific_heat", 600.0, 1e-3, 1e6, w, "materials.drill.specific_heat");
  out.initial_k = celsius_to_kelvin(ranged(s, "initial_temperature_c", -115.0, -273.0, 2000.0, w,
                                           "materials.drill.initial_temperature_c"));
  out.emissivity = ranged(s, "emissivity", 0.4, 0.0, 1.0, w, "materials.drill.emissivity");
  if (s.contains("moisture_content"))
    throw core::InputError("materials.drill.moisture_content has no meaning", w,
                           "give moisture_content under materials.soil");
  const std::string cp = core::string_or(s, "cp_model", "constant", w);
  const std::string k = core::string_or(s, "k_model", "constant", w);
  if (cp == "hayne2017" || k == "hayne2017")
    throw core::InputError("materials.drill: the hayne2017 models are for regolith", w,
                           "use constant or nist304 for the drill");
  out.cp = SpecificHeat::from_name(cp, out.specific_heat, w + ".cp_model");
  out.k = Conductivity::from_name(k, out.conductivity, w + ".k_model");
  return out;
}

EnvironmentSettings parse_environment(const Json& doc, const std::string& where) {
  const Json& e = object_or_empty(doc, "environment", where);
  const std::string w = where + ": environment";
  core::check_known_keys(
      e, {"preset", "temperature_c", "gas_temperature_c", "convection_coefficient", "pressure_pa"},
      w);
  EnvironmentSettings out;
  out.preset = core::string_or(e, "preset", "lunar", w);
  double t_env = -240.0, t_gas = -240.0, h = 0.0, p = 0.0;
  if (out.preset == "rig") {
    t_env = -196.0, t_gas = -196.0, h = 5.0, p = 1.01e5;
  } else if (out.preset != "lunar") {
    throw core::InputError("environment.preset '" + out.preset + "' is not known", w,
                           "use lunar (vacuum, radiation to -240 C) or rig (nitrogen, -196 C)");
  }
  out.radiative_k = celsius_to_kelvin(
      ranged(e, "temperature_c", t_env, -273.15, 2000.0, w, "environment.temperature_c"));
  out.gas_k = celsius_to_kelvin(
      ranged(e, "gas_temperature_c", t_gas, -273.15, 2000.0, w, "environment.gas_temperature_c"));
  out.convection =
      ranged(e, "convection_coefficient", h, 0.0, 1e5, w, "environment.convection_coefficient");
  out.pressure = ranged(e, "pressure_pa", p, 0.0, 1e8, w, "environment.pressure_pa");
  return out;
}

std::vector<std::string> parse_terms(const Json& heat, const std::string& where) {
  std::vector<std::string> terms;
  const auto it = heat.find("terms");
  if (it == heat.end()) {
    for (const auto& t : term_registry())
      if (t.paper_default) terms.emplace_back(t.name);
    return terms;
  }
  if (!it->is_array())
    throw core::InputError("heat.terms must be a list of term names", where,
                           "write e.g. [\"contact_conduction\", \"friction\"]");
  for (const auto& v : *it) {
    if (!v.is_string() || !find_term(v.get<std::string>())) {
      std::string names;
      for (const auto& t : term_registry())
        names += (names.empty() ? "" : ", ") + std::string(t.name);
      throw core::InputError("heat.terms: unknown term " + v.dump(), where, "use one of " + names);
    }
    const std::string name = v.get<std::string>();
    if (std::find(terms.begin(), terms.end(), name) != terms.end())
      throw core::InputError("heat.terms lists '" + name + "' twice", where, "list each term once");
    terms.push_back(name);
  }
  return terms;
}

void check_heat_keys(const Json& heat, const std::string& where) {
  for (const auto& [key, value] : heat.items()) {
    if (std::find(std::begin(kCommonHeat), std::end(kCommonHeat), key) != std::end(kCommonHeat))
      continue;
    if (std::find(std::begin(kLaneHeat), std::end(kLaneHeat), key) != std::end(kLaneHeat)) continue;
    if (find_term(key)) continue;
    std::string names;
    for (const auto& t : term_registry()) names += ", " + std::string(t.name);
    throw core::InputError("unknown key \"" + key + "\" in heat", where,
                           "use enabled, terms, lanes, thermal_dt_s, probe_interval_s, "
                           "stability_safety, sample, drill or a term's name" +
                               names);
  }
}

std::vector<InitialRegion> parse_regions(const Json& heat, const std::string& where) {
  std::vector<InitialRegion> out;
  const auto it = heat.find("initial_regions");
  if (it == heat.end()) return out;
  if (!it->is_array())
    throw core::InputError("heat.initial_regions must be a list", where,
                           "write [{\"box_mm\": [x0, x1, y0, y1, z0, z1], \"temperature_c\": T}]");
  for (std::size_t k = 0; k < it->size(); ++k) {
    const Json& r = (*it)[k];
    const std::string w = where + ".initial_regions[" + std::to_string(k) + "]";
    if (!r.is_object()) throw core::InputError("a region must be an object", w, "see docs/heat.md");
    core::check_known_keys(r, {"box_mm", "temperature_c"}, w);
    const Json& box = core::require(r, "box_mm", w);
    if (!box.is_array() || box.size() != 6)
      throw core::InputError("box_mm must list x0, x1, y0, y1, z0, z1 in mm", w,
                             "give six numbers");
    InitialRegion reg;
    for (std::size_t q = 0; q < 6; ++q) {
      if (!box[q].is_number())
        throw core::InputError("box_mm holds a non-number", w, "give six numbers");
      reg.box[q] = 1e-3 * box[q].get<double>();
    }
    reg.temperature_k = celsius_to_kelvin(
        ranged(r, "temperature_c", 0.0, -273.0, 2000.0, w, "heat.initial_regions.temperature_c"));
    out.push_back(reg);
  }
  return out;
}

LaneSettings parse_lane(std::string name, std::string where, Json doc) {
  LaneSettings lane;
  lane.name = std::move(name);
  lane.where = std::move(where);
  lane.doc = std::move(doc);
  const Json& heat = object_or_empty(lane.doc, "heat", lane.where);
  check_heat_keys(heat, lane.where + ": heat");
  lane.terms = parse_terms(heat, lane.where + ": heat");
  lane.soil = parse_soil(lane.doc, lane.where);
  lane.drill = parse_drill(lane.doc, lane.where);
  lane.env = parse_environment(lane.doc, lane.where);
  lane.regions = parse_regions(heat, lane.where + ": heat");
  return lane;
}

void set_path(Json& doc, const std::string& path, const Json& value, const std::string& where) {
  const auto parts = core::split(path, '.');
  Json* node = &doc;
  for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
    if (parts[k].empty()) break;
    if (!node->contains(parts[k])) (*node)[parts[k]] = Json::object();
    node = &(*node)[parts[k]];
    if (!node->is_object())
      throw core::InputError("cannot set '" + path + "': '" + parts[k] + "' is not an object",
                             where, "give a path to a parameter");
  }
  if (parts.empty() || parts.back().empty())
    throw core::InputError("malformed dotted path '" + path + "'", where,
                           "write e.g. materials.soil.thermal_conductivity");
  (*node)[parts.back()] = value;
}

CommonSettings parse_common(const Json& doc, const Json& heat, const std::string& where) {
  CommonSettings c;
  const std::string w = where + ": heat";
  c.thermal_dt = ranged(heat, "thermal_dt_s", c.thermal_dt, 0.0, 10.0, w, "heat.thermal_dt_s");
  c.probe_interval =
      ranged(heat, "probe_interval_s", c.probe_interval, 0.0, 1e6, w, "heat.probe_interval_s");
  c.safety = ranged(heat, "stability_safety", c.safety, 1e-3, 1.0, w, "heat.stability_safety");
  const Json& sample = object_or_empty(heat, "sample", w);
  core::check_known_keys(sample, {"diameter_mm", "height_mm", "offset_mm"}, w + ".sample");
  c.sample_diameter =
      1e-3 * ranged(sample, "diameter_mm", 21.0, 0.0, 1e4, w, "heat.sample.diameter_mm");
  c.sample_height = 1e-3 * ranged(sample, "height_mm", 30.0, 0.0, 1e4, w, "heat.sample.height_mm");
  // Absent: the region starts at the top of the bit (one element above the tip).
  c.sample_offset = sample.contains("offset_mm") ? 1e-3 * ranged(sample, "offset_mm", 0.0, -1e4,
                                                                 1e4, w, "heat.sample.offset_mm")
                                                 : kNoOffset;
  // The auger's pitch and flight thickness are the mechanics' drill geometry; read them when
  // the drill section names them, heat.drill overrides.
  const Json& drill = object_or_empty(doc, "drill", where);
  const Json& hd = object_or_empty(heat, "drill", w);
  core::check_known_keys(
      hd, {"pitch_mm", "flight_thickness_mm", "cross_section_m2", "bit_cross_section_m2"},
      w + ".drill");
  const double pitch = core::number_or(drill.is_object() ? drill : Json::object(), "pitch_mm", 10.0,
                                       where + ": drill");
  const double thick = core::number_or(drill.is_object() ? drill : Json::object(),
                                       "flight_thickness_mm", 1.5, where + ": drill");
  c.pitch = 1e-3 * ranged(hd, "pitch_mm", pitch, 1e-3, 1e4, w + ".drill", "heat.drill.pitch_mm");
  c.flight_thickness = 1e-3 * ranged(hd, "flight_thickness_mm", thick, 0.0, 1e4, w + ".drill",
                                     "heat.drill.flight_thickness_mm");
  c.cross_section =
      ranged(hd, "cross_section_m2", -1.0, -1.0, 10.0, w + ".drill", "heat.drill.cross_section_m2");
  c.bit_cross_section = ranged(hd, "bit_cross_section_m2", -1.0, -1.0, 10.0, w + ".drill",
                               "heat.drill.bit_cross_section_m2");
  const Json& materials = object_or_empty(doc, "materials", where);
  const Json& md = object_or_empty(materials, "drill", where + ": materials");
  c.drill_density = ranged(md, "density", 7850.0, 1.0, 1e5, where + ": materials.drill",
                           "materials.drill.density");
  return c;
}

}  // namespace

bool is_lane_settable(const std::string& path, std::string& why) {
  const auto parts = core::split(path, '.');
  if (parts.size() >= 2 && parts[0] == "environment") return true;
  if (parts.size() == 3 && parts[0] == "materials" && (parts[1] == "soil" || parts[1] == "drill")) {
    if (std::find(std::begin(kSoilThermal), std::end(kSoilThermal), parts[2]) !=
        std::end(kSoilThermal))
      return true;
    why =
        "a mechanical parameter (thermal ones are thermal_conductivity, specific_heat, "
        "initial_temperature_c, moisture_content, emissivity, k_model, cp_model)";
    return false;
  }
  if (parts.size() >= 2 && parts[0] == "heat") {
    if (std::find(std::begin(kCommonHeat), std::end(kCommonHeat), parts[1]) !=
        std::end(kCommonHeat)) {
      why = "shared by all lanes (it sets the step, the probes or the geometry)";
      return false;
    }
    return true;
  }
  why = "a mechanical parameter";
  return false;
}

HeatConfig parse_heat_config(const core::Json& scenario, const std::string& source) {
  HeatConfig cfg;
  if (!scenario.is_object() || !scenario.contains("heat")) return cfg;
  const Json& heat = scenario["heat"];
  if (!heat.is_object())
    throw core::InputError("\"heat\" must be an object", source, "see docs/heat.md");
  if (heat.contains("enabled")) {
    if (!heat["enabled"].is_boolean())
      throw core::InputError("heat.enabled must be true or false", source + ": heat",
                             "write true or false");
    if (!heat["enabled"].get<bool>()) return cfg;
  }
  cfg.enabled = true;
  check_heat_keys(heat, source + ": heat");
  cfg.common = parse_common(scenario, heat, source);

  const auto lanes_it = heat.find("lanes");
  if (lanes_it == heat.end()) {
    cfg.lanes.push_back(parse_lane("default", source, scenario));
    return cfg;
  }
  if (!lanes_it->is_array() || lanes_it->empty())
    throw core::InputError("heat.lanes must be a non-empty list of {\"name\", \"set\"}",
                           source + ": heat", "see docs/heat.md, Lanes");
  std::set<std::string> names;
  for (std::size_t k = 0; k < lanes_it->size(); ++k) {
    const Json& entry = (*lanes_it)[k];
    const std::string where0 = source + ": heat.lanes[" + std::to_string(k) + "]";
    if (!entry.is_object())
      throw core::InputError("a lane must be an object {\"name\", \"set\"}", where0,
                             "see docs/heat.md, Lanes");
    core::check_known_keys(entry, {"name", "set"}, where0);
    const std::string name = core::require_string(entry, "name", where0);
    if (name.empty() || !names.insert(name).second)
      throw core::InputError("lane name '" + name + "' is empty or used twice", where0,
                             "give each lane its own name");
    const std::string where = where0 + " (\"" + name + "\")";
    Json doc = scenario;
    if (entry.contains("set")) {
      const Json& set = entry["set"];
      if (!set.is_object())
        throw core::InputError("\"set\" must be an object of dotted paths", where,
                               "write {\"materials.soil.thermal_conductivity\": 75.25}");
      for (const auto& [path, value] : set.items()) {
        std::string why;
        if (!is_lane_settable(path, why))
          throw core::InputError("lanes may not set '" + path + "': it is " + why, where,
                                 "only thermal parameters may differ between lanes; make a "
                                 "separate run for other changes");
        set_path(doc, path, value, where);
      }
    }
    doc["heat"].erase("lanes");
    cfg.lanes.push_back(parse_lane(name, where, std::move(doc)));
  }
  return cfg;
}

}  // namespace icedrill::engine::heat
