// Synthetic rig recordings for the diagnose tests: a truth run of the lumped surrogate
// (finer step, a seed-dependent power ripple the baseline lacks) plus thermocouple noise
// (AR(1) + white), a sensor offset and quantisation, as the benchmark prescribes.
#pragma once

#include <cmath>
#include <cstdint>
#include <string>

#include "icedrill/core/rng.h"
#include "icedrill/diagnose/recording.h"
#include "lumped_simulator.h"

namespace icedrill::diagnose::testing {

struct NoiseSpec {
  double white = 0.05, ar_sd = 0.08, phi = 0.9, quantum = 0.05;
  double offset_bit = 0.15, offset_sample = -0.1;
};

// A recording of `truth` with thermocouple noise, an offset and quantisation.
inline Recording make_recording(const Series& truth, std::uint64_t seed, const NoiseSpec& ns = {}) {
  core::Rng rng(seed);
  Recording rec;
  rec.source = "synthetic";
  rec.time_s = truth.time_s;
  for (const std::string name : {"bit", "sample"}) {
    SensorSeries s;
    s.name = name;
    s.column = name + "_c";
    const double innov = ns.ar_sd * std::sqrt(1 - ns.phi * ns.phi);
    double ar = ns.ar_sd * rng.normal();
    const double off = name == "bit" ? ns.offset_bit : ns.offset_sample;
    for (double v : truth.sensors_c.at(name)) {
      ar = ns.phi * ar + innov * rng.normal();
      const double y = v + off + ar + ns.white * rng.normal();
      s.values_c.push_back(ns.quantum * std::round(y / ns.quantum));
    }
    rec.sensors.push_back(std::move(s));
  }
  for (double t : rec.time_s) rec.phase.push_back(t < 80.0 ? "drill" : "dwell");
  return rec;
}

inline Series truth_run(const SimSettings& hidden, std::uint64_t seed,
                        LumpedTruthExtras extras = {}) {
  // The truth differs from the baseline's model beyond the hidden effect: a 5× finer step and
  // a seed-dependent ripple of the power (the stand-in for a different bed seed).
  core::Rng rng(seed * 7919 + 1);
  extras.ripple = 0.02 + 0.02 * rng.uniform();
  extras.ripple_period_s = 5.0 + 5.0 * rng.uniform();
  LumpedSimulator truth({}, 0.01, 0.5, 120.0, extras);
  return truth.run(hidden);
}

}  // namespace icedrill::diagnose::testing
