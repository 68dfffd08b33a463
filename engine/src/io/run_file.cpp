#include "icedrill/engine/run_file.h"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <sstream>

#include "icedrill/core/atomic_file.h"
#include "icedrill/core/error.h"
#include "icedrill/core/schema.h"

namespace icedrill::engine {

void Series::add(const std::string& name, double v) {
  auto it = columns.find(name);
  if (it == columns.end()) {
    names.push_back(name);
    it = columns.emplace(name, std::vector<double>{}).first;
  }
  it->second.push_back(v);
}

std::size_t Series::rows() const {
  return columns.empty() ? 0 : columns.begin()->second.size();
}

namespace {

void check(herr_t e, const char* what) {
  if (e < 0) throw core::InternalError(std::string("HDF5 failure: ") + what);
}

void write_doubles(hid_t loc, const std::string& name, const double* data, hsize_t rows,
                   hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  const hid_t ds =
      H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) throw core::InternalError("HDF5: cannot create dataset " + name);
  check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name.c_str());
  H5Dclose(ds);
  H5Sclose(space);
}

void write_ints(hid_t loc, const std::string& name, const std::int32_t* data, hsize_t rows) {
  const hid_t space = H5Screate_simple(1, &rows, nullptr);
  const hid_t ds =
      H5Dcreate2(loc, name.c_str(), H5T_STD_I32LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Dwrite(ds, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name.c_str());
  H5Dclose(ds);
  H5Sclose(space);
}

void attr_double(hid_t loc, const std::string& name, double v) {
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(loc, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, &v), name.c_str());
  H5Aclose(a);
  H5Sclose(space);
}

void attr_string(hid_t loc, const std::string& name, const std::string& v) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(1, v.size()));
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, type, v.c_str()), name.c_str());
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
}

void dataset_string(hid_t loc, const std::string& name, const std::string& v) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, std::max<std::size_t>(1, v.size()));
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t ds =
      H5Dcreate2(loc, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.c_str()), name.c_str());
  H5Dclose(ds);
  H5Sclose(space);
  H5Tclose(type);
}

std::string snap_name(std::size_t k) {
  char b[32];
  std::snprintf(b, sizeof b, "%06zu", k);
  return b;
}

}  // namespace

