// `icedrill predict`: predictions from a model file alone — mean, standard error, confidence
// and prediction intervals (two-sided or one-sided) and an outside-the-design-region flag, at
// points given on the command line or for every row of a CSV file; for one or more models,
// with the phase-change margin, exceedance probability, sublimation and Monte Carlo / Sobol
// propagation of factor distributions (phase_margin.h, docs/predict.md).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"
#include "icedrill/surrogate/model.h"
#include "phase_margin.h"

namespace icedrill::apps {
namespace {

using core::Json;
namespace sg = surrogate;

struct PredictArgs {
  std::string data, output, sides = "two-sided";
  std::vector<std::string> models, at;
  PredictExtension ext;  // threshold, margin, Monte Carlo (phase_margin.h)
  double level = 0.95;
  bool json = false;
};

Json num(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

std::string g(double v) {
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

Json prediction_json(const sg::Model& m, const std::vector<double>& x, const sg::Prediction& p) {
  Json at = Json::object();
  for (std::size_t j = 0; j < m.factors.size(); ++j) at[m.factors[j].name] = x[j];
  Json r = {{"at", at},
            {"mean", p.mean},
            {"se_fit", p.se_fit},
            {"sigma", p.sigma},
            {"df", p.df},
            {"ci", {num(p.ci_low), num(p.ci_high)}},
            {"pi", {num(p.pi_low), num(p.pi_high)}},
            {"outside_region", p.outside_region}};
  if (p.outside_region) r["outside_reason"] = p.outside_reason;
  return r;
}

void run_predict(const PredictArgs& a) {
  std::vector<sg::Model> ms;
  for (const auto& path : a.models) ms.push_back(sg::Model::load(path));
  const Threshold thr = a.ext.threshold();
  const auto sides = sg::parse_sides(a.sides, "--sides");
  if (!(a.level > 0 && a.level < 1)) {
    throw core::InputError("--level " + g(a.level) + " is outside (0, 1)", "command line",
                           "give e.g. 0.95");
  }
  if (a.at.empty() == a.data.empty()) {
    throw core::InputError("give either --at POINT or --data FILE", "command line",
                           "e.g. --at \"Kp=40,Cp=700,Kg=20,Cg=500\"");
  }
  if (!a.data.empty() && !a.ext.uncertainty.dists.empty()) {
    throw core::InputError("--dist works with --at, not --data", "command line",
                           "give the fixed factor values with --at");
  }
  Json blocks = Json::array();
  if (!a.data.empty()) {
    const core::CsvTable t = core::read_csv(a.data);
    core::CsvTable out;
    out.header = t.header;
    out.rows = t.rows;
    for (std::size_t mi = 0; mi < ms.size(); ++mi) {
      const sg::Model& m = ms[mi];
      const std::string pre = ms.size() > 1 ? m.response + ":" : "";
      std::vector<std::size_t> cols;
      for (const auto& f : m.factors) {
        auto c = t.find_column(f.name);
        if (!c) {
          throw core::InputError("column '" + f.name + "' (a factor of the model) is missing",
                                 a.data, "add a column per model factor");
        }
        cols.push_back(*c);
      }
      for (const char* h :
           {"mean", "se_fit", "ci_low", "ci_high", "pi_low", "pi_high", "outside_region"})
        out.header.push_back(pre + h);
      if (a.ext.csv_margin()) {
        for (const auto& h : margin_csv_columns()) out.header.push_back(pre + h);
      }
      Json list = Json::array();
      for (std::size_t r = 0; r < t.rows.size(); ++r) {
        std::vector<double> x;
        for (auto c : cols) x.push_back(t.number(r, c));
        const auto p = m.predict(x, a.level, sides);
        auto& row = out.rows[r];
        for (double v : {p.mean, p.se_fit, p.ci_low, p.ci_high, p.pi_low, p.pi_high})
          row.push_back(g(v));
        row.push_back(p.outside_region ? "1" : "0");
        const auto mr = margin_from_prediction(m.response, p, thr);
        if (a.ext.csv_margin()) {
          for (const auto& cell : margin_csv_cells(mr)) row.push_back(cell);
        }
        if (a.json) list.push_back(prediction_json(m, x, p));
        if (a.json) list.back().update(mr.margin_json());
      }
      blocks.push_back({{"model", a.models[mi]}, {"response", m.response}, {"predictions", list}});
    }
    if (!a.output.empty() || !a.json) write_output(a.output, core::to_csv(out));
    if (a.json) print_json(predict_output_json(blocks, a.level, sg::sides_name(sides), thr, {}));
    return;
  }
  std::ostringstream o;
  o << "threshold " << g(thr.celsius) << " °C (" << thr.origin << ")\n";
  for (std::size_t mi = 0; mi < ms.size(); ++mi) {
    const sg::Model& m = ms[mi];
    Json list = Json::array();
    for (const auto& text : a.at) {
      const auto x = m.parse_point(text, "--at \"" + text + "\"");
      const auto p = m.predict(x, a.level, sides);
      const auto mr = margin_from_prediction(m.response, p, thr);
      list.push_back(prediction_json(m, x, p));
      list.back().update(mr.margin_json());
      o << m.response << " at " << text << ": " << g(p.mean) << " (se " << g(p.se_fit) << ", sigma "
        << g(p.sigma) << ", df " << g(p.df) << ")\n  " << g(100 * a.level) << " % "
        << sg::sides_name(sides) << " CI [" << g(p.ci_low) << ", " << g(p.ci_high) << "], PI ["
        << g(p.pi_low) << ", " << g(p.pi_high) << "]\n";
      if (p.outside_region) o << "  outside the design region: " << p.outside_reason << "\n";
      o << mr.text();
    }
    blocks.push_back({{"model", a.models[mi]}, {"response", m.response}, {"predictions", list}});
  }
  Json mc;
  if (!a.ext.uncertainty.dists.empty()) {
    std::vector<const sg::Model*> ptrs;
    for (const auto& m : ms) ptrs.push_back(&m);
    mc = propagate_uncertainty(ptrs, parse_named_values(a.at.front(), "--at"), thr,
                               a.ext.uncertainty);
    o << format_uncertainty(mc);
  }
  if (a.json) {
    print_json(predict_output_json(blocks, a.level, sg::sides_name(sides), thr, mc));
  } else {
    std::cout << o.str();
  }
}

void setup_predict_command(CLI::App& root) {
  auto a = std::make_shared<PredictArgs>();
  CLI::App* c = root.add_subcommand("predict",
                                    "Predict from a model file: mean, CI, PI, outside-region flag");
  c->add_option("--model", a->models,
                "model file written by 'icedrill fit -o' (repeat for several, e.g. bit and sample)")
      ->required();
  c->add_option("--at", a->at, "point as \"NAME=VALUE,...\" in actual units (repeatable)");
  c->add_option("--data", a->data, "CSV with one column per model factor: predict every row");
  c->add_option("-o,--output", a->output, "CSV output for --data (default stdout)");
  c->add_option("--level", a->level, "confidence level")->capture_default_str();
  c->add_option("--sides", a->sides, "two-sided|upper|lower (one-sided bounds)")
      ->capture_default_str();
  c->add_flag("--json", a->json, "print one JSON object");
  a->ext.add_options(*c);
  set_examples(*c,
               "  icedrill predict --model m.json --at \"Kp=40,Cp=700,Kg=20,Cg=500\"\n"
               "  icedrill predict --model m.json --at \"Kp=40,Cp=700,Kg=20,Cg=500\" "
               "--sides upper --level 0.99 --json\n"
               "  icedrill predict --model m.json --data points.csv -o predicted.csv\n"
               "  icedrill predict --model bit.json --model sample.json --at "
               "\"Kp=50.5,Cp=600,Kg=27.5,Cg=600\" --ice-loss 1% --exposure 1h\n"
               "  icedrill predict --model sample.json --at \"Kp=50.5,Cp=600,Kg=27.5,Cg=600\" "
               "--dist \"Kp=uniform(25,75)\" --dist \"Cp=normal(600,50)\"\n");
  c->callback([a] { run_predict(*a); });
}

}  // namespace

ICEDRILL_COMMAND(predict, 50, setup_predict_command);

}  // namespace icedrill::apps
