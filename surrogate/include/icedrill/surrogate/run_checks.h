// Checks of individual runs after a fit, from general rules rather than knowledge of any one
// dataset: high leverage, outlying externally studentised residuals, replicates that disagree
// (exactly, for deterministic data, or beyond what pure error allows), identical responses at
// different settings (a copied result), and pairs of runs whose exchange explains most of the
// residual variation (swapped results). Each flag carries a reason a person can check.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Dense>

#include "icedrill/surrogate/response_surface.h"

namespace icedrill::surrogate {

struct RunCheckOptions {
  // Family-wise significance of each statistical check (Bonferroni over the runs or pairs it
  // examines). 0.01 rather than 0.05: a flag says "this run may be wrong", so it should be rare
  // on clean data.
  double alpha = 0.01;
  // |externally studentised residual| above this is an outlier; NaN = Bonferroni limit
  // t(1 − alpha/(2n), n − p − 1).
  double outlier_t = kNaN;
  // Leverage above leverage_factor · p / n, or above max_leverage, is flagged. 2p/n (Belsley,
  // Kuh & Welsch) flags the axial points of every small CCD, which are there by design; 3p/n
  // (Velleman & Welsch's small-sample rule) and 0.9 (the residual keeps under a third of the
  // run's error) leave designed points alone and catch runs that alone determine the fit.
  double leverage_factor = 3.0;
  double max_leverage = 0.9;
  // The data comes from a deterministic simulator: replicates must agree exactly.
  bool deterministic = false;
  // Two responses count as identical when they differ by at most this fraction of the
  // response's range (a copy is exact; 1e-12 allows for text round trips).
  double identical_tolerance = 1e-12;
  // Rounded data coincide by chance: with resolution q (detected from the values: the
  // largest power of ten they are all multiples of) and range R, a pair of runs matches in
  // one response with probability ≈ q/R, in all m responses with ≈ Π q/R. Identical
  // responses are flagged only when the expected number of chance matches over all pairs at
  // different settings is below alpha.
  // When replicates agree exactly, σ comes from the model's lack of fit, which for a smooth
  // deterministic response is curvature the model lacks rather than noise. An outlier or swap
  // found then is tested again with the model extended by each factor's pure cubic term (where
  // the design estimates it: a CCD's axial points at ±α ≠ ±1); if the extended model explains
  // the run, the finding is a note (kind lack_of_fit), not a flag.
  bool smooth_misfit_check = true;
};

struct RunFlag {
  std::string run;   // label of the run
  std::string kind;  // high_leverage, outlier, replicate_mismatch, identical_response,
                     // swapped_responses; lack_of_fit for a note
  std::string message;
};

// `other` holds the table's other responses (n × m, may have 0 columns) and `other_names`
// their names: a copied result usually copies every response of the row. `notes`, when given,
// receives the findings that the smooth-misfit check turned from flags into notes.
std::vector<RunFlag> check_runs(const ResponseSurfaceFit& fit, const RunCheckOptions& options,
                                const Eigen::MatrixXd& other = Eigen::MatrixXd(),
                                const std::vector<std::string>& other_names = {},
                                std::vector<RunFlag>* notes = nullptr);

}  // namespace icedrill::surrogate
