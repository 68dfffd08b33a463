#include "icedrill/diagnose/locate.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "icedrill/core/error.h"

namespace icedrill::diagnose {
namespace {

struct Prefix {
  std::vector<double> s;
  explicit Prefix(const std::vector<double>& x) : s(x.size() + 1, 0.0) {
    for (std::size_t i = 0; i < x.size(); ++i) s[i + 1] = s[i] + x[i];
  }
  double sum(std::size_t a, std::size_t b_excl) const { return s[b_excl] - s[a]; }
};

// Recursive binary segmentation, with each step also trying an "epidemic" change (a bump
// that returns to the level it left: two change points at once), which a single split of a
// long segment cannot see when the bump is short and in the middle.
void split(const Prefix& p, std::size_t a, std::size_t b, double lrv, double penalty,
           std::size_t min_seg, std::vector<std::size_t>& starts) {
  const std::size_t n = b - a;
  if (n < 2 * min_seg || !(lrv > 0.0)) return;
  const double total = p.sum(a, b);
  const double dn = static_cast<double>(n);
  // Between-piece sum of squares of a split into pieces, relative to one mean.
  auto between = [&](std::size_t lo, std::size_t hi) {
    const double m = static_cast<double>(hi - lo);
    const double sum = p.sum(lo, hi);
    return sum * sum / m;
  };
  const double base = total * total / dn;
  double best1 = 0.0;
  std::size_t k1 = 0;
  for (std::size_t k = a + min_seg; k + min_seg <= b; ++k) {
    const double gain = (between(a, k) + between(k, b) - base) / lrv;
    if (gain > best1) {
      best1 = gain;
      k1 = k;
    }
  }
  double best2 = 0.0;
  std::size_t i2 = 0, j2 = 0;
  if (n >= 3 * min_seg) {
    // Coarser grid for long segments keeps this O(n²/stride²).
    const std::size_t stride = std::max<std::size_t>(1, n / 400);
    for (std::size_t i = a + min_seg; i + 2 * min_seg <= b; i += stride) {
      const double left = between(a, i);
      for (std::size_t j = i + min_seg; j + min_seg <= b; j += stride) {
        const double gain = (left + between(i, j) + between(j, b) - base) / lrv;
        if (gain > best2) {
          best2 = gain;
          i2 = i;
          j2 = j;
        }
      }
    }
  }
  if (best2 - best1 > penalty && best2 > 2.0 * penalty) {
    starts.push_back(i2);
    starts.push_back(j2);
    split(p, a, i2, lrv, penalty, min_seg, starts);
    split(p, i2, j2, lrv, penalty, min_seg, starts);
    split(p, j2, b, lrv, penalty, min_seg, starts);
  } else if (best1 > penalty) {
    starts.push_back(k1);
    split(p, a, k1, lrv, penalty, min_seg, starts);
    split(p, k1, b, lrv, penalty, min_seg, starts);
  }
}

double mean_of(const std::vector<double>& x, std::size_t a, std::size_t b) {
  return std::accumulate(x.begin() + static_cast<std::ptrdiff_t>(a),
                         x.begin() + static_cast<std::ptrdiff_t>(b + 1), 0.0) /
         static_cast<double>(b - a + 1);
}

}  // namespace

void LocateOptions::validate() const {
  if (!(alpha > 0.0 && alpha < 0.5)) {
    throw core::InputError("locate alpha " + std::to_string(alpha), "diagnose options",
                           "give a level in (0, 0.5)");
  }
  if (min_segment < 2) {
    throw core::InputError("locate min_segment " + std::to_string(min_segment), "diagnose options",
                           "give at least 2 samples");
  }
  if (!(penalty_factor > 0.0)) {
    throw core::InputError("locate penalty_factor", "diagnose options", "give a positive factor");
  }
}

bool LocateResult::significant() const {
  return std::any_of(sensors.begin(), sensors.end(),
                     [](const SensorLocate& s) { return !s.windows.empty(); });
}

std::vector<Segment> segment_mean(const std::vector<double>& x,
                                  const std::vector<std::size_t>& breaks, double long_run_variance,
                                  const LocateOptions& options) {
  std::vector<std::size_t> starts = {0};
  for (std::size_t b : breaks) {
    if (b > 0 && b < x.size()) starts.push_back(b);
  }
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  const Prefix p(x);
  const double penalty = options.penalty_factor * std::log(static_cast<double>(x.size()));
  // A noise-free residual (e.g. a synthetic recording against itself) has zero variance: keep
  // a floor of 1e-12 K² (1 µK sd, far below any thermocouple's resolution) so that its exact
  // steps are still found.
  long_run_variance = std::max(long_run_variance, 1e-12);
  const std::vector<std::size_t> forced = starts;
  for (std::size_t i = 0; i < forced.size(); ++i) {
    const std::size_t a = forced[i], b = i + 1 < forced.size() ? forced[i + 1] : x.size();
    split(p, a, b, long_run_variance, penalty, options.min_segment, starts);
  }
  std::sort(starts.begin(), starts.end());
  std::vector<Segment> segs;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    Segment s;
    s.first = starts[i];
    s.last = (i + 1 < starts.size() ? starts[i + 1] : x.size()) - 1;
    s.mean = mean_of(x, s.first, s.last);
    segs.push_back(s);
  }
  return segs;
}

