// A seeded random number generator with a fixed algorithm (xoshiro256**, seeded through
// splitmix64) and hand-written distributions, so that the same seed gives the same stream
// on every platform and standard library (std::*_distribution is implementation-defined).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

namespace icedrill::core {

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0x1ced711ULL);

  std::uint64_t next_u64();
  // Uniform on [0, 1) with 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [0, n), unbiased (rejection). n must be > 0.
  std::uint64_t below(std::uint64_t n);
  // Standard normal (Marsaglia polar method, cached pair).
  double normal();
  double normal(double mean, double sd) { return mean + sd * normal(); }

  template <class T>
  void shuffle(std::vector<T>& v) {
    for (std::size_t i = v.size(); i > 1; --i) {
      std::size_t j = static_cast<std::size_t>(below(i));
      std::swap(v[i - 1], v[j]);
    }
  }

  // An independent stream derived from this seed and an index (e.g. one per design run).
  static Rng substream(std::uint64_t seed, std::uint64_t index);

 private:
  std::uint64_t s_[4];
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace icedrill::core
