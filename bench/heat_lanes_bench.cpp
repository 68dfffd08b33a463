// Cost of one thermal step of the heat model on a 20,000-particle bed with 6 contacts per
// particle and 400 drill contacts, for 1 and 30 lanes and with the paper's terms. The
// mechanics calls it once per substeps() mechanical steps; bench/README.md relates it to a
// mechanical step.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/heat/heat_model.h"

namespace {

namespace eh = icedrill::engine::heat;
namespace en = icedrill::engine;
using icedrill::core::Json;

struct Fixture {
  std::vector<double> x, y, z, r, m;
  std::vector<std::int32_t> mat;
  en::ThermalStepInput in;
  eh::MechanicalContext ctx;

  explicit Fixture(int n) {
    // A cubic lattice (spacing 2 r) holding n particles; neighbours in x, y, z touch.
    const int side = static_cast<int>(std::ceil(std::cbrt(n)));
    const double rad = 0.9e-3, s = 2 * rad;
    for (int i = 0; i < n; ++i) {
      const int a = i % side, b = (i / side) % side, c = i / (side * side);
      x.push_back((a - side / 2) * s);
      y.push_back((b - side / 2) * s);
      z.push_back(c * s);
      r.push_back(rad);
      m.push_back(3000.0 * 4.0 / 3.0 * std::numbers::pi * rad * rad * rad);
      mat.push_back(0);
    }
    in.dt = 1e-3;
    for (int i = 0; i < n; ++i) {
      const int a = i % side, b = (i / side) % side;
      if (a + 1 < side && i + 1 < n) in.pairs.push_back({i, i + 1, 3e-5 * in.dt, 1e-9});
      if (b + 1 < side && i + side < n) in.pairs.push_back({i, i + side, 3e-5 * in.dt, 1e-9});
      if (i + side * side < n) in.pairs.push_back({i, i + side * side, 3e-5 * in.dt, 1e-9});
    }
    for (int k = 0; k < 400; ++k) in.drill.push_back({(k * 37) % n, k % 30, 4e-5 * in.dt, 1e-7});
    in.torque_omega_mean = 1.0;
    ctx.soil_youngs_sim = 1e8;
    ctx.drill_youngs = 2e11;
    ctx.mechanical_dt = 5e-6;
    ctx.drill.tip_z = 0.02;
    ctx.bed_top_z = z.back();
    ctx.bucket_radius = side * rad;
    ctx.radius = r;
    ctx.mass = m;
  }
  en::ParticleView view() const { return {x, y, z, r, m, mat}; }
};

Json scenario(int lanes, const Json& terms) {
  Json s;
  s["heat"]["terms"] = terms;
  if (lanes > 1) {
    Json list = Json::array();
    for (int l = 0; l < lanes; ++l)
      list.push_back({{"name", "lane" + std::to_string(l)},
                      {"set",
                       {{"materials.soil.thermal_conductivity", 1.0 + 3.0 * l},
                        {"materials.soil.specific_heat", 200.0 + 25.0 * l}}}});
    s["heat"]["lanes"] = list;
  }
  return s;
}

void run(benchmark::State& state, const Json& terms) {
  static const Fixture fx(20000);
  const int lanes = static_cast<int>(state.range(0));
  auto model = eh::make_heat_model(scenario(lanes, terms), "bench", fx.ctx);
  model->begin(fx.view(), fx.ctx.drill);
  en::ThermalStepInput in = fx.in;
  int k = 0;
  for (auto _ : state) {
    in.t0 = k++ * in.dt;
    model->advance(in, fx.view(), fx.ctx.drill);
  }
  state.counters["lanes"] = lanes;
  state.counters["contacts"] = static_cast<double>(fx.in.pairs.size());
}

void BM_HeatStepPaperTerms(benchmark::State& state) {
  run(state, {"contact_conduction", "drill_conduction", "friction", "drill_axial"});
}
void BM_HeatStepConductionOnly(benchmark::State& state) {
  run(state, {"contact_conduction"});
}

BENCHMARK(BM_HeatStepPaperTerms)->Arg(1)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HeatStepConductionOnly)->Arg(1)->Arg(30)->Unit(benchmark::kMillisecond);

}  // namespace
