// Locate: planted windows in autocorrelated noise are found with the right sign, phase and
// times; pure AR(1) noise yields no window at (about) the stated familywise rate.
#include "icedrill/diagnose/locate.h"

#include <cmath>
#include <cstdint>
#include <cstdio>

#include <gtest/gtest.h>

#include "icedrill/core/error.h"
#include "icedrill/core/rng.h"
#include "icedrill/diagnose/series.h"

namespace icedrill::diagnose {
namespace {

// Thermocouple-like noise: AR(1) with marginal sd `sd` plus white noise of sd `white`.
std::vector<double> noise(core::Rng& rng, std::size_t n, double phi, double sd, double white) {
  std::vector<double> x(n);
  const double innov = sd * std::sqrt(1 - phi * phi);
  double v = sd * rng.normal();
  for (auto& xi : x) {
    v = phi * v + innov * rng.normal();
    xi = v + white * rng.normal();
  }
  return x;
}

std::vector<double> times(std::size_t n, double dt) {
  std::vector<double> t(n);
  for (std::size_t i = 0; i < n; ++i) t[i] = dt * static_cast<double>(i);
  return t;
}

TEST(Locate, SegmentationFindsANoiselessStepExactly) {
  std::vector<double> x(100, 0.0);
  for (std::size_t i = 37; i < 100; ++i) x[i] = 1.0;
  const auto segs = segment_mean(x, {}, 0.01, LocateOptions{});
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_EQ(segs[1].first, 37u);
  EXPECT_DOUBLE_EQ(segs[1].mean, 1.0);
}

TEST(Locate, FindsPlantedWindowsWithSignAndTimes) {
  // Two planted shifts of 4σ (+0.8 K over 30 s, −0.8 K over 15 s; the benchmark
  // floor is a peak of 4 noise sd) in noise of marginal sd 0.2 K (AR(1) φ 0.8, plus 0.05 K
  // white), 40 noise realisations. A realisation
  // counts as located when it gives exactly two windows with the right signs whose ends are
  // within ±2 s (8 samples: the change point's position is uncertain by a few samples at
  // this signal-to-noise) of the planted ones. Measured 36/40; require ≥ 34 (85 %).
  // Extra windows come from long noise excursions when the long-run variance is
  // under-estimated (see the null test and docs/diagnose.md).
  int located = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    core::Rng rng(seed);
    const std::size_t n = 800;
    auto r = noise(rng, n, 0.8, 0.2, 0.05);
    for (std::size_t i = 200; i < 320; ++i) r[i] += 0.8;
    for (std::size_t i = 500; i < 560; ++i) r[i] -= 0.8;
    const SensorLocate s = locate_residual("bit", r, times(n, 0.25), {{"all", 0, n - 1}}, {});
    if (s.windows.size() != 2) continue;
    const Window& a = s.windows[0];
    const Window& b = s.windows[1];
    const bool ok = a.mean_c > 0 && b.mean_c < 0 && std::abs(a.t_start - 50.0) <= 2.0 &&
                    std::abs(a.t_end - 80.0) <= 2.0 && std::abs(b.t_start - 125.0) <= 2.0 &&
                    std::abs(b.t_end - 140.0) <= 2.0;
    located += ok;
    if (ok && seed == 1) {
      // Sizes within 4 standard errors of the planted ones, p-values tiny.
      EXPECT_NEAR(a.mean_c, 0.8, 4 * s.noise.mean_standard_error(120));
      EXPECT_NEAR(b.mean_c, -0.8, 4 * s.noise.mean_standard_error(60));
      EXPECT_LT(a.p_value, 1e-6);
    }
  }
  std::printf("planted windows located in %d/40 realisations\n", located);
  EXPECT_GE(located, 34);
}

TEST(Locate, ReportsTheWindowInItsPhase) {
  core::Rng rng(3);
  const std::size_t n = 400;
  auto r = noise(rng, n, 0.5, 0.1, 0.05);
  for (std::size_t i = 250; i < 400; ++i) r[i] += 0.4;  // the whole dwell phase
  const SensorLocate s =
      locate_residual("sample", r, times(n, 0.5), {{"drill", 0, 249}, {"dwell", 250, 399}}, {});
  ASSERT_EQ(s.windows.size(), 1u);
  EXPECT_EQ(s.windows[0].phase, "dwell");
  EXPECT_EQ(s.windows[0].first, 250u);  // forced break at the phase boundary
  EXPECT_EQ(s.windows[0].last, 399u);
}

TEST(Locate, PureAr1NoiseGivesNoWindowsAtTheStatedRate) {
  // alpha = 0.01 per sensor. Measured over 1000 series each (n 300 / 1000, white part
  // 0.05 K): φ 0: 1.7 % / 1.0 %, φ 0.5: 1.2 / 1.2 %, φ 0.8: 2.3 / 1.1 %, φ 0.95: 7.4 / 2.0 %
  // (at n 300 and φ 0.95, n_eff ≈ 8 and the long-run variance is poorly determined):
  // docs/diagnose.md states these.
  core::Rng rng(99);
  const double phis[] = {0.0, 0.7, 0.95};
  for (double phi : phis) {
    int with_window = 0;
    for (int rep = 0; rep < 100; ++rep) {
      const std::size_t n = 600;
      const auto r = noise(rng, n, phi, 0.2, 0.05);
      const SensorLocate s = locate_residual("bit", r, times(n, 0.25), {{"all", 0, n - 1}}, {});
      with_window += !s.windows.empty();
    }
    std::printf("phi %.2f: %d/100 null series with a window\n", phi, with_window);
    // Per φ: 100 series of 600 samples; at a true rate of 2 % a count above 6 has p ≈ 0.005.
    EXPECT_LE(with_window, 6) << "phi " << phi;
  }
}

TEST(Locate, WholeRecordingAgainstPredictionAndJson) {
  core::Rng rng(8);
  std::string text = "time_s,bit_c,phase\n";
  for (int i = 0; i < 200; ++i) {
    const double v = (i >= 100 ? 2.0 : 0.0) + 0.05 * rng.normal();
    text += std::to_string(i) + "," + std::to_string(v) + "," + (i < 100 ? "a" : "b") + "\n";
  }
  const Recording rec = parse_recording(core::parse_csv(text, "rec.csv"));
  std::map<std::string, std::vector<double>> pred{{"bit", std::vector<double>(200, 0.0)}};
  const LocateResult res = locate(rec, pred);
  ASSERT_TRUE(res.significant());
  const core::Json j = res.to_json(rec);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["windows"].size(), 1u);
  EXPECT_EQ(j[0]["windows"][0]["phase"], "b");
  EXPECT_NEAR(j[0]["windows"][0]["mean_residual_c"].get<double>(), 2.0, 0.02);
}

TEST(Series, InterpolatesLinearlyAndRefusesShortSimulations) {
  const std::vector<double> t = {0, 1, 2}, v = {0, 10, 30};
  const auto out = interpolate(t, v, {0.0, 0.5, 1.5, 2.0}, 0.0, "sim");
  EXPECT_DOUBLE_EQ(out[1], 5.0);
  EXPECT_DOUBLE_EQ(out[2], 20.0);
  EXPECT_THROW(interpolate(t, v, {2.5}, 0.1, "sim"), core::InputError);
  EXPECT_DOUBLE_EQ(interpolate(t, v, {2.05}, 0.1, "sim")[0], 30.0);
}

}  // namespace
}  // namespace icedrill::diagnose
