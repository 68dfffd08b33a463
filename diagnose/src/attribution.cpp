#include "icedrill/diagnose/attribution.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numeric>
#include <sstream>
#include <utility>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_min.h>
#include <gsl/gsl_multimin.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <gsl/gsl_roots.h>
#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "icedrill/core/error.h"

namespace icedrill::diagnose {
namespace {

using Prediction = std::map<std::string, std::vector<double>>;
constexpr double kChi2_95_1 = 3.841458820694124;  // χ²₁ 95 % quantile (profile interval)
constexpr double kZ975 = 1.959963984540054;

// Per-sensor statistics of one residual that do not depend on how it was whitened: RMSE and
// largest error of recording − prediction − offset over the objective's rows, the
// dispersion of the whitened innovations and their Ljung–Box test. With after_ar the test is
// on the innovations after an AR(p) fit of what the noise model left in them (order by AIC,
// df = lags − p): a portmanteau test of that fit instead of whiteness itself.
void add_residual_stats(FitStats& st, const std::string& sensor, const std::vector<double>& e,
                        double offset, const std::vector<double>& innov, bool after_ar) {
  double sq = 0.0, mx = 0.0;
  for (double v : e) {
    sq += (v - offset) * (v - offset);
    mx = std::max(mx, std::abs(v - offset));
  }
  st.rmse_c[sensor] = std::sqrt(sq / static_cast<double>(e.size()));
  st.max_abs_c[sensor] = mx;
  st.max_abs_all_c = std::max(st.max_abs_all_c, mx);
  st.rmse_all_c += sq;
  LjungBox lb;
  bool tested = false;
  if (innov.size() >= 30) {
    const NoiseModel left = fit_noise(innov);
    if (left.variance > 0.0) {
      st.dispersion = std::max(st.dispersion, left.long_run_variance() / left.variance);
    }
    if (after_ar && left.order() > 0) {
      std::vector<double> c(innov);
      for (double& v : c) v -= left.mean;
      lb = ljung_box(prewhiten(c, left.phi), 20, left.order());
      tested = true;
    }
  }
  if (!tested) lb = ljung_box(innov, 20, 0);
  if (st.whiteness.lags == 0 || lb.p_value < st.whiteness.p_value) st.whiteness = lb;
}

// d x/dt on the recording's times (central differences, one-sided at the ends).
std::vector<double> time_derivative(const std::vector<double>& x, const std::vector<double>& t) {
  const std::size_t n = x.size();
  std::vector<double> d(n, 0.0);
  if (n < 2) return d;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t lo = i == 0 ? 0 : i - 1, hi = i + 1 < n ? i + 1 : n - 1;
    d[i] = (x[hi] - x[lo]) / (t[hi] - t[lo]);
  }
  return d;
}

// x delayed by `delay` s on its times t: the value at t_i − delay, linear between samples and
// continued with the first and last slopes beyond the ends (as the first-order delay does: a
// curve that already moves at the start, e.g. under a convective loss, keeps moving).
std::vector<double> delayed_on(const std::vector<double>& x, const std::vector<double>& t,
                               double delay) {
  const std::size_t n = x.size();
  if (n < 2) return x;
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double at = t[i] - delay;
    std::size_t hi = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), at) - t.begin());
    hi = std::min(std::max<std::size_t>(hi, 1), n - 1);
    const std::size_t lo = hi - 1;
    const double w = (at - t[lo]) / (t[hi] - t[lo]);
    out[i] = x[lo] + w * (x[hi] - x[lo]);
  }
  return out;
}

// A floor on σ² keeps a noiseless synthetic fit finite (1e-12 K² is far below any
// thermocouple's resolution).
constexpr double kVarianceFloor = 1e-12;
// Steps per 4 timing sd of the exact delay's start scan (docs/diagnose.md, "Bed realisation").
constexpr int kTimingScan = 16;

// Brent's method (GSL) on f from the bracket lo < m < hi, f(m) below both ends, until the
// bracket is narrower than `tol` or after `iterations`.
double brent_minimum(const std::function<double(double)>& f, double lo, double m, double hi,
                     double f_lo, double f_m, double f_hi, double tol, int iterations) {
  gsl_function F;
  F.function = [](double x, void* self) {
    return (*static_cast<const std::function<double(double)>*>(self))(x);
  };
  F.params = const_cast<std::function<double(double)>*>(&f);
  gsl_min_fminimizer* s = gsl_min_fminimizer_alloc(gsl_min_fminimizer_brent);
  gsl_min_fminimizer_set_with_values(s, &F, m, f_m, lo, f_lo, hi, f_hi);
  for (int it = 0; it < iterations; ++it) {
    if (gsl_min_fminimizer_iterate(s) != GSL_SUCCESS) break;
    const double a = gsl_min_fminimizer_x_lower(s), b = gsl_min_fminimizer_x_upper(s);
    if (gsl_min_test_interval(a, b, tol, 0.0) == GSL_SUCCESS) break;
  }
  const double x = gsl_min_fminimizer_x_minimum(s);
  gsl_min_fminimizer_free(s);
  return x;
}

// The minimum of a 1-D criterion f(b) over b ∈ [−4, 4] (a delay in timing sd): a scan in
// steps of 4/kTimingScan (plus `also`, the previous optimum), then Brent's method between the
// best point's neighbours (GSL).
double minimise_delay(const std::function<double(double)>& f, double also) {
  const double h = 4.0 / kTimingScan;
  double best = also, best_f = f(also);
  for (int k = -kTimingScan; k <= kTimingScan; ++k) {
    const double b = h * k;
    const double v = f(b);
    if (v < best_f) {
      best_f = v;
      best = b;
    }
  }
  const double lo = std::max(-4.0, best - h), hi = std::min(4.0, best + h);
  const double f_lo = f(lo), f_hi = f(hi);
  if (!(best_f < f_lo && best_f < f_hi)) return f_lo < best_f ? lo : (f_hi < best_f ? hi : best);
  return brent_minimum(f, lo, best, hi, f_lo, best_f, f_hi, 1e-4, 40);
}

// −2 log L of a prediction: per sensor, residual e = y − p on rows [0, rows), prewhitened
// with that sensor's fixed AR coefficients; the offset (a constant in e) becomes the mean of
// the whitened residual (the whitened constant is the constant 1 − Σφ), and σ² is profiled.
struct Objective {
  const Recording* rec = nullptr;
  std::map<std::string, NoiseModel> noise;
  // When set (after the noise refinement): whiten with the AR(1)+white state-space model by
  // Kalman filtering instead of the AR(p) filter.
  std::map<std::string, Ar1PlusWhite> state_space;
  std::size_t rows = 0;
  // Bed-realisation ensemble (empty without one): `shift` moves a prediction from the primary
  // bed to the ensemble mean; `shapes` are the members' deviations from that mean, scaled so
  // that Σ_j s_j s_jᵀ is the covariance of a new realisation about the mean (random effects
  // β_j ~ N(0, 1)). Full recording length, per sensor.
  Prediction shift;
  std::vector<Prediction> shapes;
  // The same members' deviations with their delays left in (scaled alike): what a new bed
  // does to an estimate, for the bed's share of the intervals.
  std::vector<Prediction> full_deviations;
  // Contact timing (docs/diagnose.md, "Bed realisation"): one more random effect, a shift in
  // time of the whole prediction, δ ~ N(0, timing_sd_s²), to first order −δ dp/dt with p the
  // prediction moved to the ensemble mean; 0 without an ensemble. `times` are the recording's.
  double timing_sd_s = 0.0;
  const std::vector<double>* times = nullptr;
  // The delay to first order (−δ dp/dt) instead of the exact shift; the members' delays alike.
  bool linear_timing = false;
  // Ljung–Box after an AR(p) fit of the innovations (AttributionOptions::whiteness_after_ar).
  bool whiteness_after_ar = true;

  static std::vector<double> moved(const std::vector<double>& p, const std::vector<double>& sh) {
    std::vector<double> q(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) q[i] = p[i] + sh[i];
    return q;
  }

  FitStats evaluate(const Prediction& pred) const {
    if (!shapes.empty()) return evaluate_with_realisations(pred);
    FitStats st;
    for (const auto& sensor : rec->sensors) {
      const auto& p = pred.at(sensor.name);
      std::vector<double> e(rows);
      for (std::size_t i = 0; i < rows; ++i) e[i] = sensor.values_c[i] - p[i];
      std::vector<double> innov;
      double offset = 0.0, log_det = 0.0;
      auto ss_it = state_space.find(sensor.name);
      if (ss_it != state_space.end()) {
        // GLS offset: the filter is linear, so the innovations of e − c are those of e minus
        // c times those of a constant 1.
        const std::vector<double> ze = standardized_innovations(e, ss_it->second, log_det);
        double ld1 = 0.0;
        const std::vector<double> z1 =
            standardized_innovations(std::vector<double>(rows, 1.0), ss_it->second, ld1);
        double num = 0.0, den = 0.0;
        for (std::size_t i = 0; i < rows; ++i) {
          num += ze[i] * z1[i];
          den += z1[i] * z1[i];
        }
        offset = den > 0.0 ? num / den : 0.0;
        innov.resize(rows);
        for (std::size_t i = 0; i < rows; ++i) innov[i] = ze[i] - offset * z1[i];
      } else {
        const auto& phi = noise.at(sensor.name).phi;
        const std::vector<double> w = prewhiten(e, phi);
        const double sphi = std::accumulate(phi.begin(), phi.end(), 0.0);
        const double wmean =
            std::accumulate(w.begin(), w.end(), 0.0) / static_cast<double>(w.size());
        offset = wmean / (1.0 - sphi);
        innov.resize(w.size());
        for (std::size_t i = 0; i < w.size(); ++i) innov[i] = w[i] - wmean;
      }
      double ss = 0.0;
      for (double v : innov) ss += v * v;
      const double n = static_cast<double>(innov.size());
      const double s2 = std::max(ss / n, kVarianceFloor);
      st.minus2loglik += log_det + n * (std::log(2.0 * M_PI * s2) + 1.0);
      st.innovations += innov.size();
      st.parameters += 2;  // offset and σ
      st.offset_c[sensor.name] = offset;
      add_residual_stats(st, sensor.name, e, offset, innov, whiteness_after_ar);
    }
    st.rmse_all_c = std::sqrt(st.rmse_all_c / static_cast<double>(rows * rec->sensors.size()));
    return st;
  }

  // x with its least-squares multiple of the whitened constant z1 removed (the offset
  // projected out).
  static std::vector<double> project_constant(std::vector<double> x,
                                              const std::vector<double>& z1) {
    double c = 0.0, z11 = 0.0;
    for (std::size_t i = 0; i < z1.size(); ++i) {
      c += x[i] * z1[i];
      z11 += z1[i] * z1[i];
    }
    c = z11 > 0.0 ? c / z11 : 0.0;
    for (std::size_t i = 0; i < z1.size(); ++i) x[i] -= c * z1[i];
    return x;
  }

