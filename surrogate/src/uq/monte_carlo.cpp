#include "icedrill/surrogate/uq/monte_carlo.h"

#include <algorithm>
#include <cmath>

#include "icedrill/core/error.h"

namespace icedrill::surrogate::uq {

void MonteCarloOptions::validate() const {
  if (samples < 2 || samples > 100'000'000) {
    throw core::InputError(
        "Monte Carlo sample count " + std::to_string(samples) + " is out of range",
        "Monte Carlo options", "give between 2 and 100000000 samples");
  }
  for (double p : quantile_levels) {
    if (!(p >= 0.0 && p <= 1.0)) {
      throw core::InputError("quantile level " + std::to_string(p) + " is outside [0, 1]",
                             "Monte Carlo options", "give levels between 0 and 1");
    }
  }
}

std::size_t MonteCarloResult::output_index(const std::string& name) const {
  for (std::size_t i = 0; i < output_names.size(); ++i) {
    if (output_names[i] == name) return i;
  }
  throw core::InputError("no Monte Carlo output named '" + name + "'", "Monte Carlo result",
                         "use one of the model outputs");
}

Proportion MonteCarloResult::fraction_below(std::size_t index, double threshold) const {
  const auto col = outputs.col(static_cast<Eigen::Index>(index));
  const double n = static_cast<double>(col.size());
  const double k = static_cast<double>((col.array() < threshold).count());
  const double p = k / n;
  return {p, std::sqrt(p * (1.0 - p) / n)};
}

double sample_quantile(const std::vector<double>& sorted, double p) {
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

core::Json MonteCarloResult::to_json() const {
  core::Json outs = core::Json::array();
  for (const auto& s : summaries) {
    core::Json q = core::Json::object();
    for (std::size_t i = 0; i < s.quantiles.size(); ++i) {
      std::string key = "p";
      key += std::to_string(static_cast<int>(std::lround(s.quantile_levels[i] * 100)));
      q[key] = s.quantiles[i];
    }
    outs.push_back({{"name", s.name},
                    {"mean", s.mean},
                    {"mean_se", s.mean_se},
                    {"sd", s.sd},
                    {"min", s.min},
                    {"max", s.max},
                    {"quantiles", q}});
  }
  return {{"samples", samples()}, {"inputs", input_names}, {"outputs", outs}};
}

MonteCarloResult run_monte_carlo(const std::vector<FactorDistribution>& inputs,
                                 const std::vector<std::string>& output_names,
                                 const VectorModel& model, const MonteCarloOptions& options) {
  options.validate();
  if (inputs.empty()) {
    throw core::InputError("no input distributions", "Monte Carlo",
                           "give at least one distribution (--dist NAME=uniform(a,b))");
  }
  const auto n = static_cast<Eigen::Index>(options.samples);
  const auto k = static_cast<Eigen::Index>(inputs.size());
  const auto m = static_cast<Eigen::Index>(output_names.size());
  MonteCarloResult r;
  for (const auto& in : inputs) r.input_names.push_back(in.name);
  r.output_names = output_names;
  r.inputs.resize(n, k);
  r.outputs.resize(n, m);
  core::Rng rng(options.seed);
  std::vector<double> x(static_cast<std::size_t>(k));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) {
      x[static_cast<std::size_t>(j)] = inputs[static_cast<std::size_t>(j)].dist.sample(rng);
      r.inputs(i, j) = x[static_cast<std::size_t>(j)];
    }
    const std::vector<double> y = model(x);
    if (static_cast<Eigen::Index>(y.size()) != m) {
      throw core::InternalError("model returned " + std::to_string(y.size()) +
                                " outputs, expected " + std::to_string(m));
    }
    for (Eigen::Index j = 0; j < m; ++j) r.outputs(i, j) = y[static_cast<std::size_t>(j)];
  }
  for (Eigen::Index j = 0; j < m; ++j) {
    OutputSummary s;
    s.name = output_names[static_cast<std::size_t>(j)];
    std::vector<double> v(r.outputs.col(j).data(), r.outputs.col(j).data() + n);
    s.mean = r.outputs.col(j).mean();
    const double ss = (r.outputs.col(j).array() - s.mean).square().sum();
    s.sd = std::sqrt(ss / static_cast<double>(n - 1));
    s.mean_se = s.sd / std::sqrt(static_cast<double>(n));
    std::sort(v.begin(), v.end());
    s.min = v.front();
    s.max = v.back();
    s.quantile_levels = options.quantile_levels;
    for (double p : options.quantile_levels) s.quantiles.push_back(sample_quantile(v, p));
    r.summaries.push_back(std::move(s));
  }
  return r;
}

}  // namespace icedrill::surrogate::uq
