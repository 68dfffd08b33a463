// Box–Behnken designs for k = 3..7 factors, as published by Box & Behnken (1960): two-level
// factorials in small groups of factors (pairs for k = 3, 4, 5; the published triples for
// k = 6 and 7, which are not "all pairs") with the other factors at their centre.
#pragma once

#include <optional>
#include <vector>

#include "icedrill/doe/design.h"

namespace icedrill::doe {

// The published groups of factors varied together (0-based factor indices).
std::vector<std::vector<int>> box_behnken_groups(std::size_t k);

struct BoxBehnkenOptions {
  std::optional<int> center;  // default: the published 3 (k = 3, 4) or 6 (k = 5, 6, 7)
};

// Standard order: the groups in published order, each as a 2^m factorial (first factor of the
// group fastest), then the centre points. Point types: edge and center. Run order unassigned.
Design box_behnken(const std::vector<Factor>& factors, const BoxBehnkenOptions& options);

int default_bbd_center(std::size_t k);

}  // namespace icedrill::doe
