// RFC 4180 CSV tables: reading with line and column in every error, writing with quoting
// only where needed. Cells are kept as text; typed access converts strictly.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace icedrill::core {

class CsvTable {
 public:
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::string source = "<memory>";     // file name used in error messages
  std::vector<std::size_t> row_lines;  // 1-based line where each row starts (parsed tables)

  // Index of a column, or nullopt.
  std::optional<std::size_t> find_column(std::string_view name) const;
  // Index of a column; InputError naming the file and the available columns if absent.
  std::size_t column(std::string_view name) const;
  // Strictly parsed number of a cell; InputError with file, line and column name otherwise.
  double number(std::size_t row, std::size_t col) const;
  // Whole numeric column by name.
  std::vector<double> numbers(std::string_view name) const;
  // "file:line" of a row, for messages.
  std::string where(std::size_t row) const;
};

// Parses CSV text. The first record is the header. Every record must have as many fields
// as the header; a quoted field may hold commas, quotes ("") and line breaks.
CsvTable parse_csv(std::string_view text, const std::string& source = "<memory>");
// Reads and parses a CSV file; InputError if it cannot be opened.
CsvTable read_csv(const std::string& path);
// Serialises with CRLF-free '\n' line ends, quoting fields that need it.
std::string to_csv(const CsvTable& table);
std::string csv_escape(std::string_view field);

}  // namespace icedrill::core
