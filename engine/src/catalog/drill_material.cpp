#include "icedrill/engine/catalog/drill_material.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <set>

#include "icedrill/core/error.h"
#include "icedrill/core/units.h"

namespace icedrill::engine::catalog {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string num(double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

// Physical plausibility limits for drill materials (wide: they catch unit mistakes, e.g. a
// density in g/cm³ or a specific heat in kJ/(kg·K), not unusual alloys).
constexpr double kDensityMin = 500, kDensityMax = 25000;
constexpr double kConductivityMin = 0.01, kConductivityMax = 2500;
constexpr double kSpecificHeatMin = 10, kSpecificHeatMax = 5000;

void check_range(double v, double lo, double hi, const std::string& what, const std::string& where,
                 const std::string& unit) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    throw core::InputError(
        what + " " + num(v) + " " + unit + " is outside " + num(lo) + " to " + num(hi) + " " + unit,
        where, "give the value in SI units (" + unit + ")");
  }
}

PropertyTable parse_table(const core::Json& obj, const std::string& key, double lo, double hi,
                          const std::string& unit, const std::string& fallback_source,
                          const std::string& where) {
  const core::Json& v = core::require(obj, key, where);
  const std::string w = where + "." + key;
  std::vector<PropertyPoint> pts;
  if (v.is_number()) {
    // Shorthand: one value at room temperature.
    pts.push_back({core::units::celsius_to_kelvin(20.0), v.get<double>(), fallback_source});
  } else if (v.is_array() && !v.empty()) {
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string wi = w + "[" + std::to_string(i) + "]";
      if (!v[i].is_object()) {
        throw core::InputError("expected an object {temperature_c, value, source}", wi,
                               "see docs/materials.md");
      }
      core::check_known_keys(v[i], {"temperature_c", "value", "source"}, wi);
      const double tc = core::require_number(v[i], "temperature_c", wi);
      if (!(tc > -273.15 && tc < 2000)) {
        throw core::InputError("temperature_c " + num(tc) + " is outside -273.15 to 2000 °C", wi,
                               "give the temperature in °C");
      }
      pts.push_back({core::units::celsius_to_kelvin(tc), core::require_number(v[i], "value", wi),
                     core::string_or(v[i], "source", fallback_source, wi)});
    }
  } else {
    throw core::InputError("'" + key + "' must be a number or a non-empty list of points", w,
                           "see docs/materials.md");
  }
  for (const auto& p : pts) check_range(p.value, lo, hi, key, w, unit);
  return PropertyTable(std::move(pts), w);
}

DrillMaterial make(std::string id, std::string name, double density, std::string density_source,
                   std::vector<PropertyPoint> k, std::vector<PropertyPoint> c, std::string notes) {
  DrillMaterial m;
  m.id = std::move(id);
  m.name = std::move(name);
  m.density = density;
  m.density_source = std::move(density_source);
  m.conductivity = PropertyTable(std::move(k), "built-in " + m.id + ".conductivity");
  m.specific_heat = PropertyTable(std::move(c), "built-in " + m.id + ".specific_heat");
  m.notes = std::move(notes);
  return m;
}

}  // namespace

PropertyTable::PropertyTable(std::vector<PropertyPoint> points, const std::string& where)
    : points_(std::move(points)) {
  if (points_.empty()) {
    throw core::InputError("property table is empty", where, "give at least one value");
  }
  std::sort(points_.begin(), points_.end(),
            [](const auto& a, const auto& b) { return a.temperature_k < b.temperature_k; });
  for (std::size_t i = 1; i < points_.size(); ++i) {
    if (points_[i].temperature_k == points_[i - 1].temperature_k) {
      throw core::InputError(
          "two values at " + num(core::units::kelvin_to_celsius(points_[i].temperature_k)) + " °C",
          where, "give one value per temperature");
    }
  }
}

PropertyValue PropertyTable::at(double t_k) const {
  if (points_.empty()) throw core::InternalError("empty property table");
  if (t_k <= points_.front().temperature_k) {
    return {points_.front().value, t_k < points_.front().temperature_k, points_.front().source};
  }
  if (t_k >= points_.back().temperature_k) {
    return {points_.back().value, t_k > points_.back().temperature_k, points_.back().source};
  }
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const auto& a = points_[i - 1];
    const auto& b = points_[i];
    if (t_k <= b.temperature_k) {
      const double f = (t_k - a.temperature_k) / (b.temperature_k - a.temperature_k);
      const std::string src = a.source == b.source ? a.source : a.source + "; " + b.source;
      return {a.value + f * (b.value - a.value), false, src};
    }
  }
  return {points_.back().value, false, points_.back().source};
}

