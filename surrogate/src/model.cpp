#include "icedrill/surrogate/model.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/schema.h"
#include "icedrill/surrogate/response_surface.h"

namespace icedrill::surrogate {
namespace {

// Coded-unit slack for the region test: settings typed with a few digits (50.5, 27.5) are
// exact, but coding from a file may leave 1e-15 round-off.
constexpr double kRegionTolerance = 1e-9;

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

IntervalSides parse_sides(std::string_view text, const std::string& where) {
  if (text == "two-sided" || text == "two_sided" || text == "both") return IntervalSides::two_sided;
  if (text == "upper") return IntervalSides::upper;
  if (text == "lower") return IntervalSides::lower;
  throw core::InputError("unknown interval side '" + std::string(text) + "'", where,
                         "use two-sided, upper or lower");
}

std::string sides_name(IntervalSides s) {
  switch (s) {
    case IntervalSides::upper:
      return "upper";
    case IntervalSides::lower:
      return "lower";
    default:
      return "two-sided";
  }
}

std::vector<std::string> Model::factor_names() const {
  std::vector<std::string> n;
  for (const auto& f : factors) n.push_back(f.name);
  return n;
}

std::vector<std::string> Model::term_names() const {
  return surrogate::term_names(terms, factor_names());
}

void Model::term_row(const double* coded, double* out) const {
  for (std::size_t t = 0; t < terms.size(); ++t) out[t] = terms[t].eval(coded);
}

double Model::mean(const double* actual) const {
  const std::size_t k = factors.size();
  double coded[64];
  std::vector<double> big;
  double* c = coded;
  if (k > 64) {
    big.resize(k);
    c = big.data();
  }
  for (std::size_t j = 0; j < k; ++j) c[j] = factors[j].to_coded(actual[j]);
  double m = 0.0;
  for (std::size_t t = 0; t < terms.size(); ++t) m += coefficients(t) * terms[t].eval(c);
  return m;
}

bool Model::outside_region(const double* actual, std::string* why) const {
  double r2 = 0.0;
  for (std::size_t j = 0; j < factors.size(); ++j) {
    const double c = factors[j].to_coded(actual[j]);
    r2 += c * c;
    if (j < region.coded_min.size() && (c < region.coded_min[j] - kRegionTolerance ||
                                        c > region.coded_max[j] + kRegionTolerance)) {
      if (why) {
        *why = factors[j].name + " = " + fmt(actual[j]) + " is outside the fitted range [" +
               fmt(factors[j].to_actual(region.coded_min[j])) + ", " +
               fmt(factors[j].to_actual(region.coded_max[j])) + "]";
      }
      return true;
    }
  }
  if (region.coded_radius > 0 && std::sqrt(r2) > region.coded_radius + kRegionTolerance) {
    if (why) {
      *why = "the point is " + fmt(std::sqrt(r2)) +
             " coded units from the centre, beyond the farthest run (" + fmt(region.coded_radius) +
             ")";
    }
    return true;
  }
  return false;
}

Prediction Model::predict(const std::vector<double>& actual, double level,
                          IntervalSides sides) const {
  if (actual.size() != factors.size()) {
    throw core::InternalError("Model::predict: point has the wrong number of factors");
  }
  if (!(level > 0.0 && level < 1.0)) {
    throw core::InputError("confidence level " + fmt(level) + " is outside (0, 1)", "--level",
                           "give e.g. 0.95");
  }
  std::vector<double> coded(factors.size()), x(terms.size());
  for (std::size_t j = 0; j < factors.size(); ++j) coded[j] = factors[j].to_coded(actual[j]);
  term_row(coded.data(), x.data());
  Eigen::Map<const Eigen::VectorXd> xv(x.data(), static_cast<Eigen::Index>(x.size()));
  Prediction p;
  p.mean = xv.dot(coefficients);
  p.se_fit = std::sqrt(std::max(0.0, xv.dot(covariance * xv)));
  p.sigma = std::sqrt(sigma2);
  p.df = df_resid;
  p.level = level;
  p.sides = sides;
  const double inf = std::numeric_limits<double>::infinity();
  const double tq =
      t_quantile(sides == IntervalSides::two_sided ? 0.5 + 0.5 * level : level, df_resid);
  const double se_pred = std::sqrt(p.se_fit * p.se_fit + sigma2);
  p.ci_low = p.mean - tq * p.se_fit;
  p.ci_high = p.mean + tq * p.se_fit;
  p.pi_low = p.mean - tq * se_pred;
  p.pi_high = p.mean + tq * se_pred;
  if (sides == IntervalSides::upper) p.ci_low = p.pi_low = -inf;
  if (sides == IntervalSides::lower) p.ci_high = p.pi_high = inf;
  p.outside_region = outside_region(actual.data(), &p.outside_reason);
  return p;
}

void Model::predict_batch(const Eigen::MatrixXd& actual, Eigen::VectorXd& out_mean,
                          Eigen::VectorXd* se_fit) const {
  const Eigen::Index n = actual.rows();
  const auto k = static_cast<Eigen::Index>(factors.size());
  const auto p = static_cast<Eigen::Index>(terms.size());
  if (actual.cols() != k) throw core::InternalError("Model::predict_batch: wrong column count");
  out_mean.resize(n);
  // se_fit = ||U x|| with covariance = U'U (Cholesky), a triangular product per point.
  Eigen::MatrixXd U;
  if (se_fit) {
    se_fit->resize(n);
    Eigen::LLT<Eigen::MatrixXd> llt(covariance);
    if (llt.info() == Eigen::Success) {
      U = llt.matrixU();
    } else {
      // Zero covariance (no residual df): every se_fit is zero.
      U = Eigen::MatrixXd::Zero(p, p);
    }
  }
  Eigen::VectorXd coded(k), x(p), ux(p);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < k; ++j) coded(j) = factors[j].to_coded(actual(i, j));
    term_row(coded.data(), x.data());
    out_mean(i) = x.dot(coefficients);
    if (se_fit) {
      ux.noalias() = U.triangularView<Eigen::Upper>() * x;
      (*se_fit)(i) = ux.norm();
    }
  }
}

