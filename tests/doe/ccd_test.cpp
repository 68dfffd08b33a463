// Central composite designs against VALIDATION.md (DOE): run counts, alpha values, the
// orthogonality properties the alpha rules promise, inscribed scaling, leverages, and the
// seed paper's Table 4 as a set of settings.
#include "icedrill/doe/ccd.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"

namespace {

using namespace icedrill::doe;

std::vector<Factor> coded_factors(std::size_t k) {
  std::vector<Factor> f;
  for (std::size_t i = 0; i < k; ++i) f.push_back({std::string(1, char('A' + i)), "", -1, 1});
  return f;
}

CcdOptions with_alpha(AlphaRule rule, int center) {
  CcdOptions o;
  o.alpha = {rule, 0};
  o.alpha_given = true;
  o.center = center;
  return o;
}

// VALIDATION.md gives alpha to 5-6 significant digits: 5e-6 absolute is half a unit in the
// last printed digit.
constexpr double kPrinted = 5e-6;

TEST(Ccd, RunCountK4) {
  const Design d = central_composite(coded_factors(4), with_alpha(AlphaRule::kRotatable, 6));
  EXPECT_EQ(d.runs.size(), 30U);  // 16 + 8 + 6
  EXPECT_EQ(d.count(PointType::kFactorial), 16U);
  EXPECT_EQ(d.count(PointType::kAxial), 8U);
  EXPECT_EQ(d.count(PointType::kCenter), 6U);
  // N = 2^(k-p) + 2k r + n0 with axial replicates.
  CcdOptions o = with_alpha(AlphaRule::kRotatable, 3);
  o.axial_replicates = 2;
  EXPECT_EQ(central_composite(coded_factors(3), o).runs.size(), 8U + 12U + 3U);
}

TEST(Ccd, RotatableAlpha) {
  const double expected[] = {1.41421, 1.68179, 2.0, 2.37841};  // k = 2, 3, 4, 5 (full cube)
  for (std::size_t k = 2; k <= 5; ++k) {
    const Design d = central_composite(coded_factors(k), with_alpha(AlphaRule::kRotatable, 4));
    ASSERT_TRUE(d.alpha);
    EXPECT_NEAR(*d.alpha, expected[k - 2], kPrinted) << "k=" << k;
    EXPECT_EQ(d.count(PointType::kFactorial), std::size_t{1} << k);
    // Rotatability: sum x_i^4 = 3 sum x_i^2 x_j^2 over the design (1e-9: rounding only).
    double s4 = 0, s22 = 0;
    for (const auto& r : d.runs) {
      s4 += std::pow(r.coded[0], 4);
      s22 += r.coded[0] * r.coded[0] * r.coded[1] * r.coded[1];
    }
    EXPECT_NEAR(s4, 3 * s22, 1e-9 * s4);
  }
}

TEST(Ccd, OrthogonalAlphaMakesSquaredColumnsOrthogonal) {
  const Design d = central_composite(coded_factors(4), with_alpha(AlphaRule::kOrthogonal, 6));
  ASSERT_TRUE(d.alpha);
  EXPECT_NEAR(*d.alpha, 1.71885, kPrinted);
  const std::size_t n = d.runs.size();
  for (std::size_t a = 0; a < 4; ++a) {
    for (std::size_t b = a + 1; b < 4; ++b) {
      double ma = 0, mb = 0;
      for (const auto& r : d.runs) {
        ma += r.coded[a] * r.coded[a] / n;
        mb += r.coded[b] * r.coded[b] / n;
      }
      double dot = 0;
      for (const auto& r : d.runs) {
        dot += (r.coded[a] * r.coded[a] - ma) * (r.coded[b] * r.coded[b] - mb);
      }
      // Exactly zero in exact arithmetic; terms are O(1), so 1e-9 is rounding only.
      EXPECT_NEAR(dot, 0.0, 1e-9) << a << "," << b;
    }
  }
  // The rotatable alpha = 2 does not make them orthogonal: the check can fail.
  const Design r = central_composite(coded_factors(4), with_alpha(AlphaRule::kRotatable, 6));
  double ma = 0, mb = 0, dot = 0;
  for (const auto& x : r.runs) ma += x.coded[0] * x.coded[0] / n, mb += x.coded[1] * x.coded[1] / n;
  for (const auto& x : r.runs)
    dot += (x.coded[0] * x.coded[0] - ma) * (x.coded[1] * x.coded[1] - mb);
  EXPECT_GT(std::abs(dot), 1.0);
}

double block_ratio(const Design& d, int block) {
  // sum x_1^2 / n over one block: equal in every block when blocks are orthogonal.
  double s = 0, n = 0;
  for (const auto& r : d.runs) {
    if (r.block != block) continue;
    s += r.coded[0] * r.coded[0];
    n += 1;
  }
  return s / n;
}

TEST(Ccd, OrthogonalBlockingAlpha) {
  CcdOptions o = with_alpha(AlphaRule::kOrthogonalBlocking, 0);
  o.center.reset();
  o.center_cube = 4;
  o.center_star = 4;
  o.blocks = true;
  Design d = central_composite(coded_factors(4), o);
  EXPECT_NEAR(*d.alpha, 2.19089, kPrinted);
  EXPECT_EQ(d.block_count(), 2);
  EXPECT_EQ(d.runs.size(), 16U + 4U + 8U + 4U);
  EXPECT_NEAR(block_ratio(d, 1), block_ratio(d, 2), 1e-12);
  // 4 cube + 2 star centres: orthogonally blocked and rotatable at alpha = 2.
  o.center_star = 2;
  d = central_composite(coded_factors(4), o);
  EXPECT_NEAR(*d.alpha, 2.0, 1e-12);
  EXPECT_NEAR(block_ratio(d, 1), block_ratio(d, 2), 1e-12);
  EXPECT_NEAR(ccd_alpha({AlphaRule::kRotatable, 0}, {4, 16, 1, 4, 2}), 2.0, 1e-12);
  // --center 6 alone splits 4 + 2 (in proportion 16 : 8).
  o = with_alpha(AlphaRule::kOrthogonalBlocking, 6);
  o.blocks = true;
  d = central_composite(coded_factors(4), o);
  EXPECT_NEAR(*d.alpha, 2.0, 1e-12);
  EXPECT_EQ(d.details["center_cube"], 4);
  EXPECT_EQ(d.details["center_star"], 2);
}

TEST(Ccd, SphericalPracticalFaceValue) {
  for (std::size_t k = 2; k <= 6; ++k) {
    EXPECT_NEAR(*central_composite(coded_factors(k), with_alpha(AlphaRule::kSpherical, 1)).alpha,
                std::sqrt(double(k)), 1e-12);
    EXPECT_NEAR(*central_composite(coded_factors(k), with_alpha(AlphaRule::kPractical, 1)).alpha,
                std::pow(double(k), 0.25), 1e-12);
  }
  const Design f = central_composite(coded_factors(3), with_alpha(AlphaRule::kFace, 1));
  EXPECT_EQ(*f.alpha, 1.0);
  EXPECT_EQ(f.ccd_type, "face");
  for (const auto& r : f.runs) {
    for (double v : r.coded) EXPECT_LE(std::abs(v), 1.0);
  }
  CcdOptions o;
  o.alpha = parse_alpha("1.5", "test");
  o.alpha_given = true;
  EXPECT_EQ(*central_composite(coded_factors(3), o).alpha, 1.5);
}

TEST(Ccd, InscribedIsCircumscribedScaledByOneOverAlpha) {
  CcdOptions c = with_alpha(AlphaRule::kRotatable, 2);
  CcdOptions i = c;
  i.type = CcdType::kInscribed;
  const Design dc = central_composite(coded_factors(3), c);
  const Design di = central_composite(coded_factors(3), i);
  ASSERT_EQ(dc.runs.size(), di.runs.size());
  const double a = *dc.alpha;
  for (std::size_t r = 0; r < dc.runs.size(); ++r) {
    for (std::size_t f = 0; f < 3; ++f) {
      EXPECT_NEAR(di.runs[r].coded[f], dc.runs[r].coded[f] / a, 1e-12);
    }
  }
  EXPECT_EQ(di.ccd_type, "inscribed");
}

TEST(Ccd, FractionalCube) {
  CcdOptions o = with_alpha(AlphaRule::kRotatable, 6);
  o.resolution = 5;
  const Design d = central_composite(coded_factors(5), o);
  EXPECT_EQ(d.count(PointType::kFactorial), 16U);  // 2^(5-1) V
  EXPECT_NEAR(*d.alpha, 2.0, 1e-12);               // (16)^(1/4)
  ASSERT_TRUE(d.alias);
  EXPECT_EQ(d.alias->resolution, 5);
  o.resolution = 0;
  o.generators = "D=ABC";
  EXPECT_THROW(central_composite(coded_factors(4), o), icedrill::core::InputError);
}

TEST(Ccd, Errors) {
  EXPECT_THROW(central_composite(coded_factors(1), CcdOptions{}), icedrill::core::InputError);
  EXPECT_THROW(parse_alpha("bogus", "--alpha"), icedrill::core::InputError);
  EXPECT_THROW(parse_alpha("-1", "--alpha"), icedrill::core::InputError);
  CcdOptions o;
  o.center = -1;
  EXPECT_THROW(central_composite(coded_factors(3), o), icedrill::core::InputError);
  o = with_alpha(AlphaRule::kSpherical, 2);
  o.type = CcdType::kFace;
  EXPECT_THROW(central_composite(coded_factors(3), o), icedrill::core::InputError);
}

TEST(Ccd, LeverageAndRelativeStandardError) {
  // VALIDATION.md: the 4-factor rotatable CCD with 6 centres and a full quadratic model has
  // leverage 0.5833 at cube and axial points, 0.1667 at the centre; sqrt(x'(X'X)^-1 x) is
  // 0.7638 at (+-1,+-1,+-1,+-1) and (+-2,0,0,0), 0.4082 at the centre.
  const Design d = central_composite(coded_factors(4), with_alpha(AlphaRule::kRotatable, 6));
  auto row = [](const std::vector<double>& x) {
    Eigen::VectorXd v(15);
    int c = 0;
    v(c++) = 1;
    for (int i = 0; i < 4; ++i) v(c++) = x[i];
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j) v(c++) = x[i] * x[j];
    }
    for (int i = 0; i < 4; ++i) v(c++) = x[i] * x[i];
    return v;
  };
  Eigen::MatrixXd X(30, 15);
  for (int r = 0; r < 30; ++r) X.row(r) = row(d.runs[r].coded).transpose();
  const Eigen::MatrixXd inv = (X.transpose() * X).inverse();
  for (const auto& r : d.runs) {
    const Eigen::VectorXd x = row(r.coded);
    const double h = x.dot(inv * x);
    // Printed to 4 digits: 5e-5 is half a unit in the last one.
    EXPECT_NEAR(h, r.type == PointType::kCenter ? 0.1667 : 0.5833, 5e-5);
  }
  const Eigen::VectorXd cube = row({1, -1, 1, -1}), axial = row({2, 0, 0, 0}),
                        centre = row({0, 0, 0, 0});
  EXPECT_NEAR(std::sqrt(cube.dot(inv * cube)), 0.7638, 5e-5);
  EXPECT_NEAR(std::sqrt(axial.dot(inv * axial)), 0.7638, 5e-5);
  EXPECT_NEAR(std::sqrt(centre.dot(inv * centre)), 0.4082, 5e-5);
}

