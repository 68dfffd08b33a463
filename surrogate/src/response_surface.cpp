#include "icedrill/surrogate/response_surface.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include <gsl/gsl_cdf.h>

#include "icedrill/core/error.h"
#include "icedrill/surrogate/model.h"

namespace icedrill::surrogate {

double f_upper_tail(double f, double df1, double df2) {
  if (!std::isfinite(f) || df1 <= 0 || df2 <= 0) return kNaN;
  return gsl_cdf_fdist_Q(f, df1, df2);
}

double t_two_sided_p(double t, double df) {
  if (!std::isfinite(t) || df <= 0) return kNaN;
  return 2.0 * gsl_cdf_tdist_Q(std::abs(t), df);
}

double t_quantile(double prob, double df) {
  if (df <= 0) return kNaN;
  return gsl_cdf_tdist_Pinv(prob, df);
}

std::vector<std::string> RsmData::factor_names() const {
  std::vector<std::string> n;
  for (const auto& f : factors) n.push_back(f.name);
  return n;
}

std::vector<std::vector<int>> group_identical_rows(const Eigen::MatrixXd& coded) {
  // Settings equal to 1e-9 coded units are the same point: coding round-off is ~1e-15.
  constexpr double tol = 1e-9;
  std::vector<std::vector<int>> groups;
  std::vector<int> owner(coded.rows(), -1);
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    if (owner[i] >= 0) continue;
    owner[i] = static_cast<int>(groups.size());
    groups.push_back({static_cast<int>(i)});
    for (Eigen::Index j = i + 1; j < coded.rows(); ++j) {
      if (owner[j] >= 0) continue;
      if ((coded.row(i) - coded.row(j)).cwiseAbs().maxCoeff() <= tol) {
        owner[j] = owner[i];
        groups.back().push_back(static_cast<int>(j));
      }
    }
  }
  return groups;
}

ResponseSurfaceFit::ResponseSurfaceFit(RsmData data, std::vector<Term> terms)
    : data_(std::move(data)), terms_(std::move(terms)) {
  const auto n = data_.y.size();
  if (data_.actual.rows() != n || data_.runs.size() != static_cast<std::size_t>(n)) {
    throw core::InternalError("RsmData: rows of actual, y and runs differ");
  }
  coded_ = to_coded(data_.factors, data_.actual);
  X_ = surrogate::model_matrix(terms_, coded_);
  ls_ = fit_least_squares(X_, data_.y, term_names(), data_.source);
  auto all = group_identical_rows(coded_);
  n_distinct_ = static_cast<int>(all.size());
  for (auto& g : all)
    if (g.size() > 1) groups_.push_back(std::move(g));
}

std::vector<std::string> ResponseSurfaceFit::term_names() const {
  return surrogate::term_names(terms_, data_.factor_names());
}

double ResponseSurfaceFit::sigma2() const {
  return ls_.df_resid() > 0 ? ls_.sse / ls_.df_resid() : kNaN;
}

bool ResponseSurfaceFit::has_curvature() const {
  return std::any_of(terms_.begin(), terms_.end(), [](const Term& t) { return t.curvature; });
}

LackOfFit ResponseSurfaceFit::lack_of_fit() const {
  LackOfFit l;
  l.groups = n_distinct_;
  for (const auto& g : groups_) {
    double m = 0;
    for (int i : g) m += data_.y(i);
    m /= static_cast<double>(g.size());
    for (int i : g) l.ss_pe += (data_.y(i) - m) * (data_.y(i) - m);
    l.df_pe += static_cast<double>(g.size() - 1);
  }
  // Replicates that agree to rounding give ~1e-27 instead of 0; call that zero.
  if (l.ss_pe <= 1e-14 * std::max(1.0, data_.y.squaredNorm())) l.ss_pe = 0.0;
  l.df_lof = ls_.df_resid() - l.df_pe;
  l.ss_lof = std::max(0.0, ls_.sse - l.ss_pe);
  if (l.df_pe <= 0) {
    l.reason = "no replicated settings, so there is no pure error to test lack of fit against";
  } else if (l.df_lof <= 0) {
    l.reason = "the model has as many terms as there are distinct settings";
  } else if (l.ss_pe == 0.0) {
    // Exact agreement of replicates (a deterministic simulator): F = x/0 is undefined.
    l.reason =
        "pure error is zero (replicates agree exactly, as from a deterministic simulator), so "
        "the lack-of-fit F is undefined";
  } else {
    l.applicable = true;
    l.f = (l.ss_lof / l.df_lof) / (l.ss_pe / l.df_pe);
    l.p = f_upper_tail(l.f, l.df_lof, l.df_pe);
  }
  return l;
}

