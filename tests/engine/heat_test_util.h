// Shared set-up for the heat tests: particles held in plain vectors, a mechanical context
// for them, and thermal steps built by hand (the synthetic stand-in for the mechanics).
#pragma once

#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/heat/heat_model.h"

namespace heat_test {

using icedrill::core::Json;
namespace eh = icedrill::engine::heat;
namespace en = icedrill::engine;

struct Bed {
  std::vector<double> x, y, z, radius, mass;
  std::vector<std::int32_t> material;
  en::DrillView drill;
  double soil_youngs = 1e8, soil_poisson = 0.25, drill_youngs = 2e11, drill_poisson = 0.25;
  double mechanical_dt = 1e-5, bucket_radius = 0.0225, floor_z = 0.0, bed_top_z = 0.09;

  void add(double px, double py, double pz, double r, double rho = 3000.0) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    radius.push_back(r);
    mass.push_back(rho * 4.0 / 3.0 * std::numbers::pi * r * r * r);
    material.push_back(0);
  }
  en::ParticleView view() const { return {x, y, z, radius, mass, material}; }
  eh::MechanicalContext context() const {
    eh::MechanicalContext c;
    c.soil_youngs_sim = soil_youngs;
    c.soil_poisson = soil_poisson;
    c.drill_youngs = drill_youngs;
    c.drill_poisson = drill_poisson;
    c.mechanical_dt = mechanical_dt;
    c.drill = drill;
    c.bucket_radius = bucket_radius;
    c.floor_z = floor_z;
    c.bed_top_z = bed_top_z;
    c.radius = radius;
    c.mass = mass;
    return c;
  }
};

// A scenario with heat on, the given terms and soil/drill thermal values.
inline Json scenario(const Json& terms, Json soil = Json::object(), Json drill = Json::object()) {
  Json s;
  s["materials"]["soil"] = std::move(soil);
  s["materials"]["drill"] = std::move(drill);
  s["heat"]["terms"] = terms;
  return s;
}

inline std::unique_ptr<eh::HeatModel> make(const Json& s, const Bed& bed) {
  auto m = eh::make_heat_model(s, "test.json", bed.context());
  m->begin(bed.view(), bed.drill);
  return m;
}

inline double celsius(double k) {
  return k - 273.15;
}

}  // namespace heat_test
