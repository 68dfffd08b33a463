#include "icedrill/core/csv.h"

#include <gtest/gtest.h>

#include "icedrill/core/error.h"

using namespace icedrill::core;

TEST(Csv, ParsesQuotedFieldsPerRfc4180) {
  auto t = parse_csv("a,b,c\n1,\"x, y\",\"he said \"\"hi\"\"\"\n2,\"multi\nline\",3\n", "t.csv");
  ASSERT_EQ(t.header.size(), 3u);
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][1], "x, y");
  EXPECT_EQ(t.rows[0][2], "he said \"hi\"");
  EXPECT_EQ(t.rows[1][1], "multi\nline");
  EXPECT_EQ(t.row_lines[1], 3u);
}

TEST(Csv, RoundTripsThroughWriter) {
  CsvTable t;
  t.header = {"name", "note"};
  t.rows = {{"a", "1,2"}, {"b", "say \"x\""}, {"c", "plain"}};
  auto back = parse_csv(to_csv(t));
  EXPECT_EQ(back.header, t.header);
  EXPECT_EQ(back.rows, t.rows);
}

TEST(Csv, CrLfLineEndsAndBlankLines) {
  auto t = parse_csv("a,b\r\n1,2\r\n\r\n3,4\r\n");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[1][1], "4");
}

TEST(Csv, ErrorsNameLineAndColumn) {
  try {
    parse_csv("a,b\n1,2\n3\n", "f.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("f.csv:3"), std::string::npos) << e.what();
    EXPECT_EQ(e.exit_code(), 2);
  }
  try {
    parse_csv("a,b\n1,\"open\n", "g.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("g.csv:2:3"), std::string::npos) << e.what();
  }
}

TEST(Csv, StrictNumbers) {
  auto t = parse_csv("x\n1.5\n2e3\nabc\nnan\n", "n.csv");
  EXPECT_DOUBLE_EQ(t.number(0, 0), 1.5);
  EXPECT_DOUBLE_EQ(t.number(1, 0), 2000.0);
  EXPECT_THROW(t.number(2, 0), InputError);
  EXPECT_THROW(t.number(3, 0), InputError);
  EXPECT_THROW(t.column("y"), InputError);
}
