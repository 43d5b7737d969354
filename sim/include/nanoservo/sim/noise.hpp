#pragma once
// Deterministic noise for the simulated sensor: a xoshiro256** generator seeded with
// splitmix64, and an approximately Gaussian variate as the sum of 8 uniform 16-bit integers
// (Irwin-Hall n = 8: excess kurtosis -0.15, tails cut at +-4.9 sigma) from two generator
// outputs, scaled to unit variance. Integer sums and one conversion: the same sequence on the
// host and on the MCU, no libm.
#include <array>
#include <cstdint>

namespace nanoservo::sim {

class Xoshiro256 {
 public:
  constexpr explicit Xoshiro256(std::uint64_t seed = 1) {
    for (auto& word : s_) word = splitmix(seed);
  }

  constexpr std::uint64_t next() {
    const std::uint64_t result = rotl(s_[1] * 5U, 7) * 9U;
    const std::uint64_t t = s_[1] << 17U;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  constexpr double uniform() {
    return static_cast<double>(next() >> 11U) * (1.0 / 9007199254740992.0);
  }

  // Zero mean, unit variance: sum of 8 uniforms on {0..65535}, mean 8 * 32767.5, variance
  // 8 (65536^2 - 1) / 12; kScale = 1 / sqrt(that).
  constexpr double gaussian() {
    // The four 16-bit fields of each word, added pairwise in two 32-bit lanes (no carry can
    // cross a lane: each lane sum is below 2^19).
    constexpr std::uint64_t kLowFields = 0x0000FFFF0000FFFFULL;
    const std::uint64_t first = next();
    const std::uint64_t second = next();
    const std::uint64_t lanes = (first & kLowFields) + ((first >> 16U) & kLowFields) +
                                (second & kLowFields) + ((second >> 16U) & kLowFields);
    const std::uint64_t sum = (lanes & 0xFFFFFFFFULL) + (lanes >> 32U);
    constexpr double kMean = 8.0 * 32767.5;
    constexpr double kScale = 1.0 / 53509.91992145008;  // sqrt(8 * (65536^2 - 1) / 12)
    return (static_cast<double>(sum) - kMean) * kScale;
  }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, unsigned k) {
    return (x << k) | (x >> (64U - k));
  }
  static constexpr std::uint64_t splitmix(std::uint64_t& state) {
    state += 0x9E3779B97F4A7C15ULL;
    std::uint64_t z = state;
    z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31U);
  }

  std::array<std::uint64_t, 4> s_{};
};

}  // namespace nanoservo::sim
