// Input distributions for uncertainty propagation: uniform, normal and triangular, sampled
// with core::Rng (so a seed gives the same stream everywhere), parsed from the command-line
// form "Kp=uniform(25,75)", "Cp=normal(600,50)", "Kg=triangular(5,27.5,50)".
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/core/rng.h"

namespace icedrill::surrogate::uq {

class Distribution {
 public:
  enum class Kind { kUniform, kNormal, kTriangular };

  // Each factory validates its parameters and throws core::InputError naming `where`.
  static Distribution uniform(double low, double high, const std::string& where = "distribution");
  static Distribution normal(double mean, double sd, const std::string& where = "distribution");
  static Distribution triangular(double low, double mode, double high,
                                 const std::string& where = "distribution");
  // "uniform(a,b)", "normal(mean,sd)", "triangular(low,mode,high)" (spaces allowed).
  static Distribution parse(std::string_view text, const std::string& where);

  Kind kind() const { return kind_; }
  double sample(core::Rng& rng) const;
  // Inverse CDF at p in (0, 1).
  double quantile(double p) const;
  double mean() const;
  double variance() const;
  // Support; ±infinity for the normal.
  double lower() const;
  double upper() const;
  // The parameters as written: uniform a b, normal mean sd, triangular low mode high.
  const std::vector<double>& parameters() const { return p_; }
  std::string to_string() const;  // round-trips through parse()
  core::Json to_json() const;

 private:
  Distribution(Kind kind, std::vector<double> p) : kind_(kind), p_(std::move(p)) {}
  Kind kind_;
  std::vector<double> p_;
};

// A distribution attached to a named input (a model factor).
struct FactorDistribution {
  std::string name;
  Distribution dist;
};

// Parses "NAME=kind(params)"; `where` names the option or file for messages.
FactorDistribution parse_factor_distribution(std::string_view spec, const std::string& where);

}  // namespace icedrill::surrogate::uq