std::vector<double> Model::point_from(const std::vector<std::pair<std::string, double>>& named,
                                      const std::string& where) const {
  std::vector<double> v(factors.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<bool> seen(factors.size(), false);
  for (const auto& [name, value] : named) {
    std::size_t j = 0;
    while (j < factors.size() && factors[j].name != name) ++j;
    if (j == factors.size()) {
      throw core::InputError(
          "unknown factor '" + name + "'", where, "the model's factors are: " + [&] {
            std::string s;
            for (const auto& f : factors) s += (s.empty() ? "" : ", ") + f.name;
            return s;
          }());
    }
    if (seen[j]) throw core::InputError("factor '" + name + "' given twice", where, "give it once");
    seen[j] = true;
    v[j] = value;
  }
  for (std::size_t j = 0; j < factors.size(); ++j) {
    if (!seen[j]) {
      throw core::InputError(
          "the point is missing factor '" + factors[j].name + "'",
          where, "give a value for every factor of the model (" + [&] {
            std::string s;
            for (const auto& f : factors) s += (s.empty() ? "" : ", ") + f.name;
            return s;
          }() + ")");
    }
  }
  return v;
}

std::vector<double> Model::parse_point(std::string_view text, const std::string& where) const {
  std::vector<std::pair<std::string, double>> named;
  for (const auto& item : core::split(text, ',')) {
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw core::InputError("'" + item + "' is not NAME=VALUE", where,
                             "write the point as \"Kp=40,Cp=700,Kg=20,Cg=500\"");
    }
    const std::string name = core::trim(item.substr(0, eq));
    named.push_back({name, core::parse_double(item.substr(eq + 1), where + " (factor " + name + ")",
                                              "give a finite number")});
  }
  return point_from(named, where);
}

core::Json Model::to_json() const {
  core::Json j;
  j["schema_version"] = core::schema::kModel;
  j["kind"] = "icedrill.response_surface";
  j["response"] = response;
  core::Json fs = core::Json::array();
  for (const auto& f : factors) {
    fs.push_back(
        {{"name", f.name}, {"unit", f.unit}, {"center", f.center}, {"half_range", f.half_range}});
  }
  j["factors"] = fs;
  j["terms"] = term_names();
  std::vector<double> c(coefficients.data(), coefficients.data() + coefficients.size());
  j["coefficients_coded"] = c;
  core::Json cov = core::Json::array();
  for (Eigen::Index r = 0; r < covariance.rows(); ++r) {
    std::vector<double> row(covariance.cols());
    for (Eigen::Index q = 0; q < covariance.cols(); ++q) row[q] = covariance(r, q);
    cov.push_back(row);
  }
  j["covariance_coded"] = cov;
  j["sigma2"] = sigma2;
  j["df_resid"] = df_resid;
  j["design_region"] = {{"coded_min", region.coded_min},
                        {"coded_max", region.coded_max},
                        {"coded_radius", region.coded_radius}};
  core::Json act = core::Json::object();
  const auto names = factor_names();
  core::Json act_terms = core::Json::array(), act_vals = core::Json::array();
  for (const auto& [t, v] : to_actual_units(terms, coefficients, factors)) {
    act_terms.push_back(t.name(names));
    act_vals.push_back(v);
  }
  j["equation_actual"] = {{"terms", act_terms}, {"coefficients", act_vals}};
  j["summary"] = summary;
  j["provenance"] = provenance;
  j["runs"] = runs;
  return j;
}

