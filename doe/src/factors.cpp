#include "icedrill/doe/factors.h"

#include <cmath>
#include <cstdio>
#include <set>

#include "icedrill/core/error.h"
#include "icedrill/core/schema.h"

namespace icedrill::doe {

namespace {

using core::InputError;
using core::Json;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

// Names become CSV column names and terms in model formulas (Kp*Cp), so they are kept to
// identifier characters, and may not collide with the design file's own columns.
void check_name(const std::string& name, const std::string& where) {
  auto ident_start = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_';
  };
  auto ident = [&](char c) { return ident_start(c) || (c >= '0' && c <= '9'); };
  bool ok = !name.empty() && ident_start(name[0]);
  for (char c : name) ok = ok && ident(c);
  if (!ok) {
    throw InputError("invalid factor name \"" + name + "\"", where,
                     "use letters, digits and '_', starting with a letter or '_' (e.g. \"Kp\")");
  }
  static const std::set<std::string> reserved = {"std_order", "run_order", "block", "point_type"};
  if (reserved.count(name) != 0U) {
    throw InputError("factor name \"" + name + "\" is reserved for a design column", where,
                     "choose another name");
  }
  if (name.size() > 6 && name.compare(name.size() - 6, 6, "_coded") == 0) {
    throw InputError("factor name \"" + name + "\" ends in \"_coded\"", where,
                     "choose a name without that suffix (it marks coded design columns)");
  }
}

double positive_alpha(const Json& obj, const std::string& where) {
  const double a = core::require_number(obj, "alpha", where);
  if (!(a > 0)) {
    throw InputError("\"alpha\" must be > 0, got " + fmt(a), where,
                     "give the coded distance of the axial range ends (e.g. 2)");
  }
  return a;
}

Factor parse_one(const Json& f, std::size_t i, bool have_default_alpha, double default_alpha,
                 const std::string& source) {
  const std::string where = source + ": factors[" + std::to_string(i) + "]";
  if (!f.is_object()) {
    throw InputError("factors[" + std::to_string(i) + "] must be an object", source,
                     "write {\"name\": ..., \"unit\": ..., \"low\": ..., \"high\": ...}");
  }
  core::check_known_keys(
      f, {"name", "unit", "low", "high", "axial_low", "axial_high", "alpha", "description"}, where);
  Factor out;
  out.name = core::require_string(f, "name", where);
  check_name(out.name, where);
  const std::string named = source + ": factor \"" + out.name + "\"";
  out.unit = core::string_or(f, "unit", "", named);
  if (f.contains("description")) (void)core::require_string(f, "description", named);

  const bool has_lh = f.contains("low") || f.contains("high");
  const bool has_axial = f.contains("axial_low") || f.contains("axial_high");
  if (has_lh && has_axial) {
    throw InputError("factor \"" + out.name + "\" gives both low/high and axial_low/axial_high",
                     named, "give one form only (docs/factors.md)");
  }
  if (!has_lh && !has_axial) {
    throw InputError("missing field \"low\"", named,
                     "give \"low\" and \"high\" (actual values at coded -1/+1) or \"axial_low\", "
                     "\"axial_high\" and \"alpha\"");
  }
  if (has_lh) {
    if (f.contains("alpha")) {
      throw InputError("\"alpha\" given with low/high", named,
                       "\"alpha\" belongs to the axial_low/axial_high form; remove it");
    }
    for (const char* key : {"low", "high"}) {
      if (!f.contains(key)) {
        throw InputError(std::string("missing field \"") + key + "\"", named,
                         std::string("give \"") + key + "\": the actual value at coded " +
                             (key[0] == 'l' ? "-1" : "+1"));
      }
    }
    out.low = core::require_number(f, "low", named);
    out.high = core::require_number(f, "high", named);
    if (!(out.low < out.high)) {
      throw InputError("low (" + fmt(out.low) + ") must be less than high (" + fmt(out.high) + ")",
                       named, "give low < high (actual values at coded -1 and +1)");
    }
  } else {
    for (const char* key : {"axial_low", "axial_high"}) {
      if (!f.contains(key)) {
        throw InputError(std::string("missing field \"") + key + "\"", named,
                         std::string("give \"") + key + "\": the actual value at coded " +
                             (key[6] == 'l' ? "-alpha" : "+alpha"));
      }
    }
    const double alow = core::require_number(f, "axial_low", named);
    const double ahigh = core::require_number(f, "axial_high", named);
    if (!(alow < ahigh)) {
      throw InputError(
          "axial_low (" + fmt(alow) + ") must be less than axial_high (" + fmt(ahigh) + ")", named,
          "give axial_low < axial_high (actual values at coded -alpha/+alpha)");
    }
    double alpha = default_alpha;
    if (f.contains("alpha")) {
      alpha = positive_alpha(f, named);
    } else if (!have_default_alpha) {
      throw InputError("missing field \"alpha\"", named,
                       "give \"alpha\" (coded distance of axial_low/axial_high) in the factor or "
                       "at the top level");
    }
    const double centre = 0.5 * (alow + ahigh);
    const double half = 0.5 * (ahigh - alow) / alpha;
    out.low = centre - half;
    out.high = centre + half;
    if (!(out.low < out.high) || !std::isfinite(out.low) || !std::isfinite(out.high)) {
      throw InputError("the axial range gives no usable low/high", named,
                       "check axial_low, axial_high and alpha");
    }
  }
  return out;
}

}  // namespace

std::vector<Factor> parse_factors(const Json& doc, const std::string& source) {
  core::check_schema_version(doc, core::schema::kFactors, source);
  core::check_known_keys(doc, {"schema_version", "factors", "alpha", "description"}, source);
  if (doc.contains("description")) (void)core::require_string(doc, "description", source);
  const bool have_alpha = doc.contains("alpha");
  const double alpha = have_alpha ? positive_alpha(doc, source) : 0.0;
  const Json& list = core::require(doc, "factors", source);
  if (!list.is_array() || list.empty()) {
    throw InputError("\"factors\" must be a non-empty list", source,
                     "list at least one factor: \"factors\": [{\"name\": ...}, ...]");
  }
  std::vector<Factor> out;
  std::set<std::string> names;
  for (std::size_t i = 0; i < list.size(); ++i) {
    Factor f = parse_one(list[i], i, have_alpha, alpha, source);
    if (!names.insert(f.name).second) {
      throw InputError("duplicate factor name \"" + f.name + "\"",
                       source + ": factors[" + std::to_string(i) + "]",
                       "give every factor a unique name");
    }
    out.push_back(std::move(f));
  }
  return out;
}

std::vector<Factor> read_factors(const std::string& path) {
  return parse_factors(core::read_json_file(path), path);
}

core::Json factors_to_json(const std::vector<Factor>& factors) {
  Json list = Json::array();
  for (const auto& f : factors) {
    list.push_back({{"name", f.name}, {"unit", f.unit}, {"low", f.low}, {"high", f.high}});
  }
  return Json{{"schema_version", core::schema::kFactors}, {"factors", list}};
}

int find_factor(const std::vector<Factor>& factors, const std::string& name) {
  for (std::size_t i = 0; i < factors.size(); ++i) {
    if (factors[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace icedrill::doe
