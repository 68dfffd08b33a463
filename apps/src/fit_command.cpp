// `icedrill fit`: fit a response surface to a table of runs, with ANOVA, reduction, fit
// statistics, coefficients in coded and actual units, per-run diagnostics and run checks;
// optionally write the model file that `icedrill predict` and `icedrill plot` read.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/doe/factors.h"
#include "icedrill/surrogate/dataset.h"
#include "icedrill/surrogate/fit_summary.h"
#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/reduction.h"
#include "icedrill/surrogate/run_checks.h"

namespace icedrill::apps {
namespace {

using core::Json;
namespace sg = surrogate;

struct FitArgs {
  std::string data, response, factors_file, factors_columns, ignore, model = "quadratic";
  std::string reduce = "none", criterion = "p", force, output, sides;
  double alpha_out = 0.10, alpha_in = 0.10, level = 0.95, flag_alpha = 0.01;
  double outlier_t = sg::kNaN;
  int anova_type = 3;
  bool hierarchy = false, json = false, deterministic = false, summary = false;
  bool plain_run_checks = false;
};

Json num(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char b[32];
  std::snprintf(b, sizeof b, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return b;
}

// The surrogate library has its own plain coding struct (it knows nothing of doe).
std::vector<sg::FactorCoding> read_coding(const std::string& path) {
  std::vector<sg::FactorCoding> out;
  for (const auto& f : doe::read_factors(path))
    out.push_back({f.name, f.unit, f.center(), f.half_range()});
  return out;
}

std::string g(double v, int digits = 6) {
  if (!std::isfinite(v)) return "-";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string pfmt(double p) {
  if (!std::isfinite(p)) return "-";
  if (p < 0.0001) return "< 0.0001";
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", p);
  return b;
}

void run_fit(const FitArgs& a) {
  sg::DataSelection sel;
  sel.response = a.response;
  if (!a.factors_columns.empty()) sel.factor_columns = core::split(a.factors_columns, ',');
  if (!a.ignore.empty()) sel.ignore = core::split(a.ignore, ',');
  if (!a.factors_file.empty()) {
    sel.coding = read_coding(a.factors_file);
    if (sel.factor_columns.empty())
      for (const auto& c : sel.coding) sel.factor_columns.push_back(c.name);
  }
  if (a.anova_type != 1 && a.anova_type != 3) {
    throw core::InputError("--anova-type " + std::to_string(a.anova_type) + " is not supported",
                           "command line", "use 1 (sequential) or 3 (partial)");
  }
  if (!(a.level > 0 && a.level < 1)) {
    throw core::InputError("--level " + g(a.level) + " is outside (0, 1)", "command line",
                           "give e.g. 0.95");
  }
  const core::CsvTable table = sg::read_table(a.data);
  const sg::LoadedData ld = sg::select_data(table, sel);
  const auto names = ld.data.factor_names();
  const auto full = sg::parse_model(a.model, names, "--model '" + a.model + "'");
  sg::ReductionOptions ro;
  ro.method = sg::parse_reduction_method(a.reduce, "--reduce");
  ro.criterion = sg::parse_reduction_criterion(a.criterion, "--criterion");
  ro.alpha_out = a.alpha_out;
  ro.alpha_in = a.alpha_in;
  ro.hierarchy = a.hierarchy;
  if (!a.force.empty())
    for (const auto& t : core::split(a.force, ','))
      ro.forced.push_back(sg::parse_term(t, names, "--force"));
  // The full model must be estimable before any reduction (names aliased terms otherwise).
  (void)sg::ResponseSurfaceFit(ld.data, full);
  const auto red = sg::reduce_model(ld.data, full, ro);
  const sg::ResponseSurfaceFit fit(ld.data, red.terms);
  const auto type = a.anova_type == 1 ? sg::AnovaType::sequential : sg::AnovaType::partial;
  const auto anova = fit.anova(type);
  const auto stats = fit.statistics();
  const auto coefs = fit.coefficients(a.level);
  const auto actual = fit.actual_coefficients();
  const auto diag = fit.diagnostics();
  sg::RunCheckOptions co;
  co.alpha = a.flag_alpha;
  co.outlier_t = a.outlier_t;
  co.deterministic = a.deterministic;
  co.smooth_misfit_check = !a.plain_run_checks;
  std::vector<sg::RunFlag> notes;
  const auto flags = sg::check_runs(fit, co, ld.other_responses, ld.other_response_names, &notes);
  const auto lof = fit.lack_of_fit();

  sg::Model model = fit.model();
  model.provenance = {{"data_file", a.data},
                      {"data_hash", fnv1a64(core::read_text_file(a.data))},
                      {"icedrill_version", ICEDRILL_VERSION},
                      {"model", a.model},
                      {"reduce", a.reduce},
                      {"criterion", a.criterion},
                      {"alpha_out", a.alpha_out},
                      {"alpha_in", a.alpha_in},
                      {"hierarchy", a.hierarchy},
                      {"coding", a.factors_file.empty() ? "midpoint and half-range of the data"
                                                        : "factors file " + a.factors_file}};
  if (!a.output.empty()) write_output(a.output, model.to_json().dump(2) + "\n");

  if (a.json) {
    Json j;
    j["response"] = a.response;
    j["factors"] = Json::array();
    for (const auto& f : ld.data.factors)
      j["factors"].push_back(
          {{"name", f.name}, {"unit", f.unit}, {"center", f.center}, {"half_range", f.half_range}});
    j["factor_rule"] = ld.factor_rule.empty() ? "" : ld.factor_rule[0];
    j["anova_type"] = a.anova_type;
    j["anova"] = Json::array();
    for (const auto& r : anova) {
      Json row = {{"source", r.source}, {"ss", num(r.ss)}, {"df", r.df},
                  {"ms", num(r.ms)},    {"f", num(r.f)},   {"p", num(r.p)}};
      if (!r.note.empty()) row["note"] = r.note;
      j["anova"].push_back(row);
    }
    j["lack_of_fit"] = {{"applicable", lof.applicable},
                        {"reason", lof.reason},
                        {"f", num(lof.f)},
                        {"p", num(lof.p)}};
    j["fit"] = {{"r2", num(stats.r2)},
                {"adj_r2", num(stats.adj_r2)},
                {"r2_plain", num(stats.r2_plain)},
                {"adj_r2_plain", num(stats.adj_r2_plain)},
                {"pred_r2", num(stats.pred_r2)},
                {"press", num(stats.press)},
                {"adeq_precision", num(stats.adeq_precision)},
                {"std_dev", num(stats.std_dev)},
                {"mean", num(stats.mean)},
                {"cv_percent", num(stats.cv_percent)},
                {"neg2_log_lik", num(stats.neg2_log_lik)},
                {"aicc", num(stats.aicc)},
                {"bic", num(stats.bic)},
                {"n", stats.n},
                {"p", stats.p},
                {"df_resid", stats.df_resid}};
    j["terms"] = fit.term_names();
    Json coded = Json::object(), act = Json::object(), table_rows = Json::array();
    for (const auto& c : coefs) {
      coded[c.term] = c.estimate;
      table_rows.push_back({{"term", c.term},
                            {"estimate", c.estimate},
                            {"se", num(c.se)},
                            {"ci_low", num(c.ci_low)},
                            {"ci_high", num(c.ci_high)},
                            {"t", num(c.t)},
                            {"p", num(c.p)},
                            {"vif", num(c.vif)}});
    }
    for (const auto& [t, v] : actual) act[t] = v;
    j["coefficients"] = {
        {"coded", coded}, {"actual", act}, {"table", table_rows}, {"level", a.level}};
    j["diagnostics"] = Json::array();
    for (const auto& d : diag) {
      j["diagnostics"].push_back({{"run", d.run},
                                  {"actual", d.actual},
                                  {"fitted", d.fitted},
                                  {"residual", d.residual},
                                  {"leverage", d.leverage},
                                  {"student_internal", num(d.student_internal)},
                                  {"student_external", num(d.student_external)},
                                  {"cooks_d", num(d.cooks_d)},
                                  {"dffits", num(d.dffits)}});
    }
    auto rows = [](const std::vector<sg::RunFlag>& v) {
      Json r = Json::array();
      for (const auto& f : v)
        r.push_back({{"run", f.run}, {"kind", f.kind}, {"message", f.message}});
      return r;
    };
    j["flags"] = rows(flags);
    j["notes"] = rows(notes);
    j["reduction"] = Json::array();
    for (const auto& s : red.steps)
      j["reduction"].push_back({{"action", s.action}, {"term", s.term}, {"value", num(s.value)}});
    if (a.summary) {
      const auto fs = sg::summarize_orders(ld.data);
      Json orders = Json::array();
      for (const auto& o : fs.orders) {
        orders.push_back({{"order", o.order},
                          {"estimable", o.estimable},
                          {"why_not", o.why_not},
                          {"terms", o.terms},
                          {"seq_ss", num(o.seq_ss)},
                          {"seq_df", num(o.seq_df)},
                          {"seq_f", num(o.seq_f)},
                          {"seq_p", num(o.seq_p)},
                          {"lack_of_fit_p", num(o.lack_of_fit.p)},
                          {"std_dev", num(o.stats.std_dev)},
                          {"r2", num(o.stats.r2)},
                          {"adj_r2", num(o.stats.adj_r2)},
                          {"pred_r2", num(o.stats.pred_r2)},
                          {"press", num(o.stats.press)}});
      }
      j["fit_summary"] = {{"orders", orders}, {"suggested", fs.suggested}, {"reason", fs.reason}};
    }
    if (!a.output.empty()) j["model_file"] = a.output;
    print_json(j);
    return;
  }

  std::ostringstream o;
  o << "Response " << a.response << " from " << a.data << ": " << stats.n << " runs, " << stats.p
    << " terms (" << (ld.factor_rule.empty() ? "" : ld.factor_rule[0]) << ")\n";
  if (!red.steps.empty()) {
    o << "\nReduction (" << a.reduce << ", " << a.criterion << "):\n";
    for (const auto& s : red.steps)
      o << "  " << s.action << " " << s.term << "  (" << g(s.value, 4) << ")\n";
  }
  char line[256];
  o << "\nANOVA (Type " << (a.anova_type == 1 ? "I, sequential" : "III, partial") << ")\n";
  std::snprintf(line, sizeof line, "  %-14s %14s %4s %14s %10s %10s\n", "Source", "SS", "df", "MS",
                "F", "p");
  o << line;
  for (const auto& r : anova) {
    std::snprintf(line, sizeof line, "  %-14s %14s %4g %14s %10s %10s\n", r.source.c_str(),
                  g(r.ss).c_str(), r.df, g(r.ms).c_str(), g(r.f, 4).c_str(), pfmt(r.p).c_str());
    o << line;
    if (!r.note.empty()) o << "    (" << r.note << ")\n";
  }
  o << "\nStd. dev. " << g(stats.std_dev) << "   Mean " << g(stats.mean) << "   C.V. % "
    << g(stats.cv_percent, 4) << "\nR² " << g(stats.r2, 4) << "   Adj R² " << g(stats.adj_r2, 4)
    << "   Pred R² " << g(stats.pred_r2, 4) << "   PRESS " << g(stats.press) << "   Adeq precision "
    << g(stats.adeq_precision, 4) << "\n-2 log L " << g(stats.neg2_log_lik) << "   AICc "
    << g(stats.aicc) << "   BIC " << g(stats.bic) << "\n";
  o << "\nCoefficients (coded units, " << g(a.level * 100, 3) << " % CI)\n";
  std::snprintf(line, sizeof line, "  %-14s %12s %12s %12s %12s %10s %8s\n", "Term", "Estimate",
                "SE", "CI low", "CI high", "p", "VIF");
  o << line;
  for (const auto& c : coefs) {
    std::snprintf(line, sizeof line, "  %-14s %12s %12s %12s %12s %10s %8s\n", c.term.c_str(),
                  g(c.estimate).c_str(), g(c.se, 4).c_str(), g(c.ci_low).c_str(),
                  g(c.ci_high).c_str(), pfmt(c.p).c_str(), g(c.vif, 4).c_str());
    o << line;
  }
  o << "\nFinal equation in actual units:\n  " << a.response << " =";
  bool first = true;
  for (const auto& [t, v] : actual) {
    std::snprintf(line, sizeof line, " %s %.6g", (v < 0 ? "-" : (first ? "+" : "+")), std::abs(v));
    o << (first ? "" : "\n     ") << line << (t == "Intercept" ? "" : " * " + t);
    first = false;
  }
  o << "\n\nRun checks: ";
  if (flags.empty())
    o << "none flagged\n";
  else
    o << flags.size() << " flag(s)\n";
  auto list = [&](const std::vector<sg::RunFlag>& v) {
    for (const auto& f : v) o << "  run " << f.run << " [" << f.kind << "] " << f.message << "\n";
  };
  list(flags);
  if (!notes.empty()) o << "Run notes (not flags): " << notes.size() << "\n";
  list(notes);
  if (a.summary) {
    const auto fs = sg::summarize_orders(ld.data);
    o << "\nFit summary (sequential model sums of squares):\n";
    for (const auto& s : fs.orders) {
      o << "  " << s.order << ": " << (s.estimable ? "" : "not estimable (" + s.why_not + ") ")
        << "seq p " << pfmt(s.seq_p) << ", lack-of-fit p " << pfmt(s.lack_of_fit.p) << ", adj R² "
        << g(s.stats.adj_r2, 4) << ", pred R² " << g(s.stats.pred_r2, 4) << "\n";
    }
    o << "  suggested: " << fs.suggested << " (" << fs.reason << ")\n";
  }
  if (!a.output.empty()) o << "\nModel written to " << a.output << "\n";
  std::cout << o.str();
}

void setup_fit_command(CLI::App& root) {
  auto a = std::make_shared<FitArgs>();
  CLI::App* c = root.add_subcommand(
      "fit", "fit a response surface (ANOVA, reduction, diagnostics); write model.json");
  c->add_option("--data", a->data, "CSV (or JSON rows) with factor and response columns")
      ->required();
  c->add_option("--response", a->response, "response column to fit")->required();
  c->add_option("--factors", a->factors_file, "factors file (names and coding, docs/factors.md)");
  c->add_option("--factors-columns", a->factors_columns,
                "factor columns, comma separated (default: see docs/surrogate.md)");
  c->add_option("--ignore", a->ignore, "columns never used as factors, comma separated");
  c->add_option("--model", a->model,
                "mean|linear|2fi|quadratic|cubic[+curvature] or a formula 'A + B + A:B + A^2'")
      ->capture_default_str();
  c->add_option("--reduce", a->reduce, "none|backward|forward|stepwise")->capture_default_str();
  c->add_option("--criterion", a->criterion, "p|aicc|bic")->capture_default_str();
  c->add_option("--alpha-out", a->alpha_out, "p above which a term leaves")->capture_default_str();
  c->add_option("--alpha-in", a->alpha_in, "p below which a term enters")->capture_default_str();
  c->add_flag("--hierarchy", a->hierarchy, "keep the model hierarchical during reduction");
  c->add_option("--force", a->force, "terms never removed, comma separated");
  c->add_option("--anova-type", a->anova_type, "1 (sequential) or 3 (partial)")
      ->capture_default_str();
  c->add_option("--level", a->level, "confidence level of the coefficient intervals")
      ->capture_default_str();
  c->add_flag("--deterministic", a->deterministic,
              "the data comes from a deterministic simulator: replicates must agree exactly");
  c->add_flag("--plain-run-checks", a->plain_run_checks,
              "with exactly agreeing replicates, flag outliers and swaps without first trying "
              "the smooth terms (cubes, fourth powers) that would explain them as curvature "
              "(docs/surrogate.md)");
  c->add_option("--flag-alpha", a->flag_alpha, "family-wise alpha of the run checks")
      ->capture_default_str();
  c->add_option("--outlier-t", a->outlier_t,
                "|studentised residual| limit (default: Bonferroni limit at --flag-alpha)");
  c->add_flag("--summary", a->summary, "add the fit summary over model orders");
  c->add_option("-o,--output", a->output, "write the model file (docs/model.md)");
  c->add_flag("--json", a->json, "print one JSON object (schema in docs/surrogate.md)");
  set_examples(*c,
               "  icedrill fit --data examples/paper/table4-as-published.csv --response bit \\\n"
               "      --factors-columns Kp,Cp,Kg,Cg\n"
               "  icedrill fit --data results.csv --response sample --factors factors.json \\\n"
               "      --reduce backward --alpha-out 0.1 -o sample-model.json\n"
               "  icedrill fit --data d.csv --response y --model 'A + B + A:B + A^2' --json\n");
  c->callback([a] { run_fit(*a); });
}

}  // namespace

ICEDRILL_COMMAND(fit, 40, setup_fit_command);

}  // namespace icedrill::apps
