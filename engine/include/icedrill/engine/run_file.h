// The run file (docs/run-file.md): an HDF5 file with /meta (the scenario JSON and format
// version), /series (time series of the drill and the bed) and /snapshots (particle states
// at intervals), plus an XDMF file beside it so that ParaView opens the snapshots. The file
// is written under a temporary name and renamed into place only when the run completes.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "icedrill/engine/particles.h"

namespace icedrill::engine {

// Named columns of equal length (one row per sample).
struct Series {
  std::vector<std::string> names;
  std::map<std::string, std::vector<double>> columns;
  void add(const std::string& name, double v);
  std::size_t rows() const;
};

class RunFileWriter {
 public:
  // Creates the temporary file beside `path`.
  explicit RunFileWriter(const std::string& path);
  ~RunFileWriter();  // discards the temporary unless commit() ran
  RunFileWriter(const RunFileWriter&) = delete;
  RunFileWriter& operator=(const RunFileWriter&) = delete;

  void write_meta(const std::string& scenario_json, const std::string& version,
                  const std::map<std::string, double>& numbers);
  // Writes the particles (in original-id order) as snapshot number `index`. `fields`: extra
  // per-particle scalars in the particles' current order (the heat side's lane
  // temperatures), written beside them and listed in the XDMF.
  void add_snapshot(double t, const Particles& p, double tip_z, double angle,
                    const std::vector<std::pair<std::string, std::vector<double>>>& fields = {});
  void write_series(const Series& s);
  // The open HDF5 file id (hid_t) for writers of other groups (the heat side).
  std::int64_t file_id() const;
  // Closes, renames into place and writes the XDMF beside it (if xdmf).
  void commit(bool xdmf);

 private:
  std::string path_, temp_;
  std::int64_t file_ = -1;
  std::size_t particles_ = 0;
  std::vector<double> times_;
  std::vector<std::string> fields_;
  bool committed_ = false;
};

// XDMF text for the snapshots of `h5_name` (a file name relative to the XDMF file).
std::string make_xdmf(const std::string& h5_name, const std::vector<double>& times,
                      std::size_t particles, const std::vector<std::string>& fields = {});

}  // namespace icedrill::engine
