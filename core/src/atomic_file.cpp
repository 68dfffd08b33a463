#include "icedrill/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <sstream>
#include <system_error>

#include "icedrill/core/error.h"

namespace icedrill::core {
namespace fs = std::filesystem;

fs::path temp_path_for(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  fs::path p = path;
  p += ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  return p;
}

static void fsync_path(const fs::path& p) {
  int fd = ::open(p.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

void commit_temp(const fs::path& temp, const fs::path& path) {
  fsync_path(temp);
  std::error_code ec;
  fs::rename(temp, path, ec);
  if (ec) {
    discard_temp(temp);
    throw InternalError("could not move " + temp.string() + " to " + path.string() + ": " +
                        ec.message());
  }
}

void discard_temp(const fs::path& temp) noexcept {
  std::error_code ec;
  fs::remove(temp, ec);
}

void check_output_file(const fs::path& path) {
  std::error_code ec;
  const fs::path parent = path.parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw InputError("output folder '" + parent.string() + "' does not exist", path.string(),
                     "create it first or choose another output path");
  }
  if (fs::is_directory(path, ec)) {
    throw InputError("output '" + path.string() + "' is a folder", "output path",
                     "give the path of a file to write");
  }
}

void make_output_folder(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw InputError("output folder '" + dir.string() + "' is a file", "output path",
                     "give the path of a folder (it is made if it does not exist)");
  }
  fs::create_directories(dir, ec);
  if (ec) {
    throw InputError("cannot create output folder '" + dir.string() + "'", ec.message(),
                     "choose a writable folder");
  }
}

void write_file_atomic(const fs::path& path, std::string_view content) {
  AtomicFile f(path);
  f.stream().write(content.data(), static_cast<std::streamsize>(content.size()));
  f.commit();
}

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  check_output_file(path_);
  temp_ = temp_path_for(path_);
  out_.open(temp_, std::ios::binary | std::ios::trunc);
  if (!out_) {
    throw InputError("cannot write '" + path_.string() + "'", "output path",
                     "check that the folder is writable");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    discard_temp(temp_);
  }
}

void AtomicFile::commit() {
  out_.flush();
  bool ok = static_cast<bool>(out_);
  out_.close();
  if (!ok) {
    discard_temp(temp_);
    committed_ = true;
    throw InternalError("writing '" + path_.string() + "' failed (disk full?)");
  }
  commit_temp(temp_, path_);
  committed_ = true;
}

std::string read_text_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    throw InputError("'" + path.string() + "' is a folder, not a file", "input path",
                     "give the path of a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError("cannot open '" + path.string() + "'", "input path",
                     "check that the file exists and is readable");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace icedrill::core
