#include "icedrill/surrogate/uq/margin_ranking.h"

#include <algorithm>

namespace icedrill::surrogate::uq {

std::vector<RankedAlternative> rank_by_margin(const std::vector<Alternative>& alternatives,
                                              const PredictiveModel& model, double threshold,
                                              double level, BoundSide side) {
  std::vector<RankedAlternative> out;
  out.reserve(alternatives.size());
  for (const auto& a : alternatives) {
    RankedAlternative r;
    r.name = a.name;
    r.x = a.x;
    r.outside = a.outside;
    r.prediction = model(a.x);
    r.margin = phase_margin(r.prediction, threshold, level, side);
    out.push_back(std::move(r));
  }
  std::stable_sort(out.begin(), out.end(), [](const auto& p, const auto& q) {
    if (p.extrapolation() != q.extrapolation()) return !p.extrapolation();
    if (p.margin.margin != q.margin.margin) return p.margin.margin > q.margin.margin;
    return p.name < q.name;
  });
  int rank = 0;
  for (auto& r : out) r.rank = r.extrapolation() ? 0 : ++rank;
  return out;
}

}  // namespace icedrill::surrogate::uq
