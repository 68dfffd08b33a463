#include "icedrill/doe/factorial.h"

#include "icedrill/core/error.h"

namespace icedrill::doe {

using core::InputError;

void check_count(int value, const char* option, int minimum) {
  if (value < minimum) {
    throw InputError(std::string(option) + " must be " + std::to_string(minimum) +
                         " or more, got " + std::to_string(value),
                     std::string("command line ") + option,
                     "give a count >= " + std::to_string(minimum));
  }
}

std::vector<double> coded_levels(int m) {
  std::vector<double> v;
  for (int l = 0; l < m; ++l) v.push_back(-1.0 + 2.0 * l / (m - 1));
  return v;
}

Design full_factorial(const std::vector<Factor>& factors, const FactorialOptions& options) {
  const std::size_t k = factors.size();
  if (k < 1) {
    throw InputError("a factorial needs at least 1 factor", "design factorial",
                     "list factors in the factors file");
  }
  check_count(options.center, "--center", 0);
  check_count(options.replicates, "--replicates", 1);
  if (options.levels.size() != 1 && options.levels.size() != k) {
    throw InputError("--levels gives " + std::to_string(options.levels.size()) + " counts for " +
                         std::to_string(k) + " factors",
                     "command line --levels", "give one count for all factors or one per factor");
  }
  std::vector<std::vector<double>> lv;
  double total = 1;
  for (std::size_t f = 0; f < k; ++f) {
    const int m = options.levels.size() == 1 ? options.levels[0] : options.levels[f];
    if (m < 2) {
      throw InputError(
          "factor " + factors[f].name + " needs at least 2 levels, got " + std::to_string(m),
          "command line --levels", "give 2 or more levels");
    }
    lv.push_back(coded_levels(m));
    total *= m;
  }
  // A design this large is a mistake, not an experiment: refuse before allocating it.
  if (total * options.replicates > 1e7) {
    throw InputError("the full factorial would have " +
                         std::to_string(static_cast<long long>(total)) + " points per replicate",
                     "command line --levels",
                     "use fewer levels, a fractional factorial or a Latin hypercube");
  }
  Design d;
  d.kind = "factorial";
  d.factors = factors;
  const std::size_t n = static_cast<std::size_t>(total);
  int order = 1;
  for (int rep = 0; rep < options.replicates; ++rep) {
    for (std::size_t r = 0; r < n; ++r) {
      std::vector<double> x(k);
      std::size_t rest = r;
      for (std::size_t f = 0; f < k; ++f) {  // first factor fastest
        x[f] = lv[f][rest % lv[f].size()];
        rest /= lv[f].size();
      }
      d.runs.push_back({order++, 0, 1, PointType::kFactorial, x});
    }
  }
  for (int c = 0; c < options.center; ++c) {
    d.runs.push_back({order++, 0, 1, PointType::kCenter, std::vector<double>(k, 0.0)});
  }
  return d;
}

}  // namespace icedrill::doe