double DrillMaterial::volumetric_heat_capacity(double t_k) const {
  return density * specific_heat.at(t_k).value;
}

core::Json DrillMaterial::to_json() const {
  auto table = [](const PropertyTable& t) {
    core::Json a = core::Json::array();
    for (const auto& p : t.points()) {
      a.push_back({{"temperature_c", core::units::kelvin_to_celsius(p.temperature_k)},
                   {"value", p.value},
                   {"source", p.source}});
    }
    return a;
  };
  return {{"id", id},
          {"name", name},
          {"density", density},
          {"density_source", density_source},
          {"conductivity", table(conductivity)},
          {"specific_heat", table(specific_heat)},
          {"notes", notes}};
}

std::vector<DrillMaterial> parse_materials(const core::Json& doc, const std::string& source) {
  if (!doc.is_object()) {
    throw core::InputError("a materials file must be a JSON object", source,
                           "see docs/materials.md");
  }
  core::check_schema_version(doc, kMaterialsSchemaVersion, source);
  core::check_known_keys(doc, {"schema_version", "materials", "description"}, source);
  const core::Json& list = core::require(doc, "materials", source);
  if (!list.is_array() || list.empty()) {
    throw core::InputError("'materials' must be a non-empty list", source + ": materials",
                           "list at least one material");
  }
  std::vector<DrillMaterial> out;
  std::set<std::string> ids;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = source + ": materials[" + std::to_string(i) + "]";
    const core::Json& m = list[i];
    if (!m.is_object()) {
      throw core::InputError("expected a material object", where, "see docs/materials.md");
    }
    core::check_known_keys(m,
                           {"id", "name", "density", "density_source", "conductivity",
                            "specific_heat", "source", "notes"},
                           where);
    DrillMaterial d;
    d.id = core::require_string(m, "id", where);
    if (d.id.empty() || d.id.find_first_of(" ,=\t") != std::string::npos) {
      throw core::InputError("material id '" + d.id + "' is empty or contains ' ', ',' or '='",
                             where + ".id", "use a short key such as my-steel");
    }
    if (!ids.insert(lower(d.id)).second) {
      throw core::InputError("material id '" + d.id + "' appears twice", where + ".id",
                             "give each material its own id");
    }
    d.name = core::string_or(m, "name", d.id, where);
    const std::string src = core::string_or(m, "source", "", where);
    d.density = core::require_number(m, "density", where);
    check_range(d.density, kDensityMin, kDensityMax, "density", where + ".density", "kg/m³");
    d.density_source = core::string_or(m, "density_source", src, where);
    d.conductivity =
        parse_table(m, "conductivity", kConductivityMin, kConductivityMax, "W/(m·K)", src, where);
    d.specific_heat =
        parse_table(m, "specific_heat", kSpecificHeatMin, kSpecificHeatMax, "J/(kg·K)", src, where);
    d.notes = core::string_or(m, "notes", "", where);
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<DrillMaterial> read_materials_file(const std::string& path) {
  return parse_materials(core::read_json_file(path), path);
}

const DrillMaterial& find_material(const std::vector<DrillMaterial>& materials,
                                   std::string_view id) {
  const std::string key = lower(id);
  std::string known;
  for (const auto& m : materials) {
    if (lower(m.id) == key) return m;
    known += (known.empty() ? "" : ", ") + m.id;
  }
  throw core::InputError("unknown drill material '" + std::string(id) + "'", "materials",
                         "use one of: " + known);
}

const std::vector<DrillMaterial>& builtin_materials() {
  // Temperatures: 77 K (liquid nitrogen), 150 K (near the paper's drill start, −115 °C) and
  // 293 K (room). NIST values are the NIST cryogenic fits evaluated at those temperatures.
  static const std::string kNist =
      "NIST Cryogenic Material Properties database (trc.nist.gov/cryogenics), fit evaluated "
      "at this temperature";
  static const std::vector<DrillMaterial> table = [] {
    std::vector<DrillMaterial> t;
    t.push_back(
        make("ti-6al-4v", "Ti-6Al-4V (UNS R56400, annealed)", 4430,
             "ASM Aerospace Specification Metals data sheet, Ti-6Al-4V Grade 5 annealed",
             {{77, 3.47, kNist + " (Ti-6Al-4V, 20-300 K, 2 % fit error)"},
              {150, 4.62, kNist + " (Ti-6Al-4V, 20-300 K, 2 % fit error)"},
              {293.15, 7.37, kNist + " (Ti-6Al-4V, 20-300 K, 2 % fit error)"}},
             {{293.15, 526.3, "ASM Aerospace Specification Metals data sheet, Ti-6Al-4V Grade 5"}},
             "the ASM sheet gives 6.7 W/(m·K) at room temperature; the NIST fit is used for all "
             "temperatures for consistency. No cryogenic specific heat in the sources used."));
    t.push_back(make("ss304", "304 stainless steel (UNS S30400, annealed)", 8000,
                     "ASM Handbook Vol. 1 / MatWeb, AISI 304",
                     {{77, 7.92, kNist + " (304 stainless, 1-300 K, 2 % fit error)"},
                      {150, 11.17, kNist + " (304 stainless, 1-300 K, 2 % fit error)"},
                      {293.15, 15.13, kNist + " (304 stainless, 1-300 K, 2 % fit error)"}},
                     {{77, 204.5, kNist + " (304 stainless, 4-300 K, 5 % fit error)"},
                      {150, 362.1, kNist + " (304 stainless, 4-300 K, 5 % fit error)"},
                      {293.15, 470.5, kNist + " (304 stainless, 4-300 K, 5 % fit error)"}},
                     "PHYSICS.md quotes the same NIST values at 77/150/300 K."));
    t.push_back(
        make("17-4ph", "17-4PH stainless steel (UNS S17400)", 7780,
             "manufacturers' data (AK Steel 17-4 PH product data bulletin), condition A",
             {{422.15, 17.9, "AK Steel 17-4 PH product data bulletin (value quoted at 149 °C)"}},
             {{293.15, 460, "typical handbook value (ASM Handbook Vol. 1 / MatWeb, 17-4PH)"}},
             "conductivity is quoted at 149 °C and held constant at lower temperatures (flagged); "
             "no cryogenic data in the sources used."));
    t.push_back(make(
        "aisi-1045", "AISI 1045 carbon steel", 7870, "MatWeb, AISI 1045 (typical)",
        {{293.15, 49.8, "MatWeb, AISI 1045 (typical)"}},
        {{293.15, 486, "MatWeb, AISI 1045 (typical)"}},
        "room-temperature values only; carbon steels become brittle at cryogenic temperature."));
    t.push_back(
        make("paper-steel", "drill steel of the seed paper (Table 3)", 7850, "seed paper, Table 3",
             {{293.15, 44.19, "seed paper, Table 3"}}, {{293.15, 544, "seed paper, Table 3"}},
             "the values the paper's simulations used; its CCD varies K_g 5-50 and C_g 400-800 "
             "around them at this density."));
    t.push_back(make(
        "invar-36", "Invar 36 (Fe-36Ni, UNS K93603)", 8050,
        "Carpenter Technology, Invar 36 technical data sheet",
        {{77, 6.19, kNist + " (Invar Fe-36Ni, 4-300 K, 2 % fit error)"},
         {150, 10.11, kNist + " (Invar Fe-36Ni, 4-300 K, 2 % fit error)"},
         {293.15, 13.76, kNist + " (Invar Fe-36Ni, 4-300 K, 2 % fit error)"}},
        {{293.15, 515, "Carpenter Technology, Invar 36 technical data sheet"}},
        "Carpenter quotes 10.15 W/(m·K) at room temperature against the NIST fit's 13.8: "
        "Invar's conductivity varies with processing; the NIST fit is used at all temperatures. "
        "NIST's Invar specific-heat fit covers only 4-27 K."));
    t.push_back(make(
        "wc-6co", "cemented tungsten carbide, WC-6 % Co", 14900,
        "typical of WC-6Co grades in manufacturers' data (14.8-15.0 g/cm³)",
        {{293.15, 100, "typical of WC-6Co grades in manufacturers' data (80-110 W/(m·K))"}},
        {{293.15, 216, "mass-weighted mixture of WC (203) and Co (421 J/(kg·K)) at 94/6 wt %"}},
        "a cutting-tooth material rather than a whole auger; values vary with grade."));
    t.push_back(make(
        "al-7075-t6", "aluminium 7075-T6", 2810,
        "ASM Aerospace Specification Metals data sheet, 7075-T6",
        {{293.15, 130, "ASM Aerospace Specification Metals data sheet, 7075-T6"}},
        {{77, 348.1,
          kNist + " (aluminium-alloy specific heat fit published for 6061-T6, applied to 7075)"},
         {150, 713.0,
          kNist + " (aluminium-alloy specific heat fit published for 6061-T6, applied to 7075)"},
         {293.15, 960, "ASM Aerospace Specification Metals data sheet, 7075-T6"}},
        "cryogenic specific heat from the NIST aluminium-alloy fit (6061-T6), which NIST also "
        "uses for 5083; no cryogenic conductivity in the sources used."));
    return t;
  }();
  return table;
}

}  // namespace icedrill::engine::catalog
