// Factors file parsing, validation and the coding formula (VALIDATION.md, "Coding").
#include "icedrill/doe/factors.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "icedrill/core/error.h"

namespace {

using icedrill::core::InputError;
using icedrill::core::Json;
using icedrill::doe::parse_factors;

std::string error_of(const std::string& text) {
  try {
    parse_factors(Json::parse(text), "f.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Factors, CodingFormula) {
  // actual = centre + coded * (high - low)/2, with +-1 at low/high.
  icedrill::doe::Factor f{"Kp", "W/(m*K)", 25.75, 75.25};
  EXPECT_DOUBLE_EQ(f.center(), 50.5);
  EXPECT_DOUBLE_EQ(f.half_range(), 24.75);
  EXPECT_DOUBLE_EQ(f.to_actual(-1), 25.75);
  EXPECT_DOUBLE_EQ(f.to_actual(1), 75.25);
  EXPECT_DOUBLE_EQ(f.to_actual(-2), 1.0);
  EXPECT_DOUBLE_EQ(f.to_actual(2), 100.0);
  EXPECT_DOUBLE_EQ(f.to_coded(100.0), 2.0);
  EXPECT_DOUBLE_EQ(f.to_coded(50.5), 0.0);
}

TEST(Factors, PaperFileGivesTable5Levels) {
  const auto fs = icedrill::doe::read_factors(std::string(ICEDRILL_SOURCE_DIR) +
                                              "/examples/paper/factors.json");
  ASSERT_EQ(fs.size(), 4U);
  // Table 5: coded -2/-1/0/+1/+2 levels of each factor.
  const double levels[4][5] = {{1, 25.75, 50.5, 75.25, 100},
                               {200, 400, 600, 800, 1000},
                               {5, 16.25, 27.5, 38.75, 50},
                               {400, 500, 600, 700, 800}};
  const char* names[4] = {"Kp", "Cp", "Kg", "Cg"};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(fs[i].name, names[i]);
    for (int c = -2; c <= 2; ++c) {
      // 1e-12 relative: only rounding in centre +- half-range/alpha.
      EXPECT_NEAR(fs[i].to_actual(c), levels[i][c + 2], 1e-12 * levels[i][4]) << names[i] << c;
    }
  }
}

TEST(Factors, LowHighFormAndPerFactorAlpha) {
  auto fs = parse_factors(Json::parse(R"({"schema_version":1,"factors":[
      {"name":"A","unit":"K","low":10,"high":20},
      {"name":"B","axial_low":0,"axial_high":10,"alpha":1.25}]})"),
                          "f.json");
  ASSERT_EQ(fs.size(), 2U);
  EXPECT_EQ(fs[0].unit, "K");
  EXPECT_EQ(fs[1].unit, "");
  EXPECT_DOUBLE_EQ(fs[1].low, 5 - 4);
  EXPECT_DOUBLE_EQ(fs[1].high, 5 + 4);
  auto again = parse_factors(icedrill::doe::factors_to_json(fs), "again");
  EXPECT_DOUBLE_EQ(again[1].low, fs[1].low);
  EXPECT_EQ(icedrill::doe::find_factor(fs, "B"), 1);
  EXPECT_EQ(icedrill::doe::find_factor(fs, "C"), -1);
}

TEST(Factors, Errors) {
  EXPECT_NE(error_of(R"({"schema_version":2,"factors":[{"name":"A","low":0,"high":1}]})")
                .find("schema_version 2"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"factors":[{"name":"A","low":0,"high":1}]})").find("schema_version"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A","low":0,"high":1,"hgh":2}]})")
                .find("unknown key \"hgh\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A","low":0,"high":1}],"x":1})")
                .find("unknown key \"x\""),
            std::string::npos);
  const std::string dup = error_of(R"({"schema_version":1,"factors":[
      {"name":"A","low":0,"high":1},{"name":"A","low":0,"high":1}]})");
  EXPECT_NE(dup.find("duplicate factor name \"A\""), std::string::npos);
  EXPECT_NE(dup.find("factors[1]"), std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A","low":1,"high":1}]})")
                .find("must be less than high"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A","low":0}]})")
                .find("missing field \"high\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"low":0,"high":1}]})")
                .find("missing field \"name\""),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A","low":"x","high":1}]})")
                .find("finite number"),
            std::string::npos);
  EXPECT_NE(
      error_of(R"({"schema_version":1,"factors":[{"name":"A","axial_low":0,"axial_high":1}]})")
          .find("missing field \"alpha\""),
      std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A","low":0,"high":1,
                         "axial_low":0,"axial_high":1}]})")
                .find("both"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"A b","low":0,"high":1}]})")
                .find("invalid factor name"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[{"name":"block","low":0,"high":1}]})")
                .find("reserved"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"factors":[]})").find("non-empty"), std::string::npos);
  EXPECT_NE(error_of(R"({"schema_version":1,"alpha":0,"factors":[{"name":"A","low":0,"high":1}]})")
                .find("> 0"),
            std::string::npos);
}

TEST(Factors, NonFiniteIsRejected) {
  Json doc = Json::parse(R"({"schema_version":1,"factors":[{"name":"A","low":0,"high":1}]})");
  doc["factors"][0]["high"] = std::numeric_limits<double>::infinity();
  try {
    parse_factors(doc, "f.json");
    FAIL() << "infinite high accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("finite"), std::string::npos);
  }
}

}  // namespace