RunFileWriter::RunFileWriter(const std::string& path) : path_(path) {
  core::check_output_file(path);
  temp_ = core::temp_path_for(path).string();
  // The HDF5 1.8 object format or later: an attribute of the original format must fit the
  // object header (64 KiB), which the scenario or the lanes' end-of-run results of a campaign
  // with many lanes outgrow (54 lanes: about 65 KB of results); later formats store large
  // attributes outside the header.
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
  // A failure is reported by the error below, not by HDF5's own error stack on stderr.
  H5E_auto2_t report = nullptr;
  void* report_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &report, &report_data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fcreate(temp_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Eset_auto2(H5E_DEFAULT, report, report_data);
  H5Pclose(fapl);
  if (file_ < 0)
    throw core::InputError("cannot create the run file " + path, "output path",
                           "check that the folder exists and is writable");
  H5Gclose(H5Gcreate2(file_, "/snapshots", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
}

RunFileWriter::~RunFileWriter() {
  if (!committed_) {
    if (file_ >= 0) H5Fclose(file_);
    core::discard_temp(temp_);
  }
}

std::int64_t RunFileWriter::file_id() const {
  return file_;
}

void RunFileWriter::write_meta(const std::string& scenario_json, const std::string& version,
                               const std::map<std::string, double>& numbers) {
  const hid_t g = H5Gcreate2(file_, "/meta", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  attr_double(g, "schema_version", core::schema::kRunFile);
  attr_string(g, "icedrill_version", version);
  dataset_string(g, "scenario", scenario_json);
  for (const auto& [k, v] : numbers) attr_double(g, k, v);
  H5Gclose(g);
}

void RunFileWriter::add_snapshot(
    double t, const Particles& p, double tip_z, double angle,
    const std::vector<std::pair<std::string, std::vector<double>>>& fields) {
  const std::size_t n = p.size();
  particles_ = n;
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[static_cast<std::size_t>(p.id[i])] = i;
  std::vector<double> pos(3 * n), vel(3 * n), rad(n);
  std::vector<std::int32_t> frozen(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    pos[3 * k] = p.x[i];
    pos[3 * k + 1] = p.y[i];
    pos[3 * k + 2] = p.z[i];
    vel[3 * k] = p.vx[i];
    vel[3 * k + 1] = p.vy[i];
    vel[3 * k + 2] = p.vz[i];
    rad[k] = p.radius[i];
    frozen[k] = p.frozen[i];
  }
  const std::string name = "/snapshots/" + snap_name(times_.size());
  const hid_t g = H5Gcreate2(file_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  attr_double(g, "time", t);
  attr_double(g, "drill_tip_z", tip_z);
  attr_double(g, "drill_angle", angle);
  write_doubles(g, "position", pos.data(), n, 3);
  write_doubles(g, "velocity", vel.data(), n, 3);
  write_doubles(g, "radius", rad.data(), n, 1);
  write_ints(g, "frozen", frozen.data(), n);
  fields_.clear();
  for (const auto& [field, values] : fields) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = values[order[k]];
    write_doubles(g, field, v.data(), n, 1);
    fields_.push_back(field);
  }
  H5Gclose(g);
  times_.push_back(t);
}

void RunFileWriter::write_series(const Series& s) {
  const hid_t g = H5Gcreate2(file_, "/series", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  for (const std::string& name : s.names) {
    const auto& col = s.columns.at(name);
    write_doubles(g, name, col.data(), col.size(), 1);
  }
  H5Gclose(g);
}

void RunFileWriter::commit(bool xdmf) {
  check(H5Fclose(file_), "close");
  file_ = -1;
  core::commit_temp(temp_, path_);
  committed_ = true;
  if (xdmf && !times_.empty()) {
    const std::filesystem::path p(path_);
    std::filesystem::path x = p;
    x.replace_extension(".xdmf");
    core::write_file_atomic(x, make_xdmf(p.filename().string(), times_, particles_, fields_));
  }
}

std::string make_xdmf(const std::string& h5, const std::vector<double>& times, std::size_t n,
                      const std::vector<std::string>& fields) {
  std::ostringstream o;
  o.precision(12);
  o << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
    << "  <Grid Name=\"particles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::string g = "/snapshots/" + snap_name(k);
    o << "   <Grid Name=\"t" << k << "\" GridType=\"Uniform\">\n"
      << "    <Time Value=\"" << times[k] << "\"/>\n"
      << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\"/>\n"
      << "    <Geometry GeometryType=\"XYZ\">\n"
      << "     <DataItem Dimensions=\"" << n
      << " 3\" NumberType=\"Float\" Precision=\"8\" "
         "Format=\"HDF\">"
      << h5 << ":" << g << "/position</DataItem>\n    </Geometry>\n"
      << "    <Attribute Name=\"radius\" AttributeType=\"Scalar\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << n
      << "\" NumberType=\"Float\" Precision=\"8\" "
         "Format=\"HDF\">"
      << h5 << ":" << g << "/radius</DataItem>\n    </Attribute>\n"
      << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n"
      << "     <DataItem Dimensions=\"" << n
      << " 3\" NumberType=\"Float\" Precision=\"8\" "
         "Format=\"HDF\">"
      << h5 << ":" << g << "/velocity</DataItem>\n    </Attribute>\n";
    for (const std::string& f : fields)
      o << "    <Attribute Name=\"" << f << "\" AttributeType=\"Scalar\" Center=\"Node\">\n"
        << "     <DataItem Dimensions=\"" << n
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << h5 << ":" << g << "/" << f
        << "</DataItem>\n    </Attribute>\n";
    o << "   </Grid>\n";
  }
  o << "  </Grid>\n </Domain>\n</Xdmf>\n";
  return o.str();
}

}  // namespace icedrill::engine
