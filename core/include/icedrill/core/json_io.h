// JSON reading with line and column in parse errors, strict key checking and the
// `schema_version` contract that every icedrill file carries.
#pragma once

#include <initializer_list>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace icedrill::core {

using Json = nlohmann::json;

// Parses JSON text; InputError "malformed JSON ..., <source>:<line>:<column>, ..." on failure.
Json parse_json(std::string_view text, const std::string& source = "<memory>");
// Reads and parses a JSON file.
Json read_json_file(const std::string& path);

// Requires obj["schema_version"] to equal `supported`; InputError naming the file otherwise.
void check_schema_version(const Json& obj, int supported, const std::string& source);

// InputError naming the first key of `obj` that is not in `allowed`.
void check_known_keys(const Json& obj, std::initializer_list<std::string_view> allowed,
                      const std::string& where);

// Typed field access with messages that name the field path: `where` is e.g.
// "factors.json: factors[2]" and the key is appended.
const Json& require(const Json& obj, const std::string& key, const std::string& where);
double require_number(const Json& obj, const std::string& key, const std::string& where);
std::string require_string(const Json& obj, const std::string& key, const std::string& where);
double number_or(const Json& obj, const std::string& key, double fallback,
                 const std::string& where);
std::string string_or(const Json& obj, const std::string& key, const std::string& fallback,
                      const std::string& where);

}  // namespace icedrill::core
