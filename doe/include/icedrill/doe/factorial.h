// Full factorial designs with any number of levels per factor (levels evenly spaced over the
// coded interval [-1, +1]), optional replicates and centre points.
#pragma once

#include <vector>

#include "icedrill/doe/design.h"

namespace icedrill::doe {

struct FactorialOptions {
  std::vector<int> levels = {2};  // one entry for all factors, or one per factor (each >= 2)
  int center = 0;                 // centre points added after the factorial points
  int replicates = 1;             // copies of the factorial points
};

// Standard order: the first factor varies fastest. Run order unassigned.
Design full_factorial(const std::vector<Factor>& factors, const FactorialOptions& options);

// The coded levels of an m-level factor: -1, ..., +1 evenly spaced.
std::vector<double> coded_levels(int m);

// Shared option checks (InputError naming the option).
void check_count(int value, const char* option, int minimum);

}  // namespace icedrill::doe
