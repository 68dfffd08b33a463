// Multi-response optimisation by desirability (Derringer & Suich): each response's prediction
// is mapped to d in [0, 1] by its goal (minimise, maximise, target, in range) with weights,
// the overall desirability is the importance-weighted geometric mean, and it is maximised
// over the design region by multi-start Nelder–Mead (GSL multimin) in coded units.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "icedrill/surrogate/model.h"

namespace icedrill::surrogate {

enum class Goal { minimize, maximize, target, in_range };

struct Desire {
  const Model* model = nullptr;
  Goal goal = Goal::maximize;
  double low = 0, high = 1;  // acceptable limits of the response
  double target = 0;         // Goal::target only
  double weight_low = 1.0;   // shape below the target / for maximise
  double weight_high = 1.0;  // shape above the target / for minimise
  int importance = 3;        // 1..5, exponent in the geometric mean
};

// d for one predicted value.
double desirability(const Desire& d, double y);

struct OptimiseOptions {
  int starts = 20;  // Nelder–Mead runs from seeded random points
  std::uint64_t seed = 0x5eed;
  int max_iterations = 2000;     // per start
  double size_tolerance = 1e-9;  // simplex size (coded units) at which a run stops
  bool spherical = true;         // also keep inside the model's coded radius
};

struct Optimum {
  std::vector<double> actual;      // factor settings
  double desirability = 0;         // overall D
  std::vector<double> responses;   // predicted mean per desire
  std::vector<double> individual;  // d per desire
};

// Distinct optima, best first. InputError if the desires are empty, limits are inconsistent
// or the models have different factors.
std::vector<Optimum> optimise_desirability(const std::vector<Desire>& desires,
                                           const OptimiseOptions& options = {});

}  // namespace icedrill::surrogate
