#include "icedrill/core/json_io.h"

#include <gtest/gtest.h>

#include "icedrill/core/error.h"

using namespace icedrill::core;

TEST(JsonIo, MalformedJsonGivesLineAndColumn) {
  try {
    parse_json("{\n  \"a\": 1,\n  \"b\": ]\n}", "x.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("x.json:3:8"), std::string::npos) << e.what();
  }
}

TEST(JsonIo, SchemaVersion) {
  EXPECT_NO_THROW(check_schema_version(parse_json(R"({"schema_version": 1})"), 1, "f"));
  EXPECT_THROW(check_schema_version(parse_json(R"({"schema_version": 7})"), 1, "f"), InputError);
  EXPECT_THROW(check_schema_version(parse_json(R"({"x": 7})"), 1, "f"), InputError);
}

TEST(JsonIo, UnknownKeysAndTypedAccess) {
  auto j = parse_json(R"({"name": "Kp", "low": 1, "bogus": 2})");
  try {
    check_known_keys(j, {"name", "low"}, "factors[0]");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bogus"), std::string::npos);
  }
  EXPECT_EQ(require_string(j, "name", "w"), "Kp");
  EXPECT_DOUBLE_EQ(require_number(j, "low", "w"), 1.0);
  EXPECT_THROW(require_number(j, "name", "w"), InputError);
  EXPECT_THROW(require(j, "high", "w"), InputError);
  EXPECT_DOUBLE_EQ(number_or(j, "high", 3.0, "w"), 3.0);
}
