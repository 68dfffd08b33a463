// Map parsing, thermal/mechanical classification and physical ranges of campaign parameters.
#include "icedrill/engine/campaign/parameter_map.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"

namespace icedrill::engine::campaign {
namespace {

// Same lists as the heat side's lane rule (engine/src/heat/heat_config.cpp): keep in step.
constexpr const char* kThermalMaterialKeys[] = {"thermal_conductivity",
                                                "specific_heat",
                                                "initial_temperature_c",
                                                "moisture_content",
                                                "emissivity",
                                                "k_model",
                                                "cp_model"};
constexpr const char* kSharedHeatKeys[] = {
    "enabled", "lanes", "thermal_dt_s", "probe_interval_s", "stability_safety", "sample", "drill"};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

struct Range {
  const char* key;  // last path component
  double lo, hi;
  bool lo_open;  // lo excluded
};

// Physical bounds by the last component of a path (SI, or °C where the key says _c).
constexpr Range kRanges[] = {
    {"thermal_conductivity", 0.0, 1e4, true},
    {"specific_heat", 0.0, 1e5, true},
    {"density", 0.0, 1e5, true},
    {"shear_modulus", 0.0, 1e13, true},
    {"youngs_modulus", 0.0, 1e13, true},
    {"real_shear_modulus", 0.0, 1e13, true},
    {"real_youngs_modulus", 0.0, 1e13, true},
    {"poisson_ratio", -1.0, 0.5, true},
    {"friction", 0.0, 10.0, false},
    {"rolling_friction", 0.0, 10.0, false},
    {"restitution", 0.0, 1.0, true},
    {"moisture_content", 0.0, 1.0, false},
    {"emissivity", 0.0, 1.0, false},
    {"initial_temperature_c", -273.15, 2000.0, true},
    {"rpm", 0.0, 1e5, true},
    {"feed_mm_per_min", 0.0, 1e6, true},
};

}  // namespace

bool is_thermal_path(const std::string& path) {
  const auto parts = core::split(path, '.');
  if (parts.size() >= 2 && parts[0] == "environment") return true;
  if (parts.size() == 3 && parts[0] == "materials" && (parts[1] == "soil" || parts[1] == "drill"))
    return std::find(std::begin(kThermalMaterialKeys), std::end(kThermalMaterialKeys), parts[2]) !=
           std::end(kThermalMaterialKeys);
  if (parts.size() >= 2 && parts[0] == "heat")
    return std::find(std::begin(kSharedHeatKeys), std::end(kSharedHeatKeys), parts[1]) ==
           std::end(kSharedHeatKeys);
  return false;
}

core::Json ParameterMap::to_json() const {
  core::Json j;
  j["schema_version"] = kMapSchemaVersion;
  core::Json b = core::Json::object();
  for (const auto& x : bindings)
    b[x.factor] = {{"path", x.path}, {"scale", x.scale}, {"offset", x.offset}};
  j["bindings"] = b;
  j["times_s"] = times_s;
  j["seed_path"] = seed_path;
  return j;
}

ParameterMap parse_parameter_map(const core::Json& doc, const std::string& source) {
  if (!doc.is_object())
    throw core::InputError("a map file must be a JSON object", source, "see docs/campaign.md");
  core::check_schema_version(doc, kMapSchemaVersion, source);
  core::check_known_keys(doc, {"schema_version", "description", "bindings", "times_s", "seed_path"},
                         source);
  ParameterMap map;
  const core::Json& b = core::require(doc, "bindings", source);
  if (!b.is_object() || b.empty())
    throw core::InputError(
        "\"bindings\" must be a non-empty object {factor: path or {path, scale, offset}}", source,
        "see docs/campaign.md");
  std::set<std::string> paths;
  for (auto it = b.begin(); it != b.end(); ++it) {
    const std::string where = source + ": bindings." + it.key();
    Binding x;
    x.factor = it.key();
    if (it->is_string()) {
      x.path = it->get<std::string>();
    } else if (it->is_object()) {
      core::check_known_keys(*it, {"path", "scale", "offset", "unit", "description"}, where);
      x.path = core::require_string(*it, "path", where);
      x.scale = core::number_or(*it, "scale", 1.0, where);
      x.offset = core::number_or(*it, "offset", 0.0, where);
      if (!std::isfinite(x.scale) || x.scale == 0.0 || !std::isfinite(x.offset))
        throw core::InputError("scale must be finite and non-zero, offset finite", where,
                               "scenario value = scale * factor value + offset");
    } else {
      throw core::InputError("a binding must be a dotted path or {\"path\", \"scale\", \"offset\"}",
                             where, "see docs/campaign.md");
    }
    if (x.path.empty() || x.path.front() == '.' || x.path.back() == '.')
      throw core::InputError("'" + x.path + "' is not a dotted scenario path", where,
                             "write e.g. materials.soil.thermal_conductivity");
    if (x.path.rfind("heat.lanes", 0) == 0 || x.path == "bed.seed")
      throw core::InputError("'" + x.path + "' cannot be a factor (the campaign sets it)", where,
                             "bind another parameter; bed seeds vary with --replicate-seeds");
    if (!paths.insert(x.path).second)
      throw core::InputError("path '" + x.path + "' is bound to two factors", where,
                             "bind each scenario parameter once");
    x.thermal = is_thermal_path(x.path);
    map.bindings.push_back(x);
  }
  if (doc.contains("times_s")) {
    const core::Json& t = doc["times_s"];
    if (!t.is_array() || t.empty())
      throw core::InputError("times_s must be a non-empty list of seconds", source + ": times_s",
                             "e.g. [80]");
    map.times_s.clear();
    for (const auto& v : t) {
      if (!v.is_number() || !(v.get<double>() >= 0.0))
        throw core::InputError("times_s holds '" + v.dump() + "'", source + ": times_s",
                               "give times in seconds, >= 0");
      map.times_s.push_back(v.get<double>());
    }
  }
  map.seed_path = core::string_or(doc, "seed_path", "bed.seed", source);
  return map;
}

ParameterMap read_parameter_map(const std::string& path) {
  return parse_parameter_map(core::read_json_file(path), path);
}

const core::Json* find_dotted(const core::Json& doc, const std::string& path) {
  const core::Json* cur = &doc;
  for (const auto& part : core::split(path, '.')) {
    if (!cur->is_object()) return nullptr;
    auto it = cur->find(part);
    if (it == cur->end()) return nullptr;
    cur = &*it;
  }
  return cur;
}

void check_against_scenario(const ParameterMap& map, const core::Json& scenario,
                            const std::string& map_source, const std::string& scenario_source) {
  for (const auto& b : map.bindings) {
    const core::Json* v = find_dotted(scenario, b.path);
    if (v == nullptr)
      throw core::InputError("factor '" + b.factor + "' is bound to '" + b.path + "', which " +
                                 scenario_source + " does not have",
                             map_source + ": bindings." + b.factor,
                             "bind an existing numeric scenario parameter (docs/scenario.md), or "
                             "add it to the scenario");
    if (!v->is_number())
      throw core::InputError(
          "scenario parameter '" + b.path + "' is " + v->dump() + ", not a number",
          map_source + ": bindings." + b.factor, "bind a numeric parameter");
  }
}

void check_physical_range(const std::string& path, double value, const std::string& where) {
  if (!std::isfinite(value))
    throw core::InputError(path + " = " + fmt(value) + " is not finite", where,
                           "give a finite value");
  const auto parts = core::split(path, '.');
  const std::string& key = parts.back();
  for (const auto& r : kRanges) {
    if (key != r.key) continue;
    const bool low_bad = r.lo_open ? !(value > r.lo) : !(value >= r.lo);
    if (low_bad || value > r.hi)
      throw core::InputError(path + " = " + fmt(value) + " is outside its physical range " +
                                 (r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) + "]",
                             where, "fix the design (or the map's scale/offset)");
    return;
  }
}

}  // namespace icedrill::engine::campaign