SensorLocate locate_residual(const std::string& sensor, const std::vector<double>& residual,
                             const std::vector<double>& time_s,
                             const std::vector<PhaseSpan>& phases, const LocateOptions& options,
                             const NoiseModel* fixed_noise) {
  options.validate();
  SensorLocate out;
  out.sensor = sensor;
  out.residual = residual;
  const std::size_t n = residual.size();
  if (n < 2 * options.min_segment) {
    throw core::InputError(
        "recording has " + std::to_string(n) + " samples", "sensor " + sensor,
        "give at least " + std::to_string(2 * options.min_segment) + " samples for a diagnosis");
  }
  double ss = 0.0;
  for (double r : residual) {
    ss += r * r;
    out.max_abs = std::max(out.max_abs, std::abs(r));
  }
  out.rmse = std::sqrt(ss / static_cast<double>(n));

  std::vector<std::size_t> breaks;
  for (const auto& ph : phases) breaks.push_back(ph.first);
  // 1. Noise model from short pieces (4 × min_segment) within each phase, each with its own
  //    mean removed, so that level shifts in the residual do not masquerade as persistence (a
  //    model fitted across a shift sees ρ → 1 and then finds no change point). The pieces
  //    that straddle a shift have inflated variance: the top 10 % by variance are left out.
  // 2. Binary segmentation with that model's long-run variance.
  // 3. The model refitted on the final segments (longer pieces, better long-run variance)
  //    for the significance tests. If step 2 missed a shift, this refit is inflated by it:
  //    the tests become conservative, never liberal.
  std::vector<Segment> segs;
  NoiseOptions noise_options = options.noise;
  noise_options.detrend = options.detrend_noise;
  if (fixed_noise != nullptr) {
    out.noise = *fixed_noise;
    segs = segment_mean(residual, breaks, out.noise.long_run_variance(), options);
  } else {
    const std::size_t piece = 4 * options.min_segment;
    std::vector<std::vector<double>> pieces;
    std::vector<double> piece_var;
    for (const auto& ph : phases) {
      for (std::size_t a = ph.first; a <= ph.last; a += piece) {
        std::size_t b = std::min(ph.last, a + piece - 1);
        if (ph.last - b < piece / 2) b = ph.last;  // fold a short tail into the last piece
        std::vector<double> x(residual.begin() + static_cast<std::ptrdiff_t>(a),
                              residual.begin() + static_cast<std::ptrdiff_t>(b + 1));
        const double mu = mean_of(residual, a, b);
        double v = 0.0;
        for (double xi : x) v += (xi - mu) * (xi - mu);
        piece_var.push_back(v / static_cast<double>(x.size()));
        pieces.push_back(std::move(x));
        if (b == ph.last) break;
      }
    }
    if (pieces.size() >= 10) {
      std::vector<double> sorted = piece_var;
      std::sort(sorted.begin(), sorted.end());
      const double cut = sorted[static_cast<std::size_t>(0.9 * static_cast<double>(sorted.size()))];
      std::vector<std::vector<double>> kept;
      for (std::size_t i = 0; i < pieces.size(); ++i) {
        if (piece_var[i] <= cut) kept.push_back(std::move(pieces[i]));
      }
      pieces = std::move(kept);
    }
    out.noise = fit_noise_pooled(pieces, noise_options);
    double lrv = out.noise.long_run_variance();
    // Segment, refit the noise on the segments, and segment again while the refit says the
    // long-run variance is larger than the one used: the sequence only grows, so it stops, and
    // an initial under-estimate (short pieces, persistent noise) cannot leave spurious splits.
    auto refit_on = [&](const std::vector<Segment>& sg_list) {
      std::vector<std::vector<double>> seg_pieces;
      for (const auto& sg : sg_list) {
        seg_pieces.emplace_back(residual.begin() + static_cast<std::ptrdiff_t>(sg.first),
                                residual.begin() + static_cast<std::ptrdiff_t>(sg.last + 1));
      }
      return fit_noise_pooled(seg_pieces, noise_options);
    };
    NoiseModel refit;
    for (int it = 0; it < std::max(1, options.iterations); ++it) {
      segs = segment_mean(residual, breaks, lrv, options);
      refit = refit_on(segs);
      const double refit_lrv = refit.long_run_variance();
      if (!(refit_lrv > lrv * 1.05)) break;
      lrv = refit_lrv;
    }
    // The first pieces can also over-state the noise (pieces straddling a jump that the
    // trimming missed). Then the final segments' refit is smaller: segment once more with it
    // and test with the refit on those segments (one step only, so that an under-estimate
    // cannot feed on itself).
    if (refit.long_run_variance() < lrv / 1.05) {
      segs = segment_mean(residual, breaks, refit.long_run_variance(), options);
      refit = refit_on(segs);
    }
    out.noise = refit;
  }
  out.n_eff = out.noise.effective_sample_size(n);

  const double m = static_cast<double>(segs.size());
  for (auto& s : segs) {
    s.p_value = std::min(1.0, m * out.noise.mean_p_value(s.mean, s.last - s.first + 1));
  }
  out.segments = segs;

  auto phase_of = [&](std::size_t i) -> std::string {
    for (const auto& ph : phases) {
      if (i >= ph.first && i <= ph.last) return ph.name;
    }
    return "all";
  };
  // Merge neighbouring significant segments of the same sign within one phase into a window.
  for (std::size_t i = 0; i < segs.size();) {
    if (segs[i].p_value >= options.alpha) {
      ++i;
      continue;
    }
    std::size_t j = i;
    const bool positive = segs[i].mean > 0.0;
    while (j + 1 < segs.size() && segs[j + 1].p_value < options.alpha &&
           (segs[j + 1].mean > 0.0) == positive &&
           phase_of(segs[j + 1].first) == phase_of(segs[i].first)) {
      ++j;
    }
    Window w;
    w.sensor = sensor;
    w.phase = phase_of(segs[i].first);
    w.first = segs[i].first;
    w.last = segs[j].last;
    w.t_start = time_s[w.first];
    w.t_end = time_s[w.last];
    const std::size_t len = w.last - w.first + 1;
    w.mean_c = mean_of(residual, w.first, w.last);
    for (std::size_t k = w.first; k <= w.last; ++k) {
      if (std::abs(residual[k]) > std::abs(w.peak_c)) w.peak_c = residual[k];
    }
    w.t_statistic = w.mean_c / out.noise.mean_standard_error(len);
    w.n_eff = out.noise.effective_sample_size(len);
    w.p_value = std::min(1.0, m * out.noise.mean_p_value(w.mean_c, len));
    w.segments = j - i + 1;
    out.windows.push_back(w);
    i = j + 1;
  }
  return out;
}

