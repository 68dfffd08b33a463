// Central composite designs: a two-level cube (full or fractional), 2k axial ("star") points
// at distance alpha, and centre points split between the cube and star blocks. Alpha is
// chosen by a named rule (rotatable, orthogonal, orthogonal-blocking, spherical, practical,
// face) or given as a number; see docs/design.md for the formulas.
#pragma once

#include <optional>
#include <string>

#include "icedrill/doe/design.h"

namespace icedrill::doe {

enum class AlphaRule {
  kRotatable,
  kOrthogonal,
  kOrthogonalBlocking,
  kSpherical,
  kPractical,
  kFace,
  kValue
};

struct AlphaSpec {
  AlphaRule rule = AlphaRule::kRotatable;
  double value = 0;  // for kValue
};

// Parses "rotatable", "orthogonal", "orthogonal-blocking", "spherical", "practical", "face"
// or a positive number; InputError naming `where` (e.g. "command line --alpha") otherwise.
AlphaSpec parse_alpha(const std::string& text, const std::string& where);
std::string to_string(AlphaRule rule);

// What the alpha rules need to know about the design.
struct CcdCounts {
  int k = 0;                 // factors
  int cube = 0;              // F: cube (factorial) runs
  int axial_replicates = 1;  // r: copies of each axial point
  int center_cube = 0;       // n_c0: centre points in the cube block
  int center_star = 0;       // n_s0: centre points in the star block
  int total() const { return cube + 2 * k * axial_replicates + center_cube + center_star; }
};

// Alpha by the rule (circumscribed scale: cube at +-1):
//   rotatable              (F/r)^(1/4)
//   orthogonal             sqrt((sqrt(F N) - F) / (2 r))           (N all runs)
//   orthogonal-blocking    sqrt(F (2 k r + n_s0) / (2 r (F + n_c0)))  (Box & Hunter 1957)
//   spherical sqrt(k), practical k^(1/4), face 1, value as given.
double ccd_alpha(const AlphaSpec& spec, const CcdCounts& counts);

enum class CcdType { kCircumscribed, kInscribed, kFace };
CcdType parse_ccd_type(const std::string& text, const std::string& where);
std::string to_string(CcdType type);

struct CcdOptions {
  CcdType type = CcdType::kCircumscribed;
  AlphaSpec alpha;
  bool alpha_given = false;  // false: rotatable (face for --type face)
  // Centre points: `center` in total, split in proportion to the block sizes (cube gets
  // round(center * F / (F + 2kr))), unless center_cube / center_star are given.
  std::optional<int> center;
  std::optional<int> center_cube, center_star;
  int axial_replicates = 1;
  std::string generators;  // fractional cube, e.g. "E=ABCD"
  int resolution = 0;      // fractional cube by resolution (>= 5); 0: full cube
  bool blocks = false;     // cube block 1, star block 2 (otherwise everything in block 1)
};

// Standard order: cube runs, then (when blocked) cube centres, then axial runs (-alpha then
// +alpha for each factor in turn), then the remaining centres. Run order unassigned.
Design central_composite(const std::vector<Factor>& factors, const CcdOptions& options);

// Default number of centre points when none is given: the paper's 6 for k = 4, otherwise
// enough for a few pure-error degrees of freedom (k = 2: 5, 3: 6, 4: 6, 5+: 6).
int default_ccd_center(std::size_t k);

}  // namespace icedrill::doe