std::vector<AnovaRow> ResponseSurfaceFit::anova(AnovaType type) const {
  const int p = ls_.p;
  const double df_e = ls_.df_resid();
  const double mse = sigma2();
  const auto names = term_names();
  std::vector<AnovaRow> term_rows;
  double ss_curv = 0.0;
  for (int j = 0; j < p; ++j) {
    if (terms_[j].is_intercept()) continue;
    AnovaRow r;
    r.source = names[j];
    r.df = 1;
    if (type == AnovaType::sequential || terms_[j].curvature) {
      // Curvature is last in the term order, so its sequential and partial SS agree with
      // Design-Expert's "Curvature" row in both ANOVA types only for the sequential form.
      r.ss = ls_.effects(j) * ls_.effects(j);
    } else {
      r.ss = ls_.beta(j) * ls_.beta(j) / ls_.xtx_inv(j, j);
    }
    if (terms_[j].curvature) ss_curv = r.ss;
    r.ms = r.ss;
    r.f = df_e > 0 ? r.ss / mse : kNaN;
    r.p = f_upper_tail(r.f, 1, df_e);
    term_rows.push_back(r);
  }
  const double mean = data_.y.mean();
  const double sst = (data_.y.array() - mean).square().sum();
  std::vector<AnovaRow> rows;
  AnovaRow model;
  model.source = "Model";
  model.df = p - 1 - (has_curvature() ? 1 : 0);
  model.ss = std::max(0.0, sst - ls_.sse - ss_curv);
  if (model.df > 0) {
    model.ms = model.ss / model.df;
    model.f = df_e > 0 ? model.ms / mse : kNaN;
    model.p = f_upper_tail(model.f, model.df, df_e);
  }
  rows.push_back(model);
  // Curvature goes after the model terms (it is already last in term order).
  for (auto& r : term_rows) rows.push_back(r);
  AnovaRow res;
  res.source = "Residual";
  res.ss = ls_.sse;
  res.df = df_e;
  res.ms = mse;
  rows.push_back(res);
  const LackOfFit l = lack_of_fit();
  AnovaRow lof, pe;
  lof.source = "Lack of Fit";
  lof.ss = l.ss_lof;
  lof.df = l.df_lof;
  if (l.df_lof > 0) lof.ms = l.ss_lof / l.df_lof;
  lof.f = l.f;
  lof.p = l.p;
  if (!l.applicable) lof.note = "not applicable: " + l.reason;
  pe.source = "Pure Error";
  pe.ss = l.ss_pe;
  pe.df = l.df_pe;
  if (l.df_pe > 0) pe.ms = l.ss_pe / l.df_pe;
  if (l.df_pe > 0 && l.df_lof >= 0) {
    rows.push_back(lof);
    rows.push_back(pe);
  }
  AnovaRow tot;
  tot.source = "Cor Total";
  tot.ss = sst;
  tot.df = ls_.n - 1;
  rows.push_back(tot);
  return rows;
}

std::vector<double> ResponseSurfaceFit::term_p_values() const {
  std::vector<double> out(terms_.size(), kNaN);
  const double mse = sigma2();
  for (int j = 0; j < ls_.p; ++j) {
    if (terms_[j].is_intercept()) continue;
    const double f = ls_.beta(j) * ls_.beta(j) / (ls_.xtx_inv(j, j) * mse);
    out[j] = f_upper_tail(f, 1, ls_.df_resid());
  }
  return out;
}

