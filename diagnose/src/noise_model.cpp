#include "icedrill/diagnose/noise_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <gsl/gsl_cdf.h>

#include "icedrill/core/error.h"

namespace icedrill::diagnose {
namespace {

// Levinson–Durbin on γ_0..γ_order; returns φ and the innovation variance.
std::vector<double> levinson(const std::vector<double>& gamma, int order, double& sigma2) {
  std::vector<double> phi;
  sigma2 = gamma[0];
  for (int k = 1; k <= order; ++k) {
    if (!(sigma2 > 0.0)) break;
    double acc = gamma[static_cast<std::size_t>(k)];
    for (int j = 1; j < k; ++j) {
      acc -= phi[static_cast<std::size_t>(j - 1)] * gamma[static_cast<std::size_t>(k - j)];
    }
    const double reflection = acc / sigma2;
    std::vector<double> next(static_cast<std::size_t>(k));
    for (int j = 1; j < k; ++j) {
      next[static_cast<std::size_t>(j - 1)] = phi[static_cast<std::size_t>(j - 1)] -
                                              reflection * phi[static_cast<std::size_t>(k - j - 1)];
    }
    next[static_cast<std::size_t>(k - 1)] = reflection;
    phi = std::move(next);
    sigma2 *= 1.0 - reflection * reflection;
  }
  phi.resize(static_cast<std::size_t>(order), 0.0);
  return phi;
}

NoiseModel select_order(const std::vector<double>& gamma, std::size_t n, double mean,
                        int max_order) {
  NoiseModel best;
  best.mean = mean;
  best.n = n;
  best.variance = gamma[0];
  best.rho1 = gamma[0] > 0.0 && gamma.size() > 1 ? gamma[1] / gamma[0] : 0.0;
  double best_aic = std::numeric_limits<double>::infinity();
  for (int p = 0; p <= max_order; ++p) {
    double s2 = 0.0;
    std::vector<double> phi = levinson(gamma, p, s2);
    if (!(s2 > 0.0)) break;
    const double aic = static_cast<double>(n) * std::log(s2) + 2.0 * p;
    if (aic < best_aic) {
      best_aic = aic;
      best.phi = std::move(phi);
      best.innovation_variance = s2;
    }
  }
  if (!std::isfinite(best_aic)) {
    // A constant series: no noise at all. Keep a zero-variance white model.
    best.phi.clear();
    best.innovation_variance = 0.0;
  }
  return best;
}

}  // namespace

double NoiseModel::long_run_variance() const {
  double s = std::accumulate(phi.begin(), phi.end(), 0.0);
  // Yule–Walker estimates of persistence are biased low in short series, and the long-run
  // variance ∝ 1/(1 − Σφ)² magnifies that (φ = 0.9 estimated 0.88 understates it by 30 %).
  // Kendall's first-order bias of the AR(1) coefficient, E φ̂ ≈ φ − (1 + 3φ)/n, applied to
  // Σφ, removes most of it; NoiseModel.MeanStandardErrorIsHonest checks the result.
  if (s > 0.0 && n > 0) s = std::min(s + (1.0 + 3.0 * s) / static_cast<double>(n), 0.999);
  const double denom = (1.0 - s) * (1.0 - s);
  // Σφ → 1 means a unit root: the mean is not estimable. Cap at a tiny denominator so that
  // the standard error becomes huge (nothing is called significant) instead of infinite.
  return innovation_variance / std::max(denom, 1e-12);
}

double NoiseModel::effective_sample_size(std::size_t samples) const {
  const double lrv = long_run_variance();
  if (!(lrv > 0.0)) return static_cast<double>(samples);
  return std::min(static_cast<double>(samples), static_cast<double>(samples) * variance / lrv);
}

double NoiseModel::mean_standard_error(std::size_t samples) const {
  return std::sqrt(long_run_variance() / static_cast<double>(std::max<std::size_t>(samples, 1)));
}

double NoiseModel::mean_p_value(double mean_value, std::size_t samples) const {
  const double se = mean_standard_error(samples);
  if (!(se > 0.0)) return mean_value == 0.0 ? 1.0 : 0.0;
  const double df = std::max(1.0, effective_sample_size(samples) - 1.0);
  return 2.0 * gsl_cdf_tdist_Q(std::abs(mean_value) / se, df);
}

std::vector<double> autocovariance(const std::vector<double>& x, double mean, int max_lag) {
  const std::size_t n = x.size();
  std::vector<double> g(static_cast<std::size_t>(max_lag) + 1, 0.0);
  for (int k = 0; k <= max_lag; ++k) {
    const auto uk = static_cast<std::size_t>(k);
    if (uk >= n) break;
    double acc = 0.0;
    for (std::size_t t = uk; t < n; ++t) acc += (x[t] - mean) * (x[t - uk] - mean);
    g[uk] = acc / static_cast<double>(n);
  }
  return g;
}

std::vector<double> yule_walker(const std::vector<double>& x, int order, double mean,
                                double& innovation_variance) {
  return levinson(autocovariance(x, mean, order), order, innovation_variance);
}

NoiseModel fit_noise(const std::vector<double>& x, const NoiseOptions& options) {
  return fit_noise_pooled({x}, options);
}

NoiseModel fit_noise_pooled(const std::vector<std::vector<double>>& pieces,
                            const NoiseOptions& options) {
  std::size_t n = 0;
  for (const auto& p : pieces) n += p.size();
  if (n < 2) throw core::InternalError("noise model needs at least 2 samples");
  const int max_order = std::max(0, std::min(options.max_order, static_cast<int>(n / 3) - 1));
  std::vector<double> gamma(static_cast<std::size_t>(max_order) + 1, 0.0);
  double grand_mean = 0.0;
  for (const auto& p : pieces) {
    if (p.empty()) continue;
    const double m = options.demean
                         ? std::accumulate(p.begin(), p.end(), 0.0) / static_cast<double>(p.size())
                         : 0.0;
    grand_mean += m * static_cast<double>(p.size());
    // Sum of lagged products within each piece (never across a piece boundary), normalised
    // by the total count: the pooled biased estimator, still positive semi-definite.
    std::vector<double> g;
    if (options.detrend && p.size() >= 3) {
      const double len = static_cast<double>(p.size());
      const double tc = 0.5 * (len - 1.0);
      double sxy = 0.0, sxx = 0.0;
      for (std::size_t t = 0; t < p.size(); ++t) {
        const double dt = static_cast<double>(t) - tc;
        sxy += dt * (p[t] - m);
        sxx += dt * dt;
      }
      const double slope = sxy / sxx;
      std::vector<double> d(p.size());
      for (std::size_t t = 0; t < p.size(); ++t) {
        d[t] = p[t] - m - slope * (static_cast<double>(t) - tc);
      }
      g = autocovariance(d, 0.0, max_order);
    } else {
      g = autocovariance(p, m, max_order);
    }
    for (std::size_t k = 0; k < gamma.size(); ++k) {
      gamma[k] += g[k] * static_cast<double>(p.size()) / static_cast<double>(n);
    }
  }
  const double mean = grand_mean / static_cast<double>(n);
  NoiseModel model = select_order(gamma, n, mean, max_order);
  if (!options.demean || !options.correct_demeaning_bias) return model;
  // Removing each piece's own mean biases every autocovariance by about −LRV/L for a piece of
  // length L, i.e. by −(m/n)·LRV pooled over m pieces; with persistent noise and short pieces
  // that halves the long-run variance. Undo it by a damped fixed-point iteration on the LRV.
  std::size_t m = 0;
  for (const auto& p : pieces) m += !p.empty();
  const double frac =
      (options.detrend ? 2.0 : 1.0) * static_cast<double>(m) / static_cast<double>(n);
  double lrv = model.long_run_variance();
  for (int it = 0; it < 30 && model.innovation_variance > 0.0; ++it) {
    std::vector<double> corrected = gamma;
    // The map is a contraction only while the shift stays small against the variance (its
    // slope grows like 1/(1 − ρ)²); cap it at a quarter of γ_0: beyond that the pieces are
    // too short to say more, and the iteration would run away to a unit root.
    const double shift = std::min(frac * lrv, 0.25 * gamma[0]);
    for (double& g : corrected) g += shift;
    NoiseModel next = select_order(corrected, n, mean, max_order);
    const double next_lrv = next.long_run_variance();
    model = std::move(next);
    if (std::abs(next_lrv - lrv) <= 1e-6 * lrv) break;
    lrv = 0.5 * (lrv + next_lrv);
  }
  return model;
}

std::vector<double> prewhiten(const std::vector<double>& x, const std::vector<double>& phi) {
  const std::size_t p = phi.size();
  if (x.size() <= p) return {};
  std::vector<double> e(x.size() - p);
  for (std::size_t t = p; t < x.size(); ++t) {
    double v = x[t];
    for (std::size_t j = 0; j < p; ++j) v -= phi[j] * x[t - j - 1];
    e[t - p] = v;
  }
  return e;
}

LjungBox ljung_box(const std::vector<double>& x, int lags, int fitted_params) {
  LjungBox out;
  const std::size_t n = x.size();
  lags = std::min(lags, static_cast<int>(n) - 1);
  out.lags = lags;
  out.df = std::max(1, lags - fitted_params);
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(n);
  const std::vector<double> g = autocovariance(x, mean, lags);
  if (!(g[0] > 0.0)) return out;
  const double dn = static_cast<double>(n);
  for (int k = 1; k <= lags; ++k) {
    const double r = g[static_cast<std::size_t>(k)] / g[0];
    out.q += r * r / (dn - k);
  }
  out.q *= dn * (dn + 2.0);
  out.p_value = gsl_cdf_chisq_Q(out.q, out.df);
  return out;
}

}  // namespace icedrill::diagnose

