// Response-surface data from a table (CSV, or JSON rows): which columns are factors, which is
// the response, what labels the runs. Selection rules (documented in docs/surrogate.md):
// explicit factor columns (a factors file or --factors-columns) win; otherwise, if the table
// has `<name>_coded` columns (an `icedrill design` file) the factors are those names;
// otherwise every numeric column except the response, bookkeeping columns (run, std_order,
// run_order, block, point_type, *_coded), columns with '@' (results.csv response names) and
// ignored columns.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "icedrill/core/csv.h"
#include "icedrill/surrogate/coding.h"
#include "icedrill/surrogate/response_surface.h"

namespace icedrill::surrogate {

struct DataSelection {
  std::string response;                     // required
  std::vector<std::string> factor_columns;  // explicit factors, in this order (optional)
  std::vector<FactorCoding> coding;         // coding per factor (from a factors file), optional
  std::vector<std::string> ignore;          // columns never used as factors
  std::string run_column = "run";           // labels runs when present
};

struct LoadedData {
  RsmData data;
  // Numeric columns that are neither factors nor bookkeeping nor the response: the table's
  // other responses, used by the identical-response check.
  std::vector<std::string> other_response_names;
  Eigen::MatrixXd other_responses;       // n × (number of other responses)
  std::vector<std::string> factor_rule;  // how the factors were chosen, for the report
};

// Builds the data; InputError for a missing column, a non-number in the response or a
// factor, a constant factor, or fewer than 2 runs.
LoadedData select_data(const core::CsvTable& table, const DataSelection& sel);

// Reads a CSV file, or a JSON file holding a list of row objects (or {"rows": [...]}),
// into a table (JSON numbers become text cells).
core::CsvTable read_table(const std::string& path);

}  // namespace icedrill::surrogate
