// A design (run matrix): runs with standard order, run order, block, point type and coded
// settings, plus what describes it (kind, alpha, alias structure). Designs are written as the
// design CSV of contracts.md (actual then coded columns, rows in run order) or as JSON.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "icedrill/core/json_io.h"
#include "icedrill/doe/factors.h"

namespace icedrill::doe {

enum class PointType { kFactorial, kAxial, kCenter, kEdge, kLhs };

// "factorial", "axial", "center", "edge", "lhs".
std::string to_string(PointType type);
// Inverse of to_string; InputError naming `where` for anything else.
PointType parse_point_type(const std::string& text, const std::string& where);

struct Run {
  int std_order = 0;  // 1-based position in standard order
  int run_order = 0;  // 1-based position in the order the runs are carried out
  int block = 1;
  PointType type = PointType::kFactorial;
  std::vector<double> coded;  // one value per factor
};

// Alias structure of a regular two-level fraction. Factors are named by letters A, B, C, ...
// in the order of the factors file.
struct AliasStructure {
  std::vector<std::string> generators;         // "D=ABC", "E=-AB"
  std::vector<std::string> defining_relation;  // words with sign: "ABCD", "-ABE"
  int resolution = 0;                          // 0: no aliasing (full factorial)
  // Each main effect and two-factor interaction (one of each alias chain) with its aliases of
  // up to `max_order` letters.
  std::vector<std::pair<std::string, std::vector<std::string>>> aliases;
  int max_order = 3;
};

struct Design {
  std::string kind;  // "factorial", "fractional", "ccd", "bbd", "lhs"
  std::vector<Factor> factors;
  std::vector<Run> runs;        // kept in standard order; run_order says the execution order
  std::optional<double> alpha;  // CCD: axial distance relative to the cube (coded)
  std::string alpha_rule;       // CCD: "rotatable", ..., "value"
  std::string ccd_type;         // CCD: "circumscribed", "inscribed", "face"
  std::optional<AliasStructure> alias;     // two-level fractions (and fractional CCD cubes)
  std::string lhs_method;                  // LHS: "random" or "maximin"
  std::optional<double> lhs_min_distance;  // LHS: smallest pairwise distance (coded units)
  std::optional<unsigned long long> seed;  // seed of the randomisation (or of the LHS)
  bool randomized = false;
  core::Json details = core::Json::object();  // design-specific facts, merged into to_json

  std::size_t count(PointType type) const;
  int block_count() const;
  // Runs sorted by run order (ties by standard order).
  std::vector<Run> in_run_order() const;
  // Actual value of factor `f` in run `r` (rounded to 12 significant digits, see format_number).
  double actual(const Run& r, std::size_t f) const;
};

// Shortest text for a value at 12 significant digits ("25.75", not "25.749999999999996"):
// designs are settings to carry out, and 12 digits are far beyond any instrument.
std::string format_number(double v);
double tidy(double v);

// Assigns run orders: shuffled within each block with core::Rng(seed) when randomize,
// otherwise equal to the standard order. Blocks are carried out in block order.
void assign_run_order(Design& design, bool randomize, unsigned long long seed);

// The design CSV (contracts.md): std_order, run_order, block, point_type, one actual column
// per factor, one `<name>_coded` column per factor; rows in run order.
std::string to_csv(const Design& design);
// One JSON object: schema_version, design, alpha (where it applies), factors, runs, ...
core::Json to_json(const Design& design);
// A short human summary (kind, counts, alpha, alias structure).
std::string summary(const Design& design);

// Reads a design CSV written by to_csv (for augmenting it). Uses the coded columns where
// present and checks them against the actual columns and `factors`.
Design read_design_csv(const std::string& path, const std::vector<Factor>& factors);

// Letter name of factor i for generators and alias words: A..Z.
char factor_letter(std::size_t i);

}  // namespace icedrill::doe
