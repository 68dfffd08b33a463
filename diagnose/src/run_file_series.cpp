#include "icedrill/diagnose/run_file_series.h"

#include <hdf5.h>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "icedrill/core/error.h"
#include "icedrill/core/json_io.h"

namespace icedrill::diagnose {
namespace {

// Closes an HDF5 handle at scope exit.
struct Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  ~Handle() {
    if (id >= 0 && close) close(id);
  }
};

std::string read_string_attr(hid_t obj, const char* name, const std::string& path) {
  Handle a{H5Aopen(obj, name, H5P_DEFAULT), H5Aclose};
  if (a.id < 0)
    throw core::InputError(std::string("run file has no attribute ") + name, path,
                           "give a run file written by icedrill simulate with heat");
  Handle type{H5Aget_type(a.id), H5Tclose};
  if (H5Tis_variable_str(type.id) > 0) {
    char* buf = nullptr;
    Handle mem{H5Tcopy(H5T_C_S1), H5Tclose};
    H5Tset_size(mem.id, H5T_VARIABLE);
    if (H5Aread(a.id, mem.id, &buf) < 0 || buf == nullptr)
      throw core::InputError(std::string("cannot read attribute ") + name, path, "check the file");
    std::string s(buf);
    H5free_memory(buf);
    return s;
  }
  const std::size_t n = H5Tget_size(type.id);
  std::string s(n, '\0');
  if (H5Aread(a.id, type.id, s.data()) < 0)
    throw core::InputError(std::string("cannot read attribute ") + name, path, "check the file");
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

std::vector<double> read_doubles(hid_t where, const std::string& name, const std::string& path,
                                 std::size_t* cols = nullptr) {
  Handle d{H5Dopen2(where, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (d.id < 0)
    throw core::InputError("run file lacks dataset " + name, path,
                           "give a run file written by icedrill simulate with heat");
  Handle sp{H5Dget_space(d.id), H5Sclose};
  const int rank = H5Sget_simple_extent_ndims(sp.id);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(sp.id, dims, nullptr);
  const std::size_t total = std::size_t(dims[0]) * (rank == 2 ? std::size_t(dims[1]) : 1);
  if (cols) *cols = rank == 2 ? std::size_t(dims[1]) : 1;
  std::vector<double> v(total);
  if (total && H5Dread(d.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw core::InputError("cannot read dataset " + name, path, "check the file");
  return v;
}

std::string safe(const std::string& name) {
  std::string s;
  for (char ch : name)
    s += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-') ? ch : '_';
  return s;
}

}  // namespace

std::vector<std::pair<std::string, Series>> read_run_heat_series(const std::string& path) {
  H5E_auto2_t old_func = nullptr;
  void* old_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &old_func, &old_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become InputErrors, not stderr noise
  struct Restore {
    H5E_auto2_t f;
    void* d;
    ~Restore() { H5Eset_auto2(H5E_DEFAULT, f, d); }
  } restore{old_func, old_data};
  Handle file{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (file.id < 0)
    throw core::InputError("cannot open the run file", path,
                           "give an HDF5 run.h5 of icedrill simulate");
  Handle heat{H5Gopen2(file.id, "heat", H5P_DEFAULT), H5Gclose};
  if (heat.id < 0)
    throw core::InputError("the run file has no /heat group", path,
                           "simulate a scenario with a heat section");
  const core::Json names = core::parse_json(read_string_attr(heat.id, "lanes_json", path), path);
  const std::vector<double> time = read_doubles(heat.id, "time_s", path);
  std::vector<std::pair<std::string, Series>> out;
  for (const auto& n : names) {
    const std::string lane = n.get<std::string>();
    Handle g{H5Gopen2(heat.id, ("lanes/" + safe(lane)).c_str(), H5P_DEFAULT), H5Gclose};
    if (g.id < 0)
      throw core::InputError("run file lacks /heat/lanes/" + safe(lane), path, "check the file");
    Series s;
    s.time_s = time;
    const std::pair<const char*, const char*> columns[] = {
        {"bit", "bit_sensor_c"},        {"bit_element", "bit_element_c"},
        {"sample", "sample_mean_c"},    {"sample_min", "sample_min_c"},
        {"sample_max", "sample_max_c"}, {"sample_peak", "collected_peak_c"}};
    for (const auto& [sensor, column] : columns) {
      s.sensors_c[sensor] = read_doubles(g.id, column, path);
      if (s.sensors_c[sensor].size() != time.size())
        throw core::InputError(std::string("dataset ") + column + " has the wrong length", path,
                               "check the file");
    }
    std::size_t elements = 0;
    const std::vector<double> d = read_doubles(g.id, "drill_elements_c", path, &elements);
    if (d.size() != time.size() * elements)
      throw core::InputError("drill_elements_c has the wrong shape", path, "check the file");
    for (std::size_t e = 0; e < elements; ++e) {
      auto& v = s.sensors_c["element_" + std::to_string(e)];
      for (std::size_t k = 0; k < time.size(); ++k) v.push_back(d[k * elements + e]);
    }
    out.emplace_back(lane, std::move(s));
  }
  return out;
}

std::string series_to_csv(const Series& series) {
  std::vector<std::string> keep;
  // Natural order: bit, bit_element, sample*, element_0, element_1, ... element_10.
  std::vector<std::string> names;
  for (const char* n : {"bit", "bit_element", "sample", "sample_min", "sample_max", "sample_peak"})
    if (series.sensors_c.count(n)) names.push_back(n);
  for (std::size_t e = 0; series.sensors_c.count("element_" + std::to_string(e)); ++e)
    names.push_back("element_" + std::to_string(e));
  for (const auto& n : names) {
    bool finite = true;
    for (double v : series.sensors_c.at(n)) finite = finite && std::isfinite(v);
    if (finite) keep.push_back(n);
  }
  std::ostringstream s;
  s << "time_s";
  for (const auto& n : keep) s << "," << n << "_c";
  s << "\n";
  char buf[64];
  for (std::size_t k = 0; k < series.time_s.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.9g", series.time_s[k]);
    s << buf;
    for (const auto& n : keep) {
      std::snprintf(buf, sizeof buf, "%.12g", series.sensors_c.at(n)[k]);
      s << "," << buf;
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace icedrill::diagnose
