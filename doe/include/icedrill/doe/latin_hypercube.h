// Latin hypercube samples over the coded cube [-1, +1]^k: each factor's range is cut into n
// equal strata and every stratum holds exactly one run. "random" permutes strata
// independently; "maximin" searches (seeded, deterministic) for the arrangement that keeps
// points far apart (largest smallest pairwise distance).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "icedrill/doe/design.h"

namespace icedrill::doe {

enum class LhsMethod { kRandom, kMaximin };
LhsMethod parse_lhs_method(const std::string& text, const std::string& where);

struct LhsOptions {
  int runs = 0;  // n >= 2
  LhsMethod method = LhsMethod::kMaximin;
  std::uint64_t seed = 1;
  bool centered = false;  // points at stratum midpoints instead of uniform within the stratum
  int iterations = 0;     // maximin swap proposals; 0: automatic (see docs/design.md)
};

Design latin_hypercube(const std::vector<Factor>& factors, const LhsOptions& options);

// Smallest Euclidean distance between two rows (coded units).
double min_pairwise_distance(const std::vector<std::vector<double>>& points);

}  // namespace icedrill::doe
