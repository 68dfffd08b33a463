#include "icedrill/surrogate/run_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>

#include <gsl/gsl_cdf.h>

#include "icedrill/core/error.h"
#include "icedrill/surrogate/least_squares.h"

namespace icedrill::surrogate {
namespace {

std::string fmt(double v, int digits = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string run_list(const RsmData& d, const std::vector<int>& idx) {
  std::string s;
  for (int i : idx) s += (s.empty() ? "" : ", ") + d.runs[i];
  return s;
}

std::string setting(const RsmData& d, int i) {
  std::string s;
  for (std::size_t j = 0; j < d.factors.size(); ++j) {
    s += (s.empty() ? "" : ", ") + d.factors[j].name + "=" +
         fmt(d.actual(i, static_cast<Eigen::Index>(j)), 6);
  }
  return s;
}

// The largest power of ten (10^6 … 10^-12) that every value is a multiple of; the values'
// rounding resolution. Continuous values give 0.
double resolution(const Eigen::VectorXd& v) {
  for (int e = 6; e >= -12; --e) {
    const double q = std::pow(10.0, e);
    bool ok = true;
    for (Eigen::Index i = 0; i < v.size() && ok; ++i) {
      const double r = v(i) / q;
      // |r| ≤ 1e9 keeps the test meaningful: a double resolves 1e-6 of q there.
      ok = std::abs(r) <= 1e9 && std::abs(r - std::round(r)) <= 1e-6;
    }
    if (ok) return q;
  }
  return 0.0;
}

// The fit's model extended by the pure cubic and quartic terms of the factors, each where the
// design estimates it beside the others (in a CCD the cube of a factor equals the factor at
// ±1, so only its axial points separate them; the quartics differ from the squares only at
// the axial points, and the design has one degree of freedom for them all). This is the
// smooth curvature along the factors that the design can see and a quadratic cannot. For
// exact-replicate data σ then comes from the extended model's lack of fit, with `df_noise`
// degrees of freedom.
struct SmoothExtension {
  LeastSquares ls;
  Eigen::MatrixXd X;
  std::vector<std::string> added;  // the added terms, e.g. "A^3"
  double df_noise = 0;
};

std::optional<SmoothExtension> smooth_extension(const ResponseSurfaceFit& fit, int groups) {
  const RsmData& d = fit.data();
  SmoothExtension e;
  e.X = fit.model_matrix();
  std::vector<std::string> names(static_cast<std::size_t>(e.X.cols()), "model term");
  for (int power : {3, 4}) {
    for (Eigen::Index j = 0; j < fit.coded().cols(); ++j) {
      Eigen::MatrixXd Xa(e.X.rows(), e.X.cols() + 1);
      Xa << e.X, fit.coded().col(j).array().pow(power).matrix();
      auto na = names;
      na.push_back(d.factors[static_cast<std::size_t>(j)].name + "^" + std::to_string(power));
      if (groups - static_cast<double>(Xa.cols()) < 2) break;  // keep σ estimable
      try {
        e.ls = fit_least_squares(Xa, d.y, na, "smooth-misfit check");
      } catch (const core::InputError&) {
        continue;  // the design does not estimate this term beside the others
      }
      e.X = std::move(Xa);
      names = std::move(na);
      e.added.push_back(names.back());
    }
  }
  e.df_noise = groups - static_cast<double>(e.X.cols());
  if (e.added.empty() || e.df_noise < 2) return std::nullopt;
  return e;  // e.ls is the fit of the last accepted extension, e.X's
}

// Residual SS after exchanging the responses of runs i and j: the residuals change by
// c·(m_i − m_j), with M = I − H and c = y_j − y_i, so it is known in closed form.
double exchanged_sse(const LeastSquares& ls, const Eigen::MatrixXd& H, const Eigen::VectorXd& y,
                     int i, int j) {
  const double c = y(j) - y(i);
  const double mii = 1 - H(i, i), mjj = 1 - H(j, j), mij = -H(i, j);
  return ls.sse + 2 * c * (ls.residuals(i) - ls.residuals(j)) + c * c * (mii + mjj - 2 * mij);
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

std::vector<RunFlag> check_runs(const ResponseSurfaceFit& fit, const RunCheckOptions& o,
                                const Eigen::MatrixXd& other,
                                const std::vector<std::string>& other_names,
                                std::vector<RunFlag>* notes) {
  auto note = [&](RunFlag f) {
    if (notes) notes->push_back(std::move(f));
  };
  std::vector<RunFlag> flags;
  const RsmData& d = fit.data();
  const LeastSquares& ls = fit.least_squares();
  const int n = ls.n, p = ls.p;
  const double yrange = d.y.maxCoeff() - d.y.minCoeff();
  const double same_tol = o.identical_tolerance * std::max(yrange, 1e-300);
  auto same = [&](double a, double b) { return std::abs(a - b) <= same_tol; };

  // Leverage.
  const double hlim = o.leverage_factor * p / n;
  for (int i = 0; i < n; ++i) {
    const double h = ls.leverage(i);
    if (h >= 1.0 - 1e-9) {
      flags.push_back({d.runs[i], "high_leverage",
                       "leverage 1: the model passes through this run exactly, so its residual "
                       "cannot be checked; add runs near " +
                           setting(d, i)});
    } else if (h > std::min(hlim, o.max_leverage)) {
      flags.push_back({d.runs[i], "high_leverage",
                       "leverage " + fmt(h) + " exceeds " +
                           (hlim < o.max_leverage ? fmt(o.leverage_factor) + "·p/n = " + fmt(hlim)
                                                  : fmt(o.max_leverage)) +
                           ": this run alone determines part of the fit, so an error in it "
                           "would hardly show in its residual; check its result"});
    }
  }

  // Outliers by the externally studentised residual. When replicates agree exactly (a
  // deterministic simulator) their pure-error degrees of freedom carry no variation, so the
  // residual mean square understates the scatter between settings: σ then comes from lack of
  // fit alone, with its degrees of freedom, and the Bonferroni count is the distinct settings.
  const LackOfFit lof = fit.lack_of_fit();
  const bool exact_replicates = lof.df_pe > 0 && lof.ss_pe == 0.0 && lof.df_lof > 1;
  const double df_noise = exact_replicates ? lof.df_lof : static_cast<double>(n - p);
  const double n_tested = exact_replicates ? lof.groups : n;
  const double df_ext = df_noise - 1;
  double tlim = o.outlier_t;
  if (!std::isfinite(tlim) && df_ext > 0)
    tlim = gsl_cdf_tdist_Qinv(o.alpha / (2.0 * n_tested), df_ext);
  std::vector<double> deleted_sse(n, kNaN);
  for (int i = 0; i < n; ++i) {
    const double omh = 1.0 - ls.leverage(i);
    if (omh > 1e-12) deleted_sse[i] = ls.sse - ls.residuals(i) * ls.residuals(i) / omh;
  }
  // With exact replicates the lack of fit may be smooth curvature the model lacks: each
  // finding is tested again with the smooth extension (RunCheckOptions::smooth_misfit_check).
  const std::optional<SmoothExtension> ext =
      exact_replicates && o.smooth_misfit_check ? smooth_extension(fit, lof.groups) : std::nullopt;
  const std::string ext_terms = ext ? "the smooth terms " + joined(ext->added) : "";
  if (std::isfinite(tlim)) {
    for (int i = 0; i < n; ++i) {
      const double omh = 1.0 - ls.leverage(i);
      if (!(omh > 1e-12) || !(deleted_sse[i] > 0)) continue;
      const double t = ls.residuals(i) / std::sqrt(deleted_sse[i] / df_ext * omh);
      if (std::abs(t) > tlim) {
        RunFlag f{d.runs[i], "outlier",
                  "externally studentised residual " + fmt(t, 3) + " beyond ±" + fmt(tlim, 3) +
                      " (Bonferroni limit at alpha " + fmt(o.alpha) + " over " + fmt(n_tested) +
                      (exact_replicates ? " distinct settings, σ from lack of fit since "
                                          "replicates agree exactly"
                                        : " runs") +
                      "); observed " + fmt(d.y(i), 6) + ", fitted " + fmt(ls.fitted(i), 6)};
        if (ext) {
          // The same statistic under the extended model.
          const LeastSquares& la = ext->ls;
          const double oma = 1.0 - la.leverage(i);
          const double dfa = ext->df_noise - 1;
          const double dsse = oma > 1e-12 ? la.sse - la.residuals(i) * la.residuals(i) / oma : 0.0;
          const double lim_a = gsl_cdf_tdist_Qinv(o.alpha / (2.0 * n_tested), dfa);
          const bool exact = !(oma > 1e-9);  // the extension passes through this run
          const double ta =
              !exact && dsse > 0 ? la.residuals(i) / std::sqrt(dsse / dfa * oma) : kNaN;
          if (exact || (std::isfinite(ta) && std::abs(ta) <= lim_a)) {
            f.kind = "lack_of_fit";
            f.message =
                "residual beyond the outlier limit under the model (t = " + fmt(t, 3) +
                ", limit ±" + fmt(tlim, 3) + "), but " +
                (exact ? "the model with " + ext_terms +
                             " added passes through this run, so the design cannot tell "
                             "curvature from a bad result here"
                       : "within the limit with " + ext_terms + " added (t = " + fmt(ta, 3) +
                             ", limit ±" + fmt(lim_a, 3) + ")") +
                ": the replicates agree exactly, so the residuals are the model's lack of "
                "fit, most likely smooth curvature it does not have; consider a transformed "
                "response or higher-order terms, and a run between this one and the centre "
                "to tell curvature from a bad result; observed " +
                fmt(d.y(i), 6) + ", fitted " + fmt(ls.fitted(i), 6);
            note(std::move(f));
            continue;
          }
          f.message += "; with " + ext_terms + " added still t = " + fmt(ta, 3) + " (limit ±" +
                       fmt(lim_a, 3) + ")";
        }
        flags.push_back(std::move(f));
      }
    }
  }

  // Replicates.
  const double y_resolution = resolution(d.y);
  const auto& groups = fit.replicate_groups();
  int n_rep = 0;
  for (const auto& g : groups) n_rep += static_cast<int>(g.size());
  auto group_ss = [&](const std::vector<int>& g, int skip) {
    double m = 0, c = 0;
    for (int i : g)
      if (i != skip) m += d.y(i), ++c;
    if (c == 0) return 0.0;
    m /= c;
    double ss = 0;
    for (int i : g)
      if (i != skip) ss += (d.y(i) - m) * (d.y(i) - m);
    return ss;
  };
  for (const auto& g : groups) {
    const std::string where = "replicates at " + setting(d, g[0]);
    // Most frequent value among the group (exact agreement).
    std::vector<int> best;
    for (int i : g) {
      std::vector<int> agree;
      for (int j : g)
        if (same(d.y(i), d.y(j))) agree.push_back(j);
      if (agree.size() > best.size()) best = agree;
    }
    const bool majority = best.size() >= 2 && best.size() * 2 > g.size();
    // Coarsely rounded noisy data can agree exactly by chance; exact agreement is evidence of
    // a deterministic process only when the others differ by much more than the rounding.
    bool far_beyond_rounding = true;
    for (int i : g)
      if (!same(d.y(i), d.y(best[0])) && std::abs(d.y(i) - d.y(best[0])) <= 10 * y_resolution)
        far_beyond_rounding = false;
    if (majority && best.size() < g.size() && far_beyond_rounding) {
      // All but a minority agree exactly: the others cannot be noise of a process whose
      // replicates reproduce to the last digit.
      for (int i : g) {
        if (same(d.y(i), d.y(best[0]))) continue;
        flags.push_back({d.runs[i], "replicate_mismatch",
                         "inconsistent replicate: " + d.response + " = " + fmt(d.y(i), 6) +
                             " but runs " + run_list(d, best) + " at the same settings (" +
                             setting(d, g[0]) + ") all give exactly " + fmt(d.y(best[0]), 6)});
      }
      continue;
    }
    if (o.deterministic) {
      bool all_same = best.size() == g.size();
      if (!all_same) {
        for (int i : g) {
          flags.push_back(
              {d.runs[i], "replicate_mismatch",
               "replicates disagree although the data is declared deterministic: " + d.response +
                   " = " + fmt(d.y(i), 6) + " among runs " + run_list(d, g) + " (" + where + ")"});
        }
      }
      continue;
    }
    // Noisy data: each replicate against the others, with pure error from the rest.
    double ss_pe_total = 0, df_pe_total = 0;
    for (const auto& h : groups) {
      ss_pe_total += group_ss(h, -1);
      df_pe_total += static_cast<double>(h.size() - 1);
    }
    const double ng = static_cast<double>(g.size());
    for (int i : g) {
      const double ss_i = ss_pe_total - group_ss(g, -1) + group_ss(g, i);
      const double df_i = df_pe_total - 1;
      if (df_i <= 0 || ss_i <= 0) continue;
      double m = 0;
      for (int j : g)
        if (j != i) m += d.y(j);
      m /= ng - 1;
      const double dev = d.y(i) - m;
      const double t = dev / std::sqrt(ss_i / df_i * (1.0 + 1.0 / (ng - 1)));
      const double lim = gsl_cdf_tdist_Qinv(o.alpha / (2.0 * n_rep), df_i);
      if (std::abs(t) > lim) {
        flags.push_back({d.runs[i], "replicate_mismatch",
                         "replicate differs from the other replicates (" + where + ") by " +
                             fmt(dev, 4) + ", t = " + fmt(t, 3) + " against pure error of the " +
                             "other replicates (limit ±" + fmt(lim, 3) + ")"});
      }
    }
  }

  // Identical responses at different settings.
  const auto all_groups = group_identical_rows(fit.coded());
  std::vector<int> setting_of(n, -1);
  for (std::size_t g = 0; g < all_groups.size(); ++g)
    for (int i : all_groups[g]) setting_of[i] = static_cast<int>(g);
  std::vector<bool> done(n, false);
  double chance = 0.0;  // expected number of chance matches over pairs at different settings
  {
    double pairs = 0;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) pairs += setting_of[i] != setting_of[j];
    chance = pairs * (yrange > 0 ? resolution(d.y) / yrange : 1.0);
    for (Eigen::Index c = 0; c < other.cols(); ++c) {
      const double r = other.col(c).maxCoeff() - other.col(c).minCoeff();
      chance *= r > 0 ? resolution(other.col(c)) / r : 1.0;
    }
  }
  for (int i = 0; i < n && chance < o.alpha; ++i) {
    if (done[i]) continue;
    std::vector<int> cluster;
    for (int j = i; j < n; ++j) {
      if (!same(d.y(i), d.y(j))) continue;
      bool all_other_same = true;
      for (Eigen::Index c = 0; c < other.cols(); ++c) {
        const double r = other.col(c).maxCoeff() - other.col(c).minCoeff();
        if (std::abs(other(i, c) - other(j, c)) > o.identical_tolerance * std::max(r, 1e-300))
          all_other_same = false;
      }
      if (all_other_same) cluster.push_back(j);
    }
    for (int j : cluster) done[j] = true;
    std::map<int, std::vector<int>> by_setting;
    for (int j : cluster) by_setting[setting_of[j]].push_back(j);
    if (by_setting.size() < 2) continue;
    // The setting with most runs owns the value; a tie leaves every run in doubt.
    std::size_t most = 0;
    int owner = -1, ties = 0;
    for (const auto& [s, runs] : by_setting) {
      if (runs.size() > most)
        most = runs.size(), owner = s, ties = 1;
      else if (runs.size() == most)
        ++ties;
    }
    std::string also;
    for (Eigen::Index c = 0; c < other.cols(); ++c)
      also += (also.empty() ? " (and " : ", ") + other_names[c] + " = " + fmt(other(i, c), 6);
    if (!also.empty()) also += ")";
    for (const auto& [s, runs] : by_setting) {
      if (ties == 1 && s == owner) continue;
      for (int j : runs) {
        std::vector<int> others;
        for (int q : cluster)
          if (setting_of[q] != s) others.push_back(q);
        flags.push_back({d.runs[j], "identical_response",
                         "response identical to another setting's: " + d.response + " = " +
                             fmt(d.y(j), 6) + also + " exactly as run(s) " + run_list(d, others) +
                             " at different settings (" + setting(d, others[0]) +
                             "); a copied or mis-assigned result?"});
      }
    }
  }

  // Swapped responses: the SSE after each exchange in closed form (exchanged_sse).
  if (df_noise > 1 && ls.sse > 0) {
    const Eigen::MatrixXd H = fit.model_matrix() * ls.xtx_inv * fit.model_matrix().transpose();
    const double df = df_noise;
    const double pairs = 0.5 * n * (n - 1);
    double best_sse = ls.sse;
    int bi = -1, bj = -1;
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        if (setting_of[i] == setting_of[j]) continue;
        const double sse = exchanged_sse(ls, H, d.y, i, j);
        // A swap must explain more than deleting either run alone would: otherwise one bad
        // value (an outlier, a copy) is "repaired" by trading it with an innocent run.
        const double alone = std::min(deleted_sse[i], deleted_sse[j]);
        if (sse < best_sse && std::isfinite(alone) && sse < alone) best_sse = sse, bi = i, bj = j;
      }
    }
    if (bi >= 0) {
      // Treat the exchange as one extra degree of freedom (conservative: a free shift would
      // fit at least as well) and require it to remove at least half of the residual SS.
      const double sse_new = std::max(best_sse, 0.0);
      const double f = (ls.sse - sse_new) / (sse_new / (df - 1));
      const double pval = sse_new > 0 ? gsl_cdf_fdist_Q(f, 1, df - 1) : 0.0;
      if (pval < o.alpha / pairs && sse_new < 0.5 * ls.sse) {
        const std::string msg = "exchanging the responses of runs " + d.runs[bi] + " and " +
                                d.runs[bj] + " lowers the residual SS from " + fmt(ls.sse) +
                                " to " + fmt(sse_new) + " (F = " + fmt(f, 3) +
                                ", p = " + fmt(pval, 2) + ", Bonferroni over " + fmt(pairs, 6) +
                                " pairs)";
        // The same exchange under the extended model: a swap is a swap whatever smooth terms
        // the model has; curvature the model lacks stops mimicking one once the model has it.
        // (pa is reported, not tested: see below.)
        bool explained = false;
        std::string why;
        if (ext) {
          const LeastSquares& la = ext->ls;
          const Eigen::MatrixXd Ha = ext->X * la.xtx_inv * ext->X.transpose();
          const double sse_a = std::max(exchanged_sse(la, Ha, d.y, bi, bj), 0.0);
          const double dfa = ext->df_noise;
          // An exchange that the extension fits as well as the data (two axial points of
          // different factors: each axial level has its own terms then) is no evidence.
          const bool lowers = la.sse - sse_a > 1e-9 * la.sse;
          const double fa =
              lowers && dfa > 1 && sse_a > 0 ? (la.sse - sse_a) / (sse_a / (dfa - 1)) : 0.0;
          const double pa = !lowers ? 1.0 : sse_a > 0 ? gsl_cdf_fdist_Q(fa, 1, dfa - 1) : 0.0;
          // Curvature explains the residuals when the extension alone fits at least as well
          // as the exchange alone, or when the exchange adds nothing to it. (Its own F test
          // has few degrees of freedom left: a real exchange would often pass it untested.)
          explained = !(la.sse > 0) || la.sse <= sse_new || !lowers;
          why = "; with " + ext_terms + " added the model's residual SS is " + fmt(la.sse) +
                (lowers ? " and the exchange would make it " + fmt(sse_a) + " (F = " + fmt(fa, 3) +
                              ", p = " + fmt(pa, 2) + ")"
                        : " and the exchange leaves it unchanged");
        }
        if (explained) {
          const std::string m = msg + why +
                                ": the replicates agree exactly, so the residuals are the "
                                "model's lack of fit, and curvature it does not have "
                                "explains them at least as well as exchanged results; consider "
                                "a transformed response or higher-order terms";
          note({d.runs[bi], "lack_of_fit", m});
          note({d.runs[bj], "lack_of_fit", m});
        } else {
          flags.push_back(
              {d.runs[bi], "swapped_responses", msg + why + "; were their results swapped?"});
          flags.push_back(
              {d.runs[bj], "swapped_responses", msg + why + "; were their results swapped?"});
        }
      }
    }
  }
  return flags;
}

}  // namespace icedrill::surrogate
