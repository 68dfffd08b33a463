// Strict text-to-number conversion: the whole string must be a finite number.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace icedrill::core {

// nullopt unless `text` (surrounding spaces allowed) is a complete, finite number.
std::optional<double> try_parse_double(std::string_view text);
// As above; InputError "'<text>' is not a number, <where>, <todo>" otherwise.
double parse_double(std::string_view text, const std::string& where,
                    const std::string& todo = "give a finite number");
std::optional<long long> try_parse_int(std::string_view text);

// Splits "a=1,b=2" style lists on a separator, trimming spaces.
std::vector<std::string> split(std::string_view text, char sep);
std::string trim(std::string_view text);

}  // namespace icedrill::core
