// Pieces of run_campaign shared by the one-process campaign (campaign.cpp) and the MPI one
// (distributed.cpp), so that both check the folder, journal runs and write results.csv the
// same way, byte for byte. Not a public header.
#pragma once

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "icedrill/engine/campaign/campaign.h"

namespace icedrill::engine::campaign::detail {

std::string run_name(int id);  // "run-007"

// A run's journal entry (DIR/runs/run-NNN.json): the exact text the serial campaign writes;
// doubles survive it exactly, so a result read back formats the same digits.
std::string result_to_journal(const GroupResult& r, int group);
// False when the text is not a journal entry of this run.
bool result_from_journal(const std::string& text, const GroupSpec& g, GroupResult& out);

struct OutputFolder {
  std::filesystem::path dir;
  std::vector<GroupResult> results;  // per group; filled for the done ones
  std::vector<bool> done;
  CampaignSummary sum;  // runs, runs_resumed, lanes, rows
};

// Checks the folder (fresh, or --resume of the same scenario, design and map), creates it and
// its manifest, and loads the journalled runs. InputError on a mismatch.
OutputFolder open_output(const CampaignOptions& opt, const CampaignPlan& plan);

// Runs one mechanical run, times it, checks its lanes and journals it (atomically).
GroupResult run_group(GroupRunner& runner, const GroupSpec& spec, const std::filesystem::path& dir);

// "campaign: 3/7 runs done (run-002<where>: 25 lanes, 41.2 s), ETA 2m 44s".
std::string progress_line(int finished, int runs, const GroupSpec& spec, const GroupResult& r,
                          double eta_s, const std::string& where);

// results.csv, atomically; fills results_path and wall_time_s.
void write_results(const CampaignOptions& opt, const CampaignPlan& plan, OutputFolder& o,
                   std::chrono::steady_clock::time_point start);

}  // namespace icedrill::engine::campaign::detail
