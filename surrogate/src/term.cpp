#include "icedrill/surrogate/term.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"

namespace icedrill::surrogate {
namespace {

// Coded values this close to 0 count as the centre (coding from a file may give 1e-16).
constexpr double kCentreTolerance = 1e-9;

std::string lower(std::string_view s) {
  std::string r(s);
  for (auto& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

bool is_order_name(const std::string& s) {
  return s == "mean" || s == "linear" || s == "2fi" || s == "quadratic" || s == "cubic";
}

void append_unique(std::vector<Term>& out, const Term& t) {
  if (std::find(out.begin(), out.end(), t) == out.end()) out.push_back(t);
}

}  // namespace

int Term::order() const {
  int s = 0;
  for (int p : powers) s += p;
  return s;
}

bool Term::contains(const Term& other) const {
  if (other.is_intercept()) return true;
  if (curvature || other.curvature) return curvature && other.curvature;
  for (std::size_t j = 0; j < powers.size(); ++j)
    if (other.powers[j] > powers[j]) return false;
  return true;
}

double Term::eval(const double* coded) const {
  if (curvature) {
    for (std::size_t j = 0; j < powers.size(); ++j)
      if (std::abs(coded[j]) > kCentreTolerance) return 0.0;
    return 1.0;
  }
  double v = 1.0;
  for (std::size_t j = 0; j < powers.size(); ++j) {
    for (int e = 0; e < powers[j]; ++e) v *= coded[j];
  }
  return v;
}

std::string Term::name(const std::vector<std::string>& factors) const {
  if (curvature) return "Curvature";
  if (order() == 0) return "Intercept";
  std::string s;
  for (std::size_t j = 0; j < powers.size(); ++j) {
    if (powers[j] == 0) continue;
    if (!s.empty()) s += ":";
    s += factors[j];
    if (powers[j] > 1) {
      s += '^';
      s += std::to_string(powers[j]);
    }
  }
  return s;
}

std::vector<Term> terms_of_order(const std::string& order_name, int k) {
  const std::string o = lower(order_name);
  int degree = -1;
  if (o == "mean") degree = 0;
  if (o == "linear") degree = 1;
  if (o == "2fi") degree = 2;
  if (o == "quadratic") degree = 2;
  if (o == "cubic") degree = 3;
  if (degree < 0) {
    throw core::InputError("unknown model order '" + order_name + "'", "--model",
                           "use mean, linear, 2fi, quadratic, cubic or a formula");
  }
  std::vector<Term> all;
  // Enumerate monomials of degree ≤ 3 and keep those the order includes.
  std::vector<int> p(k, 0);
  std::function<void(int, int)> rec = [&](int j, int left) {
    if (j == k) {
      Term t;
      t.powers = p;
      all.push_back(t);
      return;
    }
    for (int e = 0; e <= left; ++e) {
      p[j] = e;
      rec(j + 1, left - e);
    }
    p[j] = 0;
  };
  rec(0, std::max(degree, 0));
  std::vector<Term> out;
  for (const auto& t : all) {
    const int d = t.order();
    const int maxp = t.powers.empty() ? 0 : *std::max_element(t.powers.begin(), t.powers.end());
    if (d > degree) continue;
    if (o == "2fi" && maxp > 1) continue;
    out.push_back(t);
  }
  // Design-Expert's order: by degree; within degree, products of distinct factors (no power
  // above 1) before powers; then by the position of the factors (A:B before A:C before B:C).
  auto key = [](const Term& t) {
    const int maxp = t.powers.empty() ? 0 : *std::max_element(t.powers.begin(), t.powers.end());
    std::vector<int> pos;  // factor indices repeated by power, to sort lexicographically
    for (std::size_t j = 0; j < t.powers.size(); ++j)
      for (int e = 0; e < t.powers[j]; ++e) pos.push_back(static_cast<int>(j));
    return std::make_tuple(t.order(), maxp, pos);
  };
  std::stable_sort(out.begin(), out.end(),
                   [&](const Term& a, const Term& b) { return key(a) < key(b); });
  return out;
}

Term parse_term(std::string_view text, const std::vector<std::string>& factors,
                const std::string& where) {
  const std::string t = core::trim(text);
  Term term;
  term.powers.assign(factors.size(), 0);
  if (t.empty()) {
    throw core::InputError("empty term in model formula", where,
                           "write terms like Kp + Cp + Kp:Cp + Kp^2 separated by '+'");
  }
  const std::string tl = lower(t);
  if (tl == "intercept" || tl == "1") return term;
  if (tl == "curvature") {
    term.curvature = true;
    return term;
  }
  for (const auto& part : core::split(t, ':')) {
    std::string name = part;
    int power = 1;
    if (auto caret = part.find('^'); caret != std::string::npos) {
      name = core::trim(part.substr(0, caret));
      auto pw = core::try_parse_int(part.substr(caret + 1));
      if (!pw || *pw < 1 || *pw > 6) {
        throw core::InputError("bad power in term '" + t + "'", where,
                               "write powers as Kp^2 (an integer from 1 to 6)");
      }
      power = static_cast<int>(*pw);
    }
    auto it = std::find(factors.begin(), factors.end(), name);
    if (it == factors.end()) {
      std::string list;
      for (const auto& f : factors) list += (list.empty() ? "" : ", ") + f;
      throw core::InputError("model term '" + t + "' names unknown factor '" + name + "'", where,
                             "the factors are: " + list);
    }
    term.powers[it - factors.begin()] += power;
  }
  return term;
}

std::vector<Term> parse_model(std::string_view spec, const std::vector<std::string>& factors,
                              const std::string& where) {
  const int k = static_cast<int>(factors.size());
  std::vector<Term> out;
  Term intercept;
  intercept.powers.assign(k, 0);
  out.push_back(intercept);
  const std::string s = core::trim(spec);
  if (s.empty()) {
    throw core::InputError("empty model specification", where,
                           "use mean, linear, 2fi, quadratic, cubic or a formula");
  }
  for (const auto& piece : core::split(s, '+')) {
    const std::string pl = lower(core::trim(piece));
    if (is_order_name(pl)) {
      for (const auto& t : terms_of_order(pl, k)) append_unique(out, t);
    } else {
      append_unique(out, parse_term(piece, factors, where));
    }
  }
  // The curvature indicator goes last so that its sequential SS is the Design-Expert
  // "Curvature" row (the factorial terms are fitted first).
  std::stable_partition(out.begin(), out.end(), [](const Term& t) { return !t.curvature; });
  return out;
}

Eigen::MatrixXd model_matrix(const std::vector<Term>& terms, const Eigen::MatrixXd& coded) {
  Eigen::MatrixXd X(coded.rows(), static_cast<Eigen::Index>(terms.size()));
  std::vector<double> row(coded.cols());
  for (Eigen::Index i = 0; i < coded.rows(); ++i) {
    for (Eigen::Index j = 0; j < coded.cols(); ++j) row[j] = coded(i, j);
    for (std::size_t t = 0; t < terms.size(); ++t) X(i, t) = terms[t].eval(row.data());
  }
  return X;
}

bool is_hierarchical(const std::vector<Term>& terms) {
  return hierarchical_closure(terms).size() == terms.size();
}

std::vector<Term> hierarchical_closure(const std::vector<Term>& terms) {
  std::vector<Term> out;
  std::function<void(const Term&)> add = [&](const Term& t) {
    if (std::find(out.begin(), out.end(), t) != out.end()) return;
    if (!t.curvature) {
      // Parents: reduce one power at a time.
      for (std::size_t j = 0; j < t.powers.size(); ++j) {
        if (t.powers[j] == 0) continue;
        Term p = t;
        --p.powers[j];
        add(p);
      }
    }
    out.push_back(t);
  };
  for (const auto& t : terms) add(t);
  return out;
}

std::vector<std::string> term_names(const std::vector<Term>& terms,
                                    const std::vector<std::string>& factors) {
  std::vector<std::string> n;
  for (const auto& t : terms) n.push_back(t.name(factors));
  return n;
}

}  // namespace icedrill::surrogate