  // The bed's share of an estimate's uncertainty (docs/diagnose.md, "Intervals and the bed"):
  // the recording's bed is one more draw, and its deviation s from the ensemble mean moves the
  // estimate of the fit's search coordinates u. The fit takes up part of s in its random
  // effects, so δu is the u-part of the penalised least-squares solution of the joint model
  // [J B] (J = ∂prediction/∂u, B the realisation term's columns: member shapes and the timing
  // shape, each with a N(0, 1) prior). Each member in turn plays the new bed: its whole
  // deviation (delay left in, scaled to a new bed) is s_k and its own shape is left out of B
  // (leave one out: in-sample, a member's own column would take up all of it). Returns
  // Σ_k δu_k δu_kᵀ. jac[j]: ∂prediction/∂u_j per sensor on the recording's times; whitening
  // per sensor with the offset projected out, weighted by the fit's innovation variance (of the
  // residual with the realisation term removed). Zero without an ensemble.
  // `deviations`: the members' scaled deviations (default: `full_deviations`, the baseline's;
  // with member replays, the members' at the estimate), in the order of `shapes`.
  Eigen::MatrixXd bed_covariance(const std::vector<Prediction>& jac, const Prediction& fitted,
                                 const FitStats& st,
                                 const std::vector<Prediction>* deviations = nullptr) const {
    const std::vector<Prediction>& dev = deviations != nullptr ? *deviations : full_deviations;
    const long d = long(jac.size());
    Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(d, d);
    if (shapes.empty() || dev.empty() || d == 0) return cov;
    const long m = long(dev.size());
    const long nb = long(shapes.size()) + (timing_sd_s > 0.0 ? 1 : 0);
    // Normal equations of the joint model, summed over sensors: columns [J | B], right-hand
    // sides the deviations.
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(d + nb, d + nb),
                    rhs = Eigen::MatrixXd::Zero(d + nb, m);
    for (const auto& sensor : rec->sensors) {
      double ld = 0.0;
      const std::vector<double> z1 = whiten(sensor.name, std::vector<double>(rows, 1.0), ld);
      auto white = [&](const std::vector<double>& x) {
        const std::vector<double> z = project_constant(
            whiten(sensor.name, std::vector<double>(x.begin(), x.begin() + long(rows)), ld), z1);
        return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(z.data(), long(z.size())));
      };
      std::vector<double> res(rows);
      const auto& p = fitted.at(sensor.name);
      const auto real = st.realisation_c.find(sensor.name);
      for (std::size_t i = 0; i < rows; ++i) {
        res[i] =
            sensor.values_c[i] - p[i] - (real != st.realisation_c.end() ? real->second[i] : 0.0);
      }
      const Eigen::VectorXd zr = white(res);
      const double s2 = std::max(zr.squaredNorm() / double(zr.size()), kVarianceFloor);
      Eigen::MatrixXd x(zr.size(), d + nb), zs(zr.size(), m);
      for (long j = 0; j < d; ++j) x.col(j) = white(jac[std::size_t(j)].at(sensor.name));
      for (long j = 0; j < long(shapes.size()); ++j)
        x.col(d + j) = white(shapes[std::size_t(j)].at(sensor.name));
      if (nb > long(shapes.size()))
        x.col(d + nb - 1) = white(timing_shape(moved(p, shift.at(sensor.name)),
                                               linear_timing ? 0.0 : st.timing_shift_s, rows));
      for (long k = 0; k < m; ++k) zs.col(k) = white(dev[std::size_t(k)].at(sensor.name));
      normal += x.transpose() * x / s2;
      rhs += x.transpose() * zs / s2;
    }
    normal.bottomRightCorner(nb, nb) += Eigen::MatrixXd::Identity(nb, nb);
    Eigen::MatrixXd du(d, m);
    for (long k = 0; k < m; ++k) {
      // Member k's own shape column out: its row and column of the system become the identity
      // (and its right-hand side zero), which keeps that coefficient at 0.
      Eigen::MatrixXd a = normal;
      Eigen::VectorXd b = rhs.col(k);
      if (k < long(shapes.size())) {
        a.row(d + k).setZero();
        a.col(d + k).setZero();
        a(d + k, d + k) = 1.0;
        b[d + k] = 0.0;
      }
      du.col(k) = a.ldlt().solve(b).head(d);
    }
    cov = du * du.transpose();
    return cov;
  }

 private:
  // The sensor's whitening filter applied to x (rows [0, rows)); log_det: Σ ln F_t of the
  // Kalman filter (0 for the AR filter, whose innovations are conditional on its first p).
  std::vector<double> whiten(const std::string& sensor, const std::vector<double>& x,
                             double& log_det) const {
    log_det = 0.0;
    auto ss_it = state_space.find(sensor);
    if (ss_it != state_space.end()) return standardized_innovations(x, ss_it->second, log_det);
    return prewhiten(x, noise.at(sensor).phi);
  }

  // With the ensemble: e = y − q_δ − Σ_j β_j s_j − c per sensor, whitened, where q = p + shift
  // is the prediction moved to the ensemble mean and q_δ(t) = q(t − δ) the same delayed by the
  // contact timing δ = b·timing_sd_s (exact shift by interpolation; to first order in δ with
  // `linear_timing`). The offsets c are profiled out (projected), σ² per sensor profiled, and
  // the random effects (β, b) (shared by all sensors: one realisation moves every sensor) are
  // the penalised least-squares solution of Σ_s |a_s − B_s β − g_s Δ|²/σ_s² + |β|² + (b₀ + Δ)²,
  // g the timing column −timing_sd_s dq_δ/dt at the delay b₀, alternated with σ². With the
  // exact shift b₀ is the minimum of the profile over b (scan and Brent, below), so Δ is the
  // last Newton step; to first order b₀ = 0 and Δ is the delay. −2 log L adds |β|² + b² and
  // ln det(I + Σ_s [B_s g_s]ᵀ[B_s g_s]/σ_s²), the marginal likelihood with the effects
  // integrated out (exact in β for the final σ², Laplace in b).
  FitStats evaluate_with_realisations(const Prediction& pred) const {
    FitStats st;
    const std::size_t members = shapes.size();
    const bool timing = timing_sd_s > 0.0;
    const std::size_t m = members + (timing ? 1 : 0);
    struct Part {
      std::string name;
      std::vector<double> raw, moved;  // y − p, and q = p + shift on every sample
      std::vector<double> a, z1;       // whitened e with the offset projected out; whitened 1
      std::vector<double> ze;          // whitened e
      Eigen::MatrixXd b, zb;           // whitened shapes (and timing column), projected and not
      double log_det = 0.0, s2 = 1.0;
    };
    std::vector<Part> parts;
    for (const auto& sensor : rec->sensors) {
      Part pt;
      pt.name = sensor.name;
      const auto& p = pred.at(sensor.name);
      const auto& sh = shift.at(sensor.name);
      pt.raw.resize(rows);
      for (std::size_t i = 0; i < rows; ++i) pt.raw[i] = sensor.values_c[i] - p[i];
      pt.moved = moved(p, sh);
      double ld = 0.0;
      pt.z1 = whiten(sensor.name, std::vector<double>(rows, 1.0), ld);
      const std::size_t nz = pt.z1.size();
      pt.b.resize(static_cast<Eigen::Index>(nz), static_cast<Eigen::Index>(m));
      pt.zb.resize(static_cast<Eigen::Index>(nz), static_cast<Eigen::Index>(m));
      for (std::size_t j = 0; j < members; ++j) {
        const auto& sj = shapes[j].at(sensor.name);
        const std::vector<double> zc =
            whiten(sensor.name, std::vector<double>(sj.begin(), sj.begin() + long(rows)), ld);
        const std::vector<double> pc = project_constant(zc, pt.z1);
        for (std::size_t i = 0; i < nz; ++i) {
          pt.zb(long(i), long(j)) = zc[i];
          pt.b(long(i), long(j)) = pc[i];
        }
      }
      parts.push_back(std::move(pt));
    }
    // The residual and (with `column`) the timing column at the delay b0 (in timing sd):
    // e = y − q_δ, g = −timing_sd_s q_δ' (first order: b0 = 0, g = −timing_sd_s q').
    auto at_delay = [&](double b0, bool column = true) {
      const double delay = b0 * timing_sd_s;
      for (auto& pt : parts) {
        const std::vector<double> qd = delayed_moved(pt.moved, delay);
        const std::vector<double>& p = pred.at(pt.name);
        std::vector<double> e(rows);
        for (std::size_t i = 0; i < rows; ++i) e[i] = pt.raw[i] + p[i] - qd[i];
        pt.ze = whiten(pt.name, e, pt.log_det);
        pt.a = project_constant(pt.ze, pt.z1);
        if (timing && column) {
          const std::vector<double> col = timing_shape(pt.moved, delay, rows);
          double ld = 0.0;
          const std::vector<double> zc = whiten(pt.name, col, ld);
          const std::vector<double> pc = project_constant(zc, pt.z1);
          for (std::size_t i = 0; i < zc.size(); ++i) {
            pt.zb(long(i), long(members)) = zc[i];
            pt.b(long(i), long(members)) = pc[i];
          }
        }
      }
    };
    // Penalised least squares for (β, Δ) at the current delay b0, alternated with σ².
    Eigen::VectorXd x = Eigen::VectorXd::Zero(long(m));
    auto solve = [&](double b0) {
      for (int it = 0; it < 50; ++it) {
        Eigen::MatrixXd A = Eigen::MatrixXd::Identity(long(m), long(m));
        Eigen::VectorXd g = Eigen::VectorXd::Zero(long(m));
        for (const auto& pt : parts) {
          const Eigen::Map<const Eigen::VectorXd> a(pt.a.data(), long(pt.a.size()));
          A += pt.b.transpose() * pt.b / pt.s2;
          g += pt.b.transpose() * a / pt.s2;
        }
        if (timing) g[long(members)] -= b0;  // the prior is on b0 + Δ
        const Eigen::VectorXd next = A.ldlt().solve(g);
        double change = (next - x).norm();
        x = next;
        for (auto& pt : parts) {
          const Eigen::Map<const Eigen::VectorXd> a(pt.a.data(), long(pt.a.size()));
          const double s2 =
              std::max((a - pt.b * x).squaredNorm() / double(pt.a.size()), kVarianceFloor);
          change += std::abs(s2 - pt.s2) / pt.s2;
          pt.s2 = s2;
        }
        if (change < 1e-10) break;
      }
    };
    double b0 = 0.0;
    at_delay(b0);
    for (auto& pt : parts) {  // σ² of the residual with no effects to start
      double ss = 0.0;
      for (double v : pt.a) ss += v * v;
      pt.s2 = std::max(ss / static_cast<double>(pt.a.size()), kVarianceFloor);
    }
    solve(b0);
    if (timing && !linear_timing) {
      // With sharp features in the prediction (a contact's onset), the exact shift's criterion
      // has local minima: the profile over b (the penalised sum of squares at fixed σ², the
      // members' effects solved, no timing column) is scanned over ±4 timing sd and refined
      // by Brent's method between the best scan point's neighbours; σ² is then solved at that
      // delay and the profile minimised once more with it.
      auto profile = [&](double b) {
        at_delay(b, false);
        Eigen::MatrixXd A = Eigen::MatrixXd::Identity(long(members), long(members));
        Eigen::VectorXd g = Eigen::VectorXd::Zero(long(members));
        double j = b * b;
        for (const auto& pt : parts) {
          const Eigen::Map<const Eigen::VectorXd> a(pt.a.data(), long(pt.a.size()));
          const auto bm = pt.b.leftCols(long(members));
          A += bm.transpose() * bm / pt.s2;
          g += bm.transpose() * a / pt.s2;
          j += a.squaredNorm() / pt.s2;
        }
        return members > 0 ? j - g.dot(A.ldlt().solve(g)) : j;
      };
      for (int round = 0; round < 2; ++round) {
        b0 = minimise_delay(profile, round == 0 ? 0.0 : b0);
        at_delay(b0);
        x.setZero();
        solve(b0);
      }
    }
    Eigen::VectorXd beta = x;
    if (timing) beta[long(members)] += b0;  // the effects: β and the delay b in timing sd
    double log_det_a = 0.0;
    {
      Eigen::MatrixXd A = Eigen::MatrixXd::Identity(long(m), long(m));
      for (const auto& pt : parts) A += pt.b.transpose() * pt.b / pt.s2;
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(A);
      const Eigen::VectorXd d = ldlt.vectorD();
      for (Eigen::Index i = 0; i < d.size(); ++i) log_det_a += std::log(std::max(d[i], 1e-300));
    }
    st.minus2loglik = beta.squaredNorm() + log_det_a;
    st.realisation_effects.assign(beta.data(), beta.data() + beta.size());
    const double delay = timing ? beta[long(members)] * timing_sd_s : 0.0;
    st.timing_shift_s = delay;
    for (const auto& pt : parts) {
      const Eigen::Map<const Eigen::VectorXd> a(pt.a.data(), long(pt.a.size()));
      const Eigen::VectorXd u = a - pt.b * x;
      const double n = static_cast<double>(u.size());
      st.minus2loglik += pt.log_det + n * (std::log(2.0 * M_PI * pt.s2) + 1.0);
      st.innovations += std::size_t(u.size());
      st.parameters += 2;  // offset and σ
      // The offset of the full model, and the realisation term on every recording sample:
      // q_δ − p plus the members' part (first order: q − p − δ q').
      const Eigen::Map<const Eigen::VectorXd> ze(pt.ze.data(), long(pt.ze.size()));
      const Eigen::Map<const Eigen::VectorXd> z1(pt.z1.data(), long(pt.z1.size()));
      const double z11 = z1.squaredNorm();
      const double offset = z11 > 0.0 ? z1.dot(ze - pt.zb * x) / z11 : 0.0;
      st.offset_c[pt.name] = offset;
      const auto& p = pred.at(pt.name);
      std::vector<double> real = delayed_moved(pt.moved, b0 * timing_sd_s);
      for (std::size_t i = 0; i < real.size(); ++i) real[i] -= p[i];
      for (std::size_t j = 0; j < members; ++j) {
        const auto& col = shapes[j].at(pt.name);
        for (std::size_t i = 0; i < real.size(); ++i) real[i] += x[long(j)] * col[i];
      }
      if (timing) {
        const std::vector<double> col = timing_shape(pt.moved, b0 * timing_sd_s, real.size());
        for (std::size_t i = 0; i < real.size(); ++i) real[i] += x[long(members)] * col[i];
      }
      double sq = 0.0;
      for (std::size_t i = 0; i < rows; ++i) {
        const double r = pt.raw[i] - real[i] - offset;
        sq += r * r;
      }
      st.rmse_adjusted_c[pt.name] = std::sqrt(sq / static_cast<double>(rows));
      st.realisation_c[pt.name] = std::move(real);
      // The plain residual's statistics, with its own GLS offset (no realisation term).
      double ld = 0.0;
      const std::vector<double> zr = whiten(pt.name, pt.raw, ld);
      double raw_offset = 0.0;
      for (std::size_t i = 0; i < zr.size(); ++i) raw_offset += zr[i] * pt.z1[i];
      raw_offset = z11 > 0.0 ? raw_offset / z11 : 0.0;
      add_residual_stats(st, pt.name, pt.raw, raw_offset,
                         std::vector<double>(u.data(), u.data() + u.size()), whiteness_after_ar);
    }
    st.rmse_all_c = std::sqrt(st.rmse_all_c / static_cast<double>(rows * rec->sensors.size()));
    return st;
  }

  // The moved prediction q delayed by `delay` s on the recording's times (every sample).
  std::vector<double> delayed_moved(const std::vector<double>& q, double delay) const {
    return delay == 0.0 ? q : delayed_on(q, *times, delay);
  }

  // −timing_sd_s · dq_δ/dt on the first `count` samples, q_δ the moved prediction q delayed by
  // `delay`: the change that one more timing sd of delay makes there.
  std::vector<double> timing_shape(const std::vector<double>& q, double delay,
                                   std::size_t count) const {
    std::vector<double> col = time_derivative(delayed_moved(q, delay), *times);
    col.resize(count);
    for (double& v : col) v *= -timing_sd_s;
    return col;
  }
};

