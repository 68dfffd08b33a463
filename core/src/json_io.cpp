#include "icedrill/core/json_io.h"

#include <cmath>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"

namespace icedrill::core {

Json parse_json(std::string_view text, const std::string& source) {
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    // Convert the byte offset nlohmann reports into line and column.
    std::size_t byte = e.byte == 0 ? 0 : e.byte - 1;
    if (byte > text.size()) byte = text.size();
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i < byte; ++i) {
      if (text[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    std::string detail = e.what();
    // Keep only nlohmann's human part: "...: syntax error while parsing ... - <reason>".
    if (auto pos = detail.find(" - "); pos != std::string::npos) detail = detail.substr(pos + 3);
    throw InputError("malformed JSON (" + detail + ")",
                     source + ":" + std::to_string(line) + ":" + std::to_string(col),
                     "fix the JSON syntax there");
  } catch (const Json::out_of_range& e) {
    // nlohmann reports a number beyond the range of a double (1e999) this way, without a
    // position; it is still bad input, not an internal failure.
    std::string detail = e.what();
    if (auto pos = detail.find("] "); pos != std::string::npos) detail = detail.substr(pos + 2);
    throw InputError("malformed JSON (" + detail + ")", source,
                     "give numbers within the range of a double (about 1.8e308)");
  }
}

Json read_json_file(const std::string& path) {
  return parse_json(read_text_file(path), path);
}

void check_schema_version(const Json& obj, int supported, const std::string& source) {
  if (!obj.is_object()) {
    throw InputError("expected a JSON object at the top level", source,
                     "see the format's documentation in docs/");
  }
  auto it = obj.find("schema_version");
  if (it == obj.end()) {
    throw InputError("missing \"schema_version\"", source,
                     "add \"schema_version\": " + std::to_string(supported));
  }
  if (!it->is_number_integer() || it->get<long long>() != supported) {
    throw InputError("unsupported schema_version " + it->dump(), source,
                     "this icedrill reads schema_version " + std::to_string(supported));
  }
}

void check_known_keys(const Json& obj, std::initializer_list<std::string_view> allowed,
                      const std::string& where) {
  if (!obj.is_object()) return;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (auto a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string list;
      for (auto a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      throw InputError("unknown key \"" + it.key() + "\"", where, "allowed keys are: " + list);
    }
  }
}

const Json& require(const Json& obj, const std::string& key, const std::string& where) {
  if (!obj.is_object()) throw InputError("expected a JSON object", where, "see docs/");
  auto it = obj.find(key);
  if (it == obj.end()) {
    throw InputError("missing field \"" + key + "\"", where, "add it");
  }
  return *it;
}

double require_number(const Json& obj, const std::string& key, const std::string& where) {
  const Json& v = require(obj, key, where);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw InputError("field \"" + key + "\" must be a finite number, got " + v.dump(), where,
                     "give a number");
  }
  return v.get<double>();
}

std::string require_string(const Json& obj, const std::string& key, const std::string& where) {
  const Json& v = require(obj, key, where);
  if (!v.is_string()) {
    throw InputError("field \"" + key + "\" must be a string, got " + v.dump(), where,
                     "give a string in quotes");
  }
  return v.get<std::string>();
}

double number_or(const Json& obj, const std::string& key, double fallback,
                 const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  return require_number(obj, key, where);
}

std::string string_or(const Json& obj, const std::string& key, const std::string& fallback,
                      const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) return fallback;
  return require_string(obj, key, where);
}

}  // namespace icedrill::core
