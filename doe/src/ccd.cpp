#include "icedrill/doe/ccd.h"

#include <cmath>

#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/doe/factorial.h"
#include "icedrill/doe/fractional.h"

namespace icedrill::doe {

using core::InputError;

namespace {
const char* kAlphaChoices =
    "use rotatable, orthogonal, orthogonal-blocking, spherical, practical, face or a positive "
    "number";
}

AlphaSpec parse_alpha(const std::string& text, const std::string& where) {
  const std::string t = core::trim(text);
  for (auto r : {AlphaRule::kRotatable, AlphaRule::kOrthogonal, AlphaRule::kOrthogonalBlocking,
                 AlphaRule::kSpherical, AlphaRule::kPractical, AlphaRule::kFace}) {
    if (t == to_string(r)) return {r, 0};
  }
  if (auto v = core::try_parse_double(t)) {
    if (!(*v > 0)) {
      throw InputError("alpha must be > 0, got " + t, where, kAlphaChoices);
    }
    return {AlphaRule::kValue, *v};
  }
  throw InputError("unknown alpha \"" + t + "\"", where, kAlphaChoices);
}

std::string to_string(AlphaRule rule) {
  switch (rule) {
    case AlphaRule::kRotatable:
      return "rotatable";
    case AlphaRule::kOrthogonal:
      return "orthogonal";
    case AlphaRule::kOrthogonalBlocking:
      return "orthogonal-blocking";
    case AlphaRule::kSpherical:
      return "spherical";
    case AlphaRule::kPractical:
      return "practical";
    case AlphaRule::kFace:
      return "face";
    case AlphaRule::kValue:
      return "value";
  }
  return "?";
}

double ccd_alpha(const AlphaSpec& spec, const CcdCounts& c) {
  const double k = c.k, F = c.cube, r = c.axial_replicates;
  switch (spec.rule) {
    case AlphaRule::kRotatable:
      // Rotatability needs sum x^4 = 3 sum x_i^2 x_j^2: F + 2 r a^4 = 3 F.
      return std::pow(F / r, 0.25);
    case AlphaRule::kOrthogonal: {
      // Centred squared columns orthogonal: N F = (F + 2 r a^2)^2.
      const double N = c.total();
      return std::sqrt((std::sqrt(F * N) - F) / (2 * r));
    }
    case AlphaRule::kOrthogonalBlocking:
      // Block effects orthogonal to the model (Box & Hunter 1957): equal sum x_i^2 / n per
      // block, F / (F + n_c0) = 2 r a^2 / (2 k r + n_s0).
      return std::sqrt(F * (2 * k * r + c.center_star) / (2 * r * (F + c.center_cube)));
    case AlphaRule::kSpherical:
      return std::sqrt(k);
    case AlphaRule::kPractical:
      return std::pow(k, 0.25);
    case AlphaRule::kFace:
      return 1.0;
    case AlphaRule::kValue:
      return spec.value;
  }
  return 0;
}

CcdType parse_ccd_type(const std::string& text, const std::string& where) {
  for (auto t : {CcdType::kCircumscribed, CcdType::kInscribed, CcdType::kFace}) {
    if (text == to_string(t)) return t;
  }
  if (text == "face-centred" || text == "face-centered") return CcdType::kFace;
  throw InputError("unknown CCD type \"" + text + "\"", where,
                   "use circumscribed, inscribed or face");
}

std::string to_string(CcdType type) {
  switch (type) {
    case CcdType::kCircumscribed:
      return "circumscribed";
    case CcdType::kInscribed:
      return "inscribed";
    case CcdType::kFace:
      return "face";
  }
  return "?";
}

int default_ccd_center(std::size_t k) {
  return k == 2 ? 5 : 6;
}

Design central_composite(const std::vector<Factor>& factors, const CcdOptions& o) {
  const std::size_t k = factors.size();
  if (k < 2) {
    throw InputError("a central composite design needs at least 2 factors, the factors file has " +
                         std::to_string(k),
                     "design ccd", "add factors to the factors file");
  }
  check_count(o.axial_replicates, "--axial-replicates", 1);
  if (o.center) check_count(*o.center, "--center", 0);
  if (o.center_cube) check_count(*o.center_cube, "--center-cube", 0);
  if (o.center_star) check_count(*o.center_star, "--center-star", 0);

  // The cube: full, or a fraction of resolution V or more so that the two-factor
  // interactions of the quadratic model stay apart from each other and the main effects.
  if (!o.generators.empty() && o.resolution > 0) {
    throw InputError("both --generators and --resolution given", "command line",
                     "give one of them");
  }
  std::vector<Generator> gens;
  if (!o.generators.empty()) {
    gens = parse_generators(o.generators, k, "command line --generators");
  } else if (o.resolution > 0) {
    if (o.resolution < 5) {
      throw InputError("a CCD cube of resolution " + std::to_string(o.resolution) +
                           " aliases two-factor interactions of the quadratic model",
                       "command line --resolution", "give --resolution 5 or more");
    }
    std::string joined;
    for (const auto& g : standard_generators(k, o.resolution)) joined += g + ",";
    if (!joined.empty()) gens = parse_generators(joined, k, "standard generators");
  }
  std::optional<AliasStructure> alias;
  if (!gens.empty()) {
    alias = alias_structure(gens, k);
    if (alias->resolution < 5) {
      throw InputError("the fractional cube has resolution " + std::to_string(alias->resolution) +
                           ", which aliases two-factor interactions of the quadratic model",
                       "command line --generators",
                       "give generators of resolution V or more (or --resolution 5)");
    }
  }
  std::vector<std::vector<double>> cube;
  if (gens.empty()) {
    if (k > 20) {
      throw InputError("a full 2^" + std::to_string(k) + " cube is too large", "design ccd",
                       "use a fractional cube (--resolution 5 or --generators)");
    }
    FactorialOptions fo;
    cube.reserve(std::size_t{1} << k);
    for (const auto& r : full_factorial(factors, fo).runs) cube.push_back(r.coded);
  } else {
    cube = fraction_points(k, gens);
  }

  CcdCounts c;
  c.k = static_cast<int>(k);
  c.cube = static_cast<int>(cube.size());
  c.axial_replicates = o.axial_replicates;
  const int star_runs = 2 * c.k * c.axial_replicates;
  if (o.center_cube || o.center_star) {
    if (o.center_cube && o.center_star) {
      c.center_cube = *o.center_cube;
      c.center_star = *o.center_star;
      if (o.center && *o.center != c.center_cube + c.center_star) {
        throw InputError("--center " + std::to_string(*o.center) + " differs from --center-cube " +
                             std::to_string(c.center_cube) + " + --center-star " +
                             std::to_string(c.center_star),
                         "command line", "give either --center or the two block counts");
      }
    } else {
      const int given = o.center_cube ? *o.center_cube : *o.center_star;
      const int other = o.center ? *o.center - given : 0;
      if (other < 0) {
        throw InputError("--center " + std::to_string(*o.center) +
                             " is less than the centre points of one block (" +
                             std::to_string(given) + ")",
                         "command line", "raise --center or lower the block count");
      }
      c.center_cube = o.center_cube ? given : other;
      c.center_star = o.center_star ? given : other;
    }
  } else {
    const int total = o.center ? *o.center : default_ccd_center(k);
    // In proportion to the block sizes: 6 centres for k = 4 give 4 + 2, the split with which
    // alpha = 2 is both rotatable and orthogonally blocking.
    c.center_cube = static_cast<int>(
        std::lround(static_cast<double>(total) * c.cube / static_cast<double>(c.cube + star_runs)));
    c.center_star = total - c.center_cube;
  }

  CcdType type = o.type;
  AlphaSpec spec = o.alpha;
  if (!o.alpha_given) spec = type == CcdType::kFace ? AlphaSpec{AlphaRule::kFace, 0} : AlphaSpec{};
  if (spec.rule == AlphaRule::kFace) {
    if (type == CcdType::kInscribed) {
      throw InputError("--alpha face conflicts with --type inscribed", "command line",
                       "use --type face (or leave --type out)");
    }
    type = CcdType::kFace;
  }
  const double alpha = ccd_alpha(spec, c);
  if (type == CcdType::kFace && std::abs(alpha - 1.0) > 1e-12) {
    throw InputError("a face-centred CCD has alpha 1, but --alpha gives " + format_number(alpha),
                     "command line --alpha", "leave --alpha out or use --alpha face");
  }
  // Inscribed: the circumscribed design scaled by 1/alpha, so the star lies at +-1.
  const double cube_scale = type == CcdType::kInscribed ? 1.0 / alpha : 1.0;
  const double axial = type == CcdType::kInscribed ? 1.0 : alpha;

  Design d;
  d.kind = "ccd";
  d.factors = factors;
  d.alpha = alpha;
  d.alpha_rule = to_string(spec.rule);
  d.ccd_type = to_string(type);
  d.alias = alias;
  d.details = {{"cube_runs", c.cube},          {"center_cube", c.center_cube},
               {"center_star", c.center_star}, {"axial_replicates", c.axial_replicates},
               {"blocked", o.blocks},          {"axial_coded", axial},
               {"cube_coded", cube_scale}};
  int order = 1;
  const int star_block = o.blocks ? 2 : 1;
  auto centres = [&](int n, int block) {
    for (int i = 0; i < n; ++i) {
      d.runs.push_back({order++, 0, block, PointType::kCenter, std::vector<double>(k, 0.0)});
    }
  };
  for (auto p : cube) {
    for (auto& v : p) v *= cube_scale;
    d.runs.push_back({order++, 0, 1, PointType::kFactorial, p});
  }
  if (o.blocks) centres(c.center_cube, 1);
  for (int rep = 0; rep < c.axial_replicates; ++rep) {
    for (std::size_t f = 0; f < k; ++f) {
      for (double s : {-1.0, 1.0}) {
        std::vector<double> p(k, 0.0);
        p[f] = s * axial;
        d.runs.push_back({order++, 0, star_block, PointType::kAxial, p});
      }
    }
  }
  if (o.blocks) {
    centres(c.center_star, 2);
  } else {
    centres(c.center_cube + c.center_star, 1);
  }
  return d;
}

}  // namespace icedrill::doe
