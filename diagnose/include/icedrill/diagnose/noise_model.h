// The noise model of a residual series: an autoregressive AR(p) process fitted by Yule–Walker
// (p chosen by AIC, p = 1 being the AR(1) of a thermocouple's lag), its long-run variance and
// effective sample size, prewhitening, and the Ljung–Box whiteness test. Every significance
// statement in diagnose goes through this, so that autocorrelated noise is not mistaken for
// signal.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace icedrill::diagnose {

struct NoiseOptions {
  int max_order = 8;   // AR orders 0..max_order are compared by AIC
  bool demean = true;  // subtract the sample mean before estimating autocovariances
  // Undo the bias that removing each piece's mean puts on the autocovariances (−LRV/L per
  // piece of length L); see fit_noise_pooled.
  bool correct_demeaning_bias = true;
  // Remove a least-squares line from each piece instead of its mean (pieces of a smooth
  // mismatch then read as noise, not as persistence); the bias correction counts 2 removed
  // parameters per piece.
  bool detrend = false;
};

struct NoiseModel {
  std::vector<double> phi;           // AR coefficients φ_1..φ_p (empty: white noise)
  double mean = 0.0;                 // mean removed before the fit
  double variance = 0.0;             // marginal variance γ_0 of the fitted series
  double innovation_variance = 0.0;  // σ_ε² of the AR innovations
  double rho1 = 0.0;                 // lag-1 autocorrelation of the series
  std::size_t n = 0;                 // samples the model was fitted on

  int order() const { return static_cast<int>(phi.size()); }
  // Long-run variance σ_ε²/(1 − Σφ)²: the variance of √n × the sample mean.
  double long_run_variance() const;
  // n γ_0 / long-run variance; for AR(1) this is n(1 − ρ)/(1 + ρ).
  double effective_sample_size(std::size_t samples) const;
  // Standard error of the mean of `samples` consecutive values.
  double mean_standard_error(std::size_t samples) const;
  // Two-sided p-value of a mean of `samples` consecutive values against 0: Student t with
  // n_eff − 1 degrees of freedom (the long-run variance is itself estimated).
  double mean_p_value(double mean_value, std::size_t samples) const;
};

// Biased (divide-by-n) sample autocovariances γ_0..γ_maxlag of x after removing `mean`.
std::vector<double> autocovariance(const std::vector<double>& x, double mean, int max_lag);
// Yule–Walker AR(order) by Levinson–Durbin on the biased autocovariances (as statsmodels'
// yule_walker(method="mle")). Returns φ; sets `innovation_variance`.
std::vector<double> yule_walker(const std::vector<double>& x, int order, double mean,
                                double& innovation_variance);
// Fits AR(p) for p = 0..max_order and keeps the order with the smallest AIC
// n ln σ_ε² + 2p. Needs at least 3 (max_order + 1) samples; fewer lower the order.
NoiseModel fit_noise(const std::vector<double>& x, const NoiseOptions& options = {});
// Same, over several pieces that are each stationary (e.g. residuals within segments after
// removing each segment's own mean): autocovariances are pooled over the pieces.
NoiseModel fit_noise_pooled(const std::vector<std::vector<double>>& pieces,
                            const NoiseOptions& options = {});

// Innovations e_t = x_t − Σ φ_j x_{t−j} for t = p..n−1 (conditional on the first p values).
std::vector<double> prewhiten(const std::vector<double>& x, const std::vector<double>& phi);

struct LjungBox {
  double q = 0.0;
  int lags = 0;
  int df = 0;
  double p_value = 1.0;
};
// Ljung–Box Q = n(n+2) Σ_{k=1..lags} r_k²/(n−k) with df = lags − fitted_params.
LjungBox ljung_box(const std::vector<double>& x, int lags, int fitted_params = 0);

}  // namespace icedrill::diagnose

namespace icedrill::diagnose {

// The thermocouple noise model proper: a first-order (AR(1)) process plus white noise,
// y_t = a_t + w_t, a_t = φ a_{t−1} + η_t, fitted by exact Gaussian maximum likelihood
// through a scalar Kalman filter. Short AR(p) fits of this ARMA(1,1) process under-state its
// persistence, which makes likelihood intervals overconfident; this model does not.
struct Ar1PlusWhite {
  double phi = 0.0;
  double ar_variance = 0.0;     // marginal variance of a_t
  double white_variance = 0.0;  // variance of w_t
  double mean = 0.0;
  double long_run_variance() const {
    return white_variance + ar_variance * (1.0 + phi) / (1.0 - phi);
  }
};

// Maximum likelihood (demeaned series); GSL Nelder–Mead over (atanh φ, ln σ_a², ln σ_w²).
Ar1PlusWhite fit_ar1_plus_white(const std::vector<double>& x);

// Kalman innovations of x under the model, each divided by its standard deviation (unit
// variance when the model is right), and Σ ln F_t (their variances) for the likelihood.
std::vector<double> standardized_innovations(const std::vector<double>& x,
                                             const Ar1PlusWhite& model, double& log_det);

}  // namespace icedrill::diagnose
