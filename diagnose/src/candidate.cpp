#include "icedrill/diagnose/candidate.h"

#include <algorithm>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"

namespace icedrill::diagnose {

std::vector<std::string> Candidate::paths() const {
  std::vector<std::string> out;
  for (const auto& [p, v] : fixed) out.push_back(p);
  for (const auto& p : parameters) out.push_back(p.path);
  return out;
}

void Candidate::validate() const {
  if (name.empty()) throw core::InternalError("candidate without a name");
  if (parameters.size() > 2) {
    throw core::InternalError("candidate " + name + " has more than 2 fitted parameters");
  }
  for (const auto& p : parameters) {
    if (!(p.lower < p.upper) || (p.log_scale && !(p.lower > 0.0))) {
      throw core::InternalError("candidate " + name + ": bad bounds for " + p.path);
    }
  }
}

core::Json Candidate::to_json() const {
  core::Json j;
  j["name"] = name;
  j["kind"] = kind;
  j["group"] = group;
  j["description"] = description;
  j["terms"] = terms;
  j["fixed"] = core::Json::object();
  for (const auto& [p, v] : fixed) j["fixed"][p] = v;
  j["parameters"] = core::Json::array();
  for (const auto& p : parameters) {
    j["parameters"].push_back({{"path", p.path},
                               {"unit", p.unit},
                               {"lower", p.lower},
                               {"upper", p.upper},
                               {"log_scale", p.log_scale}});
  }
  return j;
}

std::vector<Candidate> default_candidate_library() {
  // Paths follow the scenario's heat section as planned for the engine (docs/diagnose.md);
  // ranges are PHYSICS.md's (Table 3 and §3).
  std::vector<Candidate> lib = {
      {"convection",
       "heat_term",
       "gas_heat_loss",
       "convection to the rig gas from exposed drill and bed surfaces, q = h (T - T_gas)",
       {"convection"},
       {},
       {{"heat.convection.coefficient", "W/(m2 K)", 0.5, 50.0, true}}},
      {"radiation",
       "heat_term",
       "gas_heat_loss",
       "radiation to the environment, q = eps sigma (T^4 - T_env^4)",
       {"radiation"},
       {},
       {{"materials.drill.emissivity", "1", 0.02, 1.0, false}}},
      {"drill_string_sink",
       "heat_term",
       "",
       "heat leak from the top drill element into the drill string and drive, Q = G theta",
       {"drill_string"},
       {{"heat.drill_string.mode", "conductance"}},
       {{"heat.drill_string.conductance_w_per_k", "W/K", 1e-3, 1.0, true}}},
      {"drive_power_heat",
       "heat_term",
       "bit_heat_input",
       "bit heat source tied to drive power, P = eta torque omega",
       {"bit_source"},
       {{"heat.bit_source.mode", "drive_power"}},
       {{"heat.bit_source.efficiency", "1", 0.0, 1.0, false}}},
      {"sublimation",
       "heat_term",
       "",
       "ice sublimation sink (Hertz-Knudsen, Murphy-Koop), latent heat L_s/M_w",
       {"ice"},
       {},
       {{"heat.ice.alpha", "1", 1e-3, 1.0, true}}},
      {"temperature_dependent_properties",
       "heat_term",
       "",
       "temperature-dependent c_p and k of regolith and steel (Hayne 2017, NIST 304)",
       {},
       {{"materials.soil.cp_model", "hayne2017"},
        {"materials.soil.k_model", "hayne2017"},
        {"materials.drill.cp_model", "nist304"},
        {"materials.drill.k_model", "nist304"}},
       {}},
      {"sensor_lag",
       "heat_term",
       "",
       "first-order bit thermocouple, tau dT_m/dt = T - T_m",
       {"sensor_lag"},
       {},
       {{"heat.sensor_lag.time_constant_s", "s", 0.1, 60.0, true}}},
      {"contact_conductance",
       "miscalibration",
       "bit_conductance",
       "contact conductance through the real shear modulus of the contact-radius correction "
       "(a ~ G_real^(-1/3))",
       {},
       {},
       {{"heat.contact_conduction.real_shear_modulus", "Pa", 4e7, 1e10, true}}},
      {"heat_partition",
       "miscalibration",
       "bit_heat_input",
       "fraction of frictional heat that goes to the drill (fixed instead of effusivity)",
       {},
       {{"heat.friction.partition", "fixed"}},
       {{"heat.friction.drill_fraction", "1", 0.0, 1.0, false}}},
      {"soil_conductivity",
       "miscalibration",
       "bit_conductance",
       "particle thermal conductivity K_p",
       {},
       {},
       {{"materials.soil.thermal_conductivity", "W/(m K)", 1.0, 100.0, true}}},
      {"soil_specific_heat",
       "miscalibration",
       "",
       "particle specific heat C_p",
       {},
       {},
       {{"materials.soil.specific_heat", "J/(kg K)", 200.0, 1000.0, false}}},
      // The drill's ranges span the materials of `icedrill select` at 77-293 K (k from
      // Ti-6Al-4V at 77 K, 3.5 W/(m K), to aluminium 7075, 130; c_p from 304 stainless at 77 K,
      // 205 J/(kg K), and WC-6Co, 216, to aluminium 7075 at 293 K, 960), wider than the paper's
      // design region (K_g 5-50, C_g 400-800).
      {"drill_conductivity",
       "miscalibration",
       "bit_conductance",
       "drill thermal conductivity K_g",
       {},
       {},
       {{"materials.drill.thermal_conductivity", "W/(m K)", 3.0, 150.0, true}}},
      {"drill_specific_heat",
       "miscalibration",
       "bit_conductance",
       "drill specific heat C_g",
       {},
       {},
       {{"materials.drill.specific_heat", "J/(kg K)", 200.0, 1000.0, true}}},
  };
  for (const auto& c : lib) c.validate();
  return lib;
}

std::vector<Candidate> select_candidates(const std::vector<Candidate>& library,
                                         const std::string& list) {
  const std::string t = core::trim(list);
  if (t.empty() || t == "all") return library;
  std::vector<Candidate> out;
  for (const std::string& name : core::split(t, ',')) {
    auto it = std::find_if(library.begin(), library.end(),
                           [&](const Candidate& c) { return c.name == name; });
    if (it == library.end()) {
      std::string names;
      for (const auto& c : library) names += (names.empty() ? "" : ", ") + c.name;
      throw core::InputError("unknown candidate '" + name + "'", "--candidates",
                             "choose from: " + names);
    }
    if (std::none_of(out.begin(), out.end(), [&](const Candidate& c) { return c.name == name; })) {
      out.push_back(*it);
    }
  }
  return out;
}

std::vector<Candidate> parse_candidate_library(const core::Json& doc, const std::string& source) {
  core::check_schema_version(doc, 1, source);
  core::check_known_keys(doc, {"schema_version", "candidates"}, source);
  const core::Json& arr = core::require(doc, "candidates", source);
  if (!arr.is_array() || arr.empty()) {
    throw core::InputError("'candidates' is not a non-empty list", source,
                           "give a list of candidate objects");
  }
  std::vector<Candidate> out;
  for (std::size_t i = 0; i < arr.size(); ++i) {
    const std::string where = source + ": candidates[" + std::to_string(i) + "]";
    const core::Json& c = arr[i];
    core::check_known_keys(
        c, {"name", "kind", "group", "description", "terms", "fixed", "parameters"}, where);
    Candidate cand;
    cand.name = core::require_string(c, "name", where);
    cand.kind = core::string_or(c, "kind", "heat_term", where);
    cand.group = core::string_or(c, "group", "", where);
    cand.description = core::string_or(c, "description", "", where);
    if (c.contains("terms")) {
      for (const auto& t : c["terms"]) {
        if (!t.is_string()) {
          throw core::InputError("terms entry " + t.dump() + " is not a name", where,
                                 "list heat-term names as strings");
        }
        cand.terms.push_back(t.get<std::string>());
      }
    }
    if (c.contains("fixed")) {
      for (const auto& [k, v] : c["fixed"].items()) cand.fixed[k] = v;
    }
    if (c.contains("parameters")) {
      for (std::size_t j = 0; j < c["parameters"].size(); ++j) {
        const core::Json& p = c["parameters"][j];
        const std::string pw = where + ".parameters[" + std::to_string(j) + "]";
        core::check_known_keys(p, {"path", "unit", "lower", "upper", "log_scale"}, pw);
        CandidateParameter cp;
        cp.path = core::require_string(p, "path", pw);
        cp.unit = core::string_or(p, "unit", "", pw);
        cp.lower = core::require_number(p, "lower", pw);
        cp.upper = core::require_number(p, "upper", pw);
        cp.log_scale = p.value("log_scale", false);
        if (!(cp.lower < cp.upper) || (cp.log_scale && !(cp.lower > 0.0))) {
          throw core::InputError("bounds " + std::to_string(cp.lower) + ".." +
                                     std::to_string(cp.upper) + " of " + cp.path,
                                 pw, "give lower < upper (and lower > 0 with log_scale)");
        }
        cand.parameters.push_back(cp);
      }
    }
    if (cand.parameters.size() > 2) {
      throw core::InputError("candidate " + cand.name + " has " +
                                 std::to_string(cand.parameters.size()) + " parameters",
                             where, "fit at most 2 parameters per candidate");
    }
    out.push_back(std::move(cand));
  }
  return out;
}

}  // namespace icedrill::diagnose