FitStatistics ResponseSurfaceFit::statistics() const {
  FitStatistics s;
  s.n = ls_.n;
  s.p = ls_.p;
  s.df_resid = ls_.df_resid();
  s.sse = ls_.sse;
  s.mean = data_.y.mean();
  s.sst = (data_.y.array() - s.mean).square().sum();
  const double mse = sigma2();
  s.std_dev = std::sqrt(mse);
  s.cv_percent = 100.0 * s.std_dev / std::abs(s.mean);
  int df_curv = 0;
  for (int j = 0; j < ls_.p; ++j) {
    if (terms_[j].curvature) {
      s.ss_curvature = ls_.effects(j) * ls_.effects(j);
      df_curv = 1;
    }
  }
  const double n = s.n;
  s.r2_plain = 1.0 - s.sse / s.sst;
  s.adj_r2_plain = 1.0 - mse / (s.sst / (n - 1));
  // Design-Expert: the curvature SS is not variation the model is asked to explain.
  const double sst_adj = s.sst - s.ss_curvature;
  s.r2 = 1.0 - s.sse / sst_adj;
  s.adj_r2 = 1.0 - mse / (sst_adj / (n - 1 - df_curv));
  bool press_ok = true;
  double press = 0;
  for (int i = 0; i < ls_.n; ++i) {
    const double one_minus_h = 1.0 - ls_.leverage(i);
    if (one_minus_h <= 1e-12)
      press_ok = false;  // leverage 1: deleted residual undefined
    else
      press += std::pow(ls_.residuals(i) / one_minus_h, 2);
  }
  if (press_ok) {
    s.press = press;
    s.pred_r2 = 1.0 - press / s.sst;
  }
  if (s.df_resid > 0) {
    const double range = ls_.fitted.maxCoeff() - ls_.fitted.minCoeff();
    s.adeq_precision = range / std::sqrt(s.p * mse / n);
  }
  // Gaussian log-likelihood at the ML variance SSE/n; k = p coefficients + σ².
  s.neg2_log_lik = n * std::log(2.0 * std::numbers::pi * s.sse / n) + n;
  const double k = s.p + 1;
  if (n - k - 1 > 0) s.aicc = s.neg2_log_lik + 2 * k + 2 * k * (k + 1) / (n - k - 1);
  s.bic = s.neg2_log_lik + k * std::log(n);
  return s;
}

std::vector<Coefficient> ResponseSurfaceFit::coefficients(double level) const {
  const int p = ls_.p;
  const double df = ls_.df_resid();
  const double mse = sigma2();
  const double tq = t_quantile(0.5 + 0.5 * level, df);
  const auto names = term_names();
  // VIF: diagonal of the inverse correlation matrix of the non-intercept columns.
  std::vector<int> cols;
  for (int j = 0; j < p; ++j)
    if (!terms_[j].is_intercept()) cols.push_back(j);
  Eigen::VectorXd vif = Eigen::VectorXd::Constant(p, kNaN);
  if (!cols.empty()) {
    Eigen::MatrixXd Z(ls_.n, static_cast<Eigen::Index>(cols.size()));
    for (std::size_t c = 0; c < cols.size(); ++c) {
      Eigen::VectorXd col = X_.col(cols[c]);
      col.array() -= col.mean();
      const double nrm = col.norm();
      Z.col(c) = nrm > 0 ? (col / nrm).eval() : col;
    }
    Eigen::MatrixXd corr = Z.transpose() * Z;
    Eigen::MatrixXd inv = corr.ldlt().solve(Eigen::MatrixXd::Identity(corr.rows(), corr.cols()));
    for (std::size_t c = 0; c < cols.size(); ++c) vif(cols[c]) = inv(c, c);
  }
  std::vector<Coefficient> out;
  for (int j = 0; j < p; ++j) {
    Coefficient c;
    c.term = names[j];
    c.estimate = ls_.beta(j);
    if (df > 0) {
      c.se = std::sqrt(mse * ls_.xtx_inv(j, j));
      c.ci_low = c.estimate - tq * c.se;
      c.ci_high = c.estimate + tq * c.se;
      c.t = c.estimate / c.se;
      c.p = t_two_sided_p(c.t, df);
    }
    c.vif = vif(j);
    out.push_back(c);
  }
  return out;
}

std::vector<RunDiagnostic> ResponseSurfaceFit::diagnostics() const {
  std::vector<RunDiagnostic> out;
  const double n = ls_.n, p = ls_.p;
  const double s2 = sigma2();
  for (int i = 0; i < ls_.n; ++i) {
    RunDiagnostic d;
    d.run = data_.runs[i];
    d.actual = data_.y(i);
    d.fitted = ls_.fitted(i);
    d.residual = ls_.residuals(i);
    d.leverage = ls_.leverage(i);
    const double omh = 1.0 - d.leverage;
    if (omh > 1e-12 && n - p > 0 && s2 > 0) {
      d.student_internal = d.residual / std::sqrt(s2 * omh);
      d.cooks_d = d.student_internal * d.student_internal * d.leverage / (p * omh);
      if (n - p - 1 > 0) {
        const double s2i = ((n - p) * s2 - d.residual * d.residual / omh) / (n - p - 1);
        if (s2i > 0) {
          d.student_external = d.residual / std::sqrt(s2i * omh);
          d.dffits = d.student_external * std::sqrt(d.leverage / omh);
        }
      }
    }
    out.push_back(d);
  }
  return out;
}

