#include "icedrill/doe/design.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>
#include <sstream>

#include "icedrill/core/csv.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"
#include "icedrill/core/rng.h"
#include "icedrill/core/schema.h"
#include "icedrill/doe/fractional.h"

namespace icedrill::doe {

using core::InputError;
using core::Json;

std::string to_string(PointType type) {
  switch (type) {
    case PointType::kFactorial:
      return "factorial";
    case PointType::kAxial:
      return "axial";
    case PointType::kCenter:
      return "center";
    case PointType::kEdge:
      return "edge";
    case PointType::kLhs:
      return "lhs";
  }
  return "?";
}

PointType parse_point_type(const std::string& text, const std::string& where) {
  for (auto t : {PointType::kFactorial, PointType::kAxial, PointType::kCenter, PointType::kEdge,
                 PointType::kLhs}) {
    if (text == to_string(t)) return t;
  }
  throw InputError("unknown point_type \"" + text + "\"", where,
                   "use factorial, axial, center, edge or lhs");
}

std::size_t Design::count(PointType type) const {
  return static_cast<std::size_t>(
      std::count_if(runs.begin(), runs.end(), [&](const Run& r) { return r.type == type; }));
}

int Design::block_count() const {
  int b = 0;
  for (const auto& r : runs) b = std::max(b, r.block);
  return b;
}

std::vector<Run> Design::in_run_order() const {
  std::vector<Run> out = runs;
  std::stable_sort(out.begin(), out.end(), [](const Run& a, const Run& b) {
    return a.run_order != b.run_order ? a.run_order < b.run_order : a.std_order < b.std_order;
  });
  return out;
}

double Design::actual(const Run& r, std::size_t f) const {
  return tidy(factors[f].to_actual(r.coded[f]));
}

std::string format_number(double v) {
  if (v == 0) return "0";  // also turns -0 into 0
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

double tidy(double v) {
  return std::stod(format_number(v));
}

void assign_run_order(Design& design, bool randomize, unsigned long long seed) {
  // Blocks are carried out in order; within a block the runs are shuffled.
  std::vector<std::size_t> idx(design.runs.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::stable_sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) {
    const Run &ra = design.runs[a], &rb = design.runs[b];
    return ra.block != rb.block ? ra.block < rb.block : ra.std_order < rb.std_order;
  });
  if (randomize) {
    core::Rng rng(seed);
    std::size_t start = 0;
    while (start < idx.size()) {
      std::size_t end = start;
      const int block = design.runs[idx[start]].block;
      while (end < idx.size() && design.runs[idx[end]].block == block) ++end;
      std::vector<std::size_t> part(idx.begin() + static_cast<std::ptrdiff_t>(start),
                                    idx.begin() + static_cast<std::ptrdiff_t>(end));
      rng.shuffle(part);
      std::copy(part.begin(), part.end(), idx.begin() + static_cast<std::ptrdiff_t>(start));
      start = end;
    }
  }
  for (std::size_t i = 0; i < idx.size(); ++i)
    design.runs[idx[i]].run_order = static_cast<int>(i) + 1;
  design.randomized = randomize;
  design.seed = randomize ? std::optional<unsigned long long>(seed) : design.seed;
}

std::string to_csv(const Design& design) {
  core::CsvTable t;
  t.header = {"std_order", "run_order", "block", "point_type"};
  for (const auto& f : design.factors) t.header.push_back(f.name);
  for (const auto& f : design.factors) t.header.push_back(f.name + "_coded");
  for (const auto& r : design.in_run_order()) {
    std::vector<std::string> row = {std::to_string(r.std_order), std::to_string(r.run_order),
                                    std::to_string(r.block), to_string(r.type)};
    for (std::size_t f = 0; f < design.factors.size(); ++f) {
      row.push_back(format_number(design.actual(r, f)));
    }
    for (std::size_t f = 0; f < design.factors.size(); ++f) {
      row.push_back(format_number(r.coded[f]));
    }
    t.rows.push_back(std::move(row));
  }
  return core::to_csv(t);
}

namespace {

Json alias_json(const AliasStructure& a, const std::vector<Factor>& factors) {
  Json letters = Json::object();
  for (std::size_t i = 0; i < factors.size() && i < 26; ++i) {
    letters[std::string(1, factor_letter(i))] = factors[i].name;
  }
  Json aliases = Json::object();
  for (const auto& [effect, list] : a.aliases) aliases[effect] = list;
  return Json{{"generators", a.generators}, {"defining_relation", a.defining_relation},
              {"resolution", a.resolution}, {"letters", letters},
              {"aliases", aliases},         {"aliases_max_order", a.max_order}};
}

std::string roman(int r) {
  static const char* names[] = {"", "I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"};
  return r >= 0 && r <= 10 ? names[r] : std::to_string(r);
}

}  // namespace

Json to_json(const Design& design) {
  Json factors = Json::array();
  for (const auto& f : design.factors) {
    factors.push_back({{"name", f.name},
                       {"unit", f.unit},
                       {"low", tidy(f.low)},
                       {"high", tidy(f.high)},
                       {"center", tidy(f.center())}});
  }
  Json runs = Json::array();
  for (const auto& r : design.in_run_order()) {
    Json coded = Json::object(), actual = Json::object();
    for (std::size_t f = 0; f < design.factors.size(); ++f) {
      coded[design.factors[f].name] = tidy(r.coded[f]);
      actual[design.factors[f].name] = design.actual(r, f);
    }
    runs.push_back({{"std_order", r.std_order},
                    {"run_order", r.run_order},
                    {"block", r.block},
                    {"point_type", to_string(r.type)},
                    {"coded", coded},
                    {"actual", actual}});
  }
  Json counts = Json::object();
  for (auto t : {PointType::kFactorial, PointType::kAxial, PointType::kCenter, PointType::kEdge,
                 PointType::kLhs}) {
    if (design.count(t) > 0) counts[to_string(t)] = design.count(t);
  }
  Json out = {{"schema_version", core::schema::kDesign},
              {"design", design.kind},
              {"runs_total", design.runs.size()},
              {"blocks", design.block_count()},
              {"counts", counts},
              {"randomized", design.randomized}};
  if (design.seed) out["seed"] = *design.seed;
  if (design.alpha) {
    out["alpha"] = *design.alpha;
    out["alpha_rule"] = design.alpha_rule;
    out["ccd_type"] = design.ccd_type;
  }
  if (design.alias) out["alias_structure"] = alias_json(*design.alias, design.factors);
  if (!design.lhs_method.empty()) out["lhs_method"] = design.lhs_method;
  if (design.lhs_min_distance) out["lhs_min_distance_coded"] = *design.lhs_min_distance;
  for (auto it = design.details.begin(); it != design.details.end(); ++it) out[it.key()] = *it;
  out["factors"] = factors;
  out["runs"] = runs;
  return out;
}

std::string summary(const Design& design) {
  std::ostringstream s;
  s << design.kind;
  if (!design.ccd_type.empty()) s << " (" << design.ccd_type << ")";
  s << ": " << design.factors.size() << " factors, " << design.runs.size() << " runs (";
  bool first = true;
  for (auto t : {PointType::kFactorial, PointType::kAxial, PointType::kEdge, PointType::kLhs,
                 PointType::kCenter}) {
    if (design.count(t) == 0) continue;
    s << (first ? "" : ", ") << design.count(t) << " " << to_string(t);
    first = false;
  }
  s << ")";
  if (design.block_count() > 1) s << ", " << design.block_count() << " blocks";
  s << "\n";
  if (design.alpha) {
    s << "alpha = " << format_number(*design.alpha) << " (" << design.alpha_rule << ")\n";
  }
  if (design.lhs_min_distance) {
    s << "method " << design.lhs_method << ", smallest pairwise distance "
      << format_number(*design.lhs_min_distance) << " (coded units)\n";
  }
  if (design.details.contains("center_cube") &&
      (design.block_count() > 1 || design.alpha_rule == "orthogonal-blocking")) {
    s << "centre points: " << design.details["center_cube"].dump() << " in the cube block, "
      << design.details["center_star"].dump() << " in the star block\n";
  }
  for (std::size_t f = 0; f < design.factors.size(); ++f) {
    const Factor& x = design.factors[f];
    s << "  " << x.name << (x.unit.empty() ? "" : " [" + x.unit + "]") << ": "
      << format_number(x.low) << " .. " << format_number(x.high) << " at coded -1 .. +1";
    if (design.alpha && design.ccd_type != "inscribed" && *design.alpha != 1.0) {
      s << "; " << format_number(tidy(x.to_actual(-*design.alpha))) << " .. "
        << format_number(tidy(x.to_actual(*design.alpha))) << " at -alpha .. +alpha";
    }
    s << "\n";
  }
  s << "run order: "
    << (design.randomized ? "randomised (seed " + std::to_string(design.seed.value_or(0)) + ")"
                          : std::string("standard order"))
    << "\n";
  if (design.alias) {
    const auto& a = *design.alias;
    s << "factor letters:";
    for (std::size_t i = 0; i < design.factors.size() && i < 26; ++i) {
      s << " " << factor_letter(i) << "=" << design.factors[i].name;
    }
    s << "\n";
    if (!a.generators.empty()) {
      s << "generators:";
      for (const auto& g : a.generators) s << " " << g;
      s << "\n";
    }
    if (a.defining_relation.empty()) {
      s << "no aliasing (full factorial)\n";
    } else {
      s << "defining relation: I";
      for (const auto& w : a.defining_relation) s << " = " << w;
      s << "\nresolution " << roman(a.resolution) << "\n";
      s << "aliases (up to " << a.max_order << "-factor interactions):\n";
      for (const auto& [effect, list] : a.aliases) {
        s << "  " << effect;
        for (const auto& x : list) s << " = " << x;
        s << "\n";
      }
    }
  }
  return s.str();
}

char factor_letter(std::size_t i) {
  return static_cast<char>('A' + i);
}

Design read_design_csv(const std::string& path, const std::vector<Factor>& factors) {
  const core::CsvTable t = core::read_csv(path);
  Design d;
  d.factors = factors;
  const std::size_t c_std = t.column("std_order"), c_run = t.column("run_order"),
                    c_block = t.column("block"), c_type = t.column("point_type");
  std::vector<std::optional<std::size_t>> c_actual, c_coded;
  for (const auto& f : factors) {
    c_actual.push_back(t.find_column(f.name));
    c_coded.push_back(t.find_column(f.name + "_coded"));
    if (!c_actual.back() && !c_coded.back()) {
      throw InputError("design has no column for factor \"" + f.name + "\"", path,
                       "use the factors file the design was made with");
    }
  }
  auto integer = [&](std::size_t row, std::size_t col, int minimum) {
    const double v = t.number(row, col);
    if (v != std::floor(v) || v < minimum || v > 1e9) {
      throw InputError("column " + t.header[col] + " must be an integer >= " +
                           std::to_string(minimum) + ", got " + t.rows[row][col],
                       t.where(row), "fix the design file");
    }
    return static_cast<int>(v);
  };
  for (std::size_t i = 0; i < t.rows.size(); ++i) {
    Run r;
    r.std_order = integer(i, c_std, 1);
    r.run_order = integer(i, c_run, 1);
    r.block = integer(i, c_block, 1);
    r.type = parse_point_type(t.rows[i][c_type], t.where(i));
    for (std::size_t f = 0; f < factors.size(); ++f) {
      double coded;
      if (c_coded[f]) {
        coded = t.number(i, *c_coded[f]);
        if (c_actual[f]) {
          const double actual = t.number(i, *c_actual[f]);
          const double expect = factors[f].to_actual(coded);
          // Files hold 12 significant digits; 1e-9 of the range is far above that rounding.
          if (std::abs(actual - expect) >
              1e-9 * (std::abs(factors[f].high - factors[f].low) + std::abs(expect))) {
            throw InputError("factor " + factors[f].name + " is " + t.rows[i][*c_actual[f]] +
                                 " but its coded value " + t.rows[i][*c_coded[f]] + " means " +
                                 format_number(expect) + " with these factors",
                             t.where(i), "use the factors file the design was made with");
          }
        }
      } else {
        coded = factors[f].to_coded(t.number(i, *c_actual[f]));
      }
      r.coded.push_back(coded);
    }
    d.runs.push_back(std::move(r));
  }
  if (d.runs.empty()) {
    throw InputError("design has no runs", path, "give a design file with at least one row");
  }
  std::vector<int> orders;
  for (const auto& r : d.runs) orders.push_back(r.std_order);
  std::sort(orders.begin(), orders.end());
  if (std::adjacent_find(orders.begin(), orders.end()) != orders.end()) {
    throw InputError("std_order " +
                         std::to_string(*std::adjacent_find(orders.begin(), orders.end())) +
                         " appears twice",
                     path, "give every run its own std_order");
  }
  std::sort(d.runs.begin(), d.runs.end(),
            [](const Run& a, const Run& b) { return a.std_order < b.std_order; });
  d.kind = "design";
  return d;
}

}  // namespace icedrill::doe
