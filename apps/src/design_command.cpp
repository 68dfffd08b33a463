// `icedrill design`: run matrices (factorial, fractional, ccd, bbd, lhs) from a factors file,
// and augmenting an existing design. Thin: parse the options, call icedrill::doe, print.
#include <iostream>
#include <memory>
#include <optional>

#include "cli_util.h"
#include "command_registry.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/doe/augment.h"
#include "icedrill/doe/box_behnken.h"
#include "icedrill/doe/ccd.h"
#include "icedrill/doe/factorial.h"
#include "icedrill/doe/fractional.h"
#include "icedrill/doe/latin_hypercube.h"

namespace icedrill::apps {
namespace {

using core::InputError;

// Options every design subcommand shares.
struct Common {
  std::string factors;
  std::string output;
  bool json = false;
  unsigned long long seed = 1;
  bool no_randomize = false;
};

void add_common(CLI::App& app, Common& c) {
  app.add_option("--factors", c.factors, "factors file (JSON, docs/factors.md)")->required();
  app.add_option("-o,--output", c.output,
                 "write the design CSV here (atomically); without it the CSV goes to stdout");
  app.add_flag("--json", c.json, "print the design as one JSON object on stdout");
  app.add_option("--seed", c.seed, "seed of the randomised run order (default 1)");
  app.add_flag("--no-randomize", c.no_randomize, "keep the run order equal to the standard order");
}

// CSV to the file (or stdout), JSON or a summary to stdout.
void emit(const doe::Design& d, const Common& c) {
  const std::string csv = doe::to_csv(d);
  if (!c.output.empty() && c.output != "-") write_output(c.output, csv);
  if (c.json) {
    print_json(doe::to_json(d));
  } else if (c.output.empty() || c.output == "-") {
    write_output("-", csv);
  } else {
    std::cout << doe::summary(d) << "wrote " << c.output << "\n";
  }
}

void finish(doe::Design d, const Common& c) {
  doe::assign_run_order(d, !c.no_randomize, c.seed);
  emit(d, c);
}

std::vector<int> parse_levels(const std::string& text) {
  std::vector<int> out;
  for (const auto& item : core::split(text, ',')) {
    auto v = core::try_parse_int(item);
    if (!v || *v < 2 || *v > 1000) {
      throw InputError("--levels entry \"" + item + "\" is not a level count",
                       "command line --levels",
                       "give an integer >= 2, or one per factor separated by commas (e.g. 3,2,4)");
    }
    out.push_back(static_cast<int>(*v));
  }
  if (out.empty()) {
    throw InputError("--levels is empty", "command line --levels", "give e.g. 2 or 3,2,4");
  }
  return out;
}

void setup_factorial(CLI::App& design) {
  auto* app = design.add_subcommand("factorial", "full factorial, any number of levels per factor");
  auto c = std::make_shared<Common>();
  auto levels = std::make_shared<std::string>("2");
  auto o = std::make_shared<doe::FactorialOptions>();
  add_common(*app, *c);
  app->add_option("--levels", *levels,
                  "levels per factor: one count for all, or one per factor (e.g. 3,2,4); "
                  "default 2")
      ->capture_default_str();
  app->add_option("--center", o->center, "centre points added (default 0)");
  app->add_option("--replicates", o->replicates, "copies of the factorial points (default 1)");
  set_examples(
      *app,
      "  icedrill design factorial --factors examples/paper/factors.json\n"
      "  icedrill design factorial --factors f.json --levels 3 --no-randomize\n"
      "  icedrill design factorial --factors f.json --levels 2,3,2,2 --center 3 -o d.csv\n");
  app->callback([=] {
    o->levels = parse_levels(*levels);
    finish(doe::full_factorial(doe::read_factors(c->factors), *o), *c);
  });
}

void setup_fractional(CLI::App& design) {
  auto* app = design.add_subcommand(
      "fractional", "two-level fractional factorial, by generators or by resolution");
  auto c = std::make_shared<Common>();
  auto o = std::make_shared<doe::FractionalOptions>();
  add_common(*app, *c);
  app->add_option("--generators", o->generators,
                  "generators, letters A, B, ... naming the factors in file order "
                  "(e.g. \"D=ABC\" or \"E=ABC,F=BCD\")");
  app->add_option("--resolution", o->resolution,
                  "smallest standard minimum-aberration fraction of at least this resolution "
                  "(3..7, k = 3..7 factors)");
  app->add_option("--center", o->center, "centre points added (default 0)");
  app->add_option("--replicates", o->replicates, "copies of the fraction (default 1)");
  set_examples(
      *app,
      "  icedrill design fractional --factors examples/paper/factors.json --generators D=ABC\n"
      "  icedrill design fractional --factors f7.json --resolution 4 -o d.csv\n"
      "  icedrill design fractional --factors f5.json --generators \"D=AB,E=AC\" --json\n"
      "The alias structure is printed with -o (summary) and in --json.\n");
  app->callback([=] { finish(doe::fractional_factorial(doe::read_factors(c->factors), *o), *c); });
}

void setup_ccd(CLI::App& design) {
  auto* app = design.add_subcommand(
      "ccd", "central composite design (circumscribed, inscribed or face-centred)");
  auto c = std::make_shared<Common>();
  auto o = std::make_shared<doe::CcdOptions>();
  auto type = std::make_shared<std::string>("circumscribed");
  auto alpha = std::make_shared<std::string>();
  auto center = std::make_shared<int>(0), center_cube = std::make_shared<int>(0),
       center_star = std::make_shared<int>(0);
  add_common(*app, *c);
  app->add_option("--type", *type, "circumscribed (default), inscribed or face");
  app->add_option("--alpha", *alpha,
                  "rotatable (default), orthogonal, orthogonal-blocking, spherical, practical, "
                  "face, or a number");
  auto* oc = app->add_option("--center", *center,
                             "centre points in total (default 6; 5 for 2 factors), split between "
                             "the cube and star blocks in proportion to their sizes");
  auto* occ = app->add_option("--center-cube", *center_cube, "centre points in the cube block");
  auto* ocs = app->add_option("--center-star", *center_star, "centre points in the star block");
  app->add_option("--axial-replicates", o->axial_replicates,
                  "copies of each axial point (default 1)");
  app->add_option("--generators", o->generators,
                  "fractional cube from generators (resolution V or more, e.g. \"E=ABCD\")");
  app->add_option("--resolution", o->resolution,
                  "fractional cube: smallest standard fraction of at least this resolution (>= 5)");
  app->add_flag("--blocks", o->blocks,
                "block column: cube and its centres block 1, star and its centres block 2");
  set_examples(
      *app,
      "  icedrill design ccd --factors examples/paper/factors.json --alpha rotatable --center 6 "
      "-o design.csv\n"
      "  icedrill design ccd --factors examples/paper/factors.json --alpha orthogonal --json\n"
      "  icedrill design ccd --factors f.json --alpha orthogonal-blocking --center-cube 4 "
      "--center-star 4 --blocks\n"
      "  icedrill design ccd --factors f.json --type face --center 3\n"
      "  icedrill design ccd --factors f5.json --resolution 5 --alpha 2\n");
  app->callback([=] {
    o->type = doe::parse_ccd_type(*type, "command line --type");
    if (!alpha->empty()) {
      o->alpha = doe::parse_alpha(*alpha, "command line --alpha");
      o->alpha_given = true;
    }
    if (oc->count() > 0) o->center = *center;
    if (occ->count() > 0) o->center_cube = *center_cube;
    if (ocs->count() > 0) o->center_star = *center_star;
    finish(doe::central_composite(doe::read_factors(c->factors), *o), *c);
  });
}

void setup_bbd(CLI::App& design) {
  auto* app =
      design.add_subcommand("bbd", "Box-Behnken design (published designs, 3 to 7 factors)");
  auto c = std::make_shared<Common>();
  auto o = std::make_shared<doe::BoxBehnkenOptions>();
  auto center = std::make_shared<int>(0);
  add_common(*app, *c);
  auto* oc = app->add_option("--center", *center,
                             "centre points (default: the published 3 for 3-4 factors, 6 for 5-7)");
  set_examples(*app,
               "  icedrill design bbd --factors examples/paper/factors.json\n"
               "  icedrill design bbd --factors f6.json --center 6 -o bbd.csv\n");
  app->callback([=] {
    if (oc->count() > 0) o->center = *center;
    finish(doe::box_behnken(doe::read_factors(c->factors), *o), *c);
  });
}

void setup_lhs(CLI::App& design) {
  auto* app = design.add_subcommand("lhs", "Latin hypercube sample (random or maximin), seeded");
  auto c = std::make_shared<Common>();
  auto o = std::make_shared<doe::LhsOptions>();
  auto method = std::make_shared<std::string>("maximin");
  add_common(*app, *c);
  app->add_option("--runs", o->runs, "number of runs = strata per factor (>= 2)")->required();
  app->add_option("--method", *method, "maximin (default) or random");
  app->add_flag("--centered", o->centered, "put points at stratum midpoints");
  app->add_option("--iterations", o->iterations, "maximin search proposals (default 0: automatic)");
  set_examples(
      *app,
      "  icedrill design lhs --factors examples/paper/factors.json --runs 30\n"
      "  icedrill design lhs --factors f.json --runs 50 --method random --seed 7 -o lhs.csv\n"
      "The seed (--seed) drives both the sample and the run order.\n");
  app->callback([=] {
    o->method = doe::parse_lhs_method(*method, "command line --method");
    o->seed = c->seed;
    finish(doe::latin_hypercube(doe::read_factors(c->factors), *o), *c);
  });
}

void setup_augment(CLI::App& design) {
  auto* app = design.add_subcommand(
      "augment", "add centre points, add the star (factorial -> CCD) or fold over a design");
  auto c = std::make_shared<Common>();
  auto path = std::make_shared<std::string>();
  auto add_center = std::make_shared<int>(0);
  auto add_star = std::make_shared<bool>(false), foldover = std::make_shared<bool>(false),
       same_block = std::make_shared<bool>(false);
  auto fold_factor = std::make_shared<std::string>();
  auto alpha = std::make_shared<std::string>("rotatable");
  auto star = std::make_shared<doe::StarOptions>();
  add_common(*app, *c);
  app->add_option("--design", *path, "the design CSV to augment (as written by icedrill design)")
      ->required();
  auto* oac = app->add_option("--add-center", *add_center, "add this many centre points");
  app->add_flag("--add-star", *add_star,
                "add the 2k axial points (and --center centres) to a two-level factorial");
  app->add_flag("--foldover", *foldover, "fold over the factorial runs (all signs switched)");
  app->add_option("--foldover-factor", *fold_factor,
                  "fold over on this factor only (implies --foldover)");
  app->add_option("--alpha", *alpha,
                  "--add-star: rotatable (default), orthogonal, orthogonal-blocking, spherical, "
                  "practical, face or a number");
  app->add_option("--center", star->center, "--add-star: centre points added with the star");
  app->add_option("--axial-replicates", star->axial_replicates,
                  "--add-star: copies of each axial point (default 1)");
  app->add_flag("--same-block", *same_block,
                "put the added runs in the design's last block (default: a new block)");
  set_examples(
      *app,
      "  icedrill design augment --design d.csv --factors f.json --add-center 3 -o d2.csv\n"
      "  icedrill design augment --design cube.csv --factors f.json --add-star --center 2 "
      "-o ccd.csv\n"
      "  icedrill design augment --design half.csv --factors f.json --foldover -o full.csv\n"
      "  icedrill design augment --design half.csv --factors f.json --foldover-factor Kp\n"
      "Existing runs keep their order; added runs follow, shuffled with --seed.\n");
  app->callback([=] {
    const bool fold = *foldover || !fold_factor->empty();
    const int actions = (oac->count() > 0 ? 1 : 0) + (*add_star ? 1 : 0) + (fold ? 1 : 0);
    if (actions != 1) {
      throw InputError(
          actions == 0 ? "no augmentation chosen" : "more than one augmentation chosen",
          "command line (design augment)",
          "give exactly one of --add-center N, --add-star, --foldover");
    }
    const auto factors = doe::read_factors(c->factors);
    doe::Design d = doe::read_design_csv(*path, factors);
    doe::infer_kind(d);
    doe::AugmentOptions ao;
    ao.new_block = !*same_block;
    ao.randomize = !c->no_randomize;
    ao.seed = c->seed;
    doe::Design out;
    if (oac->count() > 0) {
      out = doe::add_center_points(d, *add_center, ao);
    } else if (*add_star) {
      star->alpha = doe::parse_alpha(*alpha, "command line --alpha");
      out = doe::add_star(d, *star, ao);
    } else {
      std::optional<std::size_t> f;
      if (!fold_factor->empty()) {
        const int i = doe::find_factor(factors, *fold_factor);
        if (i < 0) {
          throw InputError("unknown factor \"" + *fold_factor + "\"",
                           "command line --foldover-factor", "name a factor of " + c->factors);
        }
        f = static_cast<std::size_t>(i);
      }
      out = doe::fold_over(d, f, ao);
    }
    emit(out, *c);
  });
}

void setup_design_command(CLI::App& root) {
  auto* design = root.add_subcommand(
      "design", "make a run matrix (factorial, fractional, ccd, bbd, lhs) from a factors file");
  design->require_subcommand(1);
  design->fallthrough();
  set_examples(*design,
               "  icedrill design ccd --factors examples/paper/factors.json --alpha rotatable "
               "--center 6 -o design.csv\n"
               "  icedrill design ccd --factors examples/paper/factors.json --json\n"
               "  icedrill design bbd --factors examples/paper/factors.json\n"
               "  icedrill design fractional --factors f.json --generators D=ABC\n"
               "  icedrill design lhs --factors f.json --runs 20 --seed 3\n"
               "  icedrill design augment --design d.csv --factors f.json --add-star\n"
               "Output: the design CSV (std_order, run_order, block, point_type, actual values,\n"
               "<factor>_coded values; rows in run order) to stdout or -o FILE; --json for JSON.\n"
               "Formats: docs/factors.md, docs/design.md.\n");
  setup_factorial(*design);
  setup_fractional(*design);
  setup_ccd(*design);
  setup_bbd(*design);
  setup_lhs(*design);
  setup_augment(*design);
}

}  // namespace
}  // namespace icedrill::apps

ICEDRILL_COMMAND(design, 10, icedrill::apps::setup_design_command);
