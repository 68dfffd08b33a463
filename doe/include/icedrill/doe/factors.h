// Experimental factors and their coding: each factor maps an actual range onto the coded
// interval [-1, +1]. Read from a factors file (docs/factors.md) and shared by the design,
// surrogate and campaign code, so that every module codes factors the same way.
#pragma once

#include <string>
#include <vector>

#include "icedrill/core/json_io.h"

namespace icedrill::doe {

struct Factor {
  std::string name, unit;
  double low = -1, high = 1;  // actual values at coded -1 / +1

  double center() const { return 0.5 * (low + high); }
  double half_range() const { return 0.5 * (high - low); }
  // coded = (actual - centre) / half_range; actual = centre + coded * half_range.
  double to_coded(double actual) const { return (actual - center()) / half_range(); }
  double to_actual(double coded) const { return center() + coded * half_range(); }
};

// Parses and validates a factors document (schema_version 1, docs/factors.md). `source`
// names the file in error messages. Throws core::InputError on any invalid content.
std::vector<Factor> parse_factors(const core::Json& doc, const std::string& source);
// Reads a factors file; throws core::InputError if it cannot be read or is invalid.
std::vector<Factor> read_factors(const std::string& path);

// The factors as a schema_version 1 document in the low/high form (round-trips through
// parse_factors).
core::Json factors_to_json(const std::vector<Factor>& factors);

// Index of a factor by name, or -1.
int find_factor(const std::vector<Factor>& factors, const std::string& name);

}  // namespace icedrill::doe
