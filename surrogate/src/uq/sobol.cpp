#include "icedrill/surrogate/uq/sobol.h"

#include <cmath>

#include <Eigen/Dense>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"

namespace icedrill::surrogate::uq {

namespace {

// The row-wise ingredients of both estimators for one output and one input: the index is
// mean(g) / mean(q) with g the numerator term and q the variance term of each row.
struct Estimate {
  double value, se;
};

double mean_of(const Eigen::ArrayXd& v) {
  return v.mean();
}

// Delta method for the ratio of two sample means: Var(ḡ/q̄) ≈ (1/N) [σ_g²/Q² − 2 G σ_gq / Q³ +
// G² σ_q² / Q⁴] with G = mean(g), Q = mean(q).
Estimate ratio_with_asymptotic_se(const Eigen::ArrayXd& g, const Eigen::ArrayXd& q) {
  const double n = static_cast<double>(g.size());
  const double G = mean_of(g), Q = mean_of(q);
  const Eigen::ArrayXd dg = g - G, dq = q - Q;
  const double vg = dg.square().sum() / (n - 1), vq = dq.square().sum() / (n - 1);
  const double cgq = (dg * dq).sum() / (n - 1);
  const double var =
      (vg / (Q * Q) - 2.0 * G * cgq / (Q * Q * Q) + G * G * vq / (Q * Q * Q * Q)) / n;
  return {G / Q, std::sqrt(std::max(var, 0.0))};
}

}  // namespace

void SobolOptions::validate() const {
  if (base_samples < 16 || base_samples > 10'000'000) {
    throw core::InputError(
        "Sobol base sample count " + std::to_string(base_samples) + " is out of range",
        "Sobol options", "give between 16 and 10000000");
  }
  if (error_method == SobolErrorMethod::kBootstrap &&
      (bootstrap_resamples < 10 || bootstrap_resamples > 100000)) {
    throw core::InputError(
        "bootstrap resample count " + std::to_string(bootstrap_resamples) + " is out of range",
        "Sobol options", "give between 10 and 100000");
  }
}

core::Json SobolResult::to_json() const {
  core::Json idx = core::Json::array();
  for (const auto& s : indices) {
    idx.push_back({{"name", s.name},
                   {"first_order", s.first},
                   {"first_order_se", s.first_se},
                   {"total", s.total},
                   {"total_se", s.total_se}});
  }
  return {
      {"output", output},
      {"mean", mean},
      {"variance", variance},
      {"base_samples", base_samples},
      {"evaluations", evaluations},
      {"estimators", "Saltelli 2010 (first order), Jansen 1999 (total)"},
      {"standard_error", error_method == SobolErrorMethod::kBootstrap ? "bootstrap" : "asymptotic"},
      {"indices", idx}};
}

std::vector<SobolResult> sobol_indices(const std::vector<FactorDistribution>& inputs,
                                       const std::vector<std::string>& output_names,
                                       const VectorModel& model, const SobolOptions& options) {
  options.validate();
  if (inputs.empty()) {
    throw core::InputError("no input distributions", "Sobol indices",
                           "give at least one distribution (--dist NAME=uniform(a,b))");
  }
  const std::size_t n = options.base_samples, k = inputs.size(), m = output_names.size();
  const auto N = static_cast<Eigen::Index>(n);
  core::Rng rng(options.seed);
  Eigen::MatrixXd A(N, static_cast<Eigen::Index>(k)), B(N, static_cast<Eigen::Index>(k));
  // A and B are drawn row by row from one stream: row j of A, then row j of B.
  for (Eigen::Index r = 0; r < N; ++r) {
    for (std::size_t c = 0; c < k; ++c)
      A(r, static_cast<Eigen::Index>(c)) = inputs[c].dist.sample(rng);
    for (std::size_t c = 0; c < k; ++c)
      B(r, static_cast<Eigen::Index>(c)) = inputs[c].dist.sample(rng);
  }
  auto eval = [&](const Eigen::MatrixXd& X, Eigen::MatrixXd& Y) {
    Y.resize(N, static_cast<Eigen::Index>(m));
    std::vector<double> x(k);
    for (Eigen::Index r = 0; r < N; ++r) {
      for (std::size_t c = 0; c < k; ++c) x[c] = X(r, static_cast<Eigen::Index>(c));
      const auto y = model(x);
      if (y.size() != m) {
        throw core::InternalError("model returned " + std::to_string(y.size()) +
                                  " outputs, expected " + std::to_string(m));
      }
      for (std::size_t o = 0; o < m; ++o) Y(r, static_cast<Eigen::Index>(o)) = y[o];
    }
  };
  Eigen::MatrixXd fA, fB;
  eval(A, fA);
  eval(B, fB);
  std::vector<Eigen::MatrixXd> fAB(k);
  for (std::size_t i = 0; i < k; ++i) {
    Eigen::MatrixXd ABi = A;
    ABi.col(static_cast<Eigen::Index>(i)) = B.col(static_cast<Eigen::Index>(i));
    eval(ABi, fAB[i]);
  }

  std::vector<SobolResult> results;
  for (std::size_t o = 0; o < m; ++o) {
    const auto oc = static_cast<Eigen::Index>(o);
    SobolResult res;
    res.output = output_names[o];
    res.base_samples = n;
    res.evaluations = n * (k + 2);
    res.error_method = options.error_method;
    // Centring by the pooled mean leaves the estimands unchanged and removes the large
    // f0 · (f(A_B) − f(A)) term from the first-order estimator's variance.
    const double mu = 0.5 * (fA.col(oc).mean() + fB.col(oc).mean());
    const Eigen::ArrayXd a = fA.col(oc).array() - mu, b = fB.col(oc).array() - mu;
    const Eigen::ArrayXd q = 0.5 * (a.square() + b.square());
    res.mean = mu;
    res.variance = q.mean();
    if (!(res.variance > 0.0)) {
      throw core::InputError(
          "output '" + res.output + "' does not vary over the input distributions", "Sobol indices",
          "Sobol indices are undefined for a constant output");
    }
    std::vector<Eigen::ArrayXd> g1(k), gt(k);
    for (std::size_t i = 0; i < k; ++i) {
      const Eigen::ArrayXd ab = fAB[i].col(oc).array() - mu;
      g1[i] = b * (ab - a);
      gt[i] = 0.5 * (a - ab).square();
      SobolIndex s;
      s.name = inputs[i].name;
      const Estimate e1 = ratio_with_asymptotic_se(g1[i], q);
      const Estimate et = ratio_with_asymptotic_se(gt[i], q);
      s.first = e1.value;
      s.first_se = e1.se;
      s.total = et.value;
      s.total_se = et.se;
      res.indices.push_back(s);
    }
    if (options.error_method == SobolErrorMethod::kBootstrap) {
      // Resample rows with replacement; the spread of the re-estimated indices is the SE.
      const std::size_t nb = options.bootstrap_resamples;
      core::Rng brng = core::Rng::substream(options.seed, 1000 + o);
      Eigen::MatrixXd est1(static_cast<Eigen::Index>(nb), static_cast<Eigen::Index>(k));
      Eigen::MatrixXd estt(static_cast<Eigen::Index>(nb), static_cast<Eigen::Index>(k));
      std::vector<Eigen::Index> rows(n);
      for (std::size_t bi = 0; bi < nb; ++bi) {
        for (auto& r : rows) r = static_cast<Eigen::Index>(brng.below(n));
        double sq = 0;
        for (auto r : rows) sq += q(r);
        for (std::size_t i = 0; i < k; ++i) {
          double s1 = 0, st = 0;
          for (auto r : rows) {
            s1 += g1[i](r);
            st += gt[i](r);
          }
          est1(static_cast<Eigen::Index>(bi), static_cast<Eigen::Index>(i)) = s1 / sq;
          estt(static_cast<Eigen::Index>(bi), static_cast<Eigen::Index>(i)) = st / sq;
        }
      }
      auto sd = [&](const Eigen::VectorXd& v) {
        return std::sqrt((v.array() - v.mean()).square().sum() / static_cast<double>(v.size() - 1));
      };
      for (std::size_t i = 0; i < k; ++i) {
        res.indices[i].first_se = sd(est1.col(static_cast<Eigen::Index>(i)));
        res.indices[i].total_se = sd(estt.col(static_cast<Eigen::Index>(i)));
      }
    }
    results.push_back(std::move(res));
  }
  return results;
}

}  // namespace icedrill::surrogate::uq
