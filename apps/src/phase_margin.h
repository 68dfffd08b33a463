// The phase-change margin shared by `icedrill predict` and `icedrill select`: the threshold
// (−70 °C by default, given, or derived from an acceptable ice loss by Hertz–Knudsen), the
// margin = threshold − upper prediction bound, the exceedance probability under the model's
// error model, sublimation at the predicted temperature, and Monte Carlo / Sobol propagation
// of factor distributions through one or more response-surface models.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/heat/ice_loss.h"
#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/uq/exceedance.h"

namespace icedrill::apps {

inline constexpr double kDefaultThresholdC = -70.0;  // the seed paper's sublimation onset

// Command-line options for the threshold and the margin's bound.
struct MarginOptions {
  std::optional<double> threshold_c;  // --threshold-c
  std::string ice_loss;               // --ice-loss "1%" (or a fraction "0.01")
  std::string exposure;               // --exposure "1h", "30min", "80s", "3600"
  double grain_radius_mm = 1.0;
  double grain_density = 3000.0;
  double ice_wt_pct = 5.0;
  double level = 0.95;
  std::string bound = "two-sided";  // or "one-sided"
};
void add_margin_options(CLI::App& cmd, MarginOptions& o, bool add_level = true,
                        bool add_bound = true);

// The threshold in °C and how it was obtained.
struct Threshold {
  double celsius = kDefaultThresholdC;
  std::string origin;                   // human sentence
  std::optional<double> loss_fraction;  // when derived from an ice loss
  double exposure_s = 3600.0;           // exposure for the reported loss (1 h unless given)
  engine::ice::IceGrain grain;
  core::Json to_json() const;
};
Threshold resolve_threshold(const MarginOptions& o);

// "1%" → 0.01, "0.5 %" → 0.005, "0.01" → 0.01.
double parse_fraction(const std::string& text, const std::string& where);
// "1h", "30min", "80s", "2.5 h", "3600" (seconds) → seconds.
double parse_duration(const std::string& text, const std::string& where);

// The margin of one model's prediction. The upper bound is the surrogate's own prediction
// bound (two-sided: the PI's upper end; one-sided "upper": the one-sided bound at the level),
// so the margin printed beside a PI is exactly threshold minus that PI's upper end. A
// prediction with sides "lower" has no upper bound: then `has_margin` is false.
struct MarginReport {
  std::string response;
  surrogate::Prediction prediction;
  bool has_margin = true;
  bool has_error_model = true;  // false for a model with zero residual error (df 0)
  surrogate::uq::PhaseMargin margin;
  double flux_at_mean = 0, loss_at_mean = 0;    // kg/(m²·s), fraction over the exposure
  double flux_at_bound = 0, loss_at_bound = 0;  // the same at the upper bound
  core::Json to_json() const;                   // prediction, margin and sublimation
  core::Json margin_json() const;               // margin and sublimation only
  std::string text() const;                     // two lines for the human report
  double exposure_s = 3600.0;                   // exposure of the reported losses
};
MarginReport margin_from_prediction(const std::string& response,
                                    const surrogate::Prediction& prediction,
                                    const Threshold& threshold);
MarginReport margin_report(const surrogate::Model& model, const std::vector<double>& actual,
                           const Threshold& threshold, double level, surrogate::uq::BoundSide side);
// Extra CSV columns for batch prediction, and their cells for one prediction.
std::vector<std::string> margin_csv_columns();
std::vector<std::string> margin_csv_cells(const MarginReport& r);

// What `icedrill predict` adds: the threshold options (its own --level and --sides set the
// bound) and the Monte Carlo options.
// Monte Carlo propagation and Sobol indices through models that share factor names.
struct UncertaintyOptions {
  std::vector<std::string> dists;  // "Kp=uniform(25,75)"
  std::size_t samples = 20000;
  std::size_t sobol_samples = 4096;  // 0: no Sobol indices
  std::uint64_t seed = 20260;
  bool bootstrap = false;
};
void add_uncertainty_options(CLI::App& cmd, UncertaintyOptions& o);

// Factors without a distribution take their value from `fixed` (name → actual value);
// InputError if a model factor has neither, or a distribution names no model factor.
core::Json propagate_uncertainty(const std::vector<const surrogate::Model*>& models,
                                 const std::vector<std::pair<std::string, double>>& fixed,
                                 const Threshold& threshold, const UncertaintyOptions& o);
// A few lines of human-readable summary of propagate_uncertainty's result.
std::string format_uncertainty(const core::Json& result);

// "Kp=40,Cp=700" → {{"Kp", 40}, {"Cp", 700}} (no model needed).
std::vector<std::pair<std::string, double>> parse_named_values(const std::string& text,
                                                               const std::string& where);

// predict's JSON: one model → its block {model, response, predictions}; several →
// {"models": [blocks]}; both with level, sides, threshold and, when not null, "uncertainty".
core::Json predict_output_json(const core::Json& blocks, double level, const std::string& sides,
                               const Threshold& threshold, const core::Json& uncertainty);

// Everything `icedrill predict` adds, in one struct: its own --level and --sides set the
// bound, so only the threshold and Monte Carlo options are added here.
struct PredictExtension {
  MarginOptions margin;
  UncertaintyOptions uncertainty;
  bool margin_flag = false;  // --margin
  void add_options(CLI::App& cmd);
  Threshold threshold() const { return resolve_threshold(margin); }
  // Batch CSV keeps docs/surrogate.md's columns unless a threshold is asked for (--threshold-c,
  // --ice-loss or --margin); then the margin columns follow.
  bool csv_margin() const {
    return margin_flag || margin.threshold_c.has_value() || !margin.ice_loss.empty();
  }
};

}  // namespace icedrill::apps
