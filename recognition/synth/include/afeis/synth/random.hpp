// Reproducible randomness for the synthetic diver: the same numbers on every
// compiler, standard library and thread. std:: distributions are not used
// because their algorithms differ between standard libraries; every draw here
// is defined by this header alone (xoshiro256** seeded through splitmix64).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace afeis::synth {

// One step of splitmix64: a good 64-bit mix of `x`; also used to hash seeds.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A stateless hash of up to three words (seed, index, stream) to one word.
constexpr std::uint64_t hash_words(std::uint64_t a, std::uint64_t b = 0, std::uint64_t c = 0) {
  std::uint64_t s = a;
  std::uint64_t h = splitmix64(s);
  s = h ^ b;
  h = splitmix64(s);
  s = h ^ c;
  return splitmix64(s);
}

// xoshiro256** (Blackman and Vigna), with our own distributions on top.
// Not for cryptography. Copyable: a copy continues the same sequence.
class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) {
    std::uint64_t s = seed;
    for (std::uint64_t& w : s_) w = splitmix64(s);
  }

  // The stream of item `index` of a run seeded `seed`: independent of every
  // other index, so item i is reproducible from (seed, i) alone, in any order
  // and on any thread. `stream` separates uses within one item (scene,
  // per-frame noise, ...).
  static Rng for_item(std::uint64_t seed, std::uint64_t index, std::uint64_t stream = 0) {
    return Rng(hash_words(seed, index, stream));
  }

  // 64 uniformly distributed bits.
  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1): the top 53 bits as a double (exact, no rounding).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // Uniform integer in [lo, hi] (both included); lo when hi <= lo. Exactly
  // uniform: draws below 2^64 mod range are rejected (as arc4random_uniform).
  std::int64_t uniform_int(std::int64_t lo, std::int64_t hi) {
    if (hi <= lo) return lo;
    const std::uint64_t range = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo) + 1;
    if (range == 0) return static_cast<std::int64_t>(next());  // the full 64-bit range
    const std::uint64_t reject_below = (0 - range) % range;    // 2^64 mod range
    for (;;) {
      const std::uint64_t x = next();
      if (x >= reject_below) {
        return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + x % range);
      }
    }
  }
  // An index into a collection of `count` (> 0) items.
  std::size_t choice(std::size_t count) {
    return static_cast<std::size_t>(uniform_int(0, static_cast<std::int64_t>(count) - 1));
  }
  // True with probability p.
  bool bernoulli(double p) { return uniform() < p; }
  // Standard normal (mean 0, deviation 1): Marsaglia's polar method, which
  // needs only + * / sqrt (exact in IEEE 754) and one log. A libm whose log
  // differs in the last bit changes a draw by ~1e-16, never the sequence.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    for (;;) {
      const double u = 2.0 * uniform() - 1.0, v = 2.0 * uniform() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) {
        const double f = std::sqrt(-2.0 * std::log(s) / s);
        spare_ = v * f;
        has_spare_ = true;
        return u * f;
      }
    }
  }
  // Normal with `mean` and deviation `sigma`.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }
  // Log-uniform in [lo, hi] (lo, hi > 0): scale-like quantities (distances).
  double log_uniform(double lo, double hi) {
    return lo * std::exp(uniform() * std::log(hi / lo));
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) {
    return (x << k) | (x >> (64 - k));
  }
  std::uint64_t s_[4]{};
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace afeis::synth