Prediction on_times(const Series& s, const Recording& rec, const std::string& what) {
  return on_recording_times(s, rec, what);
}

double to_value(const CandidateParameter& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  if (p.log_scale) return std::exp(std::log(p.lower) + u * (std::log(p.upper) - std::log(p.lower)));
  return p.lower + u * (p.upper - p.lower);
}

SimSettings settings(const Candidate& c, const std::vector<double>& u) {
  SimSettings s;
  s.enable_terms = c.terms;
  s.values = c.fixed;
  for (std::size_t i = 0; i < c.parameters.size(); ++i) {
    s.values[c.parameters[i].path] = to_value(c.parameters[i], u[i]);
  }
  return s;
}

// Fits one candidate; `rows` limits the objective (held-out check).
class CandidateFitter {
 public:
  CandidateFitter(const Recording& rec, Simulator& sim, const Candidate& cand, const Objective& obj,
                  const AttributionOptions& opt)
      : rec_(rec), sim_(sim), cand_(cand), obj_(obj), opt_(opt) {}

  double f(const std::vector<double>& u) {
    std::vector<double> uc = u;
    double penalty = 0.0;
    for (double& x : uc) {
      const double cl = std::clamp(x, 0.0, 1.0);
      penalty += 1e4 * (x - cl) * (x - cl);
      x = cl;
    }
    return value(uc) + penalty;
  }

  double value(const std::vector<double>& u) {
    auto it = cache_.find(u);
    if (it != cache_.end()) return it->second;
    ++evaluations;
    const Prediction p = on_times(sim_.run(settings(cand_, u)), rec_, sim_.describe());
    const double v = obj_.evaluate(p).minus2loglik;
    cache_[u] = v;
    return v;
  }

  void batch(const std::vector<std::vector<double>>& us) {
    std::vector<std::vector<double>> todo;
    for (const auto& u : us) {
      if (!cache_.count(u)) todo.push_back(u);
    }
    if (todo.empty()) return;
    std::vector<SimSettings> sets;
    for (const auto& u : todo) sets.push_back(settings(cand_, u));
    const std::vector<Series> out = sim_.run_batch(sets);
    for (std::size_t i = 0; i < todo.size(); ++i) {
      ++evaluations;
      cache_[todo[i]] = obj_.evaluate(on_times(out[i], rec_, sim_.describe())).minus2loglik;
    }
  }

  std::vector<double> optimise() {
    const std::size_t d = cand_.parameters.size();
    if (d == 0) return {};
    if (d == 1) return {optimise_1d()};
    return optimise_2d();
  }

  int evaluations = 0;

 private:
  double optimise_1d() {
    const int g = std::max(3, opt_.grid_1d);
    std::vector<std::vector<double>> grid;
    for (int i = 0; i < g; ++i) grid.push_back({static_cast<double>(i) / (g - 1)});
    batch(grid);
    int best = 0;
    for (int i = 1; i < g; ++i) {
      if (value(grid[static_cast<std::size_t>(i)]) < value(grid[static_cast<std::size_t>(best)]))
        best = i;
    }
    const double h = 1.0 / (g - 1);
    double lo = std::max(0.0, (best - 1) * h), hi = std::min(1.0, (best + 1) * h);
    double m = best * h;
    if (best == 0 || best == g - 1) {
      // At an end: look between the end and its neighbour for an interior bracket.
      const double edge = best == 0 ? 0.0 : 1.0, nb = best == 0 ? h : 1.0 - h;
      const double mid = 0.5 * (edge + nb);
      if (value({mid}) >= value({edge})) return edge;
      lo = std::min(edge, nb);
      hi = std::max(edge, nb);
      m = mid;
      if (value({lo}) <= value({m}) || value({hi}) <= value({m}))
        return value({lo}) < value({hi}) ? lo : hi;
    }
    return brent(lo, m, hi);
  }

  double brent(double lo, double m, double hi) {
    return brent_minimum([this](double x) { return value({x}); }, lo, m, hi, value({lo}),
                         value({m}), value({hi}), 1e-5, 60);
  }

  std::vector<double> optimise_2d() {
    const int g = std::max(3, opt_.grid_2d);
    std::vector<std::vector<double>> grid;
    for (int i = 0; i < g; ++i) {
      for (int j = 0; j < g; ++j) {
        grid.push_back({static_cast<double>(i) / (g - 1), static_cast<double>(j) / (g - 1)});
      }
    }
    batch(grid);
    std::vector<double> start = grid.front();
    for (const auto& u : grid) {
      if (value(u) < value(start)) start = u;
    }
    gsl_multimin_function F;
    F.n = 2;
    F.f = [](const gsl_vector* x, void* self) {
      return static_cast<CandidateFitter*>(self)->f({gsl_vector_get(x, 0), gsl_vector_get(x, 1)});
    };
    F.params = this;
    gsl_vector* x = gsl_vector_alloc(2);
    gsl_vector* step = gsl_vector_alloc(2);
    gsl_vector_set(x, 0, start[0]);
    gsl_vector_set(x, 1, start[1]);
    gsl_vector_set_all(step, 0.5 / (g - 1));
    gsl_multimin_fminimizer* s =
        gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, 2);
    gsl_multimin_fminimizer_set(s, &F, x, step);
    for (int it = 0; it < 150; ++it) {
      if (gsl_multimin_fminimizer_iterate(s) != GSL_SUCCESS) break;
      if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s), 1e-4) == GSL_SUCCESS) break;
    }
    std::vector<double> best = {std::clamp(gsl_vector_get(s->x, 0), 0.0, 1.0),
                                std::clamp(gsl_vector_get(s->x, 1), 0.0, 1.0)};
    gsl_multimin_fminimizer_free(s);
    gsl_vector_free(x);
    gsl_vector_free(step);
    return best;
  }

  const Recording& rec_;
  Simulator& sim_;
  const Candidate& cand_;
  const Objective& obj_;
  const AttributionOptions& opt_;
  std::map<std::vector<double>, double> cache_;

  friend void intervals(CandidateFitter&, const Candidate&, const std::vector<double>&, double,
                        const Eigen::MatrixXd&, CandidateFit&);
};

