// `icedrill campaign` spread over MPI ranks (mpirun -np N): rank 0 plans and checks everything,
// hands each rank its share of the mechanical runs, gathers their results and writes the same
// results.csv as a one-process campaign. Built without MPI, several ranks are refused.
// docs/campaign.md, "Running under mpirun".
#pragma once

#include "icedrill/engine/campaign/campaign.h"
#include "icedrill/engine/campaign/group_runner.h"

namespace icedrill::engine::campaign {

// Where an MPI launcher placed this process, read from the environment it sets (Open MPI:
// OMPI_COMM_WORLD_SIZE / OMPI_COMM_WORLD_RANK; MPICH and Intel MPI: PMI_SIZE / PMI_RANK).
// {rank 0, size 1} when no launcher started it.
struct LaunchInfo {
  int rank = 0;
  int size = 1;
};
LaunchInfo launch_info_from_env();

// True when this build has MPI (CMake found it: ICEDRILL_HAVE_MPI).
bool built_with_mpi();

// InputError when `info` says several ranks and this build has no MPI: each rank would run
// the whole campaign into the same folder. Returns normally otherwise.
void check_launch(const LaunchInfo& info, bool have_mpi);

// The campaign over all ranks of MPI_COMM_WORLD; every rank calls it with the same options
// and its own runner. It initialises and finalises MPI itself (once per process).
// Rank 0 reads and checks the inputs and the folder before anything is distributed, assigns
// the runs still to do round-robin, runs its own share, gathers every rank's results (each
// rank journals its runs as a one-process campaign does) and writes results.csv. Only rank 0
// logs. Errors: rank 0 throws (bad input: InputError, before any run starts; a run failing
// on any rank: that rank's error, after the runs in flight have finished); the other ranks
// return with root false and say nothing, so that rank 0's one line is the only report.
CampaignSummary run_campaign_mpi(const CampaignOptions& opt, GroupRunner& runner);

// What `icedrill campaign` calls: run_campaign as one process, run_campaign_mpi when an MPI
// launcher started several ranks; several ranks without MPI are refused (InputError on rank
// 0; the other ranks return with root false).
CampaignSummary run_campaign_launched(const CampaignOptions& opt, GroupRunner& runner);

}  // namespace icedrill::engine::campaign
