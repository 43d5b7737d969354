// The host form of the Q31 kernels (section_q31_host.hpp, "Host form": 64-bit words, merged
// floors, floor_by_power, outside()) against the portable form the MCU runs (section_q31.hpp,
// which includes the host form on this host), on the same host: every output, every state word and
// every saturation count must be identical, for every biquad postShift and every δ exponent the
// quantizer allows (kBiquadMaxPostShift, kDeltaMinExponent, kDeltaMaxExponent), with random
// mantissas and inputs that include the edge values INT32_MIN, INT32_MAX and ±(2^31 - 1) mantissas
// and drive each clamp. The helper identities are checked on their own first, over every shift
// count they are used with.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <random>

#include "nanoservo/generated/paper_50hz.hpp"
#include "nanoservo/numeric/cascade.hpp"
#include "nanoservo/numeric/cascade_layout.hpp"
#include "nanoservo/numeric/fixed_cascade.hpp"
#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_q31.hpp"
#include "nanoservo/numeric/wide_arithmetic.hpp"

#if NANOSERVO_HOST_WIDE_WORDS  // the host form exists only there (wide_arithmetic.hpp)

namespace nanoservo::numeric {
namespace {

constexpr std::int32_t kMantissaMax = 2147483647;  // validate() rejects -2^31

class Data {
 public:
  explicit Data(std::uint64_t seed) : rng_(seed) {}

  // Uniform over the valid mantissas, with the extremes and small values over-represented.
  std::int32_t mantissa() {
    switch (pick(8)) {
      case 0:
        return kMantissaMax;
      case 1:
        return -kMantissaMax;
      case 2:
        return static_cast<std::int32_t>(pick(5)) - 2;
      default:
        return static_cast<std::int32_t>(static_cast<std::int64_t>(pick(2ULL * kMantissaMax + 1)) -
                                         kMantissaMax);
    }
  }

  // Q31 input: full-scale edges, zero, uniform, or a small value.
  std::int32_t sample() {
    switch (pick(10)) {
      case 0:
        return INT32_MIN;
      case 1:
        return INT32_MAX;
      case 2:
        return 0;
      case 3:
        return static_cast<std::int32_t>(pick(2001)) - 1000;
      default:
        return static_cast<std::int32_t>(static_cast<std::uint32_t>(rng_()));
    }
  }

  std::int64_t any64() { return static_cast<std::int64_t>(rng_()); }
  std::uint64_t pick(std::uint64_t n) { return rng_() % n; }

