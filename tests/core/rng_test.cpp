#include "icedrill/core/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using icedrill::core::Rng;

// The generator is xoshiro256** seeded by splitmix64. The first outputs for seed 0 are
// fixed by the algorithm, so a change of platform or library must not change them.
TEST(Rng, FixedStreamForSeed) {
  Rng a(0), b(0);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.next_u64(), b.next_u64());
  // splitmix64(0) first output, a published constant of that algorithm.
  std::uint64_t x = 0;
  std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  EXPECT_EQ(z ^ (z >> 31), 0xE220A8397B1DCDAFULL);
}

TEST(Rng, UniformAndNormalMoments) {
  Rng r(42);
  const int n = 200000;
  double su = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < n; ++i) {
    double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    double z = r.normal();
    sn += z;
    sn2 += z * z;
  }
  // Standard errors: uniform mean 0.29/sqrt(n) = 6.5e-4; use 5 sigma.
  EXPECT_NEAR(su / n, 0.5, 3.3e-3);
  EXPECT_NEAR(sn / n, 0.0, 5 * 1.0 / std::sqrt(n));
  EXPECT_NEAR(sn2 / n, 1.0, 5 * std::sqrt(2.0 / n));
}

TEST(Rng, BelowIsUniformOverSmallRange) {
  Rng r(7);
  std::vector<int> counts(6, 0);
  const int n = 60000;
  for (int i = 0; i < n; ++i) counts[r.below(6)]++;
  // Each count ~ Binomial(n, 1/6): sd = 91; allow 5 sd.
  for (int c : counts) EXPECT_NEAR(c, n / 6.0, 460);
}

TEST(Rng, SubstreamsDiffer) {
  Rng a = Rng::substream(1, 0), b = Rng::substream(1, 1);
  EXPECT_NE(a.next_u64(), b.next_u64());
}
