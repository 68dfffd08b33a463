#include "icedrill/diagnose/report.h"

#include <cmath>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"
#include "icedrill/core/schema.h"

namespace icedrill::diagnose {
namespace {

std::string num(double v, int prec = 4) {
  std::ostringstream s;
  s.precision(prec);
  s << v;
  return s.str();
}

// One table row per recording sample; per sensor the recording, the baseline, the refit
// (when there is one), the residual and a 0/1 window flag.
core::Figure figure(const Recording& rec, const std::map<std::string, std::vector<double>>& base,
                    const std::map<std::string, std::vector<double>>* refit,
                    const LocateResult& located) {
  core::Figure f;
  f.title = "diagnosis of " + rec.source;
  f.xlabel = "time (s)";
  // Curves are drawn as changes from the baseline's first value (K), so that a mismatch of
  // millikelvin is visible beside temperatures of -115 C; the CSV also has the absolute values.
  f.ylabel = "change from the baseline at the start (K); residual (K)";
  f.columns.push_back("time_s");
  const std::size_t per = refit != nullptr ? 5 : 4;
  for (const auto& s : rec.sensors) {
    f.columns.push_back(s.name + "_recording_c");
    f.columns.push_back(s.name + "_baseline_c");
    if (refit != nullptr) f.columns.push_back(s.name + "_refit_c");
    f.columns.push_back(s.name + "_residual_c");
    f.columns.push_back(s.name + "_window");
  }
  for (std::size_t k = 0; k < rec.sensors.size(); ++k) {
    const auto& s = rec.sensors[k];
    const std::size_t c0 = f.columns.size();
    f.columns.push_back(s.name + "_recording_change_k");
    f.columns.push_back(s.name + "_baseline_change_k");
    if (refit != nullptr) f.columns.push_back(s.name + "_refit_change_k");
    f.series.push_back({s.name + " recording", 0, c0, "points"});
    f.series.push_back({s.name + " baseline", 0, c0 + 1, "dashed"});
    if (refit != nullptr) f.series.push_back({s.name + " refit", 0, c0 + 2, "lines"});
    f.series.push_back(
        {s.name + " residual", 0, 1 + k * per + (refit != nullptr ? 3 : 2), "lines"});
  }
  for (std::size_t i = 0; i < rec.size(); ++i) {
    std::vector<double> row{rec.time_s[i]};
    std::vector<double> change;
    for (const auto& s : rec.sensors) {
      const double b = base.at(s.name)[i], b0 = base.at(s.name).front();
      row.push_back(s.values_c[i]);
      row.push_back(b);
      if (refit != nullptr) row.push_back(refit->at(s.name)[i]);
      row.push_back(s.values_c[i] - b);
      int in = 0;
      for (const auto& sl : located.sensors) {
        if (sl.sensor != s.name) continue;
        for (const auto& w : sl.windows) in |= (i >= w.first && i <= w.last);
      }
      row.push_back(in);
      change.push_back(s.values_c[i] - b0);
      change.push_back(b - b0);
      if (refit != nullptr) change.push_back(refit->at(s.name)[i] - b0);
    }
    row.insert(row.end(), change.begin(), change.end());
    f.rows.push_back(std::move(row));
  }
  return f;
}

void windows_md(std::ostringstream& md, const LocateResult& located) {
  md << "| sensor | phase | from (s) | to (s) | mean residual (K) | peak (K) | t | n_eff | p "
        "(adj.) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  bool any = false;
  for (const auto& s : located.sensors) {
    for (const auto& w : s.windows) {
      any = true;
      md << "| " << s.sensor << " | " << w.phase << " | " << num(w.t_start) << " | " << num(w.t_end)
         << " | " << num(w.mean_c, 3) << " | " << num(w.peak_c, 3) << " | " << num(w.t_statistic, 3)
         << " | " << num(w.n_eff, 3) << " | " << num(w.p_value, 2) << " |\n";
    }
  }
  if (!any) md << "| (none) | | | | | | | | |\n";
  md << "\nNoise model per sensor: ";
  for (const auto& s : located.sensors) {
    md << s.sensor << ": AR(" << s.noise.order() << "), rho1 " << num(s.noise.rho1, 3) << ", sd "
       << num(std::sqrt(s.noise.variance), 3) << " K, n_eff " << num(s.n_eff, 4) << " of "
       << s.residual.size() << "; ";
  }
  md << "\n";
}

}  // namespace

DiagnosisReport make_report(const Recording& recording,
                            const std::map<std::string, std::vector<double>>& baseline,
                            const LocateResult& located, const std::string& note) {
  DiagnosisReport r;
  r.json = {{"schema_version", 1},
            {"recording", recording.source},
            {"mode", "locate_only"},
            {"verdict", located.significant() ? "mismatch_located" : "no_significant_mismatch"},
            {"note", note},
            {"located", located.to_json(recording)}};
  std::ostringstream md;
  md << "# Diagnosis of " << recording.source << "\n\n"
     << "**Locate only** — " << note << "\n\n"
     << "Verdict: " << r.json["verdict"].get<std::string>() << "\n\n## Located mismatch\n\n";
  windows_md(md, located);
  md << "\n![recording, baseline, residual](figure.png)\n\nFigure data: figure.csv (recording, "
        "baseline, residual, windows per sensor).\n";
  r.markdown = md.str();
  r.figure = figure(recording, baseline, nullptr, located);
  return r;
}

DiagnosisReport make_report(const Recording& recording, const Attribution& a) {
  DiagnosisReport r;
  r.json = a.to_json(recording);
  r.json["schema_version"] = 1;
  r.json["recording"] = recording.source;
  r.json["mode"] = "full";
  std::ostringstream md;
  md << "# Diagnosis of " << recording.source << "\n\n"
     << "Simulator: " << a.simulator << " (" << a.evaluations << " simulations)\n\n"
     << "**Verdict: " << a.verdict << "**";
  if (!a.named.empty()) md << " — " << a.named;
  if (a.members.size() > 1) {
    md << " (members ";
    for (std::size_t i = 0; i < a.members.size(); ++i) md << (i ? ", " : "") << a.members[i];
    md << "; the best fit first)";
  }
  md << "\n\n" << a.reason << "\n\n";
  if (a.realisation_members > 0) {
    md << "## Bed realisations\n\n"
       << a.realisation_members << " beds (the primary and " << a.realisation_members - 1
       << " other seeds); timing sd of a new bed " << num(a.timing_sd_s, 3)
       << " s, the recording's bed fitted " << num(a.baseline.timing_shift_s, 3)
       << " s against their mean.";
    if (!a.bed_null_delta_bic.empty()) {
      md << " Bed null of " << a.closest << ": ΔBIC with each other bed as the recording";
      for (std::size_t k = 0; k < a.bed_null_delta_bic.size(); ++k)
        md << (k ? ", " : " ") << num(a.bed_null_delta_bic[k], 3);
      md << "; the recording's must exceed the largest, " << num(a.bed_null_threshold, 3) << ".";
    }
    for (const auto& lc : a.local_changes)
      md << " Fastest change of the " << lc.sensor << " residual: " << num(lc.change_c, 3)
         << " K across t = " << num(lc.time_s, 3) << " s (" << num(lc.width_s, 3)
         << " s each side); a bed's limit " << num(lc.limit_c, 3) << " K"
         << (lc.beyond ? " (beyond it)." : ".");
    md << "\n\n";
  }
  md << "## Located mismatch (baseline)\n\n";
  windows_md(md, a.before);
  md << "\n## Candidates (ranked by ΔBIC on prewhitened residuals)\n\n"
     << "| candidate | group | ΔBIC | estimate [95 % interval] | RMSE (K) | corr. with best |\n"
        "|---|---|---|---|---|---|\n";
  for (const auto& f : a.ranked) {
    md << "| " << f.name << " | " << f.group << " | ";
    if (!f.supported) {
      md << "not supported by the simulator | | | |\n";
      continue;
    }
    md << num(f.delta_bic, 4) << " | ";
    for (const auto& e : f.estimates) {
      md << e.path << " = " << num(e.value) << " [" << num(e.lower95) << ", " << num(e.upper95)
         << "] " << e.unit << (e.at_bound ? " (at bound)" : "") << "; ";
    }
    md << " | " << num(f.stats.rmse_all_c, 3) << " | " << num(f.signature_correlation, 3) << " |\n";
  }
  if (const CandidateFit* b = a.best(); b != nullptr && b->supported) {
    md << "\n## Refit with " << b->name << "\n\n"
       << "RMSE " << num(a.baseline.rmse_all_c, 3) << " K -> " << num(b->stats.rmse_all_c, 3)
       << " K; max error " << num(a.baseline.max_abs_all_c, 3) << " K -> "
       << num(b->stats.max_abs_all_c, 3) << " K; ΔBIC " << num(b->delta_bic, 4) << "; Ljung-Box p "
       << num(b->stats.whiteness.p_value, 3) << "\n\n";
    if (a.holdout.done) {
      md << "Held-out check (fit before " << num(a.holdout.split_time_s) << " s): RMSE "
         << num(a.holdout.rmse_train_c, 3) << " K in the fit part, "
         << num(a.holdout.rmse_holdout_c, 3) << " K held out (ratio " << num(a.holdout.ratio, 3)
         << ", mean-residual p " << num(a.holdout.p_value, 3)
         << "): " << (a.holdout.ok ? "ok" : "POOR") << "\n\n";
    }
    md << "Windows left after the refit:\n\n";
    windows_md(md, a.after);
  }
  md << "\n![recording, baseline, refit, residual](figure.png)\n\nFigure data: figure.csv "
        "(recording, baseline, refit, residual, windows).\n";
  r.markdown = md.str();
  const CandidateFit* b = a.best();
  // The refit drawn is the best candidate's with its offsets, as the RMSE after was computed.
  std::map<std::string, std::vector<double>> refit;
  if (b != nullptr && b->supported) {
    refit = b->fitted;
    for (auto& [name, v] : refit) {
      for (double& x : v) x += b->stats.offset_c.at(name);
    }
  }
  r.figure = figure(recording, a.baseline_prediction, refit.empty() ? nullptr : &refit, a.before);
  return r;
}

std::string write_report(const std::filesystem::path& dir, const DiagnosisReport& report) {
  core::make_output_folder(dir);
  core::write_file_atomic(dir / "diagnosis.json", report.json.dump(2) + "\n");
  core::write_file_atomic(dir / "report.md", report.markdown);
  try {
    core::write_figure(report.figure, dir / "figure.png");
  } catch (const core::Error& e) {
    // The figure is a view of figure.csv; a missing or failing gnuplot must not lose the
    // diagnosis. write_figure has written the CSV before it needs gnuplot.
    if (!std::filesystem::exists(dir / "figure.csv")) throw;
    return std::string("no figure.png: ") + e.what();
  }
  return "";
}

}  // namespace icedrill::diagnose