Model Model::from_json(const core::Json& doc, const std::string& source) {
  core::check_schema_version(doc, core::schema::kModel, source);
  Model m;
  m.response = core::string_or(doc, "response", "y", source);
  const auto& fs = core::require(doc, "factors", source);
  if (!fs.is_array() || fs.empty()) {
    throw core::InputError("\"factors\" must be a non-empty list", source, "see docs/model.md");
  }
  for (std::size_t i = 0; i < fs.size(); ++i) {
    const std::string w = source + ": factors[" + std::to_string(i) + "]";
    FactorCoding f;
    f.name = core::require_string(fs[i], "name", w);
    f.unit = core::string_or(fs[i], "unit", "", w);
    f.center = core::require_number(fs[i], "center", w);
    f.half_range = core::require_number(fs[i], "half_range", w);
    if (!(f.half_range > 0)) {
      throw core::InputError("half_range must be > 0, got " + fmt(f.half_range), w,
                             "fix the model file");
    }
    m.factors.push_back(f);
  }
  const auto names = m.factor_names();
  const auto& ts = core::require(doc, "terms", source);
  const auto& cs = core::require(doc, "coefficients_coded", source);
  const auto& cov = core::require(doc, "covariance_coded", source);
  if (!ts.is_array() || !cs.is_array() || ts.size() != cs.size() || ts.empty()) {
    throw core::InputError("\"terms\" and \"coefficients_coded\" must be lists of equal length",
                           source, "see docs/model.md");
  }
  const auto p = static_cast<Eigen::Index>(ts.size());
  m.coefficients.resize(p);
  for (Eigen::Index t = 0; t < p; ++t) {
    if (!ts[t].is_string()) throw core::InputError("terms must be strings", source, "fix it");
    m.terms.push_back(parse_term(ts[t].get<std::string>(), names, source + ": terms"));
    if (!cs[t].is_number()) {
      throw core::InputError("coefficients_coded[" + std::to_string(t) + "] is not a number",
                             source, "fix the model file");
    }
    m.coefficients(t) = cs[t].get<double>();
  }
  if (!cov.is_array() || static_cast<Eigen::Index>(cov.size()) != p) {
    throw core::InputError("\"covariance_coded\" must be a " + std::to_string(p) + " x " +
                               std::to_string(p) + " matrix",
                           source, "see docs/model.md");
  }
  m.covariance.resize(p, p);
  for (Eigen::Index r = 0; r < p; ++r) {
    if (!cov[r].is_array() || static_cast<Eigen::Index>(cov[r].size()) != p) {
      throw core::InputError("covariance_coded row " + std::to_string(r) + " has the wrong size",
                             source, "see docs/model.md");
    }
    for (Eigen::Index q = 0; q < p; ++q) {
      if (!cov[r][q].is_number()) {
        throw core::InputError("covariance_coded has a non-number", source, "fix the model file");
      }
      m.covariance(r, q) = cov[r][q].get<double>();
    }
  }
  m.sigma2 = core::require_number(doc, "sigma2", source);
  m.df_resid = core::require_number(doc, "df_resid", source);
  if (m.sigma2 < 0 || m.df_resid < 0) {
    throw core::InputError("sigma2 and df_resid must be >= 0", source, "fix the model file");
  }
  if (auto it = doc.find("design_region"); it != doc.end()) {
    const std::string w = source + ": design_region";
    const auto& lo = core::require(*it, "coded_min", w);
    const auto& hi = core::require(*it, "coded_max", w);
    if (!lo.is_array() || !hi.is_array() || lo.size() != m.factors.size() ||
        hi.size() != m.factors.size()) {
      throw core::InputError("coded_min/coded_max need one value per factor", w,
                             "see docs/model.md");
    }
    for (std::size_t j = 0; j < m.factors.size(); ++j) {
      m.region.coded_min.push_back(lo[j].get<double>());
      m.region.coded_max.push_back(hi[j].get<double>());
    }
    m.region.coded_radius = core::number_or(*it, "coded_radius", 0.0, w);
  }
  if (auto it = doc.find("summary"); it != doc.end()) m.summary = *it;
  if (auto it = doc.find("provenance"); it != doc.end()) m.provenance = *it;
  if (auto it = doc.find("runs"); it != doc.end() && it->is_array()) m.runs = *it;
  return m;
}

Model Model::load(const std::string& path) {
  return from_json(core::read_json_file(path), path);
}

}  // namespace icedrill::surrogate
