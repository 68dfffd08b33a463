#include "icedrill/doe/fractional.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <map>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/doe/factorial.h"

namespace icedrill::doe {

using core::InputError;

namespace {

std::string letters_of(std::size_t k) {
  return k == 0 ? "" : std::string("A..") + factor_letter(k - 1);
}

struct SignedWord {
  std::uint32_t word;
  int sign;
  std::uint32_t from;  // which generators multiply to it (bit g: generator g)
};

// All 2^p - 1 products of the generator words I = sign * (generated factor) * (its word).
std::vector<SignedWord> defining_words(const std::vector<Generator>& gens) {
  std::vector<SignedWord> out;
  const std::uint32_t p = static_cast<std::uint32_t>(gens.size());
  for (std::uint32_t combo = 1; combo < (1U << p); ++combo) {
    SignedWord w{0, 1, combo};
    for (std::uint32_t g = 0; g < p; ++g) {
      if ((combo >> g) & 1U) {
        w.word ^= gens[g].word | (1U << gens[g].factor);
        w.sign *= gens[g].sign;
      }
    }
    out.push_back(w);
  }
  return out;
}

AliasStructure structure_from_words(std::vector<SignedWord> words, std::size_t k, int max_order) {
  AliasStructure a;
  a.max_order = max_order;
  std::sort(words.begin(), words.end(), [](const SignedWord& x, const SignedWord& y) {
    const int px = std::popcount(x.word), py = std::popcount(y.word);
    return px != py ? px < py : x.word < y.word;
  });
  a.resolution = words.empty() ? 0 : std::popcount(words.front().word);
  for (const auto& w : words) a.defining_relation.push_back(word_name(w.word, w.sign));
  if (words.empty()) return a;
  auto list = [&](std::uint32_t effect) {
    std::vector<std::pair<std::uint32_t, int>> al;
    for (const auto& w : words) {
      const std::uint32_t x = effect ^ w.word;
      if (std::popcount(x) <= max_order) al.push_back({x, w.sign});
    }
    std::sort(al.begin(), al.end(), [](const auto& p1, const auto& p2) {
      const int c1 = std::popcount(p1.first), c2 = std::popcount(p2.first);
      return c1 != c2 ? c1 < c2 : p1.first < p2.first;
    });
    std::vector<std::string> names;
    for (const auto& [x, s] : al) names.push_back(word_name(x, s));
    a.aliases.push_back({word_name(effect), names});
  };
  for (std::size_t i = 0; i < k; ++i) list(1U << i);
  // A two-factor interaction already listed as an alias of an earlier one (AB = CD) is not
  // repeated (CD = AB).
  std::vector<std::uint32_t> shown;
  for (std::size_t i = 0; i < k; ++i) {
    for (std::size_t j = i + 1; j < k; ++j) {
      const std::uint32_t e = (1U << i) | (1U << j);
      if (std::find(shown.begin(), shown.end(), e) != shown.end()) continue;
      for (const auto& w : words) shown.push_back(e ^ w.word);
      list(e);
    }
  }
  return a;
}

}  // namespace

std::string word_name(std::uint32_t word, int sign) {
  std::string s = sign < 0 ? "-" : "";
  if (word == 0) return s + "I";
  for (std::size_t i = 0; i < 32; ++i) {
    if ((word >> i) & 1U) s += factor_letter(i);
  }
  return s;
}

std::vector<Generator> parse_generators(const std::string& text, std::size_t k,
                                        const std::string& where) {
  if (k > 26) {
    throw InputError(
        "fractional factorials take at most 26 factors (letters A..Z), got " + std::to_string(k),
        where, "use fewer factors or a Latin hypercube");
  }
  std::string spaced = text;
  std::replace(spaced.begin(), spaced.end(), ' ', ',');
  std::vector<Generator> gens;
  std::uint32_t generated = 0;
  for (const std::string& item : core::split(spaced, ',')) {
    if (item.empty()) continue;
    std::string g;
    for (char c : item) g += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const auto eq = g.find('=');
    const std::string form = "write generators as LETTER=WORD, e.g. \"D=ABC\" or \"E=-AB\"";
    if (eq != 1 || g.size() < 3) {
      throw InputError("generator \"" + item + "\" is not of the form LETTER=WORD", where, form);
    }
    Generator gen;
    const char lhs = g[0];
    if (lhs < 'A' || lhs > 'Z') {
      throw InputError("generator \"" + item + "\" must start with a factor letter", where, form);
    }
    gen.factor = static_cast<std::size_t>(lhs - 'A');
    std::size_t pos = 2;
    if (g[pos] == '-' || g[pos] == '+') {
      gen.sign = g[pos] == '-' ? -1 : 1;
      ++pos;
    }
    if (pos >= g.size()) {
      throw InputError("generator \"" + item + "\" has an empty word", where, form);
    }
    for (; pos < g.size(); ++pos) {
      const char c = g[pos];
      if (c < 'A' || c > 'Z') {
        throw InputError("generator \"" + item + "\" contains '" + std::string(1, c) + "'", where,
                         form);
      }
      const std::uint32_t bit = 1U << (c - 'A');
      if (gen.word & bit) {
        throw InputError("generator \"" + item + "\" uses " + std::string(1, c) + " twice", where,
                         "give each letter once (A*A = I)");
      }
      gen.word |= bit;
    }
    const std::uint32_t all = gen.word | (1U << gen.factor);
    if (static_cast<std::size_t>(std::bit_width(all)) > k) {
      throw InputError("generator \"" + item + "\" names a factor beyond the " + std::to_string(k) +
                           " in the factors file (" + letters_of(k) + ")",
                       where, "use only the letters " + letters_of(k));
    }
    if (gen.word & (1U << gen.factor)) {
      throw InputError(
          "generator \"" + item + "\" defines " + std::string(1, lhs) + " through itself", where,
          "use only other (basic) factors on the right-hand side");
    }
    if (generated & (1U << gen.factor)) {
      throw InputError("factor " + std::string(1, lhs) + " is generated twice", where,
                       "give one generator per generated factor");
    }
    generated |= 1U << gen.factor;
    gen.text = std::string(1, lhs) + "=" + (gen.sign < 0 ? "-" : "") + word_name(gen.word);
    gens.push_back(gen);
  }
  if (gens.empty()) {
    throw InputError("no generators given", where, "give e.g. \"D=ABC\" or use --resolution");
  }
  for (const auto& gen : gens) {
    if (gen.word & generated) {
      throw InputError("generator \"" + gen.text + "\" uses a generated factor (" +
                           word_name(gen.word & generated) + ")",
                       where, "build every generator from basic (not generated) factors only");
    }
  }
  if (gens.size() >= k) {
    throw InputError(std::to_string(gens.size()) + " generators for " + std::to_string(k) +
                         " factors leave no basic factor",
                     where, "give at most k - 1 generators");
  }
  // A defining word of one or two letters confounds a main effect with the mean or with
  // another main effect: such a design cannot estimate the main effects.
  for (const auto& w : defining_words(gens)) {
    const int len = std::popcount(w.word);
    if (len > 2) continue;
    std::string from;
    for (std::size_t g = 0; g < gens.size(); ++g) {
      if ((w.from >> g) & 1U) from += (from.empty() ? "" : ", ") + gens[g].text;
    }
    const std::string name = word_name(w.word);
    throw InputError(
        "generators " + from + " alias main effects " + std::string(1, name[0]) + " and " +
            std::string(1, name[1]) + " (defining word I=" + word_name(w.word, w.sign) + ")",
        where, "choose generators whose words have 3 or more letters, or use --resolution");
  }
  return gens;
}

std::vector<std::string> standard_generators(std::size_t k, int resolution) {
  // Minimum-aberration fractions (Montgomery Table 8.14), smallest first for each k.
  struct Entry {
    std::size_t k;
    int resolution;
    std::vector<std::string> gens;
  };
  static const std::vector<Entry> table = {
      {3, 3, {"C=AB"}},
      {4, 4, {"D=ABC"}},
      {5, 3, {"D=AB", "E=AC"}},
      {5, 5, {"E=ABCD"}},
      {6, 3, {"D=AB", "E=AC", "F=BC"}},
      {6, 4, {"E=ABC", "F=BCD"}},
      {6, 6, {"F=ABCDE"}},
      {7, 3, {"D=AB", "E=AC", "F=BC", "G=ABC"}},
      {7, 4, {"E=ABC", "F=BCD", "G=ACD"}},
      {7, 7, {"G=ABCDEF"}},
  };
  if (resolution < 3) {
    throw InputError("resolution " + std::to_string(resolution) + " is too low",
                     "command line --resolution",
                     "give 3 or more (resolution III keeps main effects apart)");
  }
  const Entry* best = nullptr;
  for (const auto& e : table) {
    if (e.k == k && e.resolution >= resolution) {
      if (!best || e.gens.size() > best->gens.size()) best = &e;
    }
  }
  if (best) return best->gens;
  if (k >= 3 && k <= 7) return {};  // only the full factorial reaches this resolution
  if (k <= 2) return {};
  throw InputError("standard generators are tabulated for 3 to 7 factors, got " + std::to_string(k),
                   "command line --resolution", "give --generators explicitly");
}

AliasStructure alias_structure(const std::vector<Generator>& generators, std::size_t k,
                               int max_order) {
  AliasStructure a = structure_from_words(defining_words(generators), k, max_order);
  for (const auto& g : generators) a.generators.push_back(g.text);
  return a;
}

AliasStructure alias_structure_of_points(const std::vector<std::vector<double>>& points,
                                         std::size_t k, int max_order) {
  if (k > 20) {
    throw InputError("alias structure of " + std::to_string(k) + " factors is not computed",
                     "design", "use at most 20 factors");
  }
  std::vector<SignedWord> words;
  for (std::uint32_t w = 1; w < (1U << k); ++w) {
    int first = 0;
    bool constant = true;
    for (const auto& p : points) {
      int s = 1;
      for (std::size_t i = 0; i < k; ++i) {
        if ((w >> i) & 1U) s *= p[i] < 0 ? -1 : 1;
      }
      if (first == 0) first = s;
      if (s != first) {
        constant = false;
        break;
      }
    }
    if (constant && !points.empty()) words.push_back({w, first, 0});
  }
  return structure_from_words(words, k, max_order);
}

std::vector<std::vector<double>> fraction_points(std::size_t k,
                                                 const std::vector<Generator>& generators) {
  std::uint32_t generated = 0;
  for (const auto& g : generators) generated |= 1U << g.factor;
  std::vector<std::size_t> basic;
  for (std::size_t i = 0; i < k; ++i) {
    if (!((generated >> i) & 1U)) basic.push_back(i);
  }
  const std::size_t n = std::size_t{1} << basic.size();
  std::vector<std::vector<double>> pts(n, std::vector<double>(k, 0.0));
  for (std::size_t r = 0; r < n; ++r) {
    for (std::size_t j = 0; j < basic.size(); ++j) pts[r][basic[j]] = ((r >> j) & 1U) ? 1 : -1;
    for (const auto& g : generators) {
      double v = g.sign;
      for (std::size_t i = 0; i < k; ++i) {
        if ((g.word >> i) & 1U) v *= pts[r][i];
      }
      pts[r][g.factor] = v;
    }
  }
  return pts;
}

Design fractional_factorial(const std::vector<Factor>& factors, const FractionalOptions& options) {
  const std::size_t k = factors.size();
  if (k < 3) {
    throw InputError("a fractional factorial needs at least 3 factors, the factors file has " +
                         std::to_string(k),
                     "design fractional", "add factors or use 'icedrill design factorial'");
  }
  check_count(options.center, "--center", 0);
  check_count(options.replicates, "--replicates", 1);
  if (!options.generators.empty() && options.resolution > 0) {
    throw InputError("both --generators and --resolution given", "command line",
                     "give one of them");
  }
  std::vector<Generator> gens;
  if (!options.generators.empty()) {
    gens = parse_generators(options.generators, k, "command line --generators");
  } else if (options.resolution > 0) {
    std::string joined;
    for (const auto& g : standard_generators(k, options.resolution)) joined += g + ",";
    if (joined.empty()) {
      throw InputError("no fraction of " + std::to_string(k) + " factors has resolution " +
                           std::to_string(options.resolution) + " or more",
                       "command line --resolution",
                       "lower --resolution or use 'icedrill design factorial'");
    }
    gens = parse_generators(joined, k, "standard generators");
  } else {
    throw InputError("no fraction chosen", "design fractional",
                     "give --generators (e.g. \"D=ABC\") or --resolution (3 to 7)");
  }
  Design d;
  d.kind = "fractional";
  d.factors = factors;
  d.alias = alias_structure(gens, k);
  const auto pts = fraction_points(k, gens);
  int order = 1;
  for (int rep = 0; rep < options.replicates; ++rep) {
    for (const auto& p : pts) d.runs.push_back({order++, 0, 1, PointType::kFactorial, p});
  }
  for (int c = 0; c < options.center; ++c) {
    d.runs.push_back({order++, 0, 1, PointType::kCenter, std::vector<double>(k, 0.0)});
  }
  return d;
}

}  // namespace icedrill::doe
