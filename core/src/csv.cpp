#include "icedrill/core/csv.h"

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/parse.h"

namespace icedrill::core {

std::optional<std::size_t> CsvTable::find_column(std::string_view name) const {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return i;
  }
  return std::nullopt;
}

std::size_t CsvTable::column(std::string_view name) const {
  if (auto i = find_column(name)) return *i;
  std::string cols;
  for (const auto& h : header) cols += (cols.empty() ? "" : ", ") + h;
  throw InputError("column '" + std::string(name) + "' not found",
                   source + " (columns: " + cols + ")", "check the column name");
}

std::string CsvTable::where(std::size_t row) const {
  std::size_t line = row < row_lines.size() ? row_lines[row] : row + 2;
  return source + ":" + std::to_string(line);
}

double CsvTable::number(std::size_t row, std::size_t col) const {
  const std::string& cell = rows.at(row).at(col);
  if (auto v = try_parse_double(cell)) return *v;
  throw InputError("'" + cell + "' in column '" + header.at(col) + "' is not a finite number",
                   where(row), "give a number in every cell of that column");
}

std::vector<double> CsvTable::numbers(std::string_view name) const {
  const std::size_t c = column(name);
  std::vector<double> out(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) out[r] = number(r, c);
  return out;
}

CsvTable parse_csv(std::string_view text, const std::string& source) {
  CsvTable table;
  table.source = source;
  std::vector<std::vector<std::string>> records;
  std::vector<std::size_t> lines;
  std::vector<std::string> record;
  std::string field;
  std::size_t line = 1, col = 1, record_line = 1;
  bool in_quotes = false, field_was_quoted = false, any = false;
  std::size_t quote_line = 0, quote_col = 0;

  auto end_field = [&] {
    record.push_back(field_was_quoted ? field : trim(field));
    field.clear();
    field_was_quoted = false;
  };
  auto end_record = [&] {
    end_field();
    // Skip blank lines entirely.
    if (!(record.size() == 1 && record[0].empty())) {
      records.push_back(std::move(record));
      lines.push_back(record_line);
    }
    record.clear();
  };

  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    any = true;
    if (in_quotes) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
          ++col;
        } else {
          in_quotes = false;
        }
      } else {
        field += ch;
        if (ch == '\n') {
          ++line;
          col = 0;
        }
      }
    } else if (ch == '"') {
      if (!trim(field).empty() || field_was_quoted) {
        throw InputError("unexpected quote inside an unquoted field",
                         source + ":" + std::to_string(line) + ":" + std::to_string(col),
                         "quote the whole field and double inner quotes (RFC 4180)");
      }
      field.clear();
      in_quotes = true;
      field_was_quoted = true;
      quote_line = line;
      quote_col = col;
    } else if (ch == ',') {
      end_field();
    } else if (ch == '\r') {
      // CRLF line ends: the '\n' ends the record.
    } else if (ch == '\n') {
      end_record();
      ++line;
      col = 0;
      record_line = line;
    } else {
      if (field_was_quoted) {
        throw InputError("text after a closing quote",
                         source + ":" + std::to_string(line) + ":" + std::to_string(col),
                         "put a comma after the quoted field");
      }
      field += ch;
    }
    ++col;
  }
  if (in_quotes) {
    throw InputError("unterminated quoted field",
                     source + ":" + std::to_string(quote_line) + ":" + std::to_string(quote_col),
                     "close the quote");
  }
  if (any && (!field.empty() || !record.empty() || field_was_quoted)) end_record();
  if (records.empty()) {
    throw InputError("CSV file is empty", source, "give a header row and data rows");
  }
  table.header = std::move(records[0]);
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    if (table.header[c].empty()) {
      throw InputError("empty column name in the header (column " + std::to_string(c + 1) + ")",
                       source + ":" + std::to_string(lines[0]), "name every column");
    }
    for (std::size_t d = 0; d < c; ++d) {
      if (table.header[d] == table.header[c]) {
        throw InputError("duplicate column name '" + table.header[c] + "'",
                         source + ":" + std::to_string(lines[0]), "give each column its own name");
      }
    }
  }
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() != table.header.size()) {
      throw InputError("row has " + std::to_string(records[r].size()) +
                           " fields but the header has " + std::to_string(table.header.size()),
                       source + ":" + std::to_string(lines[r]), "give every row the same columns");
    }
    table.rows.push_back(std::move(records[r]));
    table.row_lines.push_back(lines[r]);
  }
  return table;
}

CsvTable read_csv(const std::string& path) {
  return parse_csv(read_text_file(path), path);
}

std::string csv_escape(std::string_view f) {
  bool needs = f.find_first_of(",\"\n\r") != std::string_view::npos ||
               (!f.empty() && (f.front() == ' ' || f.back() == ' '));
  if (!needs) return std::string(f);
  std::string out = "\"";
  for (char c : f) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string to_csv(const CsvTable& table) {
  std::string out;
  auto write_row = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i) out += ',';
      out += csv_escape(row[i]);
    }
    out += '\n';
  };
  write_row(table.header);
  for (const auto& r : table.rows) write_row(r);
  return out;
}

}  // namespace icedrill::core
