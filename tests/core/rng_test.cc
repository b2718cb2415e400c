// The deterministic generator (xoshiro256** seeded by SplitMix64): reference values from an
// independent implementation of the published algorithms, determinism, ranges, uniformity.
#include "sert/core/rng.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <set>
#include <vector>

namespace sert {
namespace {

TEST(Rng, MatchesTheReferenceAlgorithm) {
  // Values from a Python transcription of splitmix64.c and xoshiro256starstar.c.
  uint64_t state = 0;
  EXPECT_EQ(SplitMix64(state), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(state, 0x9e3779b97f4a7c15ULL);
  Rng zero(0);
  EXPECT_EQ(zero.Next(), 0x99ec5f36cb75f2b4ULL);
  EXPECT_EQ(zero.Next(), 0xbf6e1f784956452aULL);
  EXPECT_EQ(zero.Next(), 0x1a5f849d4933e6e0ULL);
  Rng r42(42);
  EXPECT_EQ(r42.Next(), 0x15780b2e0c2ec716ULL);
  EXPECT_EQ(r42.Next(), 0x6104d9866d113a7eULL);
  EXPECT_EQ(r42.Next(), 0xae17533239e499a1ULL);
  EXPECT_EQ(DeriveSeed(7, 0), 0x6b61cc8ae9efb8b4ULL);
  EXPECT_EQ(DeriveSeed(7, 1), 0x2be7ab9d15995eeaULL);
  Rng u(42);
  std::vector<uint32_t> draws;
  for (int k = 0; k < 8; ++k) draws.push_back(u.UniformInt(10));
  EXPECT_EQ(draws, std::vector<uint32_t>({0, 3, 6, 9, 9, 7, 7, 8}));
  Rng d(42);
  EXPECT_DOUBLE_EQ(d.Uniform(), 0.08386297105988216);
}

TEST(Rng, SameSeedSameStreamOtherSeedOtherStream) {
  Rng a(123);
  Rng b(123);
  Rng c(124);
  int same_as_c = 0;
  for (int k = 0; k < 1000; ++k) {
    const uint64_t x = a.Next();
    EXPECT_EQ(x, b.Next());
    same_as_c += x == c.Next() ? 1 : 0;
  }
  EXPECT_EQ(same_as_c, 0);
  a.Seed(5);
  Rng e(5);
  EXPECT_EQ(a.Next(), e.Next());
}

TEST(Rng, StateRoundTripResumesTheStream) {
  Rng a(31);
  for (int k = 0; k < 10; ++k) a.Next();
  Rng b(0);
  b.SetState(a.State());
  for (int k = 0; k < 100; ++k) EXPECT_EQ(a.Next(), b.Next());
}

TEST(Rng, DerivedStreamsAreDistinct) {
  std::set<uint64_t> seeds;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    for (uint64_t stream = 0; stream < 50; ++stream) seeds.insert(DeriveSeed(seed, stream));
  }
  EXPECT_EQ(seeds.size(), 2500u);
}

TEST(Rng, UniformIntStaysInRange) {
  Rng rng(9);
  for (uint32_t n : {1u, 2u, 3u, 7u, 10u, 1000u, 0x80000001u, 0xffffffffu}) {
    uint32_t max_seen = 0;
    for (int k = 0; k < 20000; ++k) {
      const uint32_t x = rng.UniformInt(n);
      ASSERT_LT(x, n);
      max_seen = std::max(max_seen, x);
    }
    if (n <= 1000) {
      EXPECT_EQ(max_seen, n - 1) << n;  // the top value is reached
    }
  }
  for (int k = 0; k < 100; ++k) EXPECT_EQ(rng.UniformInt(1), 0u);
}

TEST(Rng, UniformIntIsUniform) {
  // Chi-square over 10 buckets, 100000 draws: 9 degrees of freedom, p = 0.001 at 27.9.
  Rng rng(2024);
  std::array<int, 10> counts{};
  constexpr int kDraws = 100000;
  for (int k = 0; k < kDraws; ++k) ++counts[rng.UniformInt(10)];
  double chi2 = 0;
  for (int c : counts) {
    const double e = kDraws / 10.0;
    chi2 += (c - e) * (c - e) / e;
  }
  EXPECT_LT(chi2, 27.9);
  // A range that is not a power of two near 2^32, where a plain modulo would be biased: the
  // lower and upper thirds of [0, 3 * 2^30) are hit equally often.
  const uint32_t n = 3u << 30;
  int low = 0;
  int high = 0;
  for (int k = 0; k < 90000; ++k) {
    const uint32_t x = rng.UniformInt(n);
    low += x < (1u << 30) ? 1 : 0;
    high += x >= (2u << 30) ? 1 : 0;
  }
  EXPECT_NEAR(low, 30000, 600);
  EXPECT_NEAR(high, 30000, 600);
}

TEST(Rng, UniformFloatsAndBernoulli) {
  Rng rng(77);
  double sum = 0;
  int hits = 0;
  for (int k = 0; k < 100000; ++k) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    const float f = rng.UniformFloat();
    ASSERT_GE(f, 0.0f);
    ASSERT_LT(f, 1.0f);
    sum += u;
    hits += rng.Bernoulli(0.25) ? 1 : 0;
  }
  EXPECT_NEAR(sum / 100000, 0.5, 0.005);
  EXPECT_NEAR(hits, 25000, 500);
  EXPECT_FALSE(rng.Bernoulli(0.0));
  EXPECT_TRUE(rng.Bernoulli(1.0));
}

}  // namespace
}  // namespace sert
