// Two-level fractional factorial designs: generators ("D=ABC"), the standard
// minimum-aberration generators by resolution for up to 7 factors, and the alias structure
// (defining relation, resolution, aliases of main effects and two-factor interactions).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "icedrill/doe/design.h"

namespace icedrill::doe {

// One generator: factor `factor` = sign * product of the basic factors in `word` (bit i set:
// factor i is in the product).
struct Generator {
  std::size_t factor = 0;
  std::uint32_t word = 0;
  int sign = 1;
  std::string text;  // as written, normalised ("D=ABC")
};

// Parses "D=ABC,E=-AB" (commas or spaces between generators) for k factors; letters name
// factors in file order (A = first). Checks the syntax, that each generated factor is
// defined once and only from basic (not generated) factors, and that the resulting defining
// relation aliases no two main effects (no word shorter than 3 letters). InputError names
// `where` otherwise.
std::vector<Generator> parse_generators(const std::string& text, std::size_t k,
                                        const std::string& where);

// The standard minimum-aberration generators (Montgomery, Design and Analysis of
// Experiments, Table 8.14; Wu & Hamada) of the smallest fraction of k = 3..7 factors with
// resolution >= `resolution`. Empty when only the full factorial reaches it. InputError when
// k is outside 3..7 and a fraction would be needed.
std::vector<std::string> standard_generators(std::size_t k, int resolution);

// Alias structure from the generators; aliases listed up to `max_order`-letter words.
AliasStructure alias_structure(const std::vector<Generator>& generators, std::size_t k,
                               int max_order = 3);
// Alias structure read off a set of two-level points (coded +-1): a word is in the defining
// relation when its product column is constant. Used after a fold-over. k <= 20.
AliasStructure alias_structure_of_points(const std::vector<std::vector<double>>& points,
                                         std::size_t k, int max_order = 3);

// The 2^(k-p) points of the fraction in standard order (basic factors varying fastest).
std::vector<std::vector<double>> fraction_points(std::size_t k,
                                                 const std::vector<Generator>& generators);

struct FractionalOptions {
  std::string generators;  // e.g. "D=ABC"; empty: use `resolution`
  int resolution = 0;      // 3..7; used when generators is empty
  int center = 0;          // centre points added after the fraction
  int replicates = 1;      // copies of the fraction
};

// The fraction in standard order (replicates, then centre points), run order unassigned.
Design fractional_factorial(const std::vector<Factor>& factors, const FractionalOptions& options);

// "ABC" for a word, "I" for the empty word, with a leading '-' when sign < 0.
std::string word_name(std::uint32_t word, int sign = 1);

}  // namespace icedrill::doe
