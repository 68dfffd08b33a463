// Variance-based sensitivity: first-order and total Sobol indices of a model's outputs under
// independent input distributions, by the Saltelli (2010) sampling scheme with the Saltelli
// first-order and Jansen total-effect estimators, and their standard errors.
//
// Sampling: two independent N × k input matrices A and B, and for each input i the matrix
// A_B^(i) (A with column i taken from B): N (k + 2) model evaluations. With f centred by the
// pooled mean of f(A) and f(B) and V their pooled variance,
//   S_i  = (1/N) Σ f(B) (f(A_B^(i)) − f(A)) / V            (Saltelli et al. 2010, Table 2 b)
//   ST_i = (1/2N) Σ (f(A) − f(A_B^(i)))² / V                (Jansen 1999; Saltelli 2010 f)
// Standard errors: asymptotic (delta method on the row-wise ratio of means) or bootstrap
// (resampling the N rows).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/surrogate/uq/distribution.h"
#include "icedrill/surrogate/uq/monte_carlo.h"

namespace icedrill::surrogate::uq {

enum class SobolErrorMethod { kAsymptotic, kBootstrap };

struct SobolOptions {
  std::size_t base_samples = 8192;  // N; evaluations = N (k + 2)
  std::uint64_t seed = 20261;
  SobolErrorMethod error_method = SobolErrorMethod::kAsymptotic;
  std::size_t bootstrap_resamples = 200;  // used by kBootstrap
  void validate() const;
};

struct SobolIndex {
  std::string name;
  double first = 0, first_se = 0;
  double total = 0, total_se = 0;
};

struct SobolResult {
  std::string output;
  std::vector<SobolIndex> indices;  // one per input, in input order
  double mean = 0, variance = 0;    // of the output, pooled over A and B
  std::size_t base_samples = 0, evaluations = 0;
  SobolErrorMethod error_method = SobolErrorMethod::kAsymptotic;
  core::Json to_json() const;
};

// Sobol indices of every output of `model`, from one set of N (k + 2) evaluations.
std::vector<SobolResult> sobol_indices(const std::vector<FactorDistribution>& inputs,
                                       const std::vector<std::string>& output_names,
                                       const VectorModel& model, const SobolOptions& options);

}  // namespace icedrill::surrogate::uq
