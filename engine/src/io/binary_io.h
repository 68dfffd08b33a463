// Raw binary reads and writes of checkpoint records (native byte order: a checkpoint is read
// back on the machine that wrote it). A short or implausible record is an InputError.
#pragma once

#include <cstdint>
#include <istream>
#include <ostream>
#include <vector>

#include "icedrill/core/error.h"

namespace icedrill::engine::binio {

template <class T>
void write_vec(std::ostream& o, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  o.write(reinterpret_cast<const char*>(&n), sizeof n);
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}
template <class T>
void read_vec(std::istream& in, std::vector<T>& v) {
  std::uint64_t n = 0;
  in.read(reinterpret_cast<char*>(&n), sizeof n);
  if (!in || n > (1ull << 34)) throw core::InputError("checkpoint is truncated or corrupt");
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw core::InputError("checkpoint is truncated");
}
template <class T>
void write_pod(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void read_pod(std::istream& in, T& v) {
  in.read(reinterpret_cast<char*>(&v), sizeof v);
  if (!in) throw core::InputError("checkpoint is truncated");
}

}  // namespace icedrill::engine::binio
