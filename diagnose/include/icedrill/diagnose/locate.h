// Locate: where, per sensor and phase, does a recording differ significantly from a
// simulation? Residuals against the baseline on the recording's times, an autocorrelation-aware
// noise model (noise_model.h), change points in the residual mean by binary segmentation with a
// BIC-type penalty on the long-run variance, and significant windows with their statistics.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/diagnose/noise_model.h"
#include "icedrill/diagnose/recording.h"

namespace icedrill::diagnose {

struct LocateOptions {
  // Familywise level per sensor: the chance that pure noise yields any window on a sensor.
  double alpha = 0.01;
  // Shortest segment in samples (a change point closer than this to another is not sought).
  std::size_t min_segment = 8;
  // Split a segment when the drop in cost n1 n2/n (m1 − m2)² / σ²_LR exceeds
  // penalty_factor · ln N (N samples of the sensor): BIC's ln N per added mean, ×3 because the
  // change point's position is also chosen (the maximum of a CUSUM process over positions).
  double penalty_factor = 3.0;
  int iterations = 6;
  // Estimate the noise from linearly detrended pieces and segments: a smooth (thermal)
  // mismatch is then not mistaken for persistent noise. Off, a level-shift model.
  bool detrend_noise = true;  // noise model ↔ segmentation refinements
  NoiseOptions noise;
  void validate() const;  // InputError naming the field
};

struct Segment {
  std::size_t first = 0, last = 0;  // inclusive sample indices
  double mean = 0.0;
  double p_value = 1.0;  // Bonferroni-adjusted over the sensor's segments
};

struct Window {
  std::string sensor, phase;
  std::size_t first = 0, last = 0;
  double t_start = 0.0, t_end = 0.0;  // s
  double mean_c = 0.0;                // mean residual (recording − simulation), K
  double peak_c = 0.0;                // signed residual of largest magnitude in the window, K
  double t_statistic = 0.0;           // mean / its AR-corrected standard error
  double n_eff = 0.0;                 // effective samples in the window
  double p_value = 1.0;               // Bonferroni-adjusted two-sided
  std::size_t segments = 1;           // change-point segments merged into this window
};

struct SensorLocate {
  std::string sensor;
  std::vector<double> residual;  // recording − simulation at the recording's times, K
  NoiseModel noise;              // fitted on residuals minus their segment means
  std::vector<Segment> segments;
  std::vector<Window> windows;
  double rmse = 0.0, max_abs = 0.0;
  double n_eff = 0.0;
};

struct LocateResult {
  std::vector<SensorLocate> sensors;
  bool significant() const;  // any window on any sensor
  core::Json to_json(const Recording& recording) const;
};

// Piecewise-constant segmentation of x (binary segmentation). `breaks` are forced segment
// starts (e.g. phase boundaries); `long_run_variance` scales the cost.
std::vector<Segment> segment_mean(const std::vector<double>& x,
                                  const std::vector<std::size_t>& breaks, double long_run_variance,
                                  const LocateOptions& options);

// One sensor's residual analysis; `phases` give forced breaks and window labels.
// With `fixed_noise`, that noise model is used as it is (no estimation from the residual).
SensorLocate locate_residual(const std::string& sensor, const std::vector<double>& residual,
                             const std::vector<double>& time_s,
                             const std::vector<PhaseSpan>& phases, const LocateOptions& options,
                             const NoiseModel* fixed_noise = nullptr);

// Every sensor of the recording against `predicted` (same sensors, on the recording's times).
// `fixed_noise`: per-sensor noise models to use instead of estimating them (e.g. the noise
// model of a fit that explains the mismatch; a smooth mismatch otherwise reads as persistence).
LocateResult locate(const Recording& recording,
                    const std::map<std::string, std::vector<double>>& predicted,
                    const LocateOptions& options = {},
                    const std::map<std::string, NoiseModel>* fixed_noise = nullptr);

}  // namespace icedrill::diagnose
