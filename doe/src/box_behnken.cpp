#include "icedrill/doe/box_behnken.h"

#include "icedrill/core/error.h"
#include "icedrill/doe/factorial.h"

namespace icedrill::doe {

std::vector<std::vector<int>> box_behnken_groups(std::size_t k) {
  // Box & Behnken (1960), Technometrics 2(4): pairs from balanced incomplete blocks for
  // k = 3..5; for k = 6 a partially balanced design of six triples, for k = 7 the seven
  // triples of a balanced incomplete block design (every pair once). 1-based as published.
  static const std::vector<std::vector<std::vector<int>>> published = {
      {{1, 2}, {1, 3}, {2, 3}},
      {{1, 2}, {3, 4}, {1, 4}, {2, 3}, {1, 3}, {2, 4}},
      {{1, 2}, {3, 4}, {2, 5}, {1, 3}, {4, 5}, {2, 3}, {1, 4}, {3, 5}, {1, 5}, {2, 4}},
      {{1, 2, 4}, {2, 3, 5}, {3, 4, 6}, {1, 4, 5}, {2, 5, 6}, {1, 3, 6}},
      {{4, 5, 6}, {1, 6, 7}, {2, 5, 7}, {1, 2, 4}, {3, 4, 7}, {1, 3, 5}, {2, 3, 6}},
  };
  if (k < 3 || k > 7) {
    throw core::InputError(
        "Box-Behnken designs are published for 3 to 7 factors, the factors file has " +
            std::to_string(k),
        "design bbd", "use 3 to 7 factors, or a central composite design ('icedrill design ccd')");
  }
  auto groups = published[k - 3];
  for (auto& g : groups) {
    for (auto& i : g) --i;
  }
  return groups;
}

int default_bbd_center(std::size_t k) {
  return k <= 4 ? 3 : 6;
}

Design box_behnken(const std::vector<Factor>& factors, const BoxBehnkenOptions& options) {
  const std::size_t k = factors.size();
  const auto groups = box_behnken_groups(k);
  const int center = options.center ? *options.center : default_bbd_center(k);
  check_count(center, "--center", 0);
  Design d;
  d.kind = "bbd";
  d.factors = factors;
  int order = 1;
  for (const auto& g : groups) {
    const std::size_t m = g.size();
    for (std::size_t r = 0; r < (std::size_t{1} << m); ++r) {
      std::vector<double> x(k, 0.0);
      for (std::size_t j = 0; j < m; ++j)
        x[static_cast<std::size_t>(g[j])] = ((r >> j) & 1U) ? 1 : -1;
      d.runs.push_back({order++, 0, 1, PointType::kEdge, x});
    }
  }
  for (int c = 0; c < center; ++c) {
    d.runs.push_back({order++, 0, 1, PointType::kCenter, std::vector<double>(k, 0.0)});
  }
  core::Json gj = core::Json::array();
  for (const auto& g : groups) {
    std::string s;
    for (int i : g) s += factors[static_cast<std::size_t>(i)].name + (&i == &g.back() ? "" : ",");
    gj.push_back(s);
  }
  d.details = {{"groups", gj}};
  return d;
}

}  // namespace icedrill::doe