 private:
  std::mt19937_64 rng_;
};

// One input sequence: stretches of one constant edge value (they build up the states until the
// clamps act) alternating with random samples (they leave the clamped region again).
std::int32_t drive_sample(Data& data, int n, std::int32_t& held) {
  if (n % 64 == 0)
    held = data.pick(2) == 0 ? data.sample() : (data.pick(2) ? INT32_MAX : INT32_MIN);
  return (n / 64) % 2 == 0 ? held : data.sample();
}

// The host form's whole state as a function of the portable form's (section_q31_host.hpp,
// "Host form"): δ keeps S1 and S2 as they are; kBiquad keeps the transposed words w3 = b1 x1,
// w1 = (b2 x2 >> 2) - F(a1, Y1) - F(a2, Y2) and w2 = (b2 x1 >> 2) - F(a2, Y1), with F(a, Y) the
// portable kernel's own feedback floor(floor(a Y / 2^32) / 4).
void expect_same_state(const PreparedSectionQ31Portable& p, const PreparedSectionQ31Wide& w,
                       int n) {
  if (p.kind != SectionKind::kBiquad) {
    ASSERT_EQ(p.w1, w.w1) << "sample " << n;
    ASSERT_EQ(p.w2, w.w2) << "sample " << n;
    return;
  }
  const auto feedback = [](std::int32_t a, std::int64_t y) {
    return mul_32x64_floor<32>(a, y) >> 2;
  };
  const std::int64_t b2x1 = (std::int64_t{p.m[2]} * p.x1) >> 2;
  const std::int64_t b2x2 = (std::int64_t{p.m[2]} * p.x2) >> 2;
  ASSERT_EQ(std::int64_t{p.m[1]} * p.x1, w.w3) << "sample " << n;
  ASSERT_EQ(b2x2 - feedback(p.m[3], p.w1) - feedback(p.m[4], p.w2), w.w1) << "sample " << n;
  ASSERT_EQ(b2x1 - feedback(p.m[4], p.w1), w.w2) << "sample " << n;
}

struct Coverage {
  std::uint64_t steps = 0;
  std::uint64_t clamped_steps = 0;
  std::uint64_t narrow_sections = 0;  // δ sections that also ran the narrow kernel
  std::uint64_t general_only_sections = 0;
};

// Steps both forms of one section side by side; returns how many steps clamped.
template <Q31Rounding kRounding>
void compare_section(const SectionQ31& q, Data& data, int samples, Coverage& coverage) {
  ASSERT_EQ(validate(q), QuantizeStatus::kOk);
  PreparedSectionQ31Portable portable = prepare_portable(q);
  PreparedSectionQ31Wide wide = prepare_wide(q);
  // δ: the general kernel on every section, the narrow one too where the exponents allow it.
  PreparedSectionQ31Wide narrow = wide;
  const bool is_delta = q.kind != SectionKind::kBiquad;
  if (is_delta) {
    coverage.narrow_sections += wide.narrow ? 1 : 0;
    coverage.general_only_sections += wide.narrow ? 0 : 1;
  }
  std::uint32_t sat_portable = 0;
  std::uint32_t sat_wide = 0;
  std::uint32_t sat_narrow = 0;
  std::int32_t held = 0;
  for (int n = 0; n < samples; ++n) {
    const std::int32_t x = drive_sample(data, n, held);
    const std::uint32_t before = sat_portable;
    std::int32_t y_portable = 0;
    std::int64_t y_wide = 0;
    if (!is_delta) {
      y_portable = step_biquad_q31_inline<kRounding>(portable, x, sat_portable);
      y_wide = step_biquad_q31_wide<kRounding>(wide, x, sat_wide);
    } else {
      y_portable = step_delta_q31_inline<kRounding>(portable, x, sat_portable);
      y_wide = step_delta_q31_general<kRounding>(wide, x, sat_wide);
      if (wide.narrow) {
        ASSERT_EQ(std::int64_t{y_portable}, step_delta_q31_narrow<kRounding>(narrow, x, sat_narrow))
            << "narrow, sample " << n;
        ASSERT_EQ(sat_portable, sat_narrow) << "narrow, sample " << n;
        expect_same_state(portable, narrow, n);
      }
    }
    ASSERT_EQ(std::int64_t{y_portable}, y_wide) << "sample " << n;
    ASSERT_EQ(sat_portable, sat_wide) << "sample " << n;
    expect_same_state(portable, wide, n);
    ++coverage.steps;
    coverage.clamped_steps += sat_portable != before ? 1 : 0;
  }
}

SectionQ31 random_biquad(Data& data, int post_shift) {
  SectionQ31 q;
  q.kind = SectionKind::kBiquad;
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    q.mantissa[i] = data.mantissa();
    q.exponent[i] = static_cast<std::int8_t>(post_shift);
  }
  return q;
}

int random_delta_exponent(Data& data, int lowest = kDeltaMinExponent) {
  return lowest +
         static_cast<int>(data.pick(static_cast<std::uint64_t>(kDeltaMaxExponent - lowest + 1)));
}

// The lowest exponent of a δ section the narrow host kernel takes (every shift <= 32).
constexpr int kNarrowDeltaMinExponent = -28;

// kDelta2 with every coefficient at `exponent` except the one at `slot`, which takes `exponent`
// too when slot is 5 (all the same), else a random one.
SectionQ31 random_delta(Data& data, SectionKind kind, std::size_t slot, int exponent,
                        int lowest = kDeltaMinExponent) {
  SectionQ31 q;
  q.kind = kind;
  const std::size_t used = kind == SectionKind::kDelta1 ? 3 : 5;
  for (std::size_t i = 0; i < used; ++i) {
    q.mantissa[i] = data.mantissa();
    q.exponent[i] = static_cast<std::int8_t>(
        i == slot || slot == 5 ? exponent : random_delta_exponent(data, lowest));
  }
  return q;
}

// A stable, in-range section from the quantizer: the unclamped regime with realistic values.
SectionQ31 quantized(const SectionDouble& d) {
  SectionQ31 q;
  EXPECT_EQ(quantize(d, q), QuantizeStatus::kOk);
  return q;
}

TEST(HostKernelForm, IsTheFormThisHostRuns) {
#if defined(__x86_64__) || defined(__aarch64__)
  EXPECT_TRUE(kHostWideWords);
  EXPECT_TRUE((std::same_as<PreparedSectionQ31, PreparedSectionQ31Wide>));
#else
  GTEST_SKIP() << "no host form on this host";
#endif
}

// floor(floor(m w / 2^32) / 4) = floor(m w / 2^34) and floor(floor(m w / 2^29) / 2^k) =
// floor(floor(m w / 2^27) / 2^(k + 2)) via floor_by_power, for |w| <= 2^63 (biquad Y) and
// |w| <= 2^58 (δ Yc), every k in [0, 58].
TEST(HostKernelHelpers, MergedFloorsEqualNestedFloors) {
  Data data(1);
  const std::array<std::int64_t, 6> edges{
      INT64_MIN, INT64_MAX, -(std::int64_t{1} << 58), (std::int64_t{1} << 58) - 1, 0, -1};
  for (int i = 0; i < 200000; ++i) {
    const std::int32_t m = data.mantissa();
    const std::int64_t w = i < 6 ? edges[static_cast<std::size_t>(i)] : data.any64();
    ASSERT_EQ(mul_wide_floor<34>(m, w), mul_32x64_floor<32>(m, w) >> 2) << m << " " << w;
    const std::int64_t yc = w >> 5;  // |yc| <= 2^58
    for (int k = 0; k <= 58; ++k) {
      const std::int64_t power = std::int64_t{1} << (62 - k);
      ASSERT_EQ(floor_by_power(mul_wide_floor<27>(m, yc), power), mul_32x64_floor<29>(m, yc) >> k)
          << m << " " << yc << " " << k;
    }
  }
}

// The biquad feedback on the host form's state: floor(floor(a Y / 2^32) / 4) with
// Y = c * 2^(ps + 3) equals floor((a 2^ps) c / 2^31), for every postShift ps and every clamped
// accumulator c in [-2^(60 - ps), 2^(60 - ps)), the bounds included.
TEST(HostKernelHelpers, PrescaledFeedbackEqualsScaledState) {
  Data data(4);
  for (int ps = 0; ps <= kBiquadMaxPostShift; ++ps) {
    const std::int64_t clip = std::int64_t{1} << (60 - ps);
    const std::array<std::int64_t, 6> edges{-clip, clip - 1, 0, -1, 1, clip / 3};
    for (int i = 0; i < 100000; ++i) {
      const std::int32_t a = i < 2 ? (i == 0 ? kMantissaMax : -kMantissaMax) : data.mantissa();
      const std::int64_t c =
          i < 6 ? edges[static_cast<std::size_t>(i)]
                : static_cast<std::int64_t>(data.pick(static_cast<std::uint64_t>(2 * clip))) - clip;
      const std::int64_t y = c * (std::int64_t{1} << (ps + 3));
      ASSERT_EQ(mul_wide_floor<31>(std::int64_t{a} * (std::int64_t{1} << ps), c),
                mul_32x64_floor<32>(a, y) >> 2)
          << a << " " << c << " " << ps;
    }
  }
}

// floor(m x / 2^k) for the exact 62-bit product m x, every k in [2, 60].
TEST(HostKernelHelpers, FloorByPowerEqualsShift) {
  Data data(2);
  for (int i = 0; i < 200000; ++i) {
    const std::int64_t p = std::int64_t{data.mantissa()} * data.sample();
    for (int k = 2; k <= 60; ++k) {
      ASSERT_EQ(floor_by_power(p, std::int64_t{1} << (64 - k)), p >> k) << p << " " << k;
    }
  }
}

// outside() counts exactly the values a clamp changes, at and around both bounds.
TEST(HostKernelHelpers, OutsideMatchesClampChange) {
  Data data(3);
  for (int post_shift = 0; post_shift <= kBiquadMaxPostShift; ++post_shift) {
    const PreparedSectionQ31Wide s = prepare_wide(random_biquad(data, post_shift));
    for (std::int64_t base : {s.clip_low, s.clip_high}) {
      for (std::int64_t d = -3; d <= 3; ++d) {
        const std::int64_t v = base + d;
        ASSERT_EQ(outside(v, s.clip_low, s.clip_span),
                  differs(clamp64(v, s.clip_low, s.clip_high), v));
      }
    }
    for (int i = 0; i < 100000; ++i) {
      const std::int64_t v = data.any64() >> 1;  // |acc| < 5 * 2^60 < 2^62 in the kernel
      ASSERT_EQ(outside(v, s.clip_low, s.clip_span),
                differs(clamp64(v, s.clip_low, s.clip_high), v));
    }
  }
}

template <Q31Rounding kRounding>
void biquads_over_every_post_shift() {
  Data data(10 + static_cast<std::uint64_t>(kRounding));
  Coverage coverage;
  for (int post_shift = 0; post_shift <= kBiquadMaxPostShift; ++post_shift) {
    for (int trial = 0; trial < 40; ++trial) {
      compare_section<kRounding>(random_biquad(data, post_shift), data, 2000, coverage);
    }
  }
  // Realistic sections: a resonant low-pass (postShift 1) and a high-gain one (postShift 2).
  compare_section<kRounding>(
      quantized({SectionKind::kBiquad, {0.0208, 0.0416, 0.0208, -1.6, 0.68}}), data, 20000,
      coverage);
  compare_section<kRounding>(quantized({SectionKind::kBiquad, {0.875, 1.75, 0.875, -0.5, 0.0}}),
                             data, 20000, coverage);
  // Both regimes exercised: many steps with a clamp, many without.
  EXPECT_GT(coverage.clamped_steps, coverage.steps / 20);
  EXPECT_LT(coverage.clamped_steps, coverage.steps - coverage.steps / 20);
}

TEST(HostKernelEquivalence, BiquadEveryPostShiftNearest) {
  biquads_over_every_post_shift<Q31Rounding::kNearest>();
}
TEST(HostKernelEquivalence, BiquadEveryPostShiftTruncate) {
  biquads_over_every_post_shift<Q31Rounding::kTruncate>();
}

template <Q31Rounding kRounding>
void deltas_over_every_exponent(SectionKind kind) {
  Data data(20 + static_cast<std::uint64_t>(kRounding) + 2 * static_cast<std::uint64_t>(kind));
  Coverage coverage;
  const std::size_t used = kind == SectionKind::kDelta1 ? 3 : 5;
  for (int e = kDeltaMinExponent; e <= kDeltaMaxExponent; ++e) {
    // Every coefficient at every exponent, the others random; and all at the same exponent.
    // Once more with the other coefficients in the narrow range, so the narrow kernel runs
    // at every exponent it takes, its bounds (d -28, c -30) included.
    for (std::size_t slot = 0; slot < used; ++slot) {
      compare_section<kRounding>(random_delta(data, kind, slot, e), data, 600, coverage);
      compare_section<kRounding>(random_delta(data, kind, slot, e, kNarrowDeltaMinExponent), data,
                                 600, coverage);
    }
    compare_section<kRounding>(random_delta(data, kind, 5, e), data, 600, coverage);
  }
  // The slow-pole region the paper's designs use (c0 = 5e-7, e = -20): long runs without clamps.
  compare_section<kRounding>(quantized({SectionKind::kDelta1, {0.0, 5e-7, 5e-7, 0.0, 0.0}}), data,
                             20000, coverage);
  compare_section<kRounding>(
      quantized({SectionKind::kDelta2, {2.0, 0.0157, 5.5e-4, 1.0000005, 4.98e-7}}), data, 20000,
      coverage);
  EXPECT_GT(coverage.clamped_steps, coverage.steps / 20);
  EXPECT_LT(coverage.clamped_steps, coverage.steps - coverage.steps / 20);
  EXPECT_GT(coverage.narrow_sections, 100U);
  EXPECT_GT(coverage.general_only_sections, 100U);
}

TEST(HostKernelEquivalence, Delta1EveryExponentNearest) {
  deltas_over_every_exponent<Q31Rounding::kNearest>(SectionKind::kDelta1);
}
TEST(HostKernelEquivalence, Delta2EveryExponentNearest) {
  deltas_over_every_exponent<Q31Rounding::kNearest>(SectionKind::kDelta2);
}
TEST(HostKernelEquivalence, Delta2EveryExponentTruncate) {
  deltas_over_every_exponent<Q31Rounding::kTruncate>(SectionKind::kDelta2);
}

std::int32_t step_portable(PreparedSectionQ31Portable& s, std::int32_t x, std::uint32_t& sat) {
  return s.kind == SectionKind::kBiquad ? step_biquad_q31_inline(s, x, sat)
                                        : step_delta_q31_inline(s, x, sat);
}

// The cascades in the host form (run-time Cascade and the unrolled FixedCascade, whose kDelta1
// skips the S2 work) against the portable kernels chained by hand; returns the clamped steps.
template <CascadeLayout kLayout>
void compare_cascades(const CascadeCoefficients<SectionQ31>& c, Data& data, int samples,
                      std::int32_t amplitude, Coverage& coverage) {
  Cascade<Q31> runtime;
  FixedCascade<Q31, kLayout> fixed;
  ASSERT_EQ(runtime.configure(c), QuantizeStatus::kOk);
  ASSERT_EQ(fixed.configure(c), QuantizeStatus::kOk);
  std::array<PreparedSectionQ31Portable, kMaxSections> chain{};
  for (std::size_t i = 0; i < kLayout.count; ++i) {
    chain[i] = prepare_portable(c.sections[i]);
  }
  std::uint32_t sat_chain = 0, sat_runtime = 0, sat_fixed = 0;
  std::int32_t held = 0;
  for (int n = 0; n < samples; ++n) {
    std::int32_t x = drive_sample(data, n, held);
    if (amplitude != INT32_MAX) x = static_cast<std::int32_t>(x % amplitude);
    const std::int32_t y_runtime = runtime.step(x, sat_runtime);
    const std::int32_t y_fixed = fixed.step(x, sat_fixed);
    const std::uint32_t before = sat_chain;
    for (std::size_t i = 0; i < kLayout.count; ++i) x = step_portable(chain[i], x, sat_chain);
    ASSERT_EQ(y_runtime, x) << "sample " << n;
    ASSERT_EQ(y_fixed, x) << "sample " << n;
    ASSERT_EQ(sat_runtime, sat_chain) << "sample " << n;
    ASSERT_EQ(sat_fixed, sat_chain) << "sample " << n;
    ++coverage.steps;
    coverage.clamped_steps += sat_chain != before ? 1 : 0;
  }
}

constexpr CascadeLayout kMixedLayout{
    6,
    {SectionKind::kBiquad, SectionKind::kDelta1, SectionKind::kBiquad, SectionKind::kDelta2,
     SectionKind::kBiquad, SectionKind::kDelta2}};

// Random cascades of the mixed layout, with exponents over the whole δ range (almost never all
// narrow: FixedCascade runs its general δ kernels) and within the narrow range (its narrow ones).
TEST(HostKernelEquivalence, RandomCascadesMatchPortableChain) {
  Data data(30);
  Coverage coverage;
  int all_narrow = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int lowest = trial % 2 == 0 ? kDeltaMinExponent : kNarrowDeltaMinExponent;
    CascadeCoefficients<SectionQ31> c;
    c.section_count = kMixedLayout.count;
    bool narrow = true;
    for (std::size_t i = 0; i < kMixedLayout.count; ++i) {
      const SectionKind kind = kMixedLayout.kinds[i];
      c.sections[i] =
          kind == SectionKind::kBiquad
              ? random_biquad(data, static_cast<int>(data.pick(9)))
              : random_delta(data, kind, 0, random_delta_exponent(data, lowest), lowest);
      if (kind != SectionKind::kBiquad) {
        narrow = narrow && prepare_wide(c.sections[i]).narrow;
      }
    }
    all_narrow += narrow ? 1 : 0;
    compare_cascades<kMixedLayout>(c, data, 1000, INT32_MAX, coverage);
  }
  EXPECT_GT(coverage.clamped_steps, coverage.steps / 20);
  EXPECT_GE(all_narrow, 200);
  EXPECT_LT(all_narrow, 300);
}

// The shipped paper_50hz K (5 biquads, δ1, δ2), the layout the firmware runs unrolled, with
// inputs of a quarter and of full scale: mostly unclamped, and clamped where the input is large.
TEST(HostKernelEquivalence, PaperControllerCascadeMatchesPortableChain) {
  constexpr auto& k = generated::paper_50hz::kControllerQ31.k;
  Data data(31);
  Coverage small, full;
  compare_cascades<layout_of(k)>(k, data, 50000, INT32_MAX / 4096, small);
  compare_cascades<layout_of(k)>(k, data, 50000, INT32_MAX, full);
  EXPECT_LT(small.clamped_steps, small.steps / 2);
  EXPECT_GT(full.clamped_steps, full.steps / 20);
}

}  // namespace
}  // namespace nanoservo::numeric

#endif  // NANOSERVO_HOST_WIDE_WORDS
