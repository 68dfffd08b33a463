// `icedrill demo`: the embedded default end to end in one folder — a reduced drilling scenario,
// the paper's 4-factor CCD as lanes of one mechanical run (icedrill campaign), both response
// surfaces with ANOVA and reduced equations (fit), a prediction with its margin and
// P(ice survives) (predict), a material ranking (select), the timeline with cumulative ice
// loss, temperature curves for coded −1/0/+1, effect and contour plots, and report.md linking
// them. Each step runs the same subcommand a user would run (this binary, as a child
// process), so the demo exercises exactly the documented commands; the report lists them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_util.h"
#include "command_registry.h"
#include "demo_scenario.h"
#include "icedrill/core/atomic_file.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"
#include "icedrill/core/plot.h"
#include "icedrill/engine/campaign/campaign.h"
#include "icedrill/engine/campaign/group_runner.h"

namespace icedrill::apps {
namespace {

namespace fs = std::filesystem;
namespace ec = engine::campaign;

struct DemoArgs {
  std::string out = "demo-out";
  int threads = 2;
  bool quick = false, json = false;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string g(double v, int digits = 5) {
  if (!std::isfinite(v)) return "n/a";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

class Steps {
 public:
  explicit Steps(fs::path dir) : dir_(std::move(dir)) {
    std::error_code e;
    exe_ = fs::read_symlink("/proc/self/exe", e).string();
    if (exe_.empty()) throw core::InternalError("demo: cannot find its own executable");
  }
  // Runs `icedrill ARGS` in DIR; stdout to DIR/out_name (if given); stderr to the log, or to
  // the terminal when `show` (the campaign's progress). Returns stdout.
  std::string run(const std::string& args, const std::string& out_name, bool show = false) {
    commands_.push_back("icedrill " + args);
    const fs::path out = dir_ / (out_name.empty() ? "logs/last.out" : out_name);
    const fs::path err = dir_ / "logs" / "last.err";
    const std::string cmd = "cd " + quote(dir_.string()) + " && " + quote(exe_) + " " + args +
                            " > " + quote(out.string()) +
                            (show ? "" : " 2> " + quote(err.string()));
    const int status = std::system(cmd.c_str());
    if (status != 0) {
      std::string why = show ? "" : core::read_text_file(err);
      while (!why.empty() && why.back() == '\n') why.pop_back();
      throw core::InternalError("demo step 'icedrill " + args + "' failed" +
                                (why.empty() ? "" : ": " + why));
    }
    return core::read_text_file(out);
  }
  const std::vector<std::string>& commands() const { return commands_; }

 private:
  fs::path dir_;
  std::string exe_;
  std::vector<std::string> commands_;
};

std::string figure(const core::Figure& f, const fs::path& dir, const std::string& name,
                   std::vector<std::string>& notes) {
  try {
    core::write_figure(f, dir / "figures" / name);
  } catch (const core::Error& e) {
    notes.push_back(std::string("figure ") + name + " not drawn: " + e.what());
  }
  return "figures/" + name;
}

void run_demo(const DemoArgs& a) {
  const fs::path dir = fs::absolute(a.out);
  std::error_code e;
  if (fs::exists(dir, e) && !fs::is_empty(dir, e))
    throw core::InputError("demo folder " + dir.string() + " exists and is not empty", "-o",
                           "remove it or choose another -o folder");
  core::make_output_folder(dir);
  core::make_output_folder(dir / "figures");
  core::make_output_folder(dir / "logs");
  const demo::DemoSetup setup = demo::demo_setup(a.quick);
  auto sc = setup.scenario;
  sc["bed"]["cache_dir"] = (dir / "bed-cache").string();
  core::write_file_atomic(dir / "scenario.json", sc.dump(2) + "\n");
  core::write_file_atomic(dir / "factors.json", setup.factors.dump(2) + "\n");
  core::write_file_atomic(dir / "map.json", setup.map.dump(2) + "\n");
  Steps steps(dir);
  std::vector<std::string> notes;
  const std::string tname = g(setup.response_time_s, 6);
  const std::string bit_col = "bit_c@" + tname + "s", sample_col = "sample_c@" + tname + "s";

  // 1. The paper's rotatable CCD with 6 centre points (30 runs), plus 8 "curve" points at coded
  //    ±1 of one factor (others 0) for the −1/0/+1 temperature curves; they are extra lanes of
  //    the same mechanical run and are left out of the fit.
  std::cerr << "demo: design\n";
  steps.run(
      "design ccd --factors factors.json --alpha rotatable --center 6 --no-randomize -o design.csv",
      "logs/design.out");
  core::CsvTable design = core::read_csv((dir / "design.csv").string());
  const std::vector<std::string> names{"Kp", "Cp", "Kg", "Cg"};
  std::size_t centre = design.rows.size();
  for (std::size_t r = 0; r < design.rows.size(); ++r)
    if (design.rows[r][design.column("point_type")].rfind("center", 0) == 0) {
      centre = r;
      break;
    }
  if (centre == design.rows.size()) throw core::InternalError("demo: the CCD has no centre point");
  const std::size_t n_ccd = design.rows.size();
  for (std::size_t f = 0; f < names.size(); ++f) {
    const auto& fj = setup.factors["factors"][f];
    const double lo = fj["axial_low"].get<double>(), hi = fj["axial_high"].get<double>();
    const double mid = (lo + hi) / 2, half = (hi - lo) / 4;  // axial points at ±2
    for (int s : {-1, 1}) {
      auto row = design.rows[centre];
      const std::string n = std::to_string(design.rows.size() + 1);
      row[design.column("std_order")] = n;
      row[design.column("run_order")] = n;
      row[design.column("point_type")] = "curve";
      row[design.column(names[f])] = g(mid + s * half, 10);
      if (auto c = design.find_column(names[f] + "_coded")) row[*c] = std::to_string(s);
      design.rows.push_back(row);
    }
  }
  core::write_file_atomic(dir / "campaign-design.csv", core::to_csv(design));

  // 2. The campaign: one mechanical run, the points as lanes.
  std::cerr << "demo: campaign (one mechanical run carrying every design point as a lane)\n";
  steps.run(
      "campaign --design campaign-design.csv --scenario scenario.json --map map.json -o campaign "
      "--threads " +
          std::to_string(a.threads) + " --json",
      "logs/campaign.json", true);
  const core::Json camp = core::parse_json(core::read_text_file(dir / "logs/campaign.json"));
  core::CsvTable results = core::read_csv((dir / "campaign/results.csv").string());
  core::CsvTable ccd = results;
  ccd.rows.clear();
  for (const auto& r : results.rows)
    if (r[results.column("point_type")] != "curve") ccd.rows.push_back(r);
  core::write_file_atomic(dir / "ccd-results.csv", core::to_csv(ccd));

  // 3. Response surfaces: full quadratic, backward elimination (α_out 0.10).
  std::cerr << "demo: fit\n";
  std::string fit_text[2];
  const std::string cols[2] = {bit_col, sample_col}, short_name[2] = {"bit", "sample"};
  for (int k = 0; k < 2; ++k)
    fit_text[k] =
        steps.run("fit --data ccd-results.csv --factors factors.json --response '" + cols[k] +
                      "' --reduce backward --deterministic -o " + short_name[k] + "-model.json",
                  "fit-" + short_name[k] + ".txt");

  // 4. Prediction at the paper's drill steel (K_g 44.19, C_g 544) with the margin and, over
  //    uncertain soil properties, P(ice survives); 5. material ranking.
  std::cerr << "demo: predict and select\n";
  const std::string at = "Kp=50.5,Cp=600,Kg=44.19,Cg=544";
  const std::string predict_text =
      steps.run("predict --model bit-model.json --model sample-model.json --at " + at +
                    " --margin --dist 'Kp=uniform(25.75,75.25)' --dist 'Cp=normal(600,100)'"
                    " --mc-samples 20000",
                "predict.txt");
  const std::string select_text =
      steps.run("select --model bit-model.json --model sample-model.json --soil Kp=50.5,Cp=600",
                "select.txt");

  // 6. Figures from the models: main effects and contours.
  std::cerr << "demo: figures\n";
  for (int k = 0; k < 2; ++k) {
    try {
      steps.run("plot effects --model " + short_name[k] + "-model.json -o figures/effects-" +
                    short_name[k] + ".png",
                "logs/plot-effects-" + short_name[k] + ".out");
      steps.run("plot contour --model " + short_name[k] +
                    "-model.json --x Kp --y Cp -o figures/contour-" + short_name[k] + "-Kp-Cp.png",
                "logs/plot-contour-" + short_name[k] + ".out");
    } catch (const core::Error& ex) {
      notes.push_back(ex.what());
    }
  }
  std::vector<std::string> effect_images;
  for (const auto& p : fs::directory_iterator(dir / "figures"))
    if (p.path().extension() == ".png")
      effect_images.push_back("figures/" + p.path().filename().string());
  std::sort(effect_images.begin(), effect_images.end());

  // 7. Temperature curves for coded −1/0/+1 of each factor (the journal holds every lane's
  //    series) and the centre point's timeline with cumulative ice loss (its run file).
  ec::CampaignOptions copt;
  copt.design_path = (dir / "campaign-design.csv").string();
  copt.scenario_path = (dir / "scenario.json").string();
  copt.map_path = (dir / "map.json").string();
  copt.out_dir = (dir / "campaign").string();
  const ec::CampaignPlan plan = ec::plan_campaign(copt);
  const core::Json journal = core::read_json_file((dir / "campaign/runs/run-000.json").string());
  auto lane_json = [&](std::size_t row) -> const core::Json& {
    return journal["lanes"].at(std::size_t(plan.rows.at(row).lane));
  };
  std::vector<std::string> curve_images;
  for (std::size_t f = 0; f < names.size(); ++f) {
    const std::size_t lo_row = n_ccd + 2 * f, hi_row = lo_row + 1;
    for (int k = 0; k < 2; ++k) {
      const char* key = k == 0 ? "bit_c" : "sample_c";
      core::Figure fig;
      fig.title = std::string(k == 0 ? "Drill bit" : "Sample") + " temperature, " + names[f] +
                  " at coded -1 / 0 / +1 (others 0)";
      fig.xlabel = "time [s]";
      fig.ylabel = "temperature [°C]";
      fig.columns = {"time_s", names[f] + "=-1", names[f] + "=0", names[f] + "=+1"};
      const auto& t = lane_json(lo_row)["time_s"];
      for (std::size_t i = 0; i < t.size(); ++i) {
        std::vector<double> row{t[i].get<double>()};
        bool ok = true;
        for (std::size_t rr : {lo_row, centre, hi_row}) {
          const auto& v = lane_json(rr)[key][i];
          ok = ok && v.is_number();
          row.push_back(v.is_number() ? v.get<double>() : 0.0);
        }
        if (ok) fig.rows.push_back(row);
      }
      fig.series = {
          {"coded -1", 0, 1, "lines"}, {"coded 0", 0, 2, "dashed"}, {"coded +1", 0, 3, "lines"}};
      if (fig.rows.empty()) continue;
      curve_images.push_back(figure(
          fig, dir, std::string("curve-") + (k == 0 ? "bit" : "sample") + "-" + names[f] + ".png",
          notes));
    }
  }
  const std::string centre_lane = plan.groups[0].lane_names.at(std::size_t(plan.rows[centre].lane));
  const auto series = ec::read_lane_series((dir / "campaign/run-000.h5").string(), centre_lane,
                                           {"bit_sensor_c", "sample_mean_c", "ice_lost_kg"});
  core::Figure tl;
  tl.title = "Centre point: bit and sample temperature through drilling, dwell and lift";
  tl.xlabel = "time [s]";
  tl.ylabel = "temperature [°C]";
  tl.columns = {"time_s", "bit_c", "sample_c"};
  core::Figure ice;
  ice.title = "Centre point: cumulative ice lost from the bed";
  ice.xlabel = "time [s]";
  ice.ylabel = "ice lost [mg]";
  ice.columns = {"time_s", "ice_lost_mg"};
  for (std::size_t i = 0; i < series[0].size(); ++i) {
    if (std::isfinite(series[1][i]) && std::isfinite(series[2][i]))
      tl.rows.push_back({series[0][i], series[1][i], series[2][i]});
    ice.rows.push_back({series[0][i], series[3][i] * 1e6});
  }
  tl.series = {{"bit sensor", 0, 1, "lines"}, {"sample (mean)", 0, 2, "lines"}};
  ice.series = {{"ice lost", 0, 1, "lines"}};
  const std::string tl_img = figure(tl, dir, "timeline-temperature.png", notes);
  const std::string ice_img = figure(ice, dir, "timeline-ice-loss.png", notes);

  // 8. The report.
  const auto& rt = results;
  const std::size_t crow = centre;
  const double bit_c = rt.number(crow, rt.column(bit_col));
  const double sample_c = rt.number(crow, rt.column(sample_col));
  std::ostringstream md;
  md << "# icedrill demo report\n\n"
     << "Everything here was computed by this run of `icedrill demo`"
     << (a.quick ? " (--quick: a test-length run, numbers not meaningful)" : "")
     << ": the paper's 4-factor rotatable CCD (30 points, K_p, C_p, K_g, C_g; Table 5 ranges) "
     << "run through the DEM engine with heat on a **reduced** drilling scenario, response "
     << "surfaces fitted to the bit and sample temperatures at the end of drilling (" << tname
     << " s), a prediction with its phase-change margin, a drill-material ranking, and figures.\n\n"
     << "## The reduced scenario\n\n"
     << "[scenario.json](scenario.json) — every reduction from `examples/paper/reference.json`:\n\n"
     << "| what | reference | demo | why |\n|---|---|---|---|\n";
  for (const auto& r : setup.reductions)
    md << "| " << r.what << " | " << r.reference << " | " << r.demo << " | " << r.why << " |\n";
  md << "\nThe numbers below belong to this reduced scenario, not to the paper's rig: they show "
        "the pipeline, not a validation (docs/validation.md compares the full scenario with the "
        "paper).\n\n"
     << "## Campaign\n\n"
     << "[campaign-design.csv](campaign-design.csv) = the CCD ([design.csv](design.csv)) plus 8 "
        "curve points (one factor at coded ±1). Mechanical runs: "
     << camp["runs"].get<int>() << ", lanes: " << camp["lanes"].get<int>()
     << " (repeated centre points share a lane), rows: " << camp["rows"].get<int>()
     << ", wall time " << g(camp["wall_time_s"].get<double>(), 4) << " s on " << a.threads
     << " threads.\n"
     << "Results: [campaign/results.csv](campaign/results.csv) (all rows, docs/results.md), "
        "[ccd-results.csv](ccd-results.csv) (the 30 CCD rows that were fitted), run file "
        "[campaign/run-000.h5](campaign/run-000.h5).\n\n"
     << "Centre point (K_p 50.5, C_p 600, K_g 27.5, C_g 600): bit " << g(bit_c) << " °C, sample "
     << g(sample_c) << " °C at " << tname << " s; collected-sample peak "
     << g(rt.number(crow, rt.column("sample_peak_c"))) << " °C; ice lost "
     << g(rt.number(crow, rt.column("ice_lost_kg")) * 1e6) << " mg; mean torque "
     << g(rt.number(crow, rt.column("mean_torque_nm"))) << " N·m.\n\n"
     << "## Response surfaces (full quadratic, backward elimination, α_out = 0.10)\n\n";
  for (int k = 0; k < 2; ++k)
    md << "### " << (k == 0 ? "Drill bit" : "Sample") << " (`" << cols[k] << "`, model ["
       << short_name[k] << "-model.json](" << short_name[k] << "-model.json))\n\n```\n"
       << fit_text[k] << "```\n\n";
  md << "## Prediction, margin and P(ice survives)\n\nAt " << at
     << " (the paper's drill steel), threshold −70 °C (the paper's sublimation onset); soil "
        "uncertainty K_p ~ uniform(25.75, 75.25), C_p ~ normal(600, 100):\n\n```\n"
     << predict_text << "```\n\n## Drill material ranking\n\n```\n"
     << select_text << "```\n\n"
     << "## Figures\n\n### Timeline (centre point, lane " << centre_lane << ")\n\n"
     << "Drilling 0–" << tname << " s, then dwell and lift.\n\n"
     << "![timeline](" << tl_img << ")\n\n![ice loss](" << ice_img << ")\n\n"
     << "### Temperature curves, coded −1 / 0 / +1\n\n";
  for (const auto& c : curve_images) md << "![" << c << "](" << c << ")\n";
  md << "\n### Effects and contours (from the fitted models)\n\n";
  for (const auto& c : effect_images)
    if (c.find("curve-") == std::string::npos && c.find("timeline-") == std::string::npos)
      md << "![" << c << "](" << c << ")\n";
  md << "\nEvery figure has its numbers in a CSV beside it.\n\n";
  if (!notes.empty()) {
    md << "## Notes\n\n";
    for (const auto& n : notes) md << "- " << n << "\n";
    md << "\n";
  }
  md << "## Commands run\n\n```\n";
  for (const auto& c : steps.commands()) md << c << "\n";
  md << "```\n";
  core::write_file_atomic(dir / "report.md", md.str());
  fs::remove_all(dir / "logs" / "last.err", e);
  fs::remove_all(dir / "logs" / "last.out", e);
  if (a.json) {
    print_json({{"report", (dir / "report.md").string()},
                {"campaign", camp},
                {"centre", {{bit_col, bit_c}, {sample_col, sample_c}}},
                {"notes", notes}});
  } else {
    std::cout << "demo finished: " << (dir / "report.md").string() << "\n"
              << "  centre point: bit " << g(bit_c) << " °C, sample " << g(sample_c) << " °C at "
              << tname << " s\n";
  }
}

void setup_demo_command(CLI::App& root) {
  auto a = std::make_shared<DemoArgs>();
  CLI::App* c = root.add_subcommand(
      "demo", "the embedded default end to end: CCD campaign, fits, prediction, ranking, report");
  c->add_option("-o,--output", a->out, "folder to write (must be new or empty)")
      ->capture_default_str();
  c->add_option("--threads,-t", a->threads, "OpenMP threads for the DEM run")
      ->capture_default_str();
  c->add_flag("--json", a->json, "print a JSON summary on stdout");
  c->add_flag("--quick", a->quick, "test-length run (drilling 0.05 s): checks the pipeline only")
      ->group("");
  set_examples(*c,
               "  icedrill demo                 # writes demo-out/report.md\n"
               "  icedrill demo -o mydemo --threads 2\n"
               "  make demo                     # the same, from the source tree");
  c->callback([a] { run_demo(*a); });
}

}  // namespace

ICEDRILL_COMMAND(demo, 95, setup_demo_command);

}  // namespace icedrill::apps
