// The heat side's part of run.h5 (docs/heat.md, "HDF5 layout"): /heat with the time series
// of every lane, the drill elements' temperatures and the end-of-run results as JSON.
#include <hdf5.h>

#include <cctype>
#include <string>
#include <type_traits>
#include <vector>

#include "heat_series.h"
#include "heat_term.h"
#include "icedrill/core/error.h"

namespace icedrill::engine::heat {

static_assert(std::is_same_v<hid_t, std::int64_t>, "heat_model.h passes hid_t as int64_t");

namespace {

void check(herr_t status, const std::string& what) {
  if (status < 0) throw core::InternalError("HDF5: could not write " + what);
}

hid_t checked(hid_t id, const std::string& what) {
  if (id < 0) throw core::InternalError("HDF5: could not create " + what);
  return id;
}

void write_array(hid_t where, const std::string& name, const std::vector<double>& data,
                 std::vector<hsize_t> dims) {
  const hid_t space = checked(H5Screate_simple(int(dims.size()), dims.data(), nullptr), name);
  const hid_t set = checked(H5Dcreate2(where, name.c_str(), H5T_NATIVE_DOUBLE, space, H5P_DEFAULT,
                                       H5P_DEFAULT, H5P_DEFAULT),
                            name);
  if (!data.empty())
    check(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), name);
  H5Dclose(set);
  H5Sclose(space);
}

void write_string_attr(hid_t where, const std::string& name, const std::string& value) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.empty() ? 1 : value.size());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t attr =
      checked(H5Acreate2(where, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), name);
  check(H5Awrite(attr, type, value.empty() ? "" : value.data()), name);
  H5Aclose(attr);
  H5Sclose(space);
  H5Tclose(type);
}

std::string safe(const std::string& name) {
  std::string s;
  for (char ch : name)
    s += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-') ? ch : '_';
  return s;
}

}  // namespace

void write_heat_hdf5(std::int64_t file, const SeriesStore& series,
                     const std::vector<LaneResult>& results) {
  const hid_t heat =
      checked(H5Gcreate2(file, "heat", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/heat");
  core::Json summary = core::Json::array();
  for (const auto& r : results) summary.push_back(r.to_json());
  write_string_attr(heat, "results_json", summary.dump());
  write_string_attr(heat, "lanes_json", core::Json(series.lane_names).dump());
  const hsize_t records = series.time.size();
  write_array(heat, "time_s", series.time, {records});
  const hid_t lanes =
      checked(H5Gcreate2(heat, "lanes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "/heat/lanes");
  const std::size_t L = std::size_t(series.lanes), E = std::size_t(series.elements);
  for (std::size_t l = 0; l < L; ++l) {
    const std::string gname = safe(series.lane_names[l]);
    const hid_t g =
        checked(H5Gcreate2(lanes, gname.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), gname);
    write_string_attr(g, "name", series.lane_names[l]);
    for (std::size_t c = 0; c < series.columns.size(); ++c) {
      std::vector<double> v(records);
      for (std::size_t k = 0; k < records; ++k) v[k] = series.values[c][k * L + l];
      write_array(g, series.columns[c], v, {records});
    }
    std::vector<double> d(records * E);
    for (std::size_t k = 0; k < records; ++k)
      for (std::size_t e = 0; e < E; ++e) d[k * E + e] = series.drill[(k * E + e) * L + l];
    write_array(g, "drill_elements_c", d, {records, E});
    H5Gclose(g);
  }
  H5Gclose(lanes);
  H5Gclose(heat);
}

}  // namespace icedrill::engine::heat