LocateResult locate(const Recording& recording,
                    const std::map<std::string, std::vector<double>>& predicted,
                    const LocateOptions& options,
                    const std::map<std::string, NoiseModel>* fixed_noise) {
  LocateResult result;
  const auto phases = recording.phase_spans();
  for (const auto& sensor : recording.sensors) {
    auto it = predicted.find(sensor.name);
    if (it == predicted.end() || it->second.size() != recording.size()) {
      throw core::InternalError("locate: no prediction on the recording's times for sensor " +
                                sensor.name);
    }
    std::vector<double> r(recording.size());
    for (std::size_t i = 0; i < r.size(); ++i) r[i] = sensor.values_c[i] - it->second[i];
    const NoiseModel* fixed = nullptr;
    if (fixed_noise != nullptr) {
      auto f = fixed_noise->find(sensor.name);
      if (f != fixed_noise->end()) fixed = &f->second;
    }
    result.sensors.push_back(
        locate_residual(sensor.name, r, recording.time_s, phases, options, fixed));
  }
  return result;
}

core::Json LocateResult::to_json(const Recording& recording) const {
  core::Json out = core::Json::array();
  for (const auto& s : sensors) {
    core::Json js;
    js["sensor"] = s.sensor;
    js["rmse_c"] = s.rmse;
    js["max_abs_residual_c"] = s.max_abs;
    js["noise"] = {{"ar_order", s.noise.order()},
                   {"ar_coefficients", s.noise.phi},
                   {"rho1", s.noise.rho1},
                   {"sd_c", std::sqrt(s.noise.variance)},
                   {"innovation_sd_c", std::sqrt(s.noise.innovation_variance)},
                   {"n", recording.size()},
                   {"n_eff", s.n_eff}};
    core::Json segs = core::Json::array();
    for (const auto& g : s.segments) {
      segs.push_back({{"t_start_s", recording.time_s[g.first]},
                      {"t_end_s", recording.time_s[g.last]},
                      {"mean_residual_c", g.mean},
                      {"p_value", g.p_value}});
    }
    js["segments"] = segs;
    core::Json wins = core::Json::array();
    for (const auto& w : s.windows) {
      wins.push_back({{"phase", w.phase},
                      {"t_start_s", w.t_start},
                      {"t_end_s", w.t_end},
                      {"samples", w.last - w.first + 1},
                      {"mean_residual_c", w.mean_c},
                      {"peak_residual_c", w.peak_c},
                      {"t_statistic", w.t_statistic},
                      {"n_eff", w.n_eff},
                      {"p_value", w.p_value},
                      {"segments_merged", w.segments}});
    }
    js["windows"] = wins;
    out.push_back(js);
  }
  return out;
}

}  // namespace icedrill::diagnose
