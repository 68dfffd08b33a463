// The diagnosis report: diagnosis.json (machine-readable), report.md (for people) and the
// figure (recording, baseline, refit, residual, located windows per sensor) drawn through the
// project's plotting layer (core/plot.h) as figure.png, with its data in figure.csv.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "icedrill/core/json_io.h"
#include "icedrill/core/plot.h"
#include "icedrill/diagnose/attribution.h"
#include "icedrill/diagnose/locate.h"
#include "icedrill/diagnose/recording.h"

namespace icedrill::diagnose {

struct DiagnosisReport {
  core::Json json;
  std::string markdown;
  core::Figure figure;
};

// A locate-only diagnosis (no simulator to re-simulate with): `note` says why.
DiagnosisReport make_report(const Recording& recording,
                            const std::map<std::string, std::vector<double>>& baseline,
                            const LocateResult& located, const std::string& note);
// A full diagnosis.
DiagnosisReport make_report(const Recording& recording, const Attribution& attribution);

// Writes diagnosis.json, report.md, figure.csv and figure.png into `dir` (created if
// missing), each atomically. The image needs gnuplot; without it (or if gnuplot fails) the
// CSV is still written and the returned note says why there is no image ("" when there is).
std::string write_report(const std::filesystem::path& dir, const DiagnosisReport& report);

}  // namespace icedrill::diagnose
