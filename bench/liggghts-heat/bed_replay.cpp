// Replays LIGGGHTS's frozen hot-half bed through icedrill's heat model: reads the first
// frame of dump.hot_half (positions, radii, temperatures), finds every contact from the
// geometric overlap δ (particles do not move), gives the heat model each contact's Hertz radius
// a = sqrt(r* δ) integrated over every thermal step, and prints the cold half's (x < 0) mean
// temperature at each dump time of LIGGGHTS beside LIGGGHTS's own, then the largest
// difference relative to the initial hot–cold difference.
// Usage: bed_replay dump.hot_half k c dt_mech every
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/engine/heat/heat_model.h"

namespace eh = icedrill::engine::heat;
namespace en = icedrill::engine;

struct Frame {
  long step = 0;
  std::vector<double> x, y, z, r, t;
};

std::vector<Frame> read_dump(const std::string& path) {
  std::ifstream in(path);
  std::vector<Frame> frames;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      frames.emplace_back();
      std::getline(in, line);
      frames.back().step = std::stol(line);
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      std::getline(in, line);
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      continue;
    } else if (line.rfind("ITEM:", 0) == 0) {
      for (int k = 0; k < 3; ++k) std::getline(in, line);  // box bounds
    } else if (!frames.empty()) {
      std::istringstream s(line);
      long id;
      double x, y, z, r, t;
      if (s >> id >> x >> y >> z >> r >> t) {
        auto& f = frames.back();
        f.x.push_back(x), f.y.push_back(y), f.z.push_back(z), f.r.push_back(r), f.t.push_back(t);
      }
    }
  }
  return frames;
}

int main(int argc, char** argv) {
  if (argc != 6) {
    std::cerr << "usage: bed_replay dump k c dt_mech every\n";
    return 2;
  }
  const auto frames = read_dump(argv[1]);
  const double k = std::stod(argv[2]), c = std::stod(argv[3]), dt = std::stod(argv[4]);
  const int every = std::stoi(argv[5]);
  if (frames.size() < 2) {
    std::cerr << "bed_replay: fewer than two frames in " << argv[1] << "\n";
    return 1;
  }
  const Frame& f0 = frames.front();
  const int n = static_cast<int>(f0.x.size());
  std::vector<double> mass(n), mat_dummy;
  for (int i = 0; i < n; ++i) mass[i] = 2500.0 * 4.0 / 3.0 * M_PI * std::pow(f0.r[i], 3);
  // Contacts from the geometric overlap, as LIGGGHTS sees them in the frozen bed.
  en::ThermalStepInput step;
  step.dt = dt * every;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double d = std::sqrt(std::pow(f0.x[i] - f0.x[j], 2) + std::pow(f0.y[i] - f0.y[j], 2) +
                                 std::pow(f0.z[i] - f0.z[j], 2));
      const double delta = f0.r[i] + f0.r[j] - d;
      if (delta <= 0.0) continue;
      const double rstar = f0.r[i] * f0.r[j] / (f0.r[i] + f0.r[j]);
      step.pairs.push_back({i, j, std::sqrt(rstar * delta) * step.dt, 0.0});
    }
  icedrill::core::Json s;
  s["materials"]["soil"] = {
      {"thermal_conductivity", k}, {"specific_heat", c}, {"initial_temperature_c", 100.0 - 273.15}};
  s["heat"]["terms"] = {"contact_conduction"};
  s["heat"]["contact_conduction"]["area_correction"] = false;
  s["heat"]["initial_regions"] = icedrill::core::Json::array(
      {{{"box_mm", {0.0, 1e6, -1e6, 1e6, -1e6, 1e6}}, {"temperature_c", 300.0 - 273.15}}});
  s["heat"]["thermal_dt_s"] = 0.0;
  eh::MechanicalContext ctx;
  ctx.soil_youngs_sim = 5e6;
  ctx.soil_poisson = 0.45;
  ctx.drill_youngs = 2e11;
  ctx.mechanical_dt = dt;
  ctx.drill.tip_z = 10.0;  // far above: no drill in this bed
  ctx.radius = f0.r;
  ctx.mass = mass;
  ctx.bucket_radius = 0.05;
  auto model = eh::make_heat_model(s, "bed_replay", ctx);
  std::vector<std::int32_t> mat(n, 0);
  en::ParticleView view{f0.x, f0.y, f0.z, f0.r, mass, mat};
  model->begin(view, ctx.drill);
  // Check the initial split agrees with LIGGGHTS's.
  for (int i = 0; i < n; ++i)
    if (std::abs(model->particle_temperatures()(i, 0) - f0.t[i]) > 1e-9) {
      std::cerr << "bed_replay: initial temperature of particle " << i << " differs\n";
      return 1;
    }
  auto cold_mean = [&](auto temperature) {
    double sum = 0.0;
    int count = 0;
    for (int i = 0; i < n; ++i)
      if (f0.x[i] < 0.0) sum += temperature(i), ++count;
    return sum / count;
  };
  double worst = 0.0;
  std::printf(
      "# time_s  cold_mean_liggghts_K  cold_mean_icedrill_K  diff_K  (%d particles, %zu "
      "contacts)\n",
      n, step.pairs.size());
  for (std::size_t fi = 1; fi < frames.size(); ++fi) {
    const long steps = frames[fi].step - frames[fi - 1].step;
    // One thermal step per dump interval would be coarse; step with the mechanical dt.
    en::ThermalStepInput s1 = step;
    s1.dt = dt;
    for (auto& p : s1.pairs) p.radius_time = p.radius_time / step.dt * dt;
    for (long q = 0; q < steps; ++q) {
      s1.t0 = ((frames[fi - 1].step - f0.step) + q) * dt;
      model->advance(s1, view, ctx.drill);
    }
    const auto& fr = frames[fi];
    const double lig = cold_mean([&](int i) { return fr.t[i]; });
    const double ice = cold_mean([&](int i) { return model->particle_temperatures()(i, 0); });
    worst = std::max(worst, std::abs(lig - ice) / 200.0);
    std::printf("%.5f %.6f %.6f %.6f\n", (fr.step - f0.step) * dt, lig, ice, lig - ice);
  }
  std::printf(
      "largest difference of the cold-half mean: %.4f %% of the initial hot-cold difference (limit "
      "2 %%)\n",
      100.0 * worst);
  return worst <= 0.02 ? 0 : 1;
}