std::vector<std::pair<Term, double>> to_actual_units(const std::vector<Term>& terms,
                                                     const Eigen::VectorXd& coded_beta,
                                                     const std::vector<FactorCoding>& coding) {
  const std::size_t k = coding.size();
  std::map<std::vector<int>, double> poly;
  double curvature = 0.0;
  bool has_curv = false;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    if (terms[t].curvature) {
      curvature += coded_beta(t);
      has_curv = true;
      continue;
    }
    // Π_j ((x_j − c_j)/h_j)^e_j, expanded factor by factor.
    std::map<std::vector<int>, double> acc{{std::vector<int>(k, 0), coded_beta(t)}};
    for (std::size_t j = 0; j < k; ++j) {
      const int e = terms[t].powers[j];
      if (e == 0) continue;
      const double c = coding[j].center, h = coding[j].half_range;
      std::map<std::vector<int>, double> next;
      for (const auto& [pw, v] : acc) {
        double binom = 1.0;
        for (int m = 0; m <= e; ++m) {
          if (m > 0) binom = binom * (e - m + 1) / m;
          auto q = pw;
          q[j] += m;
          next[q] += v * binom * std::pow(-c, e - m) / std::pow(h, e);
        }
      }
      acc = std::move(next);
    }
    for (const auto& [pw, v] : acc) poly[pw] += v;
  }
  std::vector<std::pair<Term, double>> out;
  std::vector<Term> order;
  for (const auto& t : terms)
    if (!t.curvature) order.push_back(t);
  for (const auto& t : hierarchical_closure(order)) out.push_back({t, poly[t.powers]});
  // Put the terms in the canonical order (intercept, linear, ...), as people read equations.
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.first.order() < b.first.order(); });
  if (has_curv) {
    Term c;
    c.powers.assign(k, 0);
    c.curvature = true;
    out.push_back({c, curvature});
  }
  return out;
}

std::vector<std::pair<std::string, double>> ResponseSurfaceFit::actual_coefficients() const {
  std::vector<std::pair<std::string, double>> out;
  const auto names = data_.factor_names();
  for (const auto& [t, v] : to_actual_units(terms_, ls_.beta, data_.factors))
    out.push_back({t.name(names), v});
  return out;
}

Model ResponseSurfaceFit::model() const {
  Model m;
  m.response = data_.response;
  m.factors = data_.factors;
  m.terms = terms_;
  m.coefficients = ls_.beta;
  m.sigma2 = sigma2();
  m.df_resid = ls_.df_resid();
  m.covariance = ls_.xtx_inv * (std::isfinite(m.sigma2) ? m.sigma2 : 0.0);
  const auto k = coded_.cols();
  m.region.coded_min.resize(k);
  m.region.coded_max.resize(k);
  for (Eigen::Index j = 0; j < k; ++j) {
    m.region.coded_min[j] = coded_.col(j).minCoeff();
    m.region.coded_max[j] = coded_.col(j).maxCoeff();
  }
  m.region.coded_radius = coded_.rowwise().norm().maxCoeff();
  const auto s = statistics();
  m.summary = {{"n", s.n}, {"p", s.p}, {"r2", s.r2}, {"adj_r2", s.adj_r2}, {"std_dev", s.std_dev}};
  if (std::isfinite(s.pred_r2)) m.summary["pred_r2"] = s.pred_r2;
  for (const auto& d : diagnostics()) {
    core::Json r = {{"run", d.run},
                    {"actual", d.actual},
                    {"fitted", d.fitted},
                    {"residual", d.residual},
                    {"leverage", d.leverage}};
    r["student_external"] =
        std::isfinite(d.student_external) ? core::Json(d.student_external) : core::Json(nullptr);
    m.runs.push_back(r);
  }
  return m;
}

}  // namespace icedrill::surrogate
