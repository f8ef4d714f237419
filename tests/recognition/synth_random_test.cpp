// The synthetic diver's random numbers: the same on every platform, and one
// independent stream per (seed, index).
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

#include "afeis/synth/random.hpp"

namespace afeis::synth {
namespace {

TEST(RandomTest, SplitmixMatchesTheReferenceSequence) {
  // Vigna's splitmix64.c seeded with 0: the published first outputs.
  std::uint64_t s = 0;
  EXPECT_EQ(splitmix64(s), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(s), 0x6E789E6AA1B965F4ull);
  EXPECT_EQ(splitmix64(s), 0x06C45D188009454Full);
}

TEST(RandomTest, SameSeedSameSequenceOtherSeedOther) {
  Rng a(42), b(42), c(43);
  std::vector<std::uint64_t> va, vb, vc;
  for (int i = 0; i < 100; ++i) va.push_back(a.next()), vb.push_back(b.next()), vc.push_back(c.next());
  EXPECT_EQ(va, vb);
  EXPECT_NE(va, vc);
}

TEST(RandomTest, ItemStreamsDependOnSeedIndexAndStreamOnly) {
  // Drawing item 5 after items 0..4 or on its own gives the same numbers.
  std::vector<double> direct;
  Rng r5 = Rng::for_item(7, 5);
  for (int i = 0; i < 10; ++i) direct.push_back(r5.uniform());
  for (int i = 0; i < 5; ++i) {
    Rng other = Rng::for_item(7, static_cast<std::uint64_t>(i));
    (void)other.uniform();
  }
  Rng again = Rng::for_item(7, 5);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(again.uniform(), direct[static_cast<std::size_t>(i)]);
  std::set<std::uint64_t> firsts;
  for (std::uint64_t seed = 0; seed < 4; ++seed)
    for (std::uint64_t index = 0; index < 50; ++index)
      for (std::uint64_t stream = 0; stream < 3; ++stream) firsts.insert(Rng::for_item(seed, index, stream).next());
  EXPECT_EQ(firsts.size(), 4u * 50u * 3u);
}

TEST(RandomTest, UniformStaysInItsRangeAndIsFlat) {
  Rng r(1);
  std::vector<int> bins(10, 0);
  for (int i = 0; i < 100000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    ++bins[static_cast<std::size_t>(u * 10)];
  }
  for (int b : bins) EXPECT_NEAR(b, 10000, 400);  // about 4 deviations
  for (int i = 0; i < 1000; ++i) {
    const double v = r.uniform(-3.0, 5.0);
    EXPECT_GE(v, -3.0);
    EXPECT_LT(v, 5.0);
  }
}

TEST(RandomTest, UniformIntCoversExactlyItsBounds) {
  Rng r(2);
  std::vector<int> seen(7, 0);
  for (int i = 0; i < 70000; ++i) {
    const std::int64_t v = r.uniform_int(-3, 3);
    ASSERT_GE(v, -3);
    ASSERT_LE(v, 3);
    ++seen[static_cast<std::size_t>(v + 3)];
  }
  for (int s : seen) EXPECT_NEAR(s, 10000, 450);
  EXPECT_EQ(r.uniform_int(5, 5), 5);
  EXPECT_EQ(r.uniform_int(5, 2), 5);
  EXPECT_LT(r.choice(3), 3u);
}

TEST(RandomTest, NormalHasMeanZeroAndUnitDeviation) {
  Rng r(3);
  double sum = 0.0, sq = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sq += x * x;
  }
  const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(sd, 1.0, 0.01);
  Rng s(3);
  EXPECT_NEAR(s.normal(10.0, 0.0), 10.0, 1e-12);
}

TEST(RandomTest, LogUniformSpreadsEvenlyInScale) {
  Rng r(4);
  int below = 0;
  for (int i = 0; i < 20000; ++i) {
    const double v = r.log_uniform(0.1, 10.0);
    ASSERT_GE(v, 0.1 - 1e-12);
    ASSERT_LE(v, 10.0 + 1e-9);
    below += v < 1.0;  // the geometric middle
  }
  EXPECT_NEAR(below, 10000, 300);
}

}  // namespace
}  // namespace afeis::synth
