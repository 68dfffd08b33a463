// Ranking alternatives (drill materials, protocols) by their phase-change margin under one
// predictive model. An alternative that lies outside the model's region is an extrapolation:
// it is reported with its numbers but never given a rank.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/surrogate/uq/exceedance.h"

namespace icedrill::surrogate::uq {

struct Alternative {
  std::string name;
  std::vector<double> x;             // model inputs
  std::vector<std::string> outside;  // why it is an extrapolation (empty: inside the region)
};

struct RankedAlternative {
  std::string name;
  std::vector<double> x;
  PredictiveDistribution prediction;
  PhaseMargin margin;
  int rank = 0;  // 1 = largest margin; 0 = not ranked (extrapolation)
  std::vector<std::string> outside;
  bool extrapolation() const { return !outside.empty(); }
};

using PredictiveModel = std::function<PredictiveDistribution(const std::vector<double>& x)>;

// In-region alternatives first, ordered by decreasing margin (ties by name) and ranked
// 1, 2, ...; extrapolations after them, ordered the same way, with rank 0.
std::vector<RankedAlternative> rank_by_margin(const std::vector<Alternative>& alternatives,
                                              const PredictiveModel& model, double threshold,
                                              double level, BoundSide side);

}  // namespace icedrill::surrogate::uq
