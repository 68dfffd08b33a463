// Augmenting an existing design: more centre points, the star of a central composite design
// added to a two-level factorial (factorial -> CCD), or a fold-over of a fractional factorial
// (all factors, or one factor, sign-switched) to break its aliases.
#pragma once

#include <optional>
#include <string>

#include "icedrill/doe/ccd.h"
#include "icedrill/doe/design.h"

namespace icedrill::doe {

struct AugmentOptions {
  bool new_block = true;  // added runs form a new block (max block + 1)
  bool randomize = true;  // shuffle the added runs among themselves (existing runs keep order)
  std::uint64_t seed = 1;
};

// Adds `n` (>= 1) centre points.
Design add_center_points(const Design& design, int n, const AugmentOptions& options);

struct StarOptions {
  AlphaSpec alpha;  // default rotatable, computed from the design's factorial runs
  int center = 0;   // centre points added with the star (n_s0)
  int axial_replicates = 1;
};
// Adds 2k axial points (and centres). The design's factorial runs must be a two-level
// factorial at coded +-1 of resolution V or more and hold no axial runs yet.
Design add_star(const Design& design, const StarOptions& star, const AugmentOptions& options);

// Folds over the factorial runs: every factor sign-switched, or only `factor` (an index)
// when given. Centre and other runs are not repeated. The alias structure of the combined
// factorial runs is recomputed.
Design fold_over(const Design& design, std::optional<std::size_t> factor,
                 const AugmentOptions& options);

// Sets kind (and the alias structure for two-level designs) from the runs' point types, for a
// design read back from CSV.
void infer_kind(Design& design);

}  // namespace icedrill::doe