// Where, between u_hat and `bound`, −2 log L rises by the χ²₁ 95 % quantile.
double profile_end(CandidateFitter& fit, double u_hat, double bound, double target, bool& hit) {
  if (fit.value({bound}) < target) {
    hit = true;
    return bound;
  }
  hit = false;
  double a = u_hat, b = bound;  // f(a) < target ≤ f(b)
  for (int it = 0; it < 40 && std::abs(b - a) > 1e-5; ++it) {
    const double m = 0.5 * (a + b);
    if (fit.value({m}) < target) {
      a = m;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

double dvalue_du(const CandidateParameter& p, double u) {
  const double v = to_value(p, u);
  return p.log_scale ? v * (std::log(p.upper) - std::log(p.lower)) : p.upper - p.lower;
}

// `bed`: the bed's covariance of u (Objective::bed_covariance), added to the likelihood's: in
// 1-D each half-width of the profile interval is combined in quadrature with z·sd_bed, in 2-D
// the Hessian covariance and the bed's are summed.
void intervals(CandidateFitter& fit, const Candidate& cand, const std::vector<double>& u,
               double dispersion, const Eigen::MatrixXd& bed, CandidateFit& out) {
  const std::size_t d = cand.parameters.size();
  out.correlation.assign(d, std::vector<double>(d, 0.0));
  for (std::size_t i = 0; i < d; ++i) out.correlation[i][i] = 1.0;
  const bool with_bed = bed.size() > 0 && bed.trace() > 0.0;
  if (d == 1) {
    const double f0 = fit.value(u);
    const double target = f0 + kChi2_95_1 * dispersion;
    bool hit_lo = false, hit_hi = false;
    double ulo = profile_end(fit, u[0], 0.0, target, hit_lo);
    double uhi = profile_end(fit, u[0], 1.0, target, hit_hi);
    const double bed_half = with_bed ? kZ975 * std::sqrt(bed(0, 0)) : 0.0;
    if (with_bed) {
      ulo = std::max(0.0, u[0] - std::hypot(u[0] - ulo, bed_half));
      uhi = std::min(1.0, u[0] + std::hypot(uhi - u[0], bed_half));
      hit_lo = hit_lo || ulo <= 0.0;
      hit_hi = hit_hi || uhi >= 1.0;
    }
    ParameterEstimate e;
    e.path = cand.parameters[0].path;
    e.unit = cand.parameters[0].unit;
    e.value = to_value(cand.parameters[0], u[0]);
    e.lower95 = to_value(cand.parameters[0], ulo);
    e.upper95 = to_value(cand.parameters[0], uhi);
    // Standard error from the profile's width (exact for a quadratic profile).
    e.se = std::abs(e.upper95 - e.lower95) / (2.0 * kZ975);
    e.at_bound = hit_lo || hit_hi || u[0] <= 1e-6 || u[0] >= 1.0 - 1e-6;
    e.method = with_bed ? "profile_likelihood+bed" : "profile_likelihood";
    e.bed_se = with_bed ? std::sqrt(bed(0, 0)) * dvalue_du(cand.parameters[0], u[0]) : 0.0;
    out.estimates.push_back(e);
    return;
  }
  if (d == 2) {
    // Hessian of −2 log L in u by central differences (one-sided steps near a bound).
    const double h = 0.01;
    auto at = [&](double a, double b) { return fit.value({a, b}); };
    double hs[2] = {h, h};
    double c[2] = {u[0], u[1]};
    for (int i = 0; i < 2; ++i) c[i] = std::clamp(c[i], h, 1.0 - h);
    const double f0 = at(c[0], c[1]);
    const double fxx = (at(c[0] + hs[0], c[1]) - 2 * f0 + at(c[0] - hs[0], c[1])) / (h * h);
    const double fyy = (at(c[0], c[1] + hs[1]) - 2 * f0 + at(c[0], c[1] - hs[1])) / (h * h);
    const double fxy = (at(c[0] + h, c[1] + h) - at(c[0] + h, c[1] - h) - at(c[0] - h, c[1] + h) +
                        at(c[0] - h, c[1] - h)) /
                       (4 * h * h);
    // Covariance of u = (H/2)⁻¹, H the Hessian of −2 log L.
    const double det = fxx * fyy - fxy * fxy;
    double cov[2][2] = {{std::nan(""), std::nan("")}, {std::nan(""), std::nan("")}};
    if (det > 0 && fxx > 0) {
      cov[0][0] = 2 * dispersion * fyy / det;
      cov[1][1] = 2 * dispersion * fxx / det;
      cov[0][1] = cov[1][0] = -2 * dispersion * fxy / det;
      if (with_bed) {
        for (int i = 0; i < 2; ++i) {
          for (int j = 0; j < 2; ++j) cov[i][j] += bed(i, j);
        }
      }
      const double r = cov[0][1] / std::sqrt(cov[0][0] * cov[1][1]);
      out.correlation[0][1] = out.correlation[1][0] = r;
    }
    for (std::size_t i = 0; i < 2; ++i) {
      const CandidateParameter& p = cand.parameters[i];
      ParameterEstimate e;
      e.path = p.path;
      e.unit = p.unit;
      e.value = to_value(p, u[i]);
      e.method = with_bed ? "hessian+bed" : "hessian";
      e.bed_se = with_bed ? std::sqrt(bed(long(i), long(i))) * dvalue_du(p, u[i]) : 0.0;
      const double su = std::sqrt(cov[i][i]);
      e.se = su * dvalue_du(p, u[i]);
      const double ulo = u[i] - kZ975 * su, uhi = u[i] + kZ975 * su;
      e.lower95 = std::isfinite(su) ? to_value(p, ulo) : p.lower;
      e.upper95 = std::isfinite(su) ? to_value(p, uhi) : p.upper;
      e.at_bound =
          !std::isfinite(su) || ulo <= 0.0 || uhi >= 1.0 || u[i] <= 1e-6 || u[i] >= 1.0 - 1e-6;
      out.estimates.push_back(e);
    }
  }
}

double bic_of(const FitStats& st, int physics_params) {
  const int k = st.parameters + physics_params;
  return st.minus2loglik + k * std::log(static_cast<double>(st.innovations));
}

std::map<std::string, double> set_realisations(Objective& obj, const Prediction& primary,
                                               const std::vector<Prediction>& others,
                                               const std::vector<double>& times, bool timing,
                                               std::vector<double>& delays);

// The ensemble terms under `s` (docs/diagnose.md, "Member replays"): the primary bed and every
// member replayed with the same settings, made into a move to the members' mean and the
// members' deviations (timing taken out as for the baseline's, scaled to a new bed) exactly
// as set_realisations makes the baseline's. A fit takes only the move from it: the deviations
// in its likelihood stay the baseline's (the prior of a bed's deviation, which a candidate
// must not be able to shrink); the bed's share of its interval takes the whole deviations.
Objective member_ensemble(const Recording& rec, Simulator& sim,
                          const std::vector<Simulator*>& members, const SimSettings& s,
                          const Objective& obj) {
  const Prediction p = on_times(sim.run(s), rec, sim.describe());
  std::vector<Prediction> others;
  others.reserve(members.size());
  for (Simulator* member : members)
    others.push_back(on_times(member->run(s), rec, member->describe()));
  Objective ens;
  ens.rec = obj.rec;
  ens.rows = obj.rows;
  ens.linear_timing = obj.linear_timing;
  ens.whiteness_after_ar = obj.whiteness_after_ar;
  std::vector<double> delays;
  set_realisations(ens, p, others, *obj.times, obj.timing_sd_s > 0.0, delays);
  return ens;
}

// n values of the AR(p) process with coefficients `phi` and innovation sd `sd`, from rest
// after 200 samples of burn-in (hist[j] is x_{t−1−j}).
std::vector<double> ar_draw(gsl_rng* rng, const std::vector<double>& phi, double sd,
                            std::size_t n) {
  std::vector<double> hist(phi.size(), 0.0), y(n);
  for (std::size_t t = 0; t < 200 + n; ++t) {
    double v = gsl_ran_gaussian(rng, sd);
    for (std::size_t j = 0; j < hist.size(); ++j) v += phi[j] * hist[j];
    if (!hist.empty()) {
      std::rotate(hist.rbegin(), hist.rbegin() + 1, hist.rend());
      hist[0] = v;
    }
    if (t >= 200) y[t - 200] = v;
  }
  return y;
}

// The bed floor (docs/diagnose.md, "The bed floor"): what a recording that differs from the
// simulation by its bed and its thermocouple alone leaves after the realisation term. Each
// member k in turn is the rig's bed: the fitted prediction moved to the ensemble mean plus
// member k's deviation from the mean of the others (its deviation about the mean of all M,
// unscaled, times M/(M − 1)), plus noise drawn from the objective's noise model (AR(1) + white
// once refined, else the AR(p) fit; a fixed seed per member, so the floor is reproducible);
// the objective without member k's shape gives the RMSE it leaves. Per sensor, the root mean
// square over the members. Empty without an ensemble of at least three.
std::map<std::string, double> bed_floor_rmse(const Objective& obj, const Prediction& fitted) {
  std::map<std::string, double> floor;
  const std::size_t m = obj.full_deviations.size();
  if (m < 3 || obj.shapes.size() != m) return floor;
  const double md = static_cast<double>(m);
  const double unscale = 1.0 / std::sqrt((1.0 + 1.0 / md) / (md - 1.0));
  const double loo = md / (md - 1.0);
  const Recording& rec = *obj.rec;
  const std::size_t n = rec.time_s.size();
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> rng(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  std::map<std::string, double> sum;
  for (std::size_t k = 0; k < m; ++k) {
    gsl_rng_set(rng.get(), 20261222UL + k);
    Recording pseudo = rec;
    for (auto& sensor : pseudo.sensors) {
      const auto& p = fitted.at(sensor.name);
      const auto& sh = obj.shift.at(sensor.name);
      const auto& dev = obj.full_deviations[k].at(sensor.name);
      std::vector<double> noise(n, 0.0);
      if (auto ss = obj.state_space.find(sensor.name); ss != obj.state_space.end()) {
        const Ar1PlusWhite& w = ss->second;
        const double eta = std::sqrt(std::max(w.ar_variance * (1.0 - w.phi * w.phi), 0.0));
        double a = gsl_ran_gaussian(rng.get(), std::sqrt(std::max(w.ar_variance, 0.0)));
        for (std::size_t i = 0; i < n; ++i) {
          a = w.phi * a + gsl_ran_gaussian(rng.get(), eta);
          noise[i] = a + gsl_ran_gaussian(rng.get(), std::sqrt(std::max(w.white_variance, 0.0)));
        }
      } else {
        const NoiseModel& nm = obj.noise.at(sensor.name);
        noise = ar_draw(rng.get(), nm.phi, std::sqrt(std::max(nm.innovation_variance, 0.0)), n);
      }
      for (std::size_t i = 0; i < n; ++i)
        sensor.values_c[i] = p[i] + sh[i] + loo * unscale * dev[i] + noise[i];
    }
    Objective o = obj;
    o.rec = &pseudo;
    o.shapes.erase(o.shapes.begin() + long(k));
    o.full_deviations.clear();
    const FitStats st = o.evaluate(fitted);
    for (const auto& [name, r] : st.rmse_adjusted_c) sum[name] += r * r;
  }
  for (const auto& [name, sq] : sum) floor[name] = std::sqrt(sq / md);
  return floor;
}

// The local-change check (AttributionOptions::local_change_check; docs/diagnose.md, "A change
// no bed makes"). Per sensor, the residual of `prediction` moved to the ensemble mean — and,
// when the recording's fitted delay `delay_s` lies beyond every member's (`member_delays_s`),
// delayed by it, since the members' deviations, which keep their delays, then do not cover
// its timing — and, for each member, its deviation from the mean of the others (as for the
// bed floor). For each width w, the largest |mean of the next w samples − mean of the
// previous w| over the recording (members alike). The limit is factor × the members' largest
// plus z × the statistic's sd under the noise: its root mean square over positions on the
// residual with the fitted realisation term (`baseline`'s) removed, from the smallest 90 % of
// the squares (so that the few positions of a fast change do not count) and corrected for the
// trimming as for Gaussian values. That residual keeps the thermocouple's autocorrelation and
// quantisation as they are, and of the bed only what the members do not span.
// Empty without an ensemble of at least three members.
std::vector<Attribution::LocalChange> local_changes(const Objective& obj,
                                                    const Prediction& prediction,
                                                    const FitStats& baseline,
                                                    const std::vector<double>& member_delays_s,
                                                    const AttributionOptions& opt) {
  const double delay_s = baseline.timing_shift_s;
  std::vector<Attribution::LocalChange> out;
  const std::size_t m = obj.full_deviations.size();
  if (m < 3) return out;
  const double md = static_cast<double>(m);
  const double member_scale = md / (md - 1.0) / std::sqrt((1.0 + 1.0 / md) / (md - 1.0));
  double member_reach = 0.0;
  for (double d : member_delays_s) member_reach = std::max(member_reach, std::abs(d));
  const bool take_delay = std::abs(delay_s) > member_reach;
  const Recording& rec = *obj.rec;
  const std::size_t n = rec.time_s.size();
  std::unique_ptr<gsl_rng, void (*)(gsl_rng*)> rng(gsl_rng_alloc(gsl_rng_mt19937), gsl_rng_free);
  // The change of mean across each position t: mean(x[t, t + w)) − mean(x[t − w, t)), for
  // t = w … n − w (entry t − w).
  auto changes = [n](const std::vector<double>& x, std::size_t w) {
    std::vector<double> c(n + 1, 0.0), d;
    for (std::size_t i = 0; i < n; ++i) c[i + 1] = c[i] + x[i];
    for (std::size_t t = w; t + w <= n; ++t)
      d.push_back(((c[t + w] - c[t]) - (c[t] - c[t - w])) / static_cast<double>(w));
    return d;
  };
  auto largest = [](const std::vector<double>& d) {
    return static_cast<std::size_t>(
        std::max_element(d.begin(), d.end(),
                         [](double a, double b) { return std::abs(a) < std::abs(b); }) -
        d.begin());
  };
  // Root mean square of the smallest 90 % of the squares, / E[Z² | Z² below its 90 % point]
  // = 0.6232.
  auto trimmed_rms = [](const std::vector<double>& d) {
    std::vector<double> sq;
    for (double v : d) sq.push_back(v * v);
    std::sort(sq.begin(), sq.end());
    const std::size_t keep = std::max<std::size_t>(1, (9 * sq.size()) / 10);
    return std::sqrt(std::accumulate(sq.begin(), sq.begin() + long(keep), 0.0) /
                     static_cast<double>(keep) / 0.6232);
  };
  for (const auto& sensor : rec.sensors) {
    const auto& p = prediction.at(sensor.name);
    std::vector<double> q = Objective::moved(p, obj.shift.at(sensor.name));
    if (take_delay) q = delayed_on(q, rec.time_s, delay_s);
    std::vector<double> e(n), adjusted(n);
    const auto real = baseline.realisation_c.find(sensor.name);
    for (std::size_t i = 0; i < n; ++i) {
      e[i] = sensor.values_c[i] - q[i];
      adjusted[i] = real != baseline.realisation_c.end() && real->second.size() == n
                        ? sensor.values_c[i] - p[i] - real->second[i]
                        : e[i];
    }
    std::vector<std::vector<double>> devs;
    for (const auto& member : obj.full_deviations) {
      devs.push_back(member.at(sensor.name));
      for (double& v : devs.back()) v *= member_scale;
    }
    // The noise's shape for the pseudo-recordings: AR(3) by Yule–Walker on the adjusted
    // residual (drawn with unit innovations: each width rescales it).
    std::vector<double> phi;
    if (opt.local_change_pseudo) {
      const double mean = std::accumulate(adjusted.begin(), adjusted.end(), 0.0) / double(n);
      double innovation = 0.0;
      phi = yule_walker(adjusted, 3, mean, innovation);
    }
    Attribution::LocalChange best;
    double best_ratio = -1.0;
    for (const int wi : opt.local_change_widths) {
      const auto w = static_cast<std::size_t>(std::max(wi, 1));
      if (2 * w > n) continue;
      const std::vector<double> d = changes(e, w);
      const std::size_t at = largest(d);
      // Each member's change series; with the pseudo null also that of its pseudo-recording,
      // the deviation plus thermocouple noise (the AR(3) above, scaled so that this
      // statistic's rms on it equals the trimmed rms on the adjusted residual, which a short
      // change hardly moves). The statistic is linear, so the two series add.
      const double noise_rms = trimmed_rms(changes(adjusted, w));
      double bed_max = 0.0, pseudo_max = 0.0;
      for (std::size_t k = 0; k < devs.size(); ++k) {
        std::vector<double> dk = changes(devs[k], w);
        bed_max = std::max(bed_max, std::abs(dk[largest(dk)]));
        if (!opt.local_change_pseudo) continue;
        gsl_rng_set(rng.get(), 20261223UL + 1000UL * k + w);
        const std::vector<double> cy = changes(ar_draw(rng.get(), phi, 1.0, n), w);
        double ms = 0.0;
        for (double v : cy) ms += v * v;
        const double scale = ms > 0.0 ? noise_rms / std::sqrt(ms / double(cy.size())) : 0.0;
        for (std::size_t i = 0; i < dk.size(); ++i) dk[i] += scale * cy[i];
        pseudo_max = std::max(pseudo_max, std::abs(dk[largest(dk)]));
      }
      const double limit = opt.local_change_pseudo ? opt.local_change_factor * pseudo_max
                                                   : opt.local_change_factor * bed_max +
                                                         opt.local_change_noise_z * noise_rms;
      const double ratio = limit > 0.0 ? std::abs(d[at]) / limit : 0.0;
      if (ratio > best_ratio) {
        best_ratio = ratio;
        best.sensor = sensor.name;
        best.time_s = rec.time_s[at + w];
        best.width_s = rec.time_s[w] - rec.time_s[0];
        best.change_c = d[at];
        best.bed_max_c = bed_max;
        best.pseudo_max_c = pseudo_max;
        best.limit_c = limit;
        best.beyond = std::abs(d[at]) > limit;
      }
    }
    if (best_ratio >= 0.0) out.push_back(best);
  }
  return out;
}

// `members`: the bed realisations' simulators (empty: the baseline's move for the candidate).
CandidateFit fit_candidate(const Recording& rec, Simulator& sim, const Candidate& cand,
                           const Objective& obj, const AttributionOptions& opt,
                           const std::vector<Simulator*>& members) {
  CandidateFit out;
  out.name = cand.name;
  out.kind = cand.kind;
  out.group = cand.group;
  for (const auto& p : cand.paths()) {
    if (!sim.supports(p)) out.supported = false;
  }
  for (const auto& t : cand.terms) {
    if (!sim.supports_term(t)) out.supported = false;
  }
  if (!out.supported) return out;
  // The fit's own objective: the shared one, whose move to the ensemble mean is the
  // baseline's, until member replays give the candidate its own.
  Objective own = obj;
  auto fitter = std::make_unique<CandidateFitter>(rec, sim, cand, own, opt);
  std::vector<double> u = fitter->optimise();
  int evaluations = 0;
  Objective own_beds;  // the ensemble terms at the estimate (member replays)
  if (!members.empty() && !own.shapes.empty() && !u.empty()) {
    // Fixed-point iteration: the move at the previous estimate, then the fit again with it.
    for (int it = 0; it < opt.member_replays; ++it) {
      own.shift = member_ensemble(rec, sim, members, settings(cand, u), own).shift;
      evaluations += fitter->evaluations + static_cast<int>(members.size()) + 1;
      fitter = std::make_unique<CandidateFitter>(rec, sim, cand, own, opt);
      u = fitter->optimise();
      out.member_replays = it + 1;
    }
    if (out.member_replays > 0) {
      out.ensemble_shift = own.shift;
      own_beds = member_ensemble(rec, sim, members, settings(cand, u), own);
      evaluations += static_cast<int>(members.size()) + 1;
    }
  }
  out.fitted = on_times(sim.run(settings(cand, u)), rec, sim.describe());
  out.stats = own.evaluate(out.fitted);
  if (!own_beds.shapes.empty()) {
    Objective check = own;
    check.shift = own_beds.shift;
    check.shapes = own_beds.shapes;
    check.timing_sd_s = own_beds.timing_sd_s;
    out.rmse_own_beds_c = check.evaluate(out.fitted).rmse_adjusted_c;
    if (opt.bed_floor_check) {
      check.full_deviations = own_beds.full_deviations;
      out.rmse_bed_floor_c = bed_floor_rmse(check, out.fitted);
    }
  } else if (opt.bed_floor_check && !own.shapes.empty()) {
    out.rmse_bed_floor_c = bed_floor_rmse(own, out.fitted);
  }
  Eigen::MatrixXd bed;
  if (!own.shapes.empty() && !u.empty()) {
    // ∂prediction/∂u by central differences (one-sided at a bound of the search box).
    const double h = 0.01;
    std::vector<SimSettings> sets;
    std::vector<double> steps;
    for (std::size_t j = 0; j < u.size(); ++j) {
      std::vector<double> lo = u, hi = u;
      hi[j] = std::min(1.0, u[j] + h);
      lo[j] = std::max(0.0, u[j] - h);
      sets.push_back(settings(cand, hi));
      sets.push_back(settings(cand, lo));
      steps.push_back(hi[j] - lo[j]);
    }
    const std::vector<Series> runs = sim.run_batch(sets);
    std::vector<Prediction> jac;
    for (std::size_t j = 0; j < u.size(); ++j) {
      const Prediction a = on_times(runs[2 * j], rec, sim.describe());
      const Prediction b = on_times(runs[2 * j + 1], rec, sim.describe());
      Prediction dj;
      for (const auto& [name, va] : a) {
        std::vector<double> v(va.size());
        for (std::size_t i = 0; i < v.size(); ++i) v[i] = (va[i] - b.at(name)[i]) / steps[j];
        dj[name] = std::move(v);
      }
      jac.push_back(std::move(dj));
    }
    fitter->evaluations += int(sets.size());
    bed =
        own.bed_covariance(jac, out.fitted, out.stats,
                           own_beds.full_deviations.empty() ? nullptr : &own_beds.full_deviations);
  }
  intervals(*fitter, cand, u, out.stats.dispersion, bed, out);
  out.stats.bic = bic_of(out.stats, static_cast<int>(cand.parameters.size()));
  out.evaluations = evaluations + fitter->evaluations + 1;
  return out;
}

std::map<std::string, NoiseModel> noise_from_residual(const Recording& rec, const Prediction& p,
                                                      const NoiseOptions& opt) {
  std::map<std::string, NoiseModel> out;
  for (const auto& s : rec.sensors) {
    std::vector<double> e(rec.size());
    for (std::size_t i = 0; i < e.size(); ++i) e[i] = s.values_c[i] - p.at(s.name)[i];
    NoiseModel m = fit_noise(e, opt);
    // Yule–Walker persistence is biased low in a recording of a few hundred samples (Kendall:
    // E φ̂ ≈ φ − (1 + 3φ)/n), which would make the whitened likelihood, and so every interval,
    // overconfident. Scale the coefficients so that their sum carries the same correction as
    // the long-run variance does (noise_model.cpp).
    const double sum = std::accumulate(m.phi.begin(), m.phi.end(), 0.0);
    if (sum > 0.0 && m.n > 0) {
      const double target = std::min(sum + (1.0 + 3.0 * sum) / static_cast<double>(m.n), 0.99);
      for (double& f : m.phi) f *= target / sum;
    }
    out[s.name] = m;
  }
  return out;
}

// The prediction plus the fit's bed-realisation term (unchanged without an ensemble).
Prediction with_realisation(const Prediction& p, const FitStats& st) {
  Prediction q = p;
  for (auto& [name, v] : q) {
    auto it = st.realisation_c.find(name);
    if (it == st.realisation_c.end()) continue;
    for (std::size_t i = 0; i < v.size(); ++i) v[i] += it->second[i];
  }
  return q;
}

// What the fitted model predicts on the recording: prediction, realisation term and offsets.
Prediction with_offsets(const Prediction& p, const FitStats& st) {
  Prediction q = with_realisation(p, st);
  for (auto& [name, v] : q) {
    for (double& x : v) x += st.offset_c.at(name);
  }
  return q;
}

// The RMSE that the verdict's checks read: what the statistical model (with the realisation
// term when there is one, built from the members replayed at the estimate when there are
// member replays) leaves unexplained.
double model_rmse(const CandidateFit& f, const std::string& sensor) {
  if (auto it = f.rmse_own_beds_c.find(sensor); it != f.rmse_own_beds_c.end()) return it->second;
  auto it = f.stats.rmse_adjusted_c.find(sensor);
  return it != f.stats.rmse_adjusted_c.end() ? it->second : f.stats.rmse_c.at(sensor);
}

// Each member's delay δ_k against the ensemble mean r̄: the least-squares fit of its deviation
// d_k ≈ c_k,s − δ_k r̄'_s over all sensors (an offset per sensor, one delay per member); unless
// `linear`, refined by Gauss–Newton to the exact shift, d_k + r̄ ≈ c_k,s + r̄(t − δ_k). The
// fitted delay part is taken out of the deviation in place (its mean per sensor left in, as the
// offset is the shapes'); returns the delays.
std::vector<double> split_delays(std::vector<Prediction>& deviations, const Prediction& mean,
                                 const std::vector<double>& times, bool linear) {
  auto centred_slope = [&](double delay, Prediction& slope) {
    double ss = 0.0;
    for (const auto& [name, r] : mean) {
      std::vector<double> d =
          time_derivative(delay == 0.0 ? r : delayed_on(r, times, delay), times);
      const double mu = std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
      for (double& v : d) {
        v -= mu;
        ss += v * v;
      }
      slope[name] = std::move(d);
    }
    return ss;
  };
  Prediction slope0;
  const double ss0 = centred_slope(0.0, slope0);
  std::vector<double> delays;
  for (const auto& dev : deviations) {
    double num = 0.0;
    for (const auto& [name, g] : slope0) {
      const auto& d = dev.at(name);
      for (std::size_t i = 0; i < d.size(); ++i) num += d[i] * g[i];
    }
    delays.push_back(ss0 > 0.0 ? -num / ss0 : 0.0);
  }
  if (linear) {
    for (std::size_t k = 0; k < deviations.size(); ++k) {
      for (const auto& [name, g] : slope0) {
        auto& d = deviations[k].at(name);
        for (std::size_t i = 0; i < d.size(); ++i) d[i] += delays[k] * g[i];
      }
    }
    return delays;
  }
  // The exact shift: the residual f = d + r̄ − r̄(t − δ), centred per sensor, ∂f/∂δ = r̄'(t − δ);
  // a scan over ±4 times the first-order delays' rms picks the start (sharp features give the
  // sum of squares local minima), Gauss–Newton refines it.
  double rms = 0.0;
  for (double d : delays) rms += d * d / static_cast<double>(delays.size());
  rms = std::sqrt(rms);
  for (std::size_t k = 0; k < deviations.size(); ++k) {
    Prediction& dev = deviations[k];
    auto residual = [&](double dl) {
      Prediction f;
      double ss = 0.0;
      for (const auto& [name, r] : mean) {
        const std::vector<double> rd = delayed_on(r, times, dl);
        const auto& d = dev.at(name);
        std::vector<double> v(d.size());
        for (std::size_t i = 0; i < d.size(); ++i) v[i] = d[i] + r[i] - rd[i];
        const double mu = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
        for (double& x : v) {
          x -= mu;
          ss += x * x;
        }
        f[name] = std::move(v);
      }
      return std::make_pair(std::move(f), ss);
    };
    double delay = delays[k], best = residual(delay).second;
    for (int j = -kTimingScan; j <= kTimingScan && rms > 0.0; ++j) {
      const double dl = 4.0 * rms * j / kTimingScan;
      const double ss = residual(dl).second;
      if (ss < best) {
        best = ss;
        delay = dl;
      }
    }
    auto [f, f_ss] = residual(delay);
    for (int it = 0; it < 12; ++it) {
      Prediction slope;
      const double ss = centred_slope(delay, slope);
      double jf = 0.0;
      for (const auto& [name, g] : slope) {
        const auto& v = f.at(name);
        for (std::size_t i = 0; i < v.size(); ++i) jf += g[i] * v[i];
      }
      const double step = ss > 0.0 ? -jf / ss : 0.0;
      auto [next, next_ss] = residual(delay + step);
      if (next_ss > f_ss) break;  // no descent
      delay += step;
      f = std::move(next);
      f_ss = next_ss;
      if (std::abs(step) < 1e-7 * (times.back() - times.front())) break;
    }
    for (auto& [name, d] : dev) {
      const auto& r = mean.at(name);
      const std::vector<double> rd = delayed_on(r, times, delay);
      std::vector<double> v(d.size());
      double mu = 0.0;
      for (std::size_t i = 0; i < d.size(); ++i) {
        v[i] = r[i] - rd[i];
        mu += v[i] / static_cast<double>(d.size());
      }
      for (std::size_t i = 0; i < d.size(); ++i) d[i] += v[i] - mu;
    }
    delays[k] = delay;
  }
  return delays;
}

// Sets up the objective's ensemble terms from the members' baselines (docs/diagnose.md, "Bed
// realisation") and returns the rms spread per sensor. With `timing`, each member's delay is
// split off its deviation and the delays' spread becomes the timing random effect; `delays`
// receives them.
std::map<std::string, double> set_realisations(Objective& obj, const Prediction& primary,
                                               const std::vector<Prediction>& others,
                                               const std::vector<double>& times, bool timing,
                                               std::vector<double>& delays) {
  std::map<std::string, double> spread;
  obj.shift.clear();
  obj.shapes.clear();
  obj.full_deviations.clear();
  obj.timing_sd_s = 0.0;
  obj.times = &times;
  delays.clear();
  if (others.empty()) return spread;
  std::vector<const Prediction*> members{&primary};
  for (const auto& o : others) members.push_back(&o);
  const double m = static_cast<double>(members.size());
  // Covariance of a new realisation about the mean of m: (1 + 1/m) S, S the sample covariance.
  const double scale = std::sqrt((1.0 + 1.0 / m) / (m - 1.0));
  obj.shapes.assign(members.size(), Prediction{});
  Prediction mean_of;
  for (const auto& [name, base] : primary) {
    const std::size_t n = base.size();
    std::vector<double> mean(n, 0.0);
    for (const Prediction* p : members) {
      for (std::size_t i = 0; i < n; ++i) mean[i] += p->at(name)[i] / m;
    }
    std::vector<double> sh(n);
    for (std::size_t i = 0; i < n; ++i) sh[i] = mean[i] - base[i];
    obj.shift[name] = sh;
    double var = 0.0;
    for (std::size_t k = 0; k < members.size(); ++k) {
      std::vector<double> d(n);
      for (std::size_t i = 0; i < n; ++i) {
        d[i] = members[k]->at(name)[i] - mean[i];
        var += d[i] * d[i] / ((m - 1.0) * static_cast<double>(n));
      }
      obj.shapes[k][name] = std::move(d);
    }
    spread[name] = std::sqrt(var);
    mean_of[name] = std::move(mean);
  }
  obj.full_deviations = obj.shapes;  // before the delays are split off
  if (timing) {
    delays = split_delays(obj.shapes, mean_of, times, obj.linear_timing);
    double sq = 0.0;
    for (double d : delays) sq += d * d;
    obj.timing_sd_s = scale * std::sqrt(sq);
  }
  for (auto* devs : {&obj.shapes, &obj.full_deviations}) {
    for (auto& dev : *devs) {
      for (auto& [name, d] : dev) {
        for (double& v : d) v *= scale;
      }
    }
  }
  return spread;
}

// Remembers the runs of one set of settings, so that the bed null's fits (the same start grid
// for every member) replay each grid point once.
class CachedSimulator : public Simulator {
 public:
  explicit CachedSimulator(Simulator& inner) : inner_(inner) {}
  Series run(const SimSettings& s) override { return run_batch({s}).front(); }
  std::vector<Series> run_batch(const std::vector<SimSettings>& sets) override {
    std::vector<SimSettings> todo;
    std::vector<std::string> todo_keys;
    for (const auto& s : sets) {
      const std::string k = key(s);
      if (!runs_.count(k) && std::find(todo_keys.begin(), todo_keys.end(), k) == todo_keys.end()) {
        todo.push_back(s);
        todo_keys.push_back(k);
      }
    }
    if (!todo.empty()) {
      std::vector<Series> got = inner_.run_batch(todo);
      for (std::size_t i = 0; i < got.size(); ++i) runs_[todo_keys[i]] = std::move(got[i]);
    }
    std::vector<Series> out;
    for (const auto& s : sets) out.push_back(runs_.at(key(s)));
    return out;
  }
  bool supports(const std::string& path) const override { return inner_.supports(path); }
  bool supports_term(const std::string& t) const override { return inner_.supports_term(t); }
  std::string describe() const override { return inner_.describe(); }
  std::size_t runs() const { return runs_.size(); }

 private:
  static std::string key(const SimSettings& s) {
    return core::Json(s.enable_terms).dump() + core::Json(s.values).dump();
  }
  Simulator& inner_;
  std::map<std::string, Series> runs_;
};

// The bed null of one candidate (docs/diagnose.md, "Bed null"): each realisation k in turn
// plays the recording — its baseline plus `residual`, what the winner's full model left of the
// real recording (noise with the recording's own structure) — against the ensemble of the
// primary bed and the other realisations, with the final noise model; the candidate is fitted
// there as on the recording (the baseline's move to the ensemble mean, no member replays) and
// its ΔBIC kept. Those are ΔBICs of a recording whose only difference from the simulation is its
// bed. `evaluations` receives the distinct re-simulations.
std::vector<double> bed_null(const Recording& rec, Simulator& sim, const Candidate& cand,
                             const Objective& obj, const AttributionOptions& opt,
                             const Prediction& primary, const std::vector<Prediction>& others,
                             const Prediction& residual, int& evaluations) {
  CachedSimulator cached(sim);
  std::vector<double> out;
  for (std::size_t k = 0; k < others.size(); ++k) {
    Recording pseudo = rec;
    for (auto& s : pseudo.sensors) {
      const auto& pk = others[k].at(s.name);
      const auto& e = residual.at(s.name);
      for (std::size_t i = 0; i < s.values_c.size(); ++i) s.values_c[i] = pk[i] + e[i];
    }
    std::vector<Prediction> rest;
    for (std::size_t j = 0; j < others.size(); ++j) {
      if (j != k) rest.push_back(others[j]);
    }
    Objective o = obj;
    o.rec = &pseudo;
    std::vector<double> delays;
    set_realisations(o, primary, rest, rec.time_s, opt.realisation_timing, delays);
    const double bic0 = bic_of(o.evaluate(primary), 0);
    CandidateFitter fitter(pseudo, cached, cand, o, opt);
    const std::vector<double> u = fitter.optimise();
    const FitStats st =
        o.evaluate(on_times(cached.run(settings(cand, u)), pseudo, cached.describe()));
    out.push_back(bic0 - bic_of(st, static_cast<int>(cand.parameters.size())));
  }
  evaluations += static_cast<int>(cached.runs());
  return out;
}

double correlation_of_effects(const Prediction& a, const Prediction& b, const Prediction& base) {
  double sab = 0, saa = 0, sbb = 0;
  for (const auto& [name, va] : a) {
    const auto& vb = b.at(name);
    const auto& v0 = base.at(name);
    // Centre each effect so that a pure offset difference does not count as similarity.
    double ma = 0, mb = 0;
    for (std::size_t i = 0; i < va.size(); ++i) {
      ma += va[i] - v0[i];
      mb += vb[i] - v0[i];
    }
    ma /= static_cast<double>(va.size());
    mb /= static_cast<double>(va.size());
    for (std::size_t i = 0; i < va.size(); ++i) {
      const double x = va[i] - v0[i] - ma, y = vb[i] - v0[i] - mb;
      sab += x * y;
      saa += x * x;
      sbb += y * y;
    }
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

}  // namespace

void AttributionOptions::validate() const {
  locate.validate();
  if (!(holdout_fraction >= 0.0 && holdout_fraction < 0.9)) {
    throw core::InputError("holdout fraction " + std::to_string(holdout_fraction),
                           "diagnose options", "give a fraction in [0, 0.9)");
  }
  if (!(delta_bic_min > 0.0) || !(group_margin >= 0.0) || !(group_rmse_ratio_max >= 1.0)) {
    throw core::InputError("ΔBIC thresholds or group RMSE ratio", "diagnose options",
                           "give positive thresholds and a ratio of at least 1");
  }
}

namespace {

Attribution attribute_on(const Recording& recording, Simulator& simulator,
                         const std::vector<Candidate>& candidates,
                         const AttributionOptions& options, const std::vector<Series>& realisations,
                         const std::vector<Simulator*>& members) {
  options.validate();
  gsl_set_error_handler_off();
  Attribution out;
  out.simulator = simulator.describe();
  const std::size_t n = recording.size();

  // Baseline, its offsets (from a white-noise GLS first: offsets do not depend on φ much),
  // and the located mismatch on the offset-corrected residual.
  out.baseline_prediction = on_times(simulator.run({}), recording, simulator.describe());
  Objective obj;
  obj.rec = &recording;
  obj.rows = n;
  obj.linear_timing = options.linear_timing;
  obj.whiteness_after_ar = options.whiteness_after_ar;
  for (const auto& s : recording.sensors) obj.noise[s.name] = NoiseModel{};
  std::vector<Prediction> others;  // the realisations' baselines on the recording's times
  if (!realisations.empty()) {
    for (const auto& r : realisations) others.push_back(on_times(r, recording, "a realisation"));
    out.realisation_sd_c = set_realisations(obj, out.baseline_prediction, others, recording.time_s,
                                            options.realisation_timing, out.realisation_delays_s);
    out.timing_sd_s = obj.timing_sd_s;
    out.realisation_members = static_cast<int>(others.size()) + 1;
  }
  FitStats white_base = obj.evaluate(out.baseline_prediction);
  out.before = locate(recording, with_offsets(out.baseline_prediction, white_base), options.locate);
  for (const auto& s : out.before.sensors) obj.noise[s.sensor] = s.noise;

  // `replay`: give each candidate its own move to the ensemble mean (the final scoring only:
  // the first, with refine_noise, serves the noise estimate).
  const std::vector<Simulator*> none;
  auto score_all = [&](std::vector<CandidateFit>& fits, bool replay) {
    out.baseline = obj.evaluate(out.baseline_prediction);
    out.baseline.bic = bic_of(out.baseline, 0);
    fits.clear();
    for (const auto& c : candidates) {
      CandidateFit f =
          fit_candidate(recording, simulator, c, obj, options, replay ? members : none);
      if (f.supported) f.delta_bic = out.baseline.bic - f.stats.bic;
      out.evaluations += f.evaluations;
      fits.push_back(std::move(f));
    }
    std::stable_sort(fits.begin(), fits.end(), [](const CandidateFit& a, const CandidateFit& b) {
      if (a.supported != b.supported) return a.supported;
      return a.delta_bic > b.delta_bic;
    });
  };
  std::vector<CandidateFit> fits;
  const bool refine = options.refine_noise;
  score_all(fits, !refine);
  if (refine && !fits.empty() && fits.front().supported) {
    // The noise model from the located segments still carries the mismatch's shape; the best
    // fit's residual is the better estimate of the noise. All models are rescored with it so
    // that their BICs stay comparable.
    const Prediction best = fits.front().delta_bic > 0
                                ? with_realisation(fits.front().fitted, fits.front().stats)
                                : with_realisation(out.baseline_prediction, out.baseline);
    obj.noise = noise_from_residual(recording, best, options.noise);
    if (options.state_space_noise) {
      for (const auto& sn : recording.sensors) {
        std::vector<double> e(n);
        for (std::size_t i = 0; i < n; ++i) e[i] = sn.values_c[i] - best.at(sn.name)[i];
        obj.state_space[sn.name] = fit_ar1_plus_white(e);
      }
    }
    score_all(fits, true);
  }
  out.noise = obj.noise;
  out.state_space = obj.state_space;
  out.ranked = std::move(fits);
  out.evaluations += 1;

  const CandidateFit* best = out.best();
  if (best == nullptr || !best->supported) {
    out.verdict = out.before.significant() ? "unexplained" : "no_significant_missing_physics";
    out.reason =
        best == nullptr ? "no candidates given" : "no candidate is supported by " + out.simulator;
    out.after = out.before;
    return out;
  }
  for (auto& f : out.ranked) {
    if (f.supported)
      f.signature_correlation =
          correlation_of_effects(f.fitted, best->fitted, out.baseline_prediction);
  }
  out.closest = best->name;
  // Locate again with the final noise model (estimated from the best fit's residual): the
  // first location estimated noise from the baseline residual itself, where a smooth mismatch
  // reads as persistent noise. When the best fit is wrong its residual inflates that model,
  // so the report keeps whichever of the two locations found the mismatch. The refit's
  // residual is located with its own noise estimate (the final model would excuse it).
  const LocateResult before_own = out.before;
  const LocateResult before_refined = locate(
      recording, with_offsets(out.baseline_prediction, out.baseline), options.locate, &obj.noise);
  out.before = before_refined.significant() ? before_refined : before_own;
  out.after = locate(recording, with_offsets(best->fitted, best->stats), options.locate);
  double peak_before = 0.0;
  for (const LocateResult* lr : {&before_own, &before_refined}) {
    for (const auto& sl : lr->sensors) {
      for (const auto& w : sl.windows) peak_before = std::max(peak_before, std::abs(w.peak_c));
    }
  }
  out.local_changes =
      local_changes(obj, out.baseline_prediction, out.baseline, out.realisation_delays_s, options);
  // The bed null: what the closest candidate gains on recordings that differ from the
  // simulation by their bed alone. Only worth it when the candidate clears the plain limit.
  if (options.bed_null && others.size() >= 2 && best->delta_bic >= options.delta_bic_min) {
    const auto cand = std::find_if(candidates.begin(), candidates.end(),
                                   [&](const Candidate& c) { return c.name == best->name; });
    if (cand != candidates.end()) {
      Prediction residual;
      const Prediction full = with_offsets(best->fitted, best->stats);
      for (const auto& s : recording.sensors) {
        std::vector<double> e(n);
        for (std::size_t i = 0; i < n; ++i) e[i] = s.values_c[i] - full.at(s.name)[i];
        residual[s.name] = std::move(e);
      }
      out.bed_null_delta_bic = bed_null(recording, simulator, *cand, obj, options,
                                        out.baseline_prediction, others, residual, out.evaluations);
      out.bed_null_threshold =
          *std::max_element(out.bed_null_delta_bic.begin(), out.bed_null_delta_bic.end());
    }
  }
  if (best->delta_bic < options.delta_bic_min || best->delta_bic <= out.bed_null_threshold) {
    const bool bed = best->delta_bic >= options.delta_bic_min;
    const std::string limit = bed ? "the " + std::to_string(out.bed_null_threshold) +
                                        " that a bed alone gives " + best->name +
                                        " (bed null, largest of " +
                                        std::to_string(out.bed_null_delta_bic.size()) + " members)"
                                  : std::to_string(options.delta_bic_min);
    // No candidate fits: the mismatch must then be significant under the final noise model
    // too (the first location's detrended noise estimate is the sensitive one, and would turn
    // a long noise excursion of persistent noise into an "unexplained" false alarm).
    out.before = before_refined;
    const auto beyond = std::find_if(out.local_changes.begin(), out.local_changes.end(),
                                     [](const auto& lc) { return lc.beyond; });
    if (before_refined.significant()) {
      out.verdict = "unexplained";
      out.reason = "significant mismatch windows, but no candidate lowers BIC by more than " +
                   limit + " (best: " + best->name + ", ΔBIC " + std::to_string(best->delta_bic) +
                   ")";
    } else if (options.local_change_check && beyond != out.local_changes.end()) {
      out.verdict = "unexplained";
      std::ostringstream r;
      r << "no located window and no candidate lowers BIC by more than " << limit << ", but the "
        << beyond->sensor << " residual changes by " << beyond->change_c << " K between the "
        << beyond->width_s << " s before and after t = " << beyond->time_s
        << " s, faster than any bed: limit " << beyond->limit_c << " K (";
      if (options.local_change_pseudo)
        r << options.local_change_factor << " x the largest over the members' pseudo-recordings, "
          << beyond->pseudo_max_c << " K)";
      else
        r << options.local_change_factor << " x the members' largest, " << beyond->bed_max_c
          << " K, + " << options.local_change_noise_z << " noise sd)";
      out.reason = r.str();
    } else {
      out.verdict = "no_significant_missing_physics";
      out.reason = "no significant mismatch window and no candidate lowers BIC by more than " +
                   limit + (bed ? " (best ΔBIC " + std::to_string(best->delta_bic) + ")" : "");
    }
    out.after = out.before;
    return out;
  }

  // Held-out check: refit the winner on the first part, predict the rest.
  if (options.holdout_fraction > 0.0) {
    const auto split = static_cast<std::size_t>(
        std::floor((1.0 - options.holdout_fraction) * static_cast<double>(n)));
    const Candidate* cand = nullptr;
    for (const auto& c : candidates) {
      if (c.name == best->name) cand = &c;
    }
    if (cand != nullptr && split >= 4 * options.locate.min_segment &&
        n - split >= options.locate.min_segment) {
      Objective train = obj;
      if (!best->ensemble_shift.empty()) train.shift = best->ensemble_shift;
      train.rows = split;
      CandidateFitter fitter(recording, simulator, *cand, train, options);
      const std::vector<double> u = fitter.optimise();
      out.evaluations += fitter.evaluations + 1;
      const Prediction p = on_times(simulator.run(settings(*cand, u)), recording, out.simulator);
      const FitStats st = train.evaluate(p);
      out.holdout.done = true;
      out.holdout.split_time_s = recording.time_s[split];
      double train_sq = 0, hold_sq = 0, worst_p = 1.0, worst_mean = 0.0;
      std::size_t count = 0;
      for (const auto& s : recording.sensors) {
        const double off = st.offset_c.at(s.name);
        const auto real = st.realisation_c.find(s.name);
        std::vector<double> r(n - split);
        for (std::size_t i = 0; i < n; ++i) {
          const double e = s.values_c[i] - p.at(s.name)[i] - off -
                           (real != st.realisation_c.end() ? real->second[i] : 0.0);
          if (i < split) {
            train_sq += e * e;
          } else {
            hold_sq += e * e;
            r[i - split] = e;
          }
        }
        const double m = std::accumulate(r.begin(), r.end(), 0.0) / static_cast<double>(r.size());
        const double pv = obj.noise.at(s.name).mean_p_value(m, r.size());
        if (pv < worst_p) {
          worst_p = pv;
          worst_mean = m;
        }
        ++count;
      }
      const double ns = static_cast<double>(count);
      out.holdout.rmse_train_c = std::sqrt(train_sq / (ns * static_cast<double>(split)));
      out.holdout.rmse_holdout_c = std::sqrt(hold_sq / (ns * static_cast<double>(n - split)));
      out.holdout.ratio = out.holdout.rmse_holdout_c / std::max(out.holdout.rmse_train_c, 1e-12);
      // Bonferroni over sensors for the held-out mean test.
      out.holdout.p_value = std::min(1.0, worst_p * ns);
      out.holdout.mean_residual_c = worst_mean;
      out.holdout.ok = out.holdout.ratio <= options.holdout_rmse_ratio_max &&
                       out.holdout.p_value >= options.holdout_alpha;
    }
  }

  std::vector<std::string> problems;
  double leftover = 0.0;
  for (const auto& sl : out.after.sensors) {
    for (const auto& w : sl.windows) leftover = std::max(leftover, std::abs(w.mean_c));
  }
  // The mismatch the leftover is measured against: the located peak, or what the winner's
  // model changes against the baseline's, whichever is larger. With a bed-realisation
  // ensemble the baseline's realisation term can absorb a smooth effect so that nothing is
  // located before the refit, while the winner still explains a clear effect.
  double explained = 0.0;
  {
    const Prediction fit = with_offsets(best->fitted, best->stats);
    const Prediction base = with_offsets(out.baseline_prediction, out.baseline);
    for (const auto& [name, v] : fit) {
      const auto& b = base.at(name);
      for (std::size_t i = 0; i < v.size(); ++i)
        explained = std::max(explained, std::abs(v[i] - b[i]));
    }
  }
  const double mismatch = std::max(peak_before, explained);
  if (out.after.significant() && leftover > options.leftover_fraction_max * mismatch) {
    problems.push_back("significant windows remain after the refit (largest mean " +
                       std::to_string(leftover) + " K against a mismatch of " +
                       std::to_string(mismatch) + " K)");
  }
  for (const auto& sl : out.after.sensors) {
    const double sd = std::sqrt(sl.noise.variance);
    const double rmse = model_rmse(*best, sl.sensor);
    const auto fl = best->rmse_bed_floor_c.find(sl.sensor);
    const double floor = fl != best->rmse_bed_floor_c.end() ? fl->second : 0.0;
    if (rmse > options.rmse_noise_ratio_max * std::max(sd, floor)) {
      problems.push_back("refit RMSE " + std::to_string(rmse) + " K on " + sl.sensor +
                         " is more than " + std::to_string(options.rmse_noise_ratio_max) +
                         " x its noise sd " + std::to_string(sd) + " K" +
                         (floor > sd ? " and its bed floor " + std::to_string(floor) + " K" : ""));
    }
  }
  // The whiteness p-value is the worst sensor's: Bonferroni over the sensors.
  const double lb_p =
      std::min(1.0, best->stats.whiteness.p_value * static_cast<double>(recording.sensors.size()));
  if (lb_p < options.whiteness_alpha) {
    problems.push_back("refit residuals are not white (Ljung-Box p " + std::to_string(lb_p) +
                       ", Bonferroni over sensors)");
  }
  if (!problems.empty()) {
    out.verdict = "unexplained";
    out.reason = "closest candidate " + best->name + " rejected: ";
    for (std::size_t i = 0; i < problems.size(); ++i) out.reason += (i ? "; " : "") + problems[i];
    return out;
  }

  out.verdict = "missing_physics";
  std::vector<std::string> rivals;
  for (std::size_t i = 1; i < out.ranked.size(); ++i) {
    const auto& f = out.ranked[i];
    if (f.supported && f.delta_bic >= best->delta_bic - options.group_margin)
      rivals.push_back(f.name);
  }
  out.named = best->name;
  out.members = {best->name};
  for (const auto& r : rivals) {
    const auto it = std::find_if(out.ranked.begin(), out.ranked.end(),
                                 [&](const CandidateFit& f) { return f.name == r; });
    if (!best->group.empty() && it->group == best->group) {
      out.members.push_back(r);
    } else {
      out.ambiguous_with.push_back(r);
    }
  }
  // The declared group as a whole: its other supported members beyond the margin too, in
  // ranking order.
  const std::size_t within_margin = out.members.size();
  if (options.name_whole_group && !best->group.empty()) {
    for (std::size_t i = 1; i < out.ranked.size(); ++i) {
      const auto& f = out.ranked[i];
      if (f.supported && f.group == best->group && f.delta_bic > options.delta_bic_min &&
          f.stats.rmse_all_c <= options.group_rmse_ratio_max * best->stats.rmse_all_c &&
          std::find(out.members.begin(), out.members.end(), f.name) == out.members.end())
        out.members.push_back(f.name);
    }
  }
  if (out.members.size() > 1) out.named = best->group;
  out.reason = "ΔBIC " + std::to_string(best->delta_bic) + " for " + best->name;
  if (out.members.size() > within_margin)
    out.reason += "; named as its declared group " + best->group +
                  " (a recording of this kind cannot separate its members)";
  else if (out.members.size() > 1)
    out.reason += "; not separable from the other members of group " + best->group;
  if (!out.ambiguous_with.empty())
    out.reason += "; rivals within the group margin outside the group";
  if (out.holdout.done && !out.holdout.ok) out.reason += "; poor held-out fit: treat with caution";
  return out;
}

}  // namespace

Attribution attribute(const Recording& recording, Simulator& simulator,
                      const std::vector<Candidate>& candidates, const AttributionOptions& options,
                      const std::vector<Series>& realisations) {
  return attribute_on(recording, simulator, candidates, options, realisations, {});
}

Attribution attribute(const Recording& recording, Simulator& simulator,
                      const std::vector<Candidate>& candidates, const AttributionOptions& options,
                      const std::vector<Simulator*>& members) {
  std::vector<Series> realisations;
  realisations.reserve(members.size());
  for (Simulator* m : members) realisations.push_back(m->run({}));
  return attribute_on(recording, simulator, candidates, options, realisations, members);
}

core::Json Attribution::to_json(const Recording& recording) const {
  core::Json j;
  j["verdict"] = verdict;
  j["named"] = named;
  j["members"] = members;
  j["ambiguous_with"] = ambiguous_with;
  j["closest_candidate"] = closest;
  j["reason"] = reason;
  j["simulator"] = simulator;
  j["simulations"] = evaluations;
  j["bed_realisations"] = {{"members", realisation_members},
                           {"spread_sd_c", realisation_sd_c},
                           {"timing_sd_s", timing_sd_s},
                           {"member_delays_s", realisation_delays_s}};
  j["bed_null"] = {{"candidate", bed_null_delta_bic.empty() ? std::string() : closest},
                   {"delta_bic", bed_null_delta_bic},
                   {"threshold", bed_null_threshold}};
  core::Json lcs = core::Json::array();
  for (const auto& lc : local_changes)
    lcs.push_back({{"sensor", lc.sensor},
                   {"time_s", lc.time_s},
                   {"width_s", lc.width_s},
                   {"change_c", lc.change_c},
                   {"bed_max_c", lc.bed_max_c},
                   {"pseudo_max_c", lc.pseudo_max_c},
                   {"limit_c", lc.limit_c},
                   {"beyond", lc.beyond}});
  j["local_change"] = lcs;
  auto stats_json = [](const FitStats& s) {
    return core::Json{{"minus2loglik", s.minus2loglik},
                      {"bic", s.bic},
                      {"parameters", s.parameters},
                      {"innovations", s.innovations},
                      {"offset_c", s.offset_c},
                      {"rmse_c", s.rmse_c},
                      {"max_abs_error_c", s.max_abs_c},
                      {"rmse_all_c", s.rmse_all_c},
                      {"max_abs_error_all_c", s.max_abs_all_c},
                      {"dispersion", s.dispersion},
                      {"rmse_realisation_adjusted_c", s.rmse_adjusted_c},
                      {"realisation_effects", s.realisation_effects},
                      {"timing_shift_s", s.timing_shift_s},
                      {"ljung_box",
                       {{"q", s.whiteness.q},
                        {"lags", s.whiteness.lags},
                        {"df", s.whiteness.df},
                        {"p_value", s.whiteness.p_value}}}};
  };
  j["baseline"] = stats_json(baseline);
  core::Json noise_j;
  for (const auto& [name, m] : noise) {
    noise_j[name] = {{"ar_coefficients", m.phi},
                     {"innovation_sd_c", std::sqrt(m.innovation_variance)},
                     {"rho1", m.rho1}};
    if (auto it = state_space.find(name); it != state_space.end()) {
      noise_j[name]["ar1_plus_white"] = {{"phi", it->second.phi},
                                         {"ar_sd_c", std::sqrt(it->second.ar_variance)},
                                         {"white_sd_c", std::sqrt(it->second.white_variance)}};
    }
  }
  j["noise_model"] = noise_j;
  j["candidates"] = core::Json::array();
  for (const auto& f : ranked) {
    core::Json c{
        {"name", f.name}, {"kind", f.kind}, {"group", f.group}, {"supported", f.supported}};
    if (f.supported) {
      c["delta_bic"] = f.delta_bic;
      c["fit"] = stats_json(f.stats);
      c["signature_correlation_with_best"] = f.signature_correlation;
      c["parameter_correlation"] = f.correlation;
      c["simulations"] = f.evaluations;
      c["member_replays"] = f.member_replays;
      if (!f.rmse_own_beds_c.empty()) c["rmse_own_beds_c"] = f.rmse_own_beds_c;
      if (!f.rmse_bed_floor_c.empty()) c["rmse_bed_floor_c"] = f.rmse_bed_floor_c;
      c["estimates"] = core::Json::array();
      for (const auto& e : f.estimates) {
        c["estimates"].push_back({{"path", e.path},
                                  {"unit", e.unit},
                                  {"value", e.value},
                                  {"ci95", {e.lower95, e.upper95}},
                                  {"se", std::isfinite(e.se) ? core::Json(e.se) : core::Json()},
                                  {"at_bound", e.at_bound},
                                  {"bed_se", e.bed_se},
                                  {"method", e.method}});
      }
    }
    j["candidates"].push_back(c);
  }
  j["holdout"] = {{"done", holdout.done},
                  {"split_time_s", holdout.split_time_s},
                  {"rmse_train_c", holdout.rmse_train_c},
                  {"rmse_holdout_c", holdout.rmse_holdout_c},
                  {"ratio", holdout.ratio},
                  {"mean_residual_c", holdout.mean_residual_c},
                  {"p_value", holdout.p_value},
                  {"ok", holdout.ok}};
  j["located_before"] = before.to_json(recording);
  j["located_after"] = after.to_json(recording);
  if (const CandidateFit* b = best();
      b != nullptr && b->supported && verdict == "missing_physics") {
    j["improvement"] = {{"rmse_before_c", baseline.rmse_all_c},
                        {"rmse_after_c", b->stats.rmse_all_c},
                        {"rmse_ratio", baseline.rmse_all_c / std::max(b->stats.rmse_all_c, 1e-12)},
                        {"max_error_before_c", baseline.max_abs_all_c},
                        {"max_error_after_c", b->stats.max_abs_all_c},
                        {"delta_bic", b->delta_bic}};
  }
  return j;
}

}  // namespace icedrill::diagnose
