// `icedrill select`: ranks drill materials by phase-change margin for given soil properties,
// through one or more response-surface models. A material enters a model through its
// conductivity (the K_g factor) and its volumetric heat capacity ρc, expressed as the
// equivalent C_g = ρc / ρ_ref (the model's C_g assumes the design's drill density, 7850 kg/m³
// in the paper). A material outside a model's fitted region is an extrapolation: shown, never
// ranked.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <iostream>
#include <set>
#include <sstream>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/units.h"
#include "icedrill/engine/catalog/drill_material.h"
#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/uq/margin_ranking.h"
#include "phase_margin.h"

namespace icedrill::apps {
namespace {

namespace uq = surrogate::uq;
namespace cat = engine::catalog;

struct SelectOptions {
  std::vector<std::string> models;
  std::string soil;
  std::string materials_file;
  std::string only;
  double drill_temperature_c = 20.0;
  std::string k_factor, c_factor;
  double reference_density = 7850.0;
  std::string rank_by;
  std::string output;
  bool json = false;
  MarginOptions margin;
};

std::string fmt(double v, const char* f = "%.4g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string normalise(std::string s) {
  std::string o;
  for (char c : s) {
    if (c != '_' && c != '-' && c != ' ')
      o += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return o;
}

// The drill factor of a model: the name given, or one whose name is K_g / Kg / k_g (resp. C_g).
std::string drill_factor(const surrogate::Model& m, const std::string& given, const char* want,
                         const std::string& option, const std::string& source) {
  std::vector<std::string> names = m.factor_names();
  if (!given.empty()) {
    if (std::find(names.begin(), names.end(), given) == names.end()) {
      throw core::InputError(
          "model has no factor '" + given + "'", source + " (" + option + ")",
          "the model's factors are: " + [&] {
            std::string s;
            for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
            return s;
          }());
    }
    return given;
  }
  for (const auto& n : names) {
    if (normalise(n) == want) return n;
  }
  throw core::InputError("cannot tell which factor of the model is the drill's " +
                             std::string(want[0] == 'k' ? "conductivity" : "specific heat"),
                         source, "name it with " + option);
}

struct LoadedModel {
  surrogate::Model model;
  std::string path, k_name, c_name;
};

void run_select(const SelectOptions& o) {
  if (o.models.empty()) {
    throw core::InputError("no model given", "--model", "give at least one model.json");
  }
  if (!(o.reference_density > 0)) {
    throw core::InputError("--reference-density " + fmt(o.reference_density) + " is not positive",
                           "command line", "give the design's drill density in kg/m³");
  }
  if (!(o.drill_temperature_c > -273.15 && o.drill_temperature_c < 1000)) {
    throw core::InputError(
        "--drill-temperature-c " + fmt(o.drill_temperature_c) + " is out of range", "command line",
        "give a temperature in °C");
  }
  const Threshold thr = resolve_threshold(o.margin);
  const auto side = uq::parse_bound_side(o.margin.bound, "--bound");

  std::vector<LoadedModel> models;
  for (const auto& p : o.models) {
    LoadedModel lm{surrogate::Model::load(p), p, "", ""};
    lm.k_name = drill_factor(lm.model, o.k_factor, "kg", "--k-factor", p);
    lm.c_name = drill_factor(lm.model, o.c_factor, "cg", "--c-factor", p);
    models.push_back(std::move(lm));
  }
  // Soil (and any other non-drill) factor values.
  std::vector<std::pair<std::string, double>> soil;
  for (const auto& item : core::split(o.soil, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw core::InputError("'" + item + "' is not NAME=VALUE", "--soil",
                             "write e.g. --soil \"Kp=50.5,Cp=600\"");
    }
    const std::string name = core::trim(item.substr(0, eq));
    soil.push_back({name, core::parse_double(item.substr(eq + 1), "--soil (" + name + ")")});
  }
  for (const auto& lm : models) {
    for (const auto& [n, v] : soil) {
      if (n == lm.k_name || n == lm.c_name) {
        throw core::InputError("--soil sets the drill factor '" + n + "'", "--soil",
                               "the drill factors come from each material; leave them out");
      }
    }
  }
  // Materials: built-in table plus a user file; --only restricts.
  std::vector<cat::DrillMaterial> mats = cat::builtin_materials();
  if (!o.materials_file.empty()) {
    for (auto& m : cat::read_materials_file(o.materials_file)) {
      for (const auto& b : mats) {
        if (normalise(b.id) == normalise(m.id)) {
          throw core::InputError("material id '" + m.id + "' is already in the built-in table",
                                 o.materials_file, "give your material another id");
        }
      }
      mats.push_back(std::move(m));
    }
  }
  if (!o.only.empty()) {
    std::vector<cat::DrillMaterial> chosen;
    for (const auto& id : core::split(o.only, ',')) {
      if (id.empty()) continue;
      const auto& m = cat::find_material(mats, id);
      for (const auto& c : chosen) {
        if (c.id == m.id) {
          throw core::InputError("material '" + id + "' given twice", "--only",
                                 "name each material once");
        }
      }
      chosen.push_back(m);
    }
    mats = std::move(chosen);
  }
  if (mats.empty()) {
    throw core::InputError("no materials to rank", "--only", "name at least one material");
  }
  // Which model ranks: --rank-by, else the one whose response mentions "sample", else the first.
  std::size_t rank_model = 0;
  if (!o.rank_by.empty()) {
    rank_model = models.size();
    for (std::size_t i = 0; i < models.size(); ++i) {
      if (models[i].model.response == o.rank_by) rank_model = i;
    }
    if (rank_model == models.size()) {
      throw core::InputError("no model has the response '" + o.rank_by + "'", "--rank-by",
                             "use the response name of one of the --model files");
    }
  } else {
    for (std::size_t i = models.size(); i-- > 0;) {
      if (models[i].model.response.find("sample") != std::string::npos) rank_model = i;
    }
  }

  const double tk = core::units::celsius_to_kelvin(o.drill_temperature_c);
  struct MaterialInputs {
    double k, c, rho_c, cg_eq;
    bool k_held, c_held;
  };
  std::vector<MaterialInputs> inputs;
  std::vector<std::vector<double>> points(models.size());  // per model, filled per material
  std::vector<uq::Alternative> alts;
  for (const auto& m : mats) {
    const auto k = m.conductivity.at(tk);
    const auto c = m.specific_heat.at(tk);
    MaterialInputs in{
        k.value, c.value, m.density * c.value, m.density * c.value / o.reference_density,
        k.held,  c.held};
    inputs.push_back(in);
    uq::Alternative a;
    a.name = m.id;
    for (const auto& lm : models) {
      auto named = soil;
      named.push_back({lm.k_name, in.k});
      named.push_back({lm.c_name, in.cg_eq});
      const auto x = lm.model.point_from(named, "--soil");
      std::string why;
      if (lm.model.outside_region(x.data(), &why)) {
        a.outside.push_back(lm.model.response + ": " + why);
      }
      if (&lm == &models[rank_model]) a.x = x;
    }
    alts.push_back(std::move(a));
  }
  const auto& rm = models[rank_model].model;
  auto predictive = [&](const std::vector<double>& x) {
    const auto p = rm.predict(x, o.margin.level, surrogate::IntervalSides::two_sided);
    return uq::PredictiveDistribution::from_regression(p.mean, p.se_fit, p.sigma, p.df);
  };
  const auto ranked = uq::rank_by_margin(alts, predictive, thr.celsius, o.margin.level, side);

  // Full report per material, in ranked order, with every model's margin.
  core::Json rows = core::Json::array();
  for (const auto& r : ranked) {
    std::size_t mi = 0;
    while (mats[mi].id != r.name) ++mi;
    const auto& m = mats[mi];
    const auto& in = inputs[mi];
    core::Json row = {{"rank", r.rank == 0 ? core::Json(nullptr) : core::Json(r.rank)},
                      {"material", m.id},
                      {"name", m.name},
                      {"density", m.density},
                      {"conductivity", in.k},
                      {"specific_heat", in.c},
                      {"rho_c", in.rho_c},
                      {"equivalent_cg", in.cg_eq},
                      {"property_temperature_c", o.drill_temperature_c},
                      {"conductivity_held", in.k_held},
                      {"specific_heat_held", in.c_held},
                      {"extrapolation", r.extrapolation()},
                      {"outside", r.outside}};
    core::Json per = core::Json::array();
    for (const auto& lm : models) {
      auto named = soil;
      named.push_back({lm.k_name, in.k});
      named.push_back({lm.c_name, in.cg_eq});
      const auto x = lm.model.point_from(named, "--soil");
      per.push_back(margin_report(lm.model, x, thr, o.margin.level, side).to_json());
    }
    row["models"] = per;
    rows.push_back(row);
  }
  core::Json out;
  out["ranked_by"] = rm.response;
  out["threshold"] = thr.to_json();
  out["reference_density"] = o.reference_density;
  out["equivalent_cg_note"] =
      "a material enters through its conductivity and volumetric heat capacity rho*c; the "
      "model's C_g assumes the design's drill density, so equivalent C_g = rho*c / " +
      fmt(o.reference_density) + " kg/m^3";
  out["soil"] = core::Json::object();
  for (const auto& [n, v] : soil) out["soil"][n] = v;
  out["materials"] = rows;

  if (o.json) {
    print_json(out);
  } else {
    std::ostringstream s;
    s << "Drill materials ranked by phase-change margin of '" << rm.response << "' (threshold "
      << fmt(thr.celsius) << " °C, " << thr.origin << ")\n"
      << "Equivalent C_g = rho*c / " << fmt(o.reference_density)
      << " kg/m^3: the model's C_g assumes the design's drill density.\n"
      << "Properties at " << fmt(o.drill_temperature_c) << " °C. Margin = threshold - "
      << (side == uq::BoundSide::kTwoSided ? "upper end of the two-sided " : "one-sided upper ")
      << fmt(100 * o.margin.level) << " % prediction bound.\n\n";
    char line[256];
    std::snprintf(line, sizeof line, "%-5s %-12s %8s %9s %8s %9s %9s %9s %9s  %s\n", "rank",
                  "material", "k W/mK", "rho*c MJ", "C_g eq", "T mean", "T upper", "margin",
                  "P(exceed)", "status");
    s << line;
    for (const auto& row : rows) {
      const auto& mj = row["models"][rank_model];
      std::string status = row["extrapolation"].get<bool>() ? "EXTRAPOLATION, not ranked: " : "ok";
      if (row["extrapolation"].get<bool>()) {
        status += row["outside"][0].get<std::string>();
      }
      if (row["conductivity_held"].get<bool>() || row["specific_heat_held"].get<bool>()) {
        status += " (property held outside its tabulated temperatures)";
      }
      std::snprintf(line, sizeof line, "%-5s %-12s %8.3g %9.3g %8.4g %9.2f %9.2f %9.2f %9.3g  %s\n",
                    row["rank"].is_null() ? "-" : std::to_string(row["rank"].get<int>()).c_str(),
                    row["material"].get<std::string>().c_str(), row["conductivity"].get<double>(),
                    row["rho_c"].get<double>() / 1e6, row["equivalent_cg"].get<double>(),
                    mj["mean"].get<double>(), mj["margin"]["upper_bound"].get<double>(),
                    mj["margin"]["margin"].get<double>(),
                    mj["margin"]["exceedance_probability"].get<double>(), status.c_str());
      s << line;
    }
    s << "\nP(exceed) is conditional on the surrogate's error model (Student t, residual df).\n";
    std::cout << s.str();
  }
  if (!o.output.empty()) write_output(o.output, out.dump(2) + "\n");
}

void setup_select_command(CLI::App& root) {
  auto opts = std::make_shared<SelectOptions>();
  auto* cmd = root.add_subcommand("select", "Rank drill materials by phase-change margin");
  cmd->add_option("--model,-m", opts->models, "Response-surface model file(s) (repeat)")
      ->required();
  cmd->add_option("--soil", opts->soil, "Values of the non-drill factors, e.g. \"Kp=50.5,Cp=600\"")
      ->required();
  cmd->add_option("--materials", opts->materials_file,
                  "Extra materials file (JSON, docs/materials.md), added to the built-in table");
  cmd->add_option("--only", opts->only, "Comma-separated material ids to rank");
  cmd->add_option("--drill-temperature-c", opts->drill_temperature_c,
                  "Temperature at which material properties are taken (°C)")
      ->capture_default_str();
  cmd->add_option("--k-factor", opts->k_factor,
                  "Model factor for drill conductivity (default: the one named K_g/Kg)");
  cmd->add_option("--c-factor", opts->c_factor,
                  "Model factor for drill specific heat (default: the one named C_g/Cg)");
  cmd->add_option("--reference-density", opts->reference_density,
                  "Drill density the model's C_g assumes (kg/m³)")
      ->capture_default_str();
  cmd->add_option("--rank-by", opts->rank_by,
                  "Response whose margin ranks (default: the model whose response mentions "
                  "'sample', else the first)");
  cmd->add_option("-o,--output", opts->output, "Also write the JSON report to this file");
  cmd->add_flag("--json", opts->json, "Machine-readable output on stdout");
  add_margin_options(*cmd, opts->margin);
  set_examples(*cmd,
               "  icedrill select -m bit.json -m sample.json --soil \"Kp=50.5,Cp=600\"\n"
               "  icedrill select -m sample.json --soil \"Kp=25,Cp=400\" --only ss304,ti-6al-4v\n"
               "  icedrill select -m sample.json --soil \"Kp=50.5,Cp=600\" --ice-loss 1% "
               "--exposure 1h --json\n"
               "  icedrill select -m sample.json --soil \"Kp=50.5,Cp=600\" --materials my.json\n");
  cmd->callback([opts] { run_select(*opts); });
}

}  // namespace

ICEDRILL_COMMAND(select, 60, setup_select_command);

}  // namespace icedrill::apps
