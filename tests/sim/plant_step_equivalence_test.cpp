// The plant step's cheaper forms against plain reference implementations of the same
// arithmetic: bit for bit (==) where the arithmetic is the same, so the results of
// `nanoservo sim` and of the processor-in-the-loop runs do not change with them, and to a few
// ulp where the order of the operations differs.
//   - Xoshiro256::gaussian (the lane sums folded by a multiplication) against xoshiro256** as
//     published and the sum of its eight 16-bit fields taken one by one;
//   - EncoderModel's fault-free fast path against the injectors tested on every sample;
//   - phi1_small (bouc_wen.hpp) against the series and against its scalar Estrin form.
#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>

#include "nanoservo/sim/encoder_model.hpp"
#include "nanoservo/sim/noise.hpp"
#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::sim {
namespace {

// xoshiro256** 1.0 (Blackman and Vigna), seeded by splitmix64 as noise.hpp documents.
class ReferenceXoshiro {
 public:
  explicit ReferenceXoshiro(std::uint64_t seed) {
    for (auto& word : s_) {
      seed += 0x9E3779B97F4A7C15ULL;
      std::uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      word = z ^ (z >> 31);
    }
  }
  std::uint64_t next() {
    const std::uint64_t result = std::rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = std::rotl(s_[3], 45);
    return result;
  }
  // Irwin-Hall n = 8 over 16-bit fields, scaled to unit variance (noise.hpp's definition).
  double gaussian() {
    std::uint64_t sum = 0;
    for (int word = 0; word < 2; ++word) {
      const std::uint64_t w = next();
      for (int field = 0; field < 4; ++field) sum += (w >> (16 * field)) & 0xFFFFU;
    }
    return (static_cast<double>(sum) - 8.0 * 32767.5) * (1.0 / 53509.91992145008);
  }

