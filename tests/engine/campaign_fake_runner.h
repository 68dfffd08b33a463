// TEST DOUBLE, not a simulator: a GroupRunner that returns made-up, deterministic probe series
// computed from each lane's thermal settings and the run's mechanical settings, so the
// campaign logic (grouping, journal, resume, results table) is testable without the DEM engine.
#pragma once

#include <chrono>
#include <cmath>
#include <thread>

#include "icedrill/core/atomic_file.h"
#include "icedrill/engine/campaign/campaign.h"
#include "icedrill/engine/campaign/parameter_map.h"

namespace icedrill::testing {

class FakeRunner : public engine::campaign::GroupRunner {
 public:
  int calls = 0;
  int sleep_ms = 0;  // per run, so that a test can kill the process halfway
  std::vector<engine::campaign::GroupSpec> seen;

  // The made-up bit temperature of a lane: a smooth function of time and of the settings.
  static double fake_bit(double t, double k, double c, double rpm, long long seed) {
    return -180.0 + (rpm / 10.0 + 0.01 * double(seed)) * (1.0 - std::exp(-t / (c / k + 1.0)));
  }
  static double fake_sample(double t, double k, double c, double rpm, long long seed) {
    return fake_bit(t, k, c, rpm, seed) - 20.0 - 0.1 * k;
  }

  engine::campaign::GroupResult run(const engine::campaign::GroupSpec& spec) override {
    ++calls;
    seen.push_back(spec);
    if (sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    const auto& sc = spec.scenario;
    const double rpm = sc["protocol"]["rpm"].get<double>();
    const long long seed = sc["bed"]["seed"].get<long long>();
    engine::campaign::GroupResult r;
    r.mean_torque_nm = 0.01 * rpm + 0.001 * double(seed);
    for (const auto& lane : sc["heat"]["lanes"]) {
      double k = sc["materials"]["soil"]["thermal_conductivity"].get<double>();
      double c = sc["materials"]["drill"]["specific_heat"].get<double>();
      const auto& set = lane["set"];
      if (set.contains("materials.soil.thermal_conductivity"))
        k = set["materials.soil.thermal_conductivity"].get<double>();
      if (set.contains("materials.drill.specific_heat"))
        c = set["materials.drill.specific_heat"].get<double>();
      engine::campaign::LaneSeries l;
      l.name = lane["name"].get<std::string>();
      for (int i = 0; i <= 100; ++i) {
        const double t = i * 1.0;  // 0 .. 100 s, 1 s apart
        l.time_s.push_back(t);
        l.bit_c.push_back(fake_bit(t, k, c, rpm, seed));
        l.sample_c.push_back(fake_sample(t, k, c, rpm, seed));
      }
      l.sample_peak_c = l.sample_c.back() + 1.0;
      l.ice_lost_kg = 1e-9 * k;
      r.lanes.push_back(l);
    }
    // Stands in for the run file (the campaign counts a run as done only when it exists).
    core::write_file_atomic(spec.h5_path, "fake run file (test double)\n");
    return r;
  }
};

}  // namespace icedrill::testing
