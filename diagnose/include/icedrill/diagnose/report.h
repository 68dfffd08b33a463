// The diagnosis report: diagnosis.json (machine-readable), report.md (for people) and
// figure.csv (time, recording, baseline, refit, residual and located windows per sensor: the
// data of the report's figure, to be drawn by the plotting layer once core/plot.h exists).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/attribution.h"
#include "icedrill/diagnose/locate.h"
#include "icedrill/diagnose/recording.h"

namespace icedrill::diagnose {

struct DiagnosisReport {
  core::Json json;
  std::string markdown;
  std::string figure_csv;
};

// A locate-only diagnosis (no simulator to re-simulate with): `note` says why.
DiagnosisReport make_report(const Recording& recording,
                            const std::map<std::string, std::vector<double>>& baseline,
                            const LocateResult& located, const std::string& note);
// A full diagnosis.
DiagnosisReport make_report(const Recording& recording, const Attribution& attribution);

// Writes the three files into `dir` (created if missing), each atomically.
void write_report(const std::filesystem::path& dir, const DiagnosisReport& report);

}  // namespace icedrill::diagnose
