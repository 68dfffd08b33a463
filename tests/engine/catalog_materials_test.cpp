#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>

#include "icedrill/core/error.h"
#include "icedrill/core/units.h"
#include "icedrill/engine/catalog/drill_material.h"
#include "support/cli.h"

using namespace icedrill;
using namespace icedrill::engine::catalog;

namespace {

// NIST cryogenic fits: log10 y = Σ a_i (log10 T)^i, coefficients as NIST publishes them.
double nist(const std::vector<double>& a, double t) {
  const double l = std::log10(t);
  double s = 0, p = 1;
  for (double c : a) {
    s += c * p;
    p *= l;
  }
  return std::pow(10.0, s);
}
const std::vector<double> kSs304K = {-1.4087, 1.3982,  0.2543, -0.626, 0.2334,
                                     0.4256,  -0.4658, 0.165,  -0.0199};
const std::vector<double> kSs304Cp = {22.0061,  -127.5528, 303.647, -381.0098,
                                      274.0328, -112.9212, 24.7593, -2.239153};
const std::vector<double> kTi64K = {-5107.8774, 19240.422, -30789.064, 27134.756,
                                    -14226.379, 4438.2154, -763.07767, 55.796592};
const std::vector<double> kInvarK = {-2.7064,  8.5191,  -15.923,  18.276,
                                     -11.9116, 4.40318, -0.86018, 0.068508};
const std::vector<double> kAlCp = {46.6467,  -314.292, 866.662,  -1298.3, 1162.27,
                                   -637.795, 210.351,  -38.3094, 2.96344};

}  // namespace

TEST(CatalogMaterials, BuiltInTableHasTheRequiredMaterialsWithSources) {
  const auto& t = builtin_materials();
  for (const char* id : {"ti-6al-4v", "ss304", "17-4ph", "aisi-1045", "invar-36", "wc-6co",
                         "al-7075-t6", "paper-steel"}) {
    const auto& m = find_material(t, id);
    EXPECT_FALSE(m.density_source.empty()) << id;
    EXPECT_GT(m.density, 1000) << id;
    for (const auto* table : {&m.conductivity, &m.specific_heat}) {
      ASSERT_FALSE(table->points().empty()) << id;
      for (const auto& p : table->points()) EXPECT_FALSE(p.source.empty()) << id;
    }
  }
  // Case-insensitive lookup; an unknown id names the known ones.
  EXPECT_EQ(find_material(t, "SS304").id, "ss304");
  try {
    find_material(t, "unobtainium");
    FAIL();
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ti-6al-4v"), std::string::npos);
  }
}

// The tabulated cryogenic values must be the NIST fits evaluated at 77, 150 and 293.15 K
// (rounded to the digits in the table: 0.01 W/(m·K) and 0.1 J/(kg·K), i.e. ≤ 0.1 % here).
TEST(CatalogMaterials, CryogenicValuesAreTheNistFits) {
  const auto& t = builtin_materials();
  for (double tk : {77.0, 150.0, 293.15}) {
    EXPECT_NEAR(find_material(t, "ss304").conductivity.at(tk).value, nist(kSs304K, tk), 0.006);
    EXPECT_NEAR(find_material(t, "ss304").specific_heat.at(tk).value, nist(kSs304Cp, tk), 0.06);
    EXPECT_NEAR(find_material(t, "ti-6al-4v").conductivity.at(tk).value, nist(kTi64K, tk), 0.006);
    EXPECT_NEAR(find_material(t, "invar-36").conductivity.at(tk).value, nist(kInvarK, tk), 0.006);
  }
  for (double tk : {77.0, 150.0}) {
    EXPECT_NEAR(find_material(t, "al-7075-t6").specific_heat.at(tk).value, nist(kAlCp, tk), 0.06);
  }
  // PHYSICS.md: 304 stainless c_p 205/362/469 J/(kg·K) and k 7.9/11.2/15.3 at 77/150/300 K.
  EXPECT_NEAR(find_material(t, "ss304").specific_heat.at(77).value, 205, 1);
  EXPECT_NEAR(find_material(t, "ss304").conductivity.at(150).value, 11.2, 0.05);
}

