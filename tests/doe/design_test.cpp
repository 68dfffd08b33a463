// Design output: run order randomisation (seeded, within blocks), the CSV columns of
// contracts.md, and the JSON object's fields.
#include "icedrill/doe/design.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "icedrill/core/csv.h"
#include "icedrill/doe/ccd.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> paper_factors() {
  return read_factors(std::string(ICEDRILL_SOURCE_DIR) + "/examples/paper/factors.json");
}

TEST(Design, RunOrderIsSeededPermutationWithinBlocks) {
  CcdOptions o;
  o.blocks = true;
  Design a = central_composite(paper_factors(), o), b = a, c = a;
  assign_run_order(a, true, 5);
  assign_run_order(b, true, 5);
  assign_run_order(c, true, 6);
  std::vector<int> ra, rb, rc;
  for (std::size_t i = 0; i < a.runs.size(); ++i) {
    ra.push_back(a.runs[i].run_order);
    rb.push_back(b.runs[i].run_order);
    rc.push_back(c.runs[i].run_order);
    // Block 1 (cube + 4 centres = 20 runs) is carried out before block 2.
    if (a.runs[i].block == 1) {
      EXPECT_LE(a.runs[i].run_order, 20);
    } else {
      EXPECT_GT(a.runs[i].run_order, 20);
    }
  }
  EXPECT_EQ(ra, rb);
  EXPECT_NE(ra, rc);
  std::vector<int> sorted = ra;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], static_cast<int>(i) + 1);
  Design s = a;
  assign_run_order(s, false, 0);
  for (const auto& r : s.runs) EXPECT_EQ(r.run_order, r.std_order);
}

TEST(Design, CsvColumnsAndRunOrder) {
  Design d = central_composite(paper_factors(), CcdOptions{});
  assign_run_order(d, true, 1);
  const auto t = icedrill::core::parse_csv(to_csv(d), "design.csv");
  EXPECT_EQ(t.header,
            (std::vector<std::string>{"std_order", "run_order", "block", "point_type", "Kp", "Cp",
                                      "Kg", "Cg", "Kp_coded", "Cp_coded", "Kg_coded", "Cg_coded"}));
  ASSERT_EQ(t.rows.size(), 30U);
  for (std::size_t i = 0; i < 30; ++i) {
    EXPECT_EQ(t.number(i, 1), static_cast<double>(i + 1));  // rows in run order
    for (std::size_t f = 0; f < 4; ++f) {
      const double coded = t.number(i, 8 + f), actual = t.number(i, 4 + f);
      EXPECT_NEAR(actual, d.factors[f].to_actual(coded), 1e-9 * d.factors[f].high);
    }
  }
  EXPECT_EQ(format_number(25.749999999999996), "25.75");
  EXPECT_EQ(format_number(-0.0), "0");
}

TEST(Design, JsonFields) {
  Design d = central_composite(paper_factors(), CcdOptions{});
  assign_run_order(d, true, 1);
  const auto j = to_json(d);
  EXPECT_EQ(j["design"], "ccd");
  EXPECT_EQ(j["alpha"], 2.0);
  EXPECT_EQ(j["factors"].size(), 4U);
  ASSERT_EQ(j["runs"].size(), 30U);
  const auto& r = j["runs"][0];
  for (const char* key : {"std_order", "run_order", "block", "point_type", "coded", "actual"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  EXPECT_EQ(r["run_order"], 1);
  EXPECT_EQ(r["coded"].size(), 4U);
  EXPECT_TRUE(r["actual"].contains("Kp"));
}

}  // namespace
