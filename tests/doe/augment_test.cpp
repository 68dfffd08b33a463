// Augmenting designs: star added to a factorial gives the CCD, fold-over breaks aliases,
// centre points are appended in a new block; designs survive a CSV round trip.
#include "icedrill/doe/augment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/doe/factorial.h"
#include "icedrill/doe/fractional.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> paper_factors() {
  return read_factors(std::string(ICEDRILL_SOURCE_DIR) + "/examples/paper/factors.json");
}

std::vector<std::vector<double>> sorted_points(const Design& d) {
  std::vector<std::vector<double>> p;
  for (const auto& r : d.runs) p.push_back(r.coded);
  std::sort(p.begin(), p.end());
  return p;
}

Design round_trip(const Design& d, const std::string& name) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("icedrill-doe-" + name + "-" + std::to_string(::getpid()) + ".csv");
  icedrill::core::write_file_atomic(path, to_csv(d));
  Design back = read_design_csv(path.string(), d.factors);
  std::filesystem::remove(path);
  infer_kind(back);
  return back;
}

TEST(Augment, CsvRoundTripKeepsRuns) {
  Design d = central_composite(paper_factors(), CcdOptions{});
  assign_run_order(d, true, 9);
  const Design back = round_trip(d, "rt");
  ASSERT_EQ(back.runs.size(), d.runs.size());
  for (std::size_t i = 0; i < d.runs.size(); ++i) {
    EXPECT_EQ(back.runs[i].std_order, d.runs[i].std_order);
    EXPECT_EQ(back.runs[i].run_order, d.runs[i].run_order);
    EXPECT_EQ(back.runs[i].type, d.runs[i].type);
    for (std::size_t f = 0; f < 4; ++f) {
      // 12 significant digits in the file.
      EXPECT_NEAR(back.runs[i].coded[f], d.runs[i].coded[f], 1e-11);
    }
  }
  EXPECT_EQ(back.kind, "ccd");
  EXPECT_NEAR(*back.alpha, 2.0, 1e-11);
}

TEST(Augment, StarOnFactorialIsTheCcd) {
  const auto factors = paper_factors();
  FactorialOptions fo;
  fo.center = 4;
  Design cube = full_factorial(factors, fo);
  assign_run_order(cube, true, 3);
  StarOptions s;
  s.center = 2;
  const Design ccd = add_star(round_trip(cube, "cube"), s, AugmentOptions{});
  EXPECT_EQ(ccd.kind, "ccd");
  EXPECT_NEAR(*ccd.alpha, 2.0, 1e-12);
  EXPECT_EQ(ccd.block_count(), 2);
  CcdOptions co;
  co.center = 6;
  const Design direct = central_composite(factors, co);
  const auto a = sorted_points(ccd), b = sorted_points(direct);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t f = 0; f < 4; ++f) EXPECT_NEAR(a[i][f], b[i][f], 1e-11);
  }
  // Existing runs keep their run order; the new ones come after them.
  for (const auto& r : ccd.runs) {
    if (r.block == 2) {
      EXPECT_GT(r.run_order, 20);
    }
  }
  // Orthogonal blocking uses the existing centres (4, cube block) and the new ones (2).
  s.alpha = {AlphaRule::kOrthogonalBlocking, 0};
  EXPECT_NEAR(*add_star(cube, s, AugmentOptions{}).alpha, 2.0, 1e-12);
  // Twice is an error.
  EXPECT_THROW(add_star(ccd, s, AugmentOptions{}), icedrill::core::InputError);
}

TEST(Augment, StarNeedsResolutionV) {
  FractionalOptions o;
  o.generators = "D=ABC";
  EXPECT_THROW(add_star(fractional_factorial(paper_factors(), o), StarOptions{}, AugmentOptions{}),
               icedrill::core::InputError);
}

TEST(Augment, FoldOverBreaksAliases) {
  const auto factors = paper_factors();
  FractionalOptions o;
  o.generators = "D=ABC";
  const Design half = fractional_factorial(factors, o);
  // Switching all signs leaves the even word ABCD unchanged: the same 8 runs again, refused.
  EXPECT_THROW(fold_over(half, std::nullopt, AugmentOptions{}), icedrill::core::InputError);
  // Folding over on D alone gives the other half: the full 2^4.
  const Design full = fold_over(half, 3, AugmentOptions{});
  EXPECT_EQ(full.runs.size(), 16U);
  EXPECT_EQ(full.kind, "factorial");
  EXPECT_EQ(sorted_points(full), sorted_points(full_factorial(factors, FactorialOptions{})));

  // The saturated 2^(7-4) III folded over is a resolution IV 2^(7-3).
  std::vector<Factor> seven;
  for (int i = 0; i < 7; ++i) seven.push_back({std::string(1, char('A' + i)), "", -1, 1});
  o.generators = "D=AB,E=AC,F=BC,G=ABC";
  const Design r3 = fractional_factorial(seven, o);
  EXPECT_EQ(r3.alias->resolution, 3);
  const Design r4 = fold_over(r3, std::nullopt, AugmentOptions{});
  ASSERT_TRUE(r4.alias);
  EXPECT_EQ(r4.runs.size(), 16U);
  EXPECT_EQ(r4.alias->resolution, 4);
  // Single-factor fold-over on A frees A's main effect and its two-factor interactions.
  const Design fa = fold_over(r3, 0, AugmentOptions{});
  ASSERT_TRUE(fa.alias);
  for (const auto& w : fa.alias->defining_relation) {
    EXPECT_EQ(w.find('A'), std::string::npos) << w;
  }
}

TEST(Augment, AddCenterPoints) {
  Design d = central_composite(paper_factors(), CcdOptions{});
  assign_run_order(d, false, 0);
  AugmentOptions ao;
  const Design more = add_center_points(d, 3, ao);
  EXPECT_EQ(more.runs.size(), 33U);
  EXPECT_EQ(more.count(PointType::kCenter), 9U);
  EXPECT_EQ(more.block_count(), 2);
  std::vector<int> orders;
  for (const auto& r : more.runs) orders.push_back(r.run_order);
  std::sort(orders.begin(), orders.end());
  for (int i = 0; i < 33; ++i) EXPECT_EQ(orders[static_cast<std::size_t>(i)], i + 1);
  ao.new_block = false;
  EXPECT_EQ(add_center_points(d, 1, ao).block_count(), 1);
  EXPECT_THROW(add_center_points(d, 0, ao), icedrill::core::InputError);
}

TEST(Augment, ReadDesignChecksFactorsAgainstFile) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("icedrill-doe-bad-" + std::to_string(::getpid()) + ".csv");
  {
    std::ofstream f(path);
    f << "std_order,run_order,block,point_type,Kp,Cp,Kg,Cg,Kp_coded,Cp_coded,Kg_coded,Cg_coded\n"
         "1,1,1,factorial,30,400,16.25,500,-1,-1,-1,-1\n";
  }
  try {
    read_design_csv(path.string(), paper_factors());
    ADD_FAILURE() << "inconsistent coded/actual accepted";
  } catch (const icedrill::core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
