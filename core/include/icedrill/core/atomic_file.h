// Atomic output: everything icedrill writes goes to a temporary name in the same folder and
// is renamed into place only when complete, so a failure never leaves a half-written file.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace icedrill::core {

// Writes `content` to `path` atomically (temporary file + fsync + rename).
void write_file_atomic(const std::filesystem::path& path, std::string_view content);

// A file being written: stream into it, then commit(). Destroyed uncommitted, the
// temporary is removed and the destination is untouched.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ofstream& stream() { return out_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  void commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temp_;
  std::ofstream out_;
  bool committed_ = false;
};

// Temporary name beside `path` for writers that cannot use a stream (HDF5): write to the
// returned path, then call commit_temp(temp, path); discard_temp(temp) on failure.
std::filesystem::path temp_path_for(const std::filesystem::path& path);
void commit_temp(const std::filesystem::path& temp, const std::filesystem::path& path);
void discard_temp(const std::filesystem::path& temp) noexcept;

// Checks, before any work is done, that `path` can become an output file: its folder
// exists and the path is not itself a folder. InputError otherwise.
void check_output_file(const std::filesystem::path& path);
// Creates the output folder `dir` with its parents (or accepts it as it is); InputError when
// the path is a file or the folder cannot be made.
void make_output_folder(const std::filesystem::path& dir);

// Reads a whole file; InputError naming it if it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace icedrill::core
