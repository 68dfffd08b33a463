// `icedrill plot`: figures from a model file (PNG or SVG through gnuplot, with the data
// behind each figure written as CSV beside it): one-factor effects with confidence bands,
// perturbation, two-factor contour and 3-D surface, predicted vs actual, residuals vs run.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/error.h"
#include "icedrill/core/plot.h"
#include "icedrill/surrogate/model.h"

namespace icedrill::apps {
namespace {

using core::Json;
namespace sg = surrogate;
namespace fs = std::filesystem;

struct PlotArgs {
  std::string kind, model, output, factor, x, y, at;
  double level = 0.95;
  int points = 101;
  bool json = false;
};

std::size_t factor_index(const sg::Model& m, const std::string& name, const std::string& opt) {
  for (std::size_t j = 0; j < m.factors.size(); ++j)
    if (m.factors[j].name == name) return j;
  std::string list;
  for (const auto& f : m.factors) list += (list.empty() ? "" : ", ") + f.name;
  throw core::InputError("unknown factor '" + name + "'", opt, "the model's factors are: " + list);
}

std::string axis_label(const sg::FactorCoding& f) {
  return f.unit.empty() ? f.name : f.name + " (" + f.unit + ")";
}

// Coded range of a factor over the design region (−1..1 when the model has no region).
std::pair<double, double> coded_range(const sg::Model& m, std::size_t j) {
  if (j < m.region.coded_min.size()) return {m.region.coded_min[j], m.region.coded_max[j]};
  return {-1.0, 1.0};
}

core::Figure effects(const sg::Model& m, std::size_t j, const std::vector<double>& ref,
                     const PlotArgs& a) {
  core::Figure f;
  f.title = "Effect of " + m.factors[j].name + " on " + m.response + " (" +
            std::to_string(static_cast<int>(std::lround(a.level * 100))) + " % CI)";
  f.xlabel = axis_label(m.factors[j]);
  f.ylabel = m.response;
  f.columns = {m.factors[j].name, "mean", "ci_low", "ci_high"};
  const auto [lo, hi] = coded_range(m, j);
  for (int i = 0; i < a.points; ++i) {
    auto x = ref;
    x[j] = m.factors[j].to_actual(lo + (hi - lo) * i / (a.points - 1));
    const auto p = m.predict(x, a.level);
    f.rows.push_back({x[j], p.mean, p.ci_low, p.ci_high});
  }
  f.series = {{"mean", 0, 1, "lines"}, {"CI low", 0, 2, "dashed"}, {"CI high", 0, 3, "dashed"}};
  return f;
}

core::Figure perturbation(const sg::Model& m, const std::vector<double>& ref, const PlotArgs& a) {
  core::Figure f;
  f.title = "Perturbation of " + m.response;
  f.xlabel = "deviation from the reference point (coded units)";
  f.ylabel = m.response;
  f.columns = {"deviation"};
  for (std::size_t j = 0; j < m.factors.size(); ++j) {
    f.columns.push_back(m.factors[j].name);
    f.series.push_back({m.factors[j].name, 0, j + 1, "lines"});
  }
  double lo = 0, hi = 0;
  for (std::size_t j = 0; j < m.factors.size(); ++j) {
    lo = std::min(lo, coded_range(m, j).first);
    hi = std::max(hi, coded_range(m, j).second);
  }
  for (int i = 0; i < a.points; ++i) {
    const double d = lo + (hi - lo) * i / (a.points - 1);
    std::vector<double> row{d};
    for (std::size_t j = 0; j < m.factors.size(); ++j) {
      auto x = ref;
      x[j] = m.factors[j].to_actual(m.factors[j].to_coded(ref[j]) + d);
      row.push_back(m.mean(x.data()));
    }
    f.rows.push_back(row);
  }
  return f;
}

core::Figure grid(const sg::Model& m, const std::vector<double>& ref, const PlotArgs& a,
                  core::Figure::Kind kind) {
  if (a.x.empty() || a.y.empty()) {
    throw core::InputError("contour and surface plots need --x and --y", "command line",
                           "e.g. --x Kp --y Cp");
  }
  const std::size_t ix = factor_index(m, a.x, "--x"), iy = factor_index(m, a.y, "--y");
  if (ix == iy) throw core::InputError("--x and --y name the same factor", "command line", "");
  core::Figure f;
  f.kind = kind;
  f.title = m.response + " over " + a.x + " and " + a.y;
  f.xlabel = axis_label(m.factors[ix]);
  f.ylabel = axis_label(m.factors[iy]);
  f.zlabel = m.response;
  f.columns = {a.x, a.y, m.response};
  const int n = std::max(11, std::min(a.points, 61));
  f.grid_nx = f.grid_ny = static_cast<std::size_t>(n);
  const auto [xl, xh] = coded_range(m, ix);
  const auto [yl, yh] = coded_range(m, iy);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      auto x = ref;
      x[ix] = m.factors[ix].to_actual(xl + (xh - xl) * c / (n - 1));
      x[iy] = m.factors[iy].to_actual(yl + (yh - yl) * r / (n - 1));
      f.rows.push_back({x[ix], x[iy], m.mean(x.data())});
    }
  }
  return f;
}