TEST(CatalogMaterials, InterpolatesAndFlagsHeldValues) {
  const auto& ss = find_material(builtin_materials(), "ss304");
  // Halfway between 77 K and 150 K in T: the mean of the two tabulated values.
  const auto mid = ss.conductivity.at(113.5);
  EXPECT_NEAR(mid.value, 0.5 * (7.92 + 11.17), 1e-12);
  EXPECT_FALSE(mid.held);
  // Below the table: the 77 K value, flagged as held.
  const auto cold = ss.conductivity.at(40);
  EXPECT_DOUBLE_EQ(cold.value, 7.92);
  EXPECT_TRUE(cold.held);
  EXPECT_FALSE(ss.conductivity.at(293.15).held);
  EXPECT_NEAR(ss.volumetric_heat_capacity(293.15), 8000 * 470.5, 1e-6);
  // Paper steel: ρc / 7850 is exactly the paper's C_g.
  const auto& p = find_material(builtin_materials(), "paper-steel");
  EXPECT_DOUBLE_EQ(p.volumetric_heat_capacity(293.15) / 7850.0, 544.0);
}

TEST(CatalogMaterials, ReadsAUserFile) {
  const auto dir = icedrill::testing::temp_dir("catalog");
  const auto path = (dir / "mats.json").string();
  std::ofstream(path) << R"({
    "schema_version": 1,
    "materials": [
      {"id": "my-steel", "name": "My steel", "density": 7800, "source": "supplier sheet",
       "conductivity": 40, "specific_heat": [
         {"temperature_c": -196, "value": 200, "source": "lab"},
         {"temperature_c": 20, "value": 480}]}
    ]})";
  const auto mats = read_materials_file(path);
  ASSERT_EQ(mats.size(), 1u);
  const auto& m = mats[0];
  EXPECT_EQ(m.id, "my-steel");
  EXPECT_DOUBLE_EQ(m.conductivity.at(293.15).value, 40);
  EXPECT_EQ(m.conductivity.points()[0].source, "supplier sheet");
  EXPECT_DOUBLE_EQ(m.specific_heat.at(core::units::celsius_to_kelvin(-196)).value, 200);
  EXPECT_EQ(m.specific_heat.at(core::units::celsius_to_kelvin(-196)).source, "lab");
  EXPECT_EQ(m.specific_heat.points()[1].source, "supplier sheet");
  // Round trip through to_json.
  core::Json doc = core::Json::object();
  doc["schema_version"] = 1;
  doc["materials"] = core::Json::array({m.to_json()});
  const auto again = parse_materials(doc, "round-trip");
  EXPECT_NEAR(again[0].specific_heat.at(200).value, m.specific_heat.at(200).value, 1e-9);
  std::filesystem::remove_all(dir);
}

TEST(CatalogMaterials, RejectsBadFiles) {
  const char* bad[] = {
      R"({"materials": [{"id": "a", "density": 7800, "conductivity": 40, "specific_heat": 500}]})",
      R"({"schema_version": 2, "materials": [{"id": "a", "density": 7800, "conductivity": 40,
          "specific_heat": 500}]})",
      R"({"schema_version": 1, "materials": []})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7.8, "conductivity": 40,
          "specific_heat": 500}]})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7800, "conductivity": -4,
          "specific_heat": 500}]})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7800, "conductivity": 40,
          "specific_heat": 0.5}]})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7800, "conductivity": 40,
          "specific_heat": 500, "colour": "grey"}]})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7800, "conductivity": 40,
          "specific_heat": 500}, {"id": "A", "density": 7800, "conductivity": 40,
          "specific_heat": 500}]})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7800,
          "conductivity": [{"temperature_c": 20, "value": 4}, {"temperature_c": 20, "value": 5}],
          "specific_heat": 500}]})",
      R"({"schema_version": 1, "materials": [{"id": "a", "density": 7800,
          "conductivity": [{"temperature_c": -300, "value": 4}], "specific_heat": 500}]})",
      R"({"schema_version": 1, "materials": [{"density": 7800, "conductivity": 40,
          "specific_heat": 500}]})",
  };
  for (const char* text : bad) {
    EXPECT_THROW(parse_materials(core::parse_json(text, "bad.json"), "bad.json"), core::InputError)
        << text;
  }
  EXPECT_THROW(read_materials_file("/nonexistent/mats.json"), core::InputError);
}
