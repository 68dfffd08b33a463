// Design generation costs: the maximin Latin hypercube search (the only design whose cost
// grows beyond the run count) against a random hypercube, and a full CCD with CSV output.
#include <benchmark/benchmark.h>

#include "icedrill/doe/ccd.h"
#include "icedrill/doe/latin_hypercube.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> coded_factors(std::size_t k) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back({std::string(1, char('A' + i)), "", -1, 1});
  return f;
}

void BM_Lhs(benchmark::State& state, LhsMethod method) {
  const auto factors = coded_factors(static_cast<std::size_t>(state.range(1)));
  LhsOptions o;
  o.runs = static_cast<int>(state.range(0));
  o.method = method;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    o.seed = seed++;
    benchmark::DoNotOptimize(latin_hypercube(factors, o));
  }
}

void BM_LhsRandom(benchmark::State& state) {
  BM_Lhs(state, LhsMethod::kRandom);
}
void BM_LhsMaximin(benchmark::State& state) {
  BM_Lhs(state, LhsMethod::kMaximin);
}
BENCHMARK(BM_LhsRandom)
    ->Args({30, 4})
    ->Args({100, 8})
    ->Args({1000, 10})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LhsMaximin)
    ->Args({30, 4})
    ->Args({100, 8})
    ->Args({1000, 10})
    ->Unit(benchmark::kMillisecond);

void BM_CcdToCsv(benchmark::State& state) {
  const auto factors = coded_factors(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    Design d = central_composite(factors, CcdOptions{});
    assign_run_order(d, true, 1);
    benchmark::DoNotOptimize(to_csv(d));
  }
}
BENCHMARK(BM_CcdToCsv)->Arg(4)->Arg(10)->Unit(benchmark::kMicrosecond);

}  // namespace
