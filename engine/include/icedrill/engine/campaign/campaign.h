// `icedrill campaign`: a design run through the engine. Design points that differ only in
// thermal parameters share one mechanical run (as lanes); points that differ mechanically get
// their own run. Every finished run is journalled (DIR/runs/run-NNN.json, atomically), so a
// campaign killed at any moment resumes with no finished work lost; results.csv is rebuilt
// from the journal and comes out byte-identical. docs/campaign.md, docs/results.md.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "icedrill/core/csv.h"
#include "icedrill/core/json_io.h"
#include "icedrill/engine/campaign/group_runner.h"
#include "icedrill/engine/campaign/parameter_map.h"

namespace icedrill::engine::campaign {

inline constexpr int kManifestSchemaVersion = 1;

struct CampaignOptions {
  std::string design_path, scenario_path, map_path, out_dir;
  bool resume = false;
  int replicate_seeds = 0;  // extra centre-point runs on other bed seeds
  // Progress lines ("run 3/7 done, 25 lanes, ETA 1m 10s"); empty: silent.
  std::function<void(const std::string&)> log;
};

// One results row: a design row (or a seed replicate of the centre) and where it is computed.
struct PlannedRow {
  std::vector<std::string> design_cells;  // the design's cells, verbatim
  long long seed = 0;
  bool replicate = false;
  int group = 0;
  int lane = 0;  // index within the group
};

struct CampaignPlan {
  core::CsvTable design;
  ParameterMap map;
  core::Json scenario;
  std::vector<GroupSpec> groups;
  std::vector<PlannedRow> rows;
  std::string fingerprint_scenario, fingerprint_design, fingerprint_map;
  std::vector<std::string> response_columns() const;
  core::Json manifest() const;
};

// Reads and validates everything (map against scenario, design columns, physical ranges,
// response times against the protocol) and groups the points. Nothing is written.
CampaignPlan plan_campaign(const CampaignOptions& opt);

struct CampaignSummary {
  int runs = 0, runs_resumed = 0, lanes = 0, rows = 0;
  int ranks = 1;     // MPI ranks that shared the runs (distributed.h)
  bool root = true;  // false on MPI ranks other than 0: they report nothing
  double wall_time_s = 0.0;
  std::string results_path;
  core::Json to_json() const;
};

// Plans, checks the output folder (a fresh folder, or with --resume one made from the same
// scenario, design and map), runs what is not yet journalled and writes results.csv.
CampaignSummary run_campaign(const CampaignOptions& opt, GroupRunner& runner);

// results.csv text from the plan and the journalled group results (exposed for tests).
std::string results_csv(const CampaignPlan& plan, const std::vector<GroupResult>& results);

// Linear interpolation of a series at t; InputError when t is outside [t0, tN].
double value_at(const std::vector<double>& t, const std::vector<double>& y, double at,
                const std::string& what);

}  // namespace icedrill::engine::campaign
