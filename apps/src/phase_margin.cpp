#include "phase_margin.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/units.h"
#include "icedrill/engine/heat/water_ice.h"
#include "icedrill/surrogate/uq/distribution.h"
#include "icedrill/surrogate/uq/monte_carlo.h"
#include "icedrill/surrogate/uq/sobol.h"

namespace icedrill::apps {

namespace uq = surrogate::uq;
using core::units::celsius_to_kelvin;

namespace {

std::string fmt(double v, const char* f = "%.4g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Splits "12.5 h" / "80s" into number and unit suffix.
std::pair<double, std::string> number_and_unit(const std::string& text, const std::string& where,
                                               const std::string& todo) {
  const std::string t = core::trim(text);
  std::size_t i = 0;
  while (i < t.size() && (std::isdigit(static_cast<unsigned char>(t[i])) || t[i] == '.' ||
                          t[i] == 'e' || t[i] == 'E' || t[i] == '+' || t[i] == '-')) {
    // An 'e' followed by a letter other than a digit/sign belongs to the unit.
    if ((t[i] == 'e' || t[i] == 'E') &&
        (i + 1 >= t.size() || !(std::isdigit(static_cast<unsigned char>(t[i + 1])) ||
                                t[i + 1] == '-' || t[i + 1] == '+'))) {
      break;
    }
    ++i;
  }
  const auto v = core::try_parse_double(t.substr(0, i));
  if (!v) throw core::InputError("'" + text + "' is not a number with a unit", where, todo);
  return {*v, core::trim(t.substr(i))};
}

}  // namespace

double parse_fraction(const std::string& text, const std::string& where) {
  const std::string todo = "write a percentage such as 1% or a fraction such as 0.01";
  auto [v, unit] = number_and_unit(text, where, todo);
  if (unit == "%") {
    v /= 100.0;
  } else if (!unit.empty()) {
    throw core::InputError("'" + text + "' has an unknown unit '" + unit + "'", where, todo);
  }
  if (!(v > 0.0 && v <= 1.0)) {
    throw core::InputError("acceptable ice loss '" + text + "' is outside (0, 100 %]", where, todo);
  }
  return v;
}

double parse_duration(const std::string& text, const std::string& where) {
  const std::string todo = "write a time such as 1h, 30min, 80s or 3600 (seconds)";
  auto [v, unit] = number_and_unit(text, where, todo);
  double scale = 1.0;
  if (unit.empty() || unit == "s") {
    scale = 1.0;
  } else if (unit == "min") {
    scale = 60.0;
  } else if (unit == "h") {
    scale = 3600.0;
  } else if (unit == "d") {
    scale = 86400.0;
  } else {
    throw core::InputError("'" + text + "' has an unknown time unit '" + unit + "'", where, todo);
  }
  if (!(v > 0.0) || !std::isfinite(v * scale)) {
    throw core::InputError("exposure time '" + text + "' is not positive", where, todo);
  }
  return v * scale;
}

void add_margin_options(CLI::App& cmd, MarginOptions& o, bool add_level, bool add_bound) {
  cmd.add_option("--threshold-c", o.threshold_c,
                 "Sublimation threshold in °C (default -70, the paper's onset)");
  cmd.add_option("--ice-loss", o.ice_loss,
                 "Derive the threshold from an acceptable ice loss, e.g. 1% (needs --exposure)");
  cmd.add_option("--exposure", o.exposure,
                 "Exposure time for --ice-loss and for the reported loss, e.g. 1h, 80s "
                 "(default 1h)");
  cmd.add_option("--grain-radius-mm", o.grain_radius_mm,
                 "Icy grain radius for the sublimation loss (mm)")
      ->capture_default_str();
  cmd.add_option("--grain-density", o.grain_density, "Icy grain bulk density (kg/m³)")
      ->capture_default_str();
  cmd.add_option("--ice-wt", o.ice_wt_pct, "Ice content of the grain (wt %)")
      ->capture_default_str();
  if (add_level) {
    cmd.add_option("--level", o.level, "Confidence level of the bound and intervals")
        ->capture_default_str();
  }
  if (add_bound) {
    cmd.add_option("--bound", o.bound,
                   "Upper bound for the margin: two-sided (PI upper end) or one-sided")
        ->capture_default_str();
  }
}

core::Json Threshold::to_json() const {
  core::Json j = {{"celsius", celsius},
                  {"kelvin", celsius_to_kelvin(celsius)},
                  {"origin", origin},
                  {"exposure_s", exposure_s},
                  {"grain", grain.to_json()}};
  if (loss_fraction) j["acceptable_loss_fraction"] = *loss_fraction;
  return j;
}

Threshold resolve_threshold(const MarginOptions& o) {
  Threshold t;
  t.grain.radius = core::units::mm_to_m(o.grain_radius_mm);
  t.grain.density = o.grain_density;
  t.grain.ice_mass_fraction = o.ice_wt_pct / 100.0;
  t.grain.validate();
  if (!o.exposure.empty()) t.exposure_s = parse_duration(o.exposure, "--exposure");
  if (!o.ice_loss.empty()) {
    if (o.threshold_c) {
      throw core::InputError("--threshold-c and --ice-loss both given", "command line",
                             "give the threshold directly or derive it from a loss, not both");
    }
    if (o.exposure.empty()) {
      throw core::InputError("--ice-loss needs an exposure time", "--exposure",
                             "add e.g. --exposure 1h");
    }
    t.loss_fraction = parse_fraction(o.ice_loss, "--ice-loss");
    const double tk = engine::ice::threshold_for_ice_loss(*t.loss_fraction, t.exposure_s, t.grain);
    t.celsius = core::units::kelvin_to_celsius(tk);
    t.origin = "derived: at most " + fmt(*t.loss_fraction * 100) + " % of the ice lost in " +
               fmt(t.exposure_s) + " s by Hertz-Knudsen sublimation of a " +
               fmt(o.grain_radius_mm) + " mm grain with " + fmt(o.ice_wt_pct) +
               " wt % ice into vacuum";
  } else if (o.threshold_c) {
    if (!(*o.threshold_c > -273.15 && *o.threshold_c < 100)) {
      throw core::InputError("--threshold-c " + fmt(*o.threshold_c) + " is outside -273.15 to 100",
                             "command line", "give a temperature in °C");
    }
    t.celsius = *o.threshold_c;
    t.origin = "given (--threshold-c)";
  } else {
    t.origin = "default: -70 °C, the seed paper's sublimation onset";
  }
  return t;
}

core::Json MarginReport::margin_json() const {
  core::Json j = core::Json::object();
  if (has_margin) {
    j["margin"] = margin.to_json();
  } else {
    j["margin"] = nullptr;
    j["margin_note"] = "no upper prediction bound with --sides lower";
  }
  j["exceedance_probability"] = margin.exceedance;
  j["exceedance_note"] =
      "P(T > threshold) under the surrogate's predictive distribution (Student t, residual df); "
      "conditional on that error model";
  j["sublimation"] = {{"flux_at_mean_kg_m2_s", flux_at_mean},
                      {"loss_at_mean", loss_at_mean},
                      {"flux_at_upper_bound_kg_m2_s", flux_at_bound},
                      {"loss_at_upper_bound", loss_at_bound}};
  return j;
}

core::Json MarginReport::to_json() const {
  const auto& p = prediction;
  auto num = [](double v) { return std::isfinite(v) ? core::Json(v) : core::Json(nullptr); };
  core::Json j = {{"response", response},
                  {"mean", p.mean},
                  {"se_fit", p.se_fit},
                  {"sigma", p.sigma},
                  {"df", p.df},
                  {"level", p.level},
                  {"sides", surrogate::sides_name(p.sides)},
                  {"ci", {num(p.ci_low), num(p.ci_high)}},
                  {"pi", {num(p.pi_low), num(p.pi_high)}},
                  {"outside_region", p.outside_region}};
  if (p.outside_region) j["outside_reason"] = p.outside_reason;
  j.update(margin_json());
  return j;
}

std::string MarginReport::text() const {
  std::ostringstream s;
  if (has_margin) {
    s << "  margin " << fmt(margin.margin) << " °C = threshold " << fmt(margin.threshold)
      << " − upper bound " << fmt(margin.upper_bound) << (margin.safe() ? "" : "  (NEGATIVE)")
      << "\n";
  } else {
    s << "  margin: not available with --sides lower\n";
  }
  s << "  P(T > " << fmt(margin.threshold) << " °C) = " << fmt(margin.exceedance)
    << " (conditional on the surrogate's error model); sublimation at the mean "
    << fmt(flux_at_mean) << " kg/(m²·s), ice loss " << fmt(100 * loss_at_mean) << " % in "
    << fmt(exposure_s) << " s\n";
  return s.str();
}

MarginReport margin_from_prediction(const std::string& response, const surrogate::Prediction& p,
                                    const Threshold& threshold) {
  MarginReport r;
  r.response = response;
  r.prediction = p;
  r.exposure_s = threshold.exposure_s;
  const auto pd = uq::PredictiveDistribution::from_regression(p.mean, p.se_fit, p.sigma, p.df);
  r.margin.threshold = threshold.celsius;
  r.margin.level = p.level;
  r.margin.side = p.sides == surrogate::IntervalSides::two_sided ? uq::BoundSide::kTwoSided
                                                                 : uq::BoundSide::kOneSided;
  r.margin.exceedance = uq::exceedance_probability(pd, threshold.celsius);
  r.has_margin = std::isfinite(p.pi_high);
  // The surrogate's own bound (the same formula as uq::upper_prediction_bound), so that
  // margin = threshold − PI upper end holds to the last digit in the printed output.
  r.margin.upper_bound = p.pi_high;
  r.margin.margin = threshold.celsius - p.pi_high;
  auto flux = [&](double tk) { return tk > 0 ? engine::ice::hertz_knudsen_flux(tk) : 0.0; };
  auto loss = [&](double tk) {
    return tk > 0 ? engine::ice::ice_loss_fraction(tk, threshold.exposure_s, threshold.grain) : 0.0;
  };
  const double tm = celsius_to_kelvin(p.mean);
  r.flux_at_mean = flux(tm);
  r.loss_at_mean = loss(tm);
  if (r.has_margin) {
    const double tb = celsius_to_kelvin(p.pi_high);
    r.flux_at_bound = flux(tb);
    r.loss_at_bound = loss(tb);
  }
  return r;
}

MarginReport margin_report(const surrogate::Model& model, const std::vector<double>& actual,
                           const Threshold& threshold, double level, uq::BoundSide side) {
  const auto sides = side == uq::BoundSide::kTwoSided ? surrogate::IntervalSides::two_sided
                                                      : surrogate::IntervalSides::upper;
  return margin_from_prediction(model.response, model.predict(actual, level, sides), threshold);
}

std::vector<std::string> margin_csv_columns() {
  return {"threshold_c", "margin", "p_exceed", "sublimation_flux", "ice_loss"};
}

std::vector<std::string> margin_csv_cells(const MarginReport& r) {
  auto g = [](double v) {
    if (!std::isfinite(v)) return std::string("");
    char b[40];
    std::snprintf(b, sizeof b, "%.10g", v);
    return std::string(b);
  };
  return {g(r.margin.threshold), r.has_margin ? g(r.margin.margin) : "", g(r.margin.exceedance),
          g(r.flux_at_mean), g(r.loss_at_mean)};
}

std::vector<std::pair<std::string, double>> parse_named_values(const std::string& text,
                                                               const std::string& where) {
  std::vector<std::pair<std::string, double>> out;
  for (const auto& item : core::split(text, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw core::InputError("'" + item + "' is not NAME=VALUE", where,
                             "write e.g. \"Kp=40,Cp=700,Kg=20,Cg=500\"");
    }
    const std::string name = core::trim(item.substr(0, eq));
    out.push_back({name, core::parse_double(item.substr(eq + 1), where + " (" + name + ")")});
  }
  return out;
}

core::Json predict_output_json(const core::Json& blocks, double level, const std::string& sides,
                               const Threshold& threshold, const core::Json& uncertainty) {
  core::Json out = blocks.size() == 1 ? blocks[0] : core::Json{{"models", blocks}};
  out["level"] = level;
  out["sides"] = sides;
  out["threshold"] = threshold.to_json();
  if (!uncertainty.is_null()) out["uncertainty"] = uncertainty;
  return out;
}

void PredictExtension::add_options(CLI::App& cmd) {
  add_margin_options(cmd, margin, /*add_level=*/false, /*add_bound=*/false);
  cmd.add_flag("--margin", margin_flag,
               "Add the margin columns to --data CSV output even with the default threshold");
  add_uncertainty_options(cmd, uncertainty);
}

void add_uncertainty_options(CLI::App& cmd, UncertaintyOptions& o) {
  cmd.add_option("--dist", o.dists,
                 "Factor distribution for Monte Carlo, e.g. \"Kp=uniform(25,75)\", "
                 "\"Cp=normal(600,50)\", \"Kg=triangular(5,27.5,50)\" (repeat)");
  cmd.add_option("--mc-samples", o.samples, "Monte Carlo draws")->capture_default_str();
  cmd.add_option("--sobol-samples", o.sobol_samples,
                 "Sobol base sample N (N·(k+2) evaluations; 0 = no Sobol indices)")
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "Random seed")->capture_default_str();
  cmd.add_flag("--bootstrap", o.bootstrap,
               "Bootstrap standard errors for the Sobol indices (default: asymptotic)");
}

core::Json propagate_uncertainty(const std::vector<const surrogate::Model*>& models,
                                 const std::vector<std::pair<std::string, double>>& fixed,
                                 const Threshold& threshold, const UncertaintyOptions& o) {
  std::vector<uq::FactorDistribution> dists;
  std::set<std::string> model_factors;
  for (const auto* m : models) {
    for (const auto& f : m->factors) model_factors.insert(f.name);
  }
  for (const auto& spec : o.dists) {
    auto d = uq::parse_factor_distribution(spec, "--dist");
    if (!model_factors.count(d.name)) {
      std::string known;
      for (const auto& n : model_factors) known += (known.empty() ? "" : ", ") + n;
      throw core::InputError("--dist names '" + d.name + "', which no model has", "--dist",
                             "use one of: " + known);
    }
    for (const auto& e : dists) {
      if (e.name == d.name) {
        throw core::InputError("two distributions for '" + d.name + "'", "--dist",
                               "give one per factor");
      }
    }
    dists.push_back(std::move(d));
  }
  // For every model, where each of its factors comes from: a distribution or a fixed value.
  struct Source {
    int dist = -1;
    double value = 0;
  };
  std::vector<std::vector<Source>> sources;
  for (const auto* m : models) {
    std::vector<Source> s;
    for (const auto& f : m->factors) {
      Source src;
      for (std::size_t i = 0; i < dists.size(); ++i) {
        if (dists[i].name == f.name) src.dist = static_cast<int>(i);
      }
      if (src.dist < 0) {
        bool found = false;
        for (const auto& [n, v] : fixed) {
          if (n == f.name) {
            src.value = v;
            found = true;
          }
        }
        if (!found) {
          throw core::InputError("factor '" + f.name + "' of model '" + m->response +
                                     "' has neither a value nor a distribution",
                                 "--dist / --at",
                                 "give it in --at or as --dist " + f.name + "=...");
        }
      }
      s.push_back(src);
    }
    sources.push_back(std::move(s));
  }
  auto actual_for = [&](std::size_t mi, const std::vector<double>& x) {
    std::vector<double> a;
    for (const auto& s : sources[mi]) a.push_back(s.dist >= 0 ? x[std::size_t(s.dist)] : s.value);
    return a;
  };
  // Per model: mean temperature, P(T < threshold | x) under the error model, outside flag.
  std::vector<std::string> names;
  for (const auto* m : models) {
    names.push_back(m->response);
    names.push_back(m->response + ":p_below");
    names.push_back(m->response + ":outside");
  }
  const double thr = threshold.celsius;
  auto mc_model = [&](const std::vector<double>& x) {
    std::vector<double> y;
    for (std::size_t mi = 0; mi < models.size(); ++mi) {
      const auto a = actual_for(mi, x);
      const auto p = models[mi]->predict(a, 0.95, surrogate::IntervalSides::two_sided);
      const double scale = std::sqrt(p.se_fit * p.se_fit + p.sigma * p.sigma);
      y.push_back(p.mean);
      y.push_back(scale > 0 && p.df > 0 ? uq::student_t_cdf((thr - p.mean) / scale, p.df)
                                        : (p.mean < thr ? 1.0 : 0.0));
      y.push_back(p.outside_region ? 1.0 : 0.0);
    }
    return y;
  };
  uq::MonteCarloOptions mco;
  mco.samples = o.samples;
  mco.seed = o.seed;
  const auto mc = uq::run_monte_carlo(dists, names, mc_model, mco);

  core::Json out;
  out["samples"] = o.samples;
  out["seed"] = o.seed;
  out["threshold_c"] = thr;
  core::Json dj = core::Json::array();
  for (const auto& d : dists) {
    core::Json e = d.dist.to_json();
    e["factor"] = d.name;
    dj.push_back(e);
  }
  out["distributions"] = dj;
  core::Json fj = core::Json::object();
  for (const auto& [n, v] : fixed) {
    if (model_factors.count(n)) fj[n] = v;
  }
  out["fixed"] = fj;
  out["note"] =
      "P(ice survives) with model error averages the surrogate's predictive probability over "
      "the factor draws and is conditional on that error model; without model error it is the "
      "fraction of draws whose mean response stays below the threshold";
  core::Json per = core::Json::array();
  for (std::size_t mi = 0; mi < models.size(); ++mi) {
    const std::size_t base = 3 * mi;
    const auto& s = mc.summaries[base];
    core::Json q = core::Json::object();
    for (std::size_t i = 0; i < s.quantiles.size(); ++i) {
      q["p" + std::to_string(static_cast<int>(std::lround(s.quantile_levels[i] * 100)))] =
          s.quantiles[i];
    }
    const auto below = mc.fraction_below(base, thr);
    const auto& pw = mc.summaries[base + 1];
    per.push_back({{"response", models[mi]->response},
                   {"temperature",
                    {{"mean", s.mean},
                     {"mean_se", s.mean_se},
                     {"sd", s.sd},
                     {"min", s.min},
                     {"max", s.max},
                     {"quantiles", q}}},
                   {"p_survive_with_model_error", pw.mean},
                   {"p_survive_with_model_error_se", pw.mean_se},
                   {"p_survive_mean_response", below.value},
                   {"p_survive_mean_response_se", below.se},
                   {"fraction_outside_region", mc.summaries[base + 2].mean}});
  }
  out["models"] = per;
  if (o.sobol_samples > 0) {
    uq::SobolOptions so;
    so.base_samples = o.sobol_samples;
    so.seed = o.seed + 1;
    so.error_method =
        o.bootstrap ? uq::SobolErrorMethod::kBootstrap : uq::SobolErrorMethod::kAsymptotic;
    std::vector<std::string> mean_names;
    for (const auto* m : models) mean_names.push_back(m->response);
    auto mean_model = [&](const std::vector<double>& x) {
      std::vector<double> y;
      for (std::size_t mi = 0; mi < models.size(); ++mi) {
        y.push_back(models[mi]->mean(actual_for(mi, x).data()));
      }
      return y;
    };
    core::Json sj = core::Json::array();
    for (const auto& r : uq::sobol_indices(dists, mean_names, mean_model, so)) {
      sj.push_back(r.to_json());
    }
    out["sobol"] = sj;
    out["sobol_note"] = "indices of the surrogate's mean response over the given distributions";
  }
  return out;
}

std::string format_uncertainty(const core::Json& r) {
  std::ostringstream s;
  s << "Monte Carlo: " << r["samples"].get<std::size_t>() << " draws over";
  for (const auto& d : r["distributions"]) {
    s << " " << d["factor"].get<std::string>() << "~" << d["kind"].get<std::string>();
  }
  s << "; threshold " << fmt(r["threshold_c"].get<double>()) << " °C\n";
  for (const auto& m : r["models"]) {
    const auto& t = m["temperature"];
    s << "  " << m["response"].get<std::string>() << ": mean " << fmt(t["mean"].get<double>())
      << " °C, sd " << fmt(t["sd"].get<double>()) << ", 5-95 % ["
      << fmt(t["quantiles"]["p5"].get<double>()) << ", " << fmt(t["quantiles"]["p95"].get<double>())
      << "]\n"
      << "    P(T < threshold) = P(ice survives at this temperature): "
      << fmt(m["p_survive_with_model_error"].get<double>())
      << " with model error (conditional on the surrogate's error model), "
      << fmt(m["p_survive_mean_response"].get<double>()) << " from the mean response alone";
    if (m["fraction_outside_region"].get<double>() > 0) {
      s << "; " << fmt(100 * m["fraction_outside_region"].get<double>())
        << " % of draws outside the design region";
    }
    s << "\n";
  }
  if (r.contains("sobol")) {
    for (const auto& so : r["sobol"]) {
      s << "  Sobol indices of " << so["output"].get<std::string>() << " ("
        << so["standard_error"].get<std::string>() << " SE):\n";
      for (const auto& i : so["indices"]) {
        s << "    " << i["name"].get<std::string>() << "  S1 "
          << fmt(i["first_order"].get<double>(), "%.3f") << " ± "
          << fmt(i["first_order_se"].get<double>(), "%.3f") << "   ST "
          << fmt(i["total"].get<double>(), "%.3f") << " ± "
          << fmt(i["total_se"].get<double>(), "%.3f") << "\n";
      }
    }
  }
  return s.str();
}

}  // namespace icedrill::apps
