// Response-surface benchmarks: one full analysis of a 30-run, 15-term CCD fit (QR fit, Type I
// and III ANOVA, fit statistics, coefficient table, per-run diagnostics, run checks) and
// batch prediction (mean and standard error) from a model.
#include <benchmark/benchmark.h>

#include <cmath>

#include "icedrill/core/rng.h"
#include "icedrill/surrogate/model.h"
#include "icedrill/surrogate/response_surface.h"
#include "icedrill/surrogate/run_checks.h"

namespace sg = icedrill::surrogate;

namespace {

sg::RsmData ccd_data() {
  icedrill::core::Rng rng(7);
  sg::RsmData d;
  d.actual.resize(30, 4);
  d.y.resize(30);
  int r = 0;
  for (int i = 0; i < 16; ++i, ++r)
    for (int j = 0; j < 4; ++j) d.actual(r, j) = (i >> j) & 1 ? 1.0 : -1.0;
  for (int j = 0; j < 4; ++j)
    for (double s : {-2.0, 2.0}) {
      d.actual.row(r).setZero();
      d.actual(r++, j) = s;
    }
  for (; r < 30; ++r) d.actual.row(r).setZero();
  for (int i = 0; i < 30; ++i) {
    d.y(i) = -120 + 5 * d.actual(i, 0) - 3 * d.actual(i, 1) * d.actual(i, 1) + rng.normal();
    d.runs.push_back(std::to_string(i + 1));
  }
  for (const char* n : {"Kp", "Cp", "Kg", "Cg"}) d.factors.push_back({n, "", 0.0, 1.0});
  return d;
}

void BM_FitAnovaDiagnostics_30x15(benchmark::State& state) {
  const sg::RsmData d = ccd_data();
  const auto terms = sg::terms_of_order("quadratic", 4);
  for (auto _ : state) {
    sg::ResponseSurfaceFit fit(d, terms);
    auto a3 = fit.anova(sg::AnovaType::partial);
    auto a1 = fit.anova(sg::AnovaType::sequential);
    auto s = fit.statistics();
    auto c = fit.coefficients();
    auto diag = fit.diagnostics();
    benchmark::DoNotOptimize(a3.data());
    benchmark::DoNotOptimize(a1.data());
    benchmark::DoNotOptimize(s.press);
    benchmark::DoNotOptimize(c.data());
    benchmark::DoNotOptimize(diag.data());
  }
}
BENCHMARK(BM_FitAnovaDiagnostics_30x15)->Unit(benchmark::kMicrosecond);

void BM_FitWithRunChecks_30x15(benchmark::State& state) {
  const sg::RsmData d = ccd_data();
  const auto terms = sg::terms_of_order("quadratic", 4);
  for (auto _ : state) {
    sg::ResponseSurfaceFit fit(d, terms);
    auto flags = sg::check_runs(fit, {});
    benchmark::DoNotOptimize(flags.data());
  }
}
BENCHMARK(BM_FitWithRunChecks_30x15)->Unit(benchmark::kMicrosecond);

void BM_PredictBatch(benchmark::State& state) {
  const sg::Model m =
      sg::ResponseSurfaceFit(ccd_data(), sg::terms_of_order("quadratic", 4)).model();
  const Eigen::Index n = state.range(0);
  icedrill::core::Rng rng(11);
  Eigen::MatrixXd pts(n, 4);
  for (Eigen::Index i = 0; i < n; ++i)
    for (int j = 0; j < 4; ++j) pts(i, j) = rng.uniform(-2, 2);
  Eigen::VectorXd mean, se;
  const bool with_se = state.range(1) != 0;
  for (auto _ : state) {
    m.predict_batch(pts, mean, with_se ? &se : nullptr);
    benchmark::DoNotOptimize(mean.data());
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_PredictBatch)->Args({100000, 0})->Args({100000, 1})->Unit(benchmark::kMillisecond);

}  // namespace