 private:
  std::array<std::uint64_t, 4> s_{};
};

TEST(PlantStepEquivalence, GaussianEqualsTheReferenceSequence) {
  for (const std::uint64_t seed :
       {std::uint64_t{1}, std::uint64_t{0x5EED5EED}, ~std::uint64_t{0}}) {
    Xoshiro256 fast(seed);
    ReferenceXoshiro reference(seed);
    int mismatches = 0;
    double extreme = 0.0;
    for (int i = 0; i < 1'000'000; ++i) {
      const double a = fast.gaussian();
      const double b = reference.gaussian();
      if (std::bit_cast<std::uint64_t>(a) != std::bit_cast<std::uint64_t>(b)) ++mismatches;
      extreme = std::max(extreme, std::abs(a));
    }
    EXPECT_EQ(mismatches, 0) << "seed " << seed;
    // The draws reach the tails where the lane sums are largest (|z| > 4 once in ~1e5 at
    // n = 8), so the carry-free fold was exercised near its limits.
    EXPECT_GT(extreme, 4.0) << "seed " << seed;
  }
}

// phi1_small evaluates the same 9 terms as series<9, 1> in another order, so the two differ by
// rounding: each form rounds 16 times on values near phi1 ~ 1 (|x| <= 1/16), where the leading
// terms carry the result and each is off by about 2 ulp (2.2e-16), so 4 ulp bound the difference.
TEST(PlantStepEquivalence, EstrinPhi1MatchesTheSeries) {
  Xoshiro256 rng(3);
  double worst = 0.0;
  auto check = [&](double x) {
    const double a = bouc_wen_math::phi1_small(x);
    const double b = bouc_wen_math::series<9, 1>(x);
    worst = std::max(worst, std::abs(a - b));
  };
  for (const double x : {0.0, -0.0, 0.0625, -0.0625, 1e-300, -1e-300, 4.9e-324, 0.02, -0.02}) {
    check(x);
  }
  for (int i = 0; i < 1'000'000; ++i) {
    const double x = (rng.uniform() - 0.5) * 0.125;  // [-1/16, 1/16)
    check(x);
    check(x * 1e-6);  // the typical |k e| of a tracking sample is 1e-3 .. 1e-6
  }
  EXPECT_LE(worst, 4.0 * 2.220446049250313e-16);
  EXPECT_EQ(bouc_wen_math::phi1_small(0.0), 1.0);
}

// phi1_small as plain scalar Estrin, the form before its pairwise sums ran as lane pairs. The
// pairs perform the same operations on the same values, so the two agree bit for bit, and
// the stage step (FS-1) that calls phi1_small gives the same h.
double scalar_estrin_phi1(double x) {
  constexpr double c0 = 1.0, c1 = 1.0 / 2.0, c2 = c1 / 3.0, c3 = c2 / 4.0, c4 = c3 / 5.0,
                   c5 = c4 / 6.0, c6 = c5 / 7.0, c7 = c6 / 8.0, c8 = c7 / 9.0;
  const double x2 = x * x;
  const double x4 = x2 * x2;
  const double q0 = (c0 + c1 * x) + (c2 + c3 * x) * x2;
  const double q1 = (c4 + c5 * x) + (c6 + c7 * x) * x2;
  return (q0 + q1 * x4) + c8 * (x4 * x4);
}

TEST(PlantStepEquivalence, PairedPhi1EqualsScalarEstrin) {
  Xoshiro256 rng(5);
  int mismatches = 0;
  auto check = [&](double x) {
    if (std::bit_cast<std::uint64_t>(bouc_wen_math::phi1_small(x)) !=
        std::bit_cast<std::uint64_t>(scalar_estrin_phi1(x))) {
      ++mismatches;
    }
  };
  for (const double x : {0.0, -0.0, 0.0625, -0.0625, 1e-300, -1e-300, 4.9e-324, 0.04, -0.04}) {
    check(x);
  }
  for (int i = 0; i < 1'000'000; ++i) {
    const double x = (rng.uniform() - 0.5) * 0.125;  // [-1/16, 1/16)
    check(x);
    check(x * 1e-6);
  }
  EXPECT_EQ(mismatches, 0);
}

// The encoder as it was: both injectors tested on every sample.
app::EncoderSample reference_encoder(const EncoderParameters& p, Xoshiro256& rng,
                                     std::int32_t& last, double position_m, std::int64_t n) {
  double measured = position_m - p.zero_offset_m;
  if (p.noise_rms_m > 0.0) measured += p.noise_rms_m * rng.gaussian();
  const double c = measured * (1.0 / p.resolution_m);
  std::int64_t counts =
      c < 0.0 ? -static_cast<std::int64_t>(-c + 0.5) : static_cast<std::int64_t>(c + 0.5);
  if (p.jump_at_sample >= 0 && n >= p.jump_at_sample) counts += p.jump_counts;
  app::EncoderSample s{};
  if (p.lost_from_sample >= 0 && n >= p.lost_from_sample &&
      n < p.lost_from_sample + p.lost_samples) {
    s.count = last;
    s.signal_ok = false;
    return s;
  }
  last = static_cast<std::int32_t>(static_cast<std::uint32_t>(counts & 0xFFFFFFFF));
  s.count = last;
  return s;
}

TEST(PlantStepEquivalence, EncoderFastPathEqualsTheInjectors) {
  struct Case {
    std::int64_t jump_at, lost_from, lost_for;
  };
  // No fault; a jump only; a loss only; a loss before a jump; a jump before a loss.
  for (const Case c : {Case{-1, -1, 0}, Case{300, -1, 0}, Case{-1, 200, 50}, Case{500, 100, 20},
                       Case{100, 400, 30}}) {
    EncoderParameters p;
    p.jump_at_sample = c.jump_at;
    p.jump_counts = 1234;
    p.lost_from_sample = c.lost_from;
    p.lost_samples = c.lost_for;
    EncoderModel encoder(p);
    Xoshiro256 rng(p.noise_seed);
    std::int32_t last = 0;
    int mismatches = 0;
    int lost = 0;
    for (std::int64_t n = 0; n < 1000; ++n) {
      // Through zero and back: both signs of the count (4 um peak, 1.2 nm counts).
      const double position =
          4e-6 * std::sin(2.0 * std::numbers::pi * static_cast<double>(n) / 400.0);
      const app::EncoderSample a = encoder.sample(position, n);
      const app::EncoderSample b = reference_encoder(p, rng, last, position, n);
      if (a.count != b.count || a.signal_ok != b.signal_ok || a.index_seen != b.index_seen) {
        ++mismatches;
      }
      if (!a.signal_ok) ++lost;
    }
    EXPECT_EQ(mismatches, 0) << "jump " << c.jump_at << " lost " << c.lost_from;
    EXPECT_EQ(lost, c.lost_from >= 0 ? c.lost_for : 0);
  }
}

}  // namespace
}  // namespace nanoservo::sim
