#include "icedrill/surrogate/dataset.h"

#include <algorithm>
#include <cstdio>

#include "icedrill/core/error.h"
#include "icedrill/core/json_io.h"
#include "icedrill/core/parse.h"

namespace icedrill::surrogate {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_bookkeeping(const std::string& c) {
  return c == "run" || c == "std_order" || c == "run_order" || c == "block" || c == "point_type" ||
         ends_with(c, "_coded");
}

bool column_is_numeric(const core::CsvTable& t, std::size_t c) {
  if (t.rows.empty()) return false;
  for (const auto& row : t.rows)
    if (!core::try_parse_double(row[c])) return false;
  return true;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

LoadedData select_data(const core::CsvTable& table, const DataSelection& sel) {
  LoadedData out;
  RsmData& d = out.data;
  d.source = table.source;
  d.response = sel.response;
  if (sel.response.empty()) {
    throw core::InputError("no response column given", "--response",
                           "name the response column, e.g. --response bit");
  }
  const std::size_t rc = table.column(sel.response);
  const std::size_t n = table.rows.size();
  if (n < 2) {
    throw core::InputError("the data has " + std::to_string(n) + " runs", table.source,
                           "a response surface needs at least 2 runs (more than its terms)");
  }
  for (const auto& ig : sel.ignore) (void)table.column(ig);  // a typo in --ignore is an error
  std::vector<std::string> factors = sel.factor_columns;
  if (!factors.empty()) {
    out.factor_rule.push_back("factors given explicitly");
  } else {
    for (const auto& h : table.header) {
      if (ends_with(h, "_coded")) {
        const std::string base = h.substr(0, h.size() - 6);
        if (table.find_column(base) && base != sel.response && !contains(sel.ignore, base))
          factors.push_back(base);
      }
    }
    if (!factors.empty()) {
      out.factor_rule.push_back("factors are the columns with a matching <name>_coded column");
    } else {
      for (std::size_t c = 0; c < table.header.size(); ++c) {
        const auto& h = table.header[c];
        if (c == rc || is_bookkeeping(h) || h.find('@') != std::string::npos ||
            contains(sel.ignore, h) || !column_is_numeric(table, c))
          continue;
        factors.push_back(h);
      }
      out.factor_rule.push_back(
          "factors are all numeric columns except the response, run/std_order/run_order/block/"
          "point_type/*_coded, names with '@' and --ignore");
    }
  }
  if (factors.empty()) {
    throw core::InputError("no factor columns found", table.source,
                           "name them with --factors FILE or --factors-columns A,B,C");
  }
  if (contains(factors, sel.response)) {
    throw core::InputError("column '" + sel.response + "' is both the response and a factor",
                           table.source, "choose another response or drop it from the factors");
  }
  const auto k = static_cast<Eigen::Index>(factors.size());
  d.actual.resize(static_cast<Eigen::Index>(n), k);
  d.y.resize(static_cast<Eigen::Index>(n));
  for (Eigen::Index j = 0; j < k; ++j) {
    const std::size_t c = table.column(factors[j]);
    for (std::size_t i = 0; i < n; ++i)
      d.actual(static_cast<Eigen::Index>(i), j) = table.number(i, c);
  }
  for (std::size_t i = 0; i < n; ++i) d.y(static_cast<Eigen::Index>(i)) = table.number(i, rc);
  const auto run_col = table.find_column(sel.run_column);
  for (std::size_t i = 0; i < n; ++i)
    d.runs.push_back(run_col ? core::trim(table.rows[i][*run_col]) : std::to_string(i + 1));
  if (!sel.coding.empty()) {
    for (const auto& f : factors) {
      auto it = std::find_if(sel.coding.begin(), sel.coding.end(),
                             [&](const FactorCoding& c) { return c.name == f; });
      if (it == sel.coding.end()) {
        throw core::InputError("factor '" + f + "' has no coding in the factors file", table.source,
                               "add it to the factors file");
      }
      d.factors.push_back(*it);
    }
  } else {
    d.factors = coding_from_data(factors, d.actual, table.source);
  }
  // Other numeric columns: the table's other responses.
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const auto& h = table.header[c];
    if (c == rc || is_bookkeeping(h) || contains(factors, h) || contains(sel.ignore, h)) continue;
    if (!column_is_numeric(table, c)) continue;
    out.other_response_names.push_back(h);
  }
  out.other_responses.resize(static_cast<Eigen::Index>(n),
                             static_cast<Eigen::Index>(out.other_response_names.size()));
  for (std::size_t o = 0; o < out.other_response_names.size(); ++o) {
    const std::size_t c = table.column(out.other_response_names[o]);
    for (std::size_t i = 0; i < n; ++i)
      out.other_responses(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(o)) =
          table.number(i, c);
  }
  return out;
}

core::CsvTable read_table(const std::string& path) {
  if (!ends_with(path, ".json")) return core::read_csv(path);
  core::Json doc = core::read_json_file(path);
  const core::Json* rows = &doc;
  if (doc.is_object()) rows = &core::require(doc, "rows", path);
  if (!rows->is_array() || rows->empty() || !(*rows)[0].is_object()) {
    throw core::InputError("expected a list of row objects", path,
                           "write [{\"Kp\": 1, \"bit\": -51.2}, ...] or {\"rows\": [...]}");
  }
  core::CsvTable t;
  t.source = path;
  for (auto it = (*rows)[0].begin(); it != (*rows)[0].end(); ++it) t.header.push_back(it.key());
  for (std::size_t r = 0; r < rows->size(); ++r) {
    const auto& obj = (*rows)[r];
    std::vector<std::string> cells;
    for (const auto& h : t.header) {
      const std::string w = path + ": rows[" + std::to_string(r) + "]";
      const auto& v = core::require(obj, h, w);
      if (v.is_string()) {
        cells.push_back(v.get<std::string>());
      } else if (v.is_number()) {
        char b[40];
        std::snprintf(b, sizeof b, "%.17g", v.get<double>());
        cells.push_back(b);
      } else {
        cells.push_back(v.dump());
      }
    }
    t.rows.push_back(cells);
    t.row_lines.push_back(r + 1);
  }
  return t;
}

}  // namespace icedrill::surrogate
