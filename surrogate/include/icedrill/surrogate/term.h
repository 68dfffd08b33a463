// Model terms of a polynomial response surface: a term is a monomial in the coded factors
// (powers per factor) or the centre-point curvature indicator of a factorial design. Names
// follow the CLI contract: factor names, `A:B` products, `A^2` powers, `Intercept`, `Curvature`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

namespace icedrill::surrogate {

struct Term {
  std::vector<int> powers;  // one exponent per factor; all zero = Intercept
  bool curvature = false;   // 1 at centre points (all coded factors 0), 0 elsewhere

  int order() const;
  bool is_intercept() const { return !curvature && order() == 0; }
  // True when `other` divides this monomial (other is a parent for hierarchy); the
  // intercept divides everything; curvature is its own family.
  bool contains(const Term& other) const;
  // Value of the term at a coded point (k values).
  double eval(const double* coded) const;
  std::string name(const std::vector<std::string>& factors) const;
  bool operator==(const Term& o) const { return powers == o.powers && curvature == o.curvature; }
};

// Canonical model of a given order over k factors: "mean", "linear", "2fi", "quadratic",
// "cubic" (all monomials of total degree ≤ 3). Terms are ordered as Design-Expert lists
// them: intercept, main effects, two-factor interactions, squares, then higher terms.
std::vector<Term> terms_of_order(const std::string& order, int k);

// Parses a model specification: an order name (above), optionally followed by
// "+curvature", or a formula such as "Kp + Cp + Kg + Kp:Cp + Kp^2" (an order name may appear
// as a formula term: "linear + Kp:Cp"). The intercept is always included and first; duplicate
// terms are dropped. InputError naming the unknown factor or malformed term.
std::vector<Term> parse_model(std::string_view spec, const std::vector<std::string>& factors,
                              const std::string& where);

// Parses one term name ("Kp:Cp", "Kp^2", "Intercept", "Curvature").
Term parse_term(std::string_view text, const std::vector<std::string>& factors,
                const std::string& where);

// The n × p model matrix of coded points (rows) for the terms.
Eigen::MatrixXd model_matrix(const std::vector<Term>& terms, const Eigen::MatrixXd& coded);

// True when each term's parents (every monomial dividing it) are in the set.
bool is_hierarchical(const std::vector<Term>& terms);
// The smallest hierarchical superset, parents inserted before the terms that need them.
std::vector<Term> hierarchical_closure(const std::vector<Term>& terms);

std::vector<std::string> term_names(const std::vector<Term>& terms,
                                    const std::vector<std::string>& factors);

}  // namespace icedrill::surrogate
