// Drill materials: density, thermal conductivity and specific heat with the temperature at
// which each value holds and where it comes from. A built-in table (docs/materials.md) covers
// common auger materials; users add their own in a materials file (JSON, schema_version 1).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "icedrill/core/json_io.h"

namespace icedrill::engine::catalog {

inline constexpr int kMaterialsSchemaVersion = 1;  // docs/materials.md

// One tabulated value of a property at a temperature, with its source.
struct PropertyPoint {
  double temperature_k = 293.15;
  double value = 0.0;
  std::string source;
};

// A property's value at a requested temperature: linear in T between tabulated points;
// outside the tabulated range it is held at the nearest point and `held` says so.
struct PropertyValue {
  double value = 0.0;
  bool held = false;  // requested T outside the table: nearest value used
  std::string source;
};

class PropertyTable {
 public:
  PropertyTable() = default;
  // Points in any order; sorted here. InputError on an empty table or a repeated temperature.
  PropertyTable(std::vector<PropertyPoint> points, const std::string& where);
  PropertyValue at(double t_k) const;
  const std::vector<PropertyPoint>& points() const { return points_; }

 private:
  std::vector<PropertyPoint> points_;
};

struct DrillMaterial {
  std::string id;        // short key used on the command line, e.g. "ti-6al-4v"
  std::string name;      // e.g. "Ti-6Al-4V (UNS R56400, annealed)"
  double density = 0.0;  // kg/m³ (room temperature; its change to 77 K is below 1 %)
  std::string density_source;
  PropertyTable conductivity;   // W/(m·K)
  PropertyTable specific_heat;  // J/(kg·K)
  std::string notes;

  // ρ c at t_k, J/(m³·K).
  double volumetric_heat_capacity(double t_k) const;
  core::Json to_json() const;
};

// The built-in table (docs/materials.md lists every value and its source).
const std::vector<DrillMaterial>& builtin_materials();

// A materials file: {"schema_version": 1, "materials": [ ... ]} (docs/materials.md).
std::vector<DrillMaterial> parse_materials(const core::Json& doc, const std::string& source);
std::vector<DrillMaterial> read_materials_file(const std::string& path);

// Finds a material by id (case-insensitive); InputError listing the known ids otherwise.
const DrillMaterial& find_material(const std::vector<DrillMaterial>& materials,
                                   std::string_view id);

}  // namespace icedrill::engine::catalog
