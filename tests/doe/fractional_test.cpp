// Two-level fractions: generators, the standard minimum-aberration table (resolutions
// recomputed from the words, not trusted), alias structure and the errors.
#include "icedrill/doe/fractional.h"

#include <gtest/gtest.h>

#include <bit>
#include <map>

#include "icedrill/core/error.h"

namespace {

using namespace icedrill::doe;
using icedrill::core::InputError;

std::vector<Factor> coded_factors(std::size_t k) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back({std::string(1, char('A' + i)), "", -1, 1});
  return f;
}

std::string error_of(const std::string& gens, std::size_t k) {
  try {
    parse_generators(gens, k, "--generators");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Fractional, HalfFractionOfFour) {
  FractionalOptions o;
  o.generators = "D=ABC";
  const Design d = fractional_factorial(coded_factors(4), o);
  ASSERT_EQ(d.runs.size(), 8U);
  for (const auto& r : d.runs) {
    EXPECT_EQ(r.coded[3], r.coded[0] * r.coded[1] * r.coded[2]);
  }
  ASSERT_TRUE(d.alias);
  EXPECT_EQ(d.alias->resolution, 4);
  EXPECT_EQ(d.alias->defining_relation, std::vector<std::string>{"ABCD"});
  std::map<std::string, std::vector<std::string>> al(d.alias->aliases.begin(),
                                                     d.alias->aliases.end());
  EXPECT_EQ(al["A"], std::vector<std::string>{"BCD"});
  EXPECT_EQ(al["AB"], std::vector<std::string>{"CD"});
  EXPECT_EQ(al.count("CD"), 0U);  // shown once, as AB = CD
  // Basic factors vary fastest in standard order: A -1,+1,-1,... B -1,-1,+1,+1.
  EXPECT_EQ(d.runs[0].coded[0], -1);
  EXPECT_EQ(d.runs[1].coded[0], 1);
  EXPECT_EQ(d.runs[2].coded[1], 1);
}

TEST(Fractional, NegativeGeneratorAndEmpiricalAliasAgree) {
  const auto gens = parse_generators("D=-AB, E=AC", 5, "test");
  const auto a = alias_structure(gens, 5);
  const auto b = alias_structure_of_points(fraction_points(5, gens), 5);
  EXPECT_EQ(a.defining_relation, b.defining_relation);
  EXPECT_EQ(a.resolution, 3);
  EXPECT_EQ(a.defining_relation[0], "-ABD");
}

TEST(Fractional, StandardTableResolutionsAndRunCounts) {
  struct Case {
    std::size_t k;
    int resolution;
    std::size_t runs;
    int word_length;  // resolution recomputed from the defining relation
  };
  const Case cases[] = {{3, 3, 4, 3},  {4, 4, 8, 4},  {5, 3, 8, 3},  {5, 5, 16, 5},
                        {6, 3, 8, 3},  {6, 4, 16, 4}, {6, 5, 32, 6}, {7, 3, 8, 3},
                        {7, 4, 16, 4}, {7, 5, 64, 7}, {7, 7, 64, 7}};
  for (const auto& c : cases) {
    FractionalOptions o;
    o.resolution = c.resolution;
    const Design d = fractional_factorial(coded_factors(c.k), o);
    EXPECT_EQ(d.runs.size(), c.runs) << "k=" << c.k << " R=" << c.resolution;
    EXPECT_EQ(d.alias->resolution, c.word_length) << "k=" << c.k << " R=" << c.resolution;
    // Every column is balanced and every pair of columns orthogonal.
    for (std::size_t a = 0; a < c.k; ++a) {
      double s = 0;
      for (const auto& r : d.runs) s += r.coded[a];
      EXPECT_EQ(s, 0);
      for (std::size_t b = a + 1; b < c.k; ++b) {
        double p = 0;
        for (const auto& r : d.runs) p += r.coded[a] * r.coded[b];
        EXPECT_EQ(p, 0);
      }
    }
  }
  // Minimum aberration: 2^(6-2) IV has three 4-letter words, 2^(7-2) IV only one.
  EXPECT_EQ(alias_structure(parse_generators("E=ABC,F=BCD", 6, "t"), 6).defining_relation.size(),
            3U);
  const auto a72 = alias_structure(parse_generators("F=ABCD,G=ABDE", 7, "t"), 7);
  int fours = 0;
  for (const auto& w : a72.defining_relation) fours += w.size() == 4;
  EXPECT_EQ(fours, 1);
  EXPECT_TRUE(standard_generators(4, 5).empty());  // only the full 2^4
}

TEST(Fractional, GeneratorErrors) {
  EXPECT_NE(error_of("C=AB,D=AB", 4).find("alias main effects C and D"), std::string::npos);
  EXPECT_NE(error_of("D=A", 4).find("alias main effects A and D"), std::string::npos);
  EXPECT_NE(error_of("D=ABC,D=AB", 4).find("generated twice"), std::string::npos);
  EXPECT_NE(error_of("E=ABC", 4).find("beyond"), std::string::npos);
  EXPECT_NE(error_of("DABC", 4).find("LETTER=WORD"), std::string::npos);
  EXPECT_NE(error_of("D=ABD", 4).find("through itself"), std::string::npos);
  EXPECT_NE(error_of("D=AAB", 4).find("twice"), std::string::npos);
  EXPECT_NE(error_of("D=ABC,E=ABD", 5).find("generated factor"), std::string::npos);
  EXPECT_NE(error_of("", 4).find("no generators"), std::string::npos);
  EXPECT_THROW(fractional_factorial(coded_factors(2), FractionalOptions{"C=AB", 0, 0, 1}),
               InputError);
  FractionalOptions o;
  o.resolution = 5;
  EXPECT_THROW(fractional_factorial(coded_factors(4), o), InputError);  // needs the full 2^4
}

}  // namespace