#include <gsl/gsl_multimin.h>

namespace icedrill::diagnose {

std::vector<double> standardized_innovations(const std::vector<double>& x, const Ar1PlusWhite& m,
                                             double& log_det) {
  // State a_t with prior N(0, ar_variance) (stationary); observation y = a + w.
  std::vector<double> z(x.size());
  log_det = 0.0;
  const double q = m.ar_variance * (1.0 - m.phi * m.phi);  // innovation variance of a_t
  double a = 0.0, p = m.ar_variance;
  for (std::size_t t = 0; t < x.size(); ++t) {
    if (t > 0) {
      a = m.phi * a;
      p = m.phi * m.phi * p + q;
    }
    const double f = std::max(p + m.white_variance, 1e-300);
    const double v = x[t] - a;
    z[t] = v / std::sqrt(f);
    log_det += std::log(f);
    const double k = p / f;
    a += k * v;
    p *= (1.0 - k);
  }
  return z;
}

namespace {

struct Ar1wData {
  const std::vector<double>* x;
};

Ar1PlusWhite from_params(const gsl_vector* v) {
  Ar1PlusWhite m;
  m.phi = std::tanh(gsl_vector_get(v, 0));
  m.ar_variance = std::exp(gsl_vector_get(v, 1));
  m.white_variance = std::exp(gsl_vector_get(v, 2));
  return m;
}

double ar1w_m2ll(const gsl_vector* v, void* params) {
  const auto* d = static_cast<const Ar1wData*>(params);
  const Ar1PlusWhite m = from_params(v);
  double log_det = 0.0;
  const auto z = standardized_innovations(*d->x, m, log_det);
  double ss = 0.0;
  for (double zi : z) ss += zi * zi;
  return log_det + ss;
}

}  // namespace

Ar1PlusWhite fit_ar1_plus_white(const std::vector<double>& x_in) {
  if (x_in.size() < 10) throw core::InternalError("AR(1)+white fit needs at least 10 samples");
  const double mean =
      std::accumulate(x_in.begin(), x_in.end(), 0.0) / static_cast<double>(x_in.size());
  std::vector<double> x(x_in.size());
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = x_in[i] - mean;
  const std::vector<double> g = autocovariance(x, 0.0, 2);
  if (!(g[0] > 0.0)) {
    Ar1PlusWhite m;
    m.mean = mean;
    return m;
  }
  // Moment start: φ = γ2/γ1, AR variance γ1/φ, white the rest (clamped to sane values).
  double phi0 = g[1] > 0.0 ? std::clamp(g[2] / g[1], 0.05, 0.98) : 0.1;
  double var_ar = std::clamp(g[1] / phi0, 0.05 * g[0], 0.95 * g[0]);
  double var_w = std::max(g[0] - var_ar, 0.05 * g[0]);
  Ar1wData data{&x};
  gsl_multimin_function f;
  f.n = 3;
  f.f = ar1w_m2ll;
  f.params = &data;
  gsl_vector* start = gsl_vector_alloc(3);
  gsl_vector* step = gsl_vector_alloc(3);
  gsl_vector_set(start, 0, std::atanh(phi0));
  gsl_vector_set(start, 1, std::log(var_ar));
  gsl_vector_set(start, 2, std::log(var_w));
  gsl_vector_set_all(step, 0.5);
  gsl_multimin_fminimizer* s = gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, 3);
  gsl_multimin_fminimizer_set(s, &f, start, step);
  for (int it = 0; it < 500; ++it) {
    if (gsl_multimin_fminimizer_iterate(s) != GSL_SUCCESS) break;
    if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s), 1e-6) == GSL_SUCCESS) break;
  }
  Ar1PlusWhite m = from_params(s->x);
  m.mean = mean;
  gsl_multimin_fminimizer_free(s);
  gsl_vector_free(start);
  gsl_vector_free(step);
  return m;
}

}  // namespace icedrill::diagnose