core::Figure from_runs(const sg::Model& m, bool residuals) {
  if (m.runs.empty()) {
    throw core::InputError("the model file has no per-run data", "--model",
                           "refit with this version of 'icedrill fit -o'");
  }
  core::Figure f;
  if (residuals) {
    f.title = "Externally studentised residuals of " + m.response + " vs run";
    f.xlabel = "run";
    f.ylabel = "externally studentised residual";
    f.columns = {"run", "student_external", "zero"};
    f.series = {{"residual", 0, 1, "linespoints"}, {"", 0, 2, "lines"}};
  } else {
    f.title = m.response + ": predicted vs actual";
    f.xlabel = "actual";
    f.ylabel = "predicted";
    f.columns = {"run", "actual", "predicted"};
    f.series = {{"runs", 1, 2, "points"}, {"predicted = actual", 1, 1, "lines"}};
  }
  for (std::size_t i = 0; i < m.runs.size(); ++i) {
    const auto& r = m.runs[i];
    // Run labels may be text; the figure uses the row number when they are not numbers.
    double run = static_cast<double>(i + 1);
    if (r["run"].is_string()) {
      try {
        run = std::stod(r["run"].get<std::string>());
      } catch (const std::exception&) {
      }
    }
    if (residuals) {
      const double t =
          r["student_external"].is_number() ? r["student_external"].get<double>() : std::nan("");
      f.rows.push_back({run, t, 0.0});
    } else {
      f.rows.push_back({run, r["actual"].get<double>(), r["fitted"].get<double>()});
    }
  }
  return f;
}

void run_plot(const PlotArgs& a) {
  const sg::Model m = sg::Model::load(a.model);
  if (a.points < 2 || a.points > 10000) {
    throw core::InputError("--points " + std::to_string(a.points) + " is outside 2..10000",
                           "command line", "");
  }
  std::vector<double> ref;
  for (const auto& f : m.factors) ref.push_back(f.center);
  if (!a.at.empty()) ref = m.parse_point(a.at, "--at");
  const fs::path out(a.output);
  std::vector<std::pair<core::Figure, fs::path>> figs;
  if (a.kind == "effects") {
    if (!a.factor.empty()) {
      figs.push_back({effects(m, factor_index(m, a.factor, "--factor"), ref, a), out});
    } else {
      for (std::size_t j = 0; j < m.factors.size(); ++j) {
        fs::path p = out;
        p.replace_filename(out.stem().string() + "-" + m.factors[j].name +
                           out.extension().string());
        figs.push_back({effects(m, j, ref, a), p});
      }
    }
  } else if (a.kind == "perturbation") {
    figs.push_back({perturbation(m, ref, a), out});
  } else if (a.kind == "contour") {
    figs.push_back({grid(m, ref, a, core::Figure::Kind::contour), out});
  } else if (a.kind == "surface") {
    figs.push_back({grid(m, ref, a, core::Figure::Kind::surface), out});
  } else if (a.kind == "pred-vs-actual") {
    figs.push_back({from_runs(m, false), out});
  } else if (a.kind == "residuals") {
    figs.push_back({from_runs(m, true), out});
  } else {
    throw core::InputError("unknown plot kind '" + a.kind + "'", "command line",
                           "use effects, perturbation, contour, surface, pred-vs-actual or "
                           "residuals");
  }
  Json list = Json::array();
  for (const auto& [fig, path] : figs) {
    const auto files = core::write_figure(fig, path);
    list.push_back({{"image", files.image.string()}, {"csv", files.csv.string()}});
    if (!a.json)
      std::cout << "wrote " << files.image.string() << " (data " << files.csv.string() << ")\n";
  }
  if (a.json) print_json({{"kind", a.kind}, {"figures", list}});
}

void setup_plot_command(CLI::App& root) {
  auto a = std::make_shared<PlotArgs>();
  CLI::App* c = root.add_subcommand(
      "plot", "Figures (PNG/SVG through gnuplot, data as CSV beside them) from a model file");
  c->add_option("kind", a->kind,
                "effects | perturbation | contour | surface | pred-vs-actual | residuals")
      ->required();
  c->add_option("--model", a->model, "model file from 'icedrill fit -o'")->required();
  c->add_option("-o,--output", a->output, "image path ending .png or .svg")->required();
  c->add_option("--factor", a->factor, "effects: one factor (default: one figure per factor)");
  c->add_option("--x", a->x, "contour/surface: factor on the x axis");
  c->add_option("--y", a->y, "contour/surface: factor on the y axis");
  c->add_option("--at", a->at, "reference point for the other factors (default: centre)");
  c->add_option("--level", a->level, "confidence level of the effect bands")->capture_default_str();
  c->add_option("--points", a->points, "points along each axis")->capture_default_str();
  c->add_flag("--json", a->json, "print the written files as JSON");
  set_examples(*c,
               "  icedrill plot effects --model sample.json -o fig9.png    # fig9-Kp.png, ...\n"
               "  icedrill plot contour --model sample.json --x Kp --y Cp -o kp-cp.svg\n"
               "  icedrill plot surface --model bit.json --x Kp --y Kg -o bit-kp-kg.png\n"
               "  icedrill plot residuals --model bit.json -o bit-residuals.png\n"
               "A missing gnuplot is reported in one line; the figure's CSV is still written.\n");
  c->callback([a] { run_plot(*a); });
}

}  // namespace

ICEDRILL_COMMAND(plot, 90, setup_plot_command);

}  // namespace icedrill::apps
