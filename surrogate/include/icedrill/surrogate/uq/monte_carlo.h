// Monte Carlo uncertainty propagation: draw the inputs from their distributions, push each
// draw through a model given as a callable (any number of outputs), and summarise every
// output (mean, sd, quantiles) and the probability that it stays below a threshold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "icedrill/core/json_io.h"
#include "icedrill/surrogate/uq/distribution.h"

namespace icedrill::surrogate::uq {

// A model: input values (in the order of the distributions) -> one value per output.
using VectorModel = std::function<std::vector<double>(const std::vector<double>& x)>;

struct MonteCarloOptions {
  std::size_t samples = 10000;
  std::uint64_t seed = 20260;
  // Quantile levels reported for every output.
  std::vector<double> quantile_levels = {0.05, 0.25, 0.5, 0.75, 0.95};
  void validate() const;  // InputError naming the bad field
};

struct OutputSummary {
  std::string name;
  double mean = 0, sd = 0, min = 0, max = 0;
  double mean_se = 0;  // sd / sqrt(n): the Monte Carlo error of the mean
  std::vector<double> quantile_levels, quantiles;
};

// A fraction of draws with its binomial standard error sqrt(p(1-p)/n).
struct Proportion {
  double value = 0, se = 0;
};

struct MonteCarloResult {
  std::vector<std::string> input_names, output_names;
  Eigen::MatrixXd inputs;   // samples × inputs
  Eigen::MatrixXd outputs;  // samples × outputs
  std::vector<OutputSummary> summaries;

  std::size_t samples() const { return static_cast<std::size_t>(outputs.rows()); }
  std::size_t output_index(const std::string& name) const;  // InputError if absent
  // Fraction of draws whose output `index` is strictly below `threshold`.
  Proportion fraction_below(std::size_t index, double threshold) const;
  core::Json to_json() const;  // summaries only (not the raw draws)
};

// Sample quantile with linear interpolation between order statistics (Hyndman & Fan type 7,
// numpy's default); `sorted` ascending and non-empty.
double sample_quantile(const std::vector<double>& sorted, double p);

MonteCarloResult run_monte_carlo(const std::vector<FactorDistribution>& inputs,
                                 const std::vector<std::string>& output_names,
                                 const VectorModel& model, const MonteCarloOptions& options);

}  // namespace icedrill::surrogate::uq
