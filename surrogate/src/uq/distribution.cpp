#include "icedrill/surrogate/uq/distribution.h"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include <gsl/gsl_cdf.h>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"

namespace icedrill::surrogate::uq {

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(12);
  s << v;
  return s.str();
}

void require_finite(const std::vector<double>& p, const std::string& where) {
  for (double v : p) {
    if (!std::isfinite(v)) {
      throw core::InputError("distribution parameter " + num(v) + " is not finite", where,
                             "give finite numbers");
    }
  }
}

}  // namespace

Distribution Distribution::uniform(double low, double high, const std::string& where) {
  require_finite({low, high}, where);
  if (!(low < high)) {
    throw core::InputError("uniform(" + num(low) + "," + num(high) + ") needs low < high", where,
                           "write uniform(low,high) with low below high");
  }
  return Distribution(Kind::kUniform, {low, high});
}

Distribution Distribution::normal(double mean, double sd, const std::string& where) {
  require_finite({mean, sd}, where);
  if (!(sd > 0.0)) {
    throw core::InputError("normal(" + num(mean) + "," + num(sd) + ") needs sd > 0", where,
                           "write normal(mean,sd) with a positive standard deviation");
  }
  return Distribution(Kind::kNormal, {mean, sd});
}

Distribution Distribution::triangular(double low, double mode, double high,
                                      const std::string& where) {
  require_finite({low, mode, high}, where);
  if (!(low < high) || mode < low || mode > high) {
    throw core::InputError("triangular(" + num(low) + "," + num(mode) + "," + num(high) +
                               ") needs low <= mode <= high and low < high",
                           where, "write triangular(low,mode,high)");
  }
  return Distribution(Kind::kTriangular, {low, mode, high});
}

Distribution Distribution::parse(std::string_view text, const std::string& where) {
  const std::string t = core::trim(text);
  const auto open = t.find('(');
  if (open == std::string::npos || t.back() != ')') {
    throw core::InputError("'" + t + "' is not a distribution", where,
                           "write uniform(a,b), normal(mean,sd) or triangular(low,mode,high)");
  }
  const std::string kind = core::trim(t.substr(0, open));
  std::vector<double> p;
  for (const auto& part : core::split(t.substr(open + 1, t.size() - open - 2), ',')) {
    p.push_back(core::parse_double(part, where + " (" + t + ")"));
  }
  auto need = [&](std::size_t n, const char* form) {
    if (p.size() != n) {
      throw core::InputError(kind + " takes " + std::to_string(n) + " parameters, got " +
                                 std::to_string(p.size()) + " in '" + t + "'",
                             where, std::string("write ") + form);
    }
  };
  if (kind == "uniform") {
    need(2, "uniform(low,high)");
    return uniform(p[0], p[1], where);
  }
  if (kind == "normal") {
    need(2, "normal(mean,sd)");
    return normal(p[0], p[1], where);
  }
  if (kind == "triangular") {
    need(3, "triangular(low,mode,high)");
    return triangular(p[0], p[1], p[2], where);
  }
  throw core::InputError("unknown distribution '" + kind + "'", where,
                         "use uniform, normal or triangular");
}

double Distribution::sample(core::Rng& rng) const {
  switch (kind_) {
    case Kind::kUniform:
      return rng.uniform(p_[0], p_[1]);
    case Kind::kNormal:
      return rng.normal(p_[0], p_[1]);
    case Kind::kTriangular:
      return quantile(rng.uniform());
  }
  return 0.0;
}

double Distribution::quantile(double p) const {
  switch (kind_) {
    case Kind::kUniform:
      return p_[0] + p * (p_[1] - p_[0]);
    case Kind::kNormal:
      return p_[0] + p_[1] * gsl_cdf_ugaussian_Pinv(p);
    case Kind::kTriangular: {
      const double a = p_[0], c = p_[1], b = p_[2];
      const double fc = (c - a) / (b - a);  // CDF at the mode
      if (p < fc) return a + std::sqrt(p * (b - a) * (c - a));
      return b - std::sqrt((1.0 - p) * (b - a) * (b - c));
    }
  }
  return 0.0;
}

double Distribution::mean() const {
  switch (kind_) {
    case Kind::kUniform:
      return 0.5 * (p_[0] + p_[1]);
    case Kind::kNormal:
      return p_[0];
    case Kind::kTriangular:
      return (p_[0] + p_[1] + p_[2]) / 3.0;
  }
  return 0.0;
}

double Distribution::variance() const {
  switch (kind_) {
    case Kind::kUniform:
      return (p_[1] - p_[0]) * (p_[1] - p_[0]) / 12.0;
    case Kind::kNormal:
      return p_[1] * p_[1];
    case Kind::kTriangular: {
      const double a = p_[0], c = p_[1], b = p_[2];
      return (a * a + b * b + c * c - a * b - a * c - b * c) / 18.0;
    }
  }
  return 0.0;
}

double Distribution::lower() const {
  return kind_ == Kind::kNormal ? -std::numeric_limits<double>::infinity() : p_[0];
}

double Distribution::upper() const {
  return kind_ == Kind::kNormal ? std::numeric_limits<double>::infinity() : p_.back();
}

std::string Distribution::to_string() const {
  std::string s = kind_ == Kind::kUniform  ? "uniform("
                  : kind_ == Kind::kNormal ? "normal("
                                           : "triangular(";
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (i > 0) s += ',';
    s += num(p_[i]);
  }
  return s + ")";
}

core::Json Distribution::to_json() const {
  core::Json j;
  switch (kind_) {
    case Kind::kUniform:
      j = {{"kind", "uniform"}, {"low", p_[0]}, {"high", p_[1]}};
      break;
    case Kind::kNormal:
      j = {{"kind", "normal"}, {"mean", p_[0]}, {"sd", p_[1]}};
      break;
    case Kind::kTriangular:
      j = {{"kind", "triangular"}, {"low", p_[0]}, {"mode", p_[1]}, {"high", p_[2]}};
      break;
  }
  return j;
}

FactorDistribution parse_factor_distribution(std::string_view spec, const std::string& where) {
  const std::string s = core::trim(spec);
  const auto eq = s.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw core::InputError("'" + s + "' does not name a factor", where,
                           "write NAME=uniform(a,b), e.g. Kp=uniform(25,75)");
  }
  const std::string name = core::trim(s.substr(0, eq));
  return {name, Distribution::parse(s.substr(eq + 1), where + " (factor " + name + ")")};
}

}  // namespace icedrill::surrogate::uq