TEST(Ccd, PaperDesignEqualsTable4AsMultiset) {
  const auto factors =
      read_factors(std::string(ICEDRILL_SOURCE_DIR) + "/examples/paper/factors.json");
  Design d = central_composite(factors, with_alpha(AlphaRule::kRotatable, 6));
  assign_run_order(d, true, 1);
  const auto table = icedrill::core::read_csv(std::string(ICEDRILL_SOURCE_DIR) +
                                              "/examples/paper/table4-as-published.csv");
  ASSERT_EQ(table.rows.size(), 30U);
  std::vector<std::vector<double>> ours, theirs;
  for (const auto& r : d.runs) {
    std::vector<double> x;
    for (std::size_t f = 0; f < 4; ++f) x.push_back(d.actual(r, f));
    ours.push_back(x);
  }
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    std::vector<double> x;
    for (const char* name : {"Kp", "Cp", "Kg", "Cg"})
      x.push_back(table.number(i, table.column(name)));
    theirs.push_back(x);
  }
  std::sort(ours.begin(), ours.end());
  std::sort(theirs.begin(), theirs.end());
  for (std::size_t i = 0; i < 30; ++i) {
    for (std::size_t f = 0; f < 4; ++f) {
      // Table 4 prints the settings exactly (two decimals at most); 1e-9 is rounding only.
      EXPECT_NEAR(ours[i][f], theirs[i][f], 1e-9) << "sorted row " << i << " factor " << f;
    }
  }
}

}  // namespace
