// The ARMv7-M section kernels against their portable references, on the target (QEMU mps2-an385
// for Cortex-M3, mps2-an386 for Cortex-M4F): 10^6 samples per section kind with random
// coefficients (redrawn every kSamplesPerSet samples, magnitudes spread over every exponent)
// and random inputs (full-scale noise, INT32_MIN/MAX stretches that drive every clamp, quiet
// stretches). Every output, state word and saturation count must be identical; the test also
// requires both saturating and non-saturating samples, so both regimes were exercised. On the
// Cortex-M4F the float32 biquad (section_f32.hpp) is compared bit for bit the same way, and the
// controller's int32 saturations (wide_arithmetic.hpp) with their 64-bit form.
#include <array>
#include <cstdint>

#include "nanoservo/numeric/fixed_cascade.hpp"
#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_f32.hpp"
#include "nanoservo/numeric/section_q31.hpp"
#include "target_test.hpp"

namespace {

using namespace nanoservo;
using namespace nanoservo::numeric;

constexpr unsigned kSamples = 1'000'000;
constexpr unsigned kSamplesPerSet = 500;

struct Random {
  std::uint64_t state = 0x9E37'79B9'7F4A'7C15ULL;
  std::uint32_t next() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return static_cast<std::uint32_t>(state >> 32);
  }
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint32_t>(n)); }
  // A mantissa of random magnitude: any bit length, the extremes included.
  std::int32_t mantissa() {
    switch (below(8)) {
      case 0:
        return 2147483647;
      case 1:
        return -2147483647;
      case 2:
        return 0;
      default: {
        const auto m = static_cast<std::int32_t>(next() >> 1) >> below(31);
        return (next() & 1U) != 0U ? m : -m;
      }
    }
  }
  std::int32_t input(unsigned phase) {
    switch (phase % 4) {
      case 0:
        return static_cast<std::int32_t>(next());
      case 1:
        return (next() & 1U) != 0U ? INT32_MAX : INT32_MIN;
      case 2:
        return static_cast<std::int32_t>(next()) >> (8 + below(20));
      default:
        return static_cast<std::int32_t>(next()) >> below(31);
    }
  }
};

SectionQ31 random_section(Random& r, SectionKind kind, bool narrow) {
  SectionQ31 s;
  s.kind = kind;
  if (kind == SectionKind::kBiquad) {
    const auto post_shift = static_cast<std::int8_t>(r.below(kBiquadMaxPostShift + 1));
    for (std::size_t i = 0; i < 5; ++i) {
      s.mantissa[i] = r.mantissa();
      s.exponent[i] = post_shift;
    }
    return s;
  }
  const std::size_t used = kind == SectionKind::kDelta1 ? 3 : 5;
  for (std::size_t i = 0; i < used; ++i) {
    // Narrow: d exponents >= -28, c exponents >= -29 (section_q31_armv7m.hpp).
    const bool c_slot = i >= used - (kind == SectionKind::kDelta1 ? 1 : 2);
    const int low = narrow ? (c_slot ? -29 : -28) : kDeltaMinExponent;
    s.mantissa[i] = r.mantissa();
    s.exponent[i] = static_cast<std::int8_t>(low + r.below(kDeltaMaxExponent - low + 1));
  }
  return s;
}

struct Tally {
  unsigned mismatches = 0;
  unsigned saturating_samples = 0;
  unsigned quiet_samples = 0;
  unsigned fast_sets = 0;
  unsigned fallback_sets = 0;
};

bool same_state(const Q31ContractState& a, const Q31ContractState& b, bool biquad) {
  return a.w1 == b.w1 && a.w2 == b.w2 && (!biquad || (a.x1 == b.x1 && a.x2 == b.x2));
}

// One coefficient set: kSamplesPerSet samples through both forms.
void run_set(Random& r, const SectionQ31& q, unsigned& phase, Tally& t) {
  PreparedSectionQ31Portable reference = prepare_portable(q);
  PreparedSectionQ31 fast = prepare(q);
  (fast.fast ? t.fast_sets : t.fallback_sets) += 1;
  const bool biquad = q.kind == SectionKind::kBiquad;
  for (unsigned n = 0; n < kSamplesPerSet; ++n) {
    if (n % 50 == 0) ++phase;
    const std::int32_t x = r.input(phase);
    std::uint32_t sat_reference = 0;
    std::uint32_t sat_fast = 0;
    // The run-time cascades' calls: kDelta1 runs the kDelta2 path in the reference.
    const std::int32_t y_reference = biquad ? step_biquad_q31_inline(reference, x, sat_reference)
                                            : step_delta_q31_inline(reference, x, sat_reference);
    const std::int32_t y_fast = step_section(fast, x, sat_fast);
    const bool same = y_reference == y_fast && sat_reference == sat_fast &&
                      same_state(contract_state(reference), contract_state(fast), biquad);
    if (!same) ++t.mismatches;
    (sat_reference != 0 ? t.saturating_samples : t.quiet_samples) += 1;
  }
}

void expect_equal_forms(SectionKind kind, bool narrow, unsigned samples) {
  Random r;
  r.state ^= static_cast<std::uint64_t>(kind) * 0x1234'5678'9ABCULL + (narrow ? 1U : 0U);
  Tally t;
  unsigned phase = 0;
  for (unsigned done = 0; done < samples; done += kSamplesPerSet) {
    run_set(r, random_section(r, kind, narrow), phase, t);
  }
  board::print("  samples ");
  board::print_unsigned(samples);
  board::print(", saturating ");
  board::print_unsigned(t.saturating_samples);
  board::print(", fast sets ");
  board::print_unsigned(t.fast_sets);
  board::print(", portable-fallback sets ");
  board::print_unsigned(t.fallback_sets);
  board::print(", mismatches ");
  board::print_unsigned(t.mismatches);
  board::print("\n");
  NS_EXPECT(t.mismatches == 0);
  NS_EXPECT(t.saturating_samples > samples / 100);
  NS_EXPECT(t.quiet_samples > samples / 100);
  NS_EXPECT(narrow ? t.fallback_sets == 0 : t.fallback_sets > 0);
}

void biquad_q31() {
  expect_equal_forms(SectionKind::kBiquad, true, kSamples);
}
void delta1_q31() {
  expect_equal_forms(SectionKind::kDelta1, true, kSamples);
}
void delta2_q31() {
  expect_equal_forms(SectionKind::kDelta2, true, kSamples);
}
// Exponents over the whole δ range: the sections outside the narrow one run the portable
// kernel on the fast form's words.
void delta1_q31_any_exponent() {
  expect_equal_forms(SectionKind::kDelta1, false, 100'000);
}
void delta2_q31_any_exponent() {
  expect_equal_forms(SectionKind::kDelta2, false, 100'000);
}

// A fixed cascade (biquad, δ1, δ2) against the reference kernels chained the same way, with
// coefficient sets inside and outside the fast δ range: both of FixedCascade's forms (the fast
// kernels walking the cascade, and the out-of-line general form).
void fixed_cascade_q31() {
  constexpr CascadeLayout kLayout{
      3, {SectionKind::kBiquad, SectionKind::kDelta1, SectionKind::kDelta2}};
  Random r;
  unsigned mismatches = 0;
  unsigned general_sets = 0;
  unsigned phase = 0;
  for (unsigned set = 0; set < 200; ++set) {
    const bool narrow = set % 2 == 0;
    CascadeCoefficients<SectionQ31> c{};
    c.section_count = 3;
    for (std::size_t i = 0; i < 3; ++i) c.sections[i] = random_section(r, kLayout.kinds[i], narrow);
    static FixedCascade<Q31, kLayout> fixed;
    if (fixed.configure(c) != QuantizeStatus::kOk) ++mismatches;
    std::array<PreparedSectionQ31Portable, 3> chain{};
    bool all_fast = true;
    for (std::size_t i = 0; i < 3; ++i) {
      chain[i] = prepare_portable(c.sections[i]);
      all_fast = all_fast && prepare(c.sections[i]).fast;
    }
    if (!all_fast) ++general_sets;
    for (unsigned n = 0; n < kSamplesPerSet; ++n) {
      if (n % 50 == 0) ++phase;
      const std::int32_t x = r.input(phase);
      std::uint32_t sat_reference = 0;
      std::uint32_t sat_fixed = 0;
      std::int32_t y = step_biquad_q31_inline(chain[0], x, sat_reference);
      y = step_delta_q31_inline<Q31Rounding::kNearest, false>(chain[1], y, sat_reference);
      y = step_delta_q31_inline<Q31Rounding::kNearest, true>(chain[2], y, sat_reference);
      if (fixed.step(x, sat_fixed) != y || sat_fixed != sat_reference) ++mismatches;
    }
  }
  board::print("  samples ");
  board::print_unsigned(200 * kSamplesPerSet);
  board::print(", general-form sets ");
  board::print_unsigned(general_sets);
  board::print(", mismatches ");
  board::print_unsigned(mismatches);
  board::print("\n");
  NS_EXPECT(mismatches == 0);
  NS_EXPECT(general_sets > 20 && general_sets < 180);
}

// The controller's int32 saturations (wide_arithmetic.hpp) against the 64-bit reference.
void int32_saturations() {
  Random r;
  unsigned mismatches = 0;
  unsigned saturating = 0;
  for (unsigned n = 0; n < kSamples; ++n) {
    const std::int32_t a = r.input(n / 64);
    const std::int32_t b = r.input(n / 64 + 1 + (n & 1U));
    const unsigned k = static_cast<unsigned>(r.below(31));
    std::uint32_t counts[6] = {};
    const bool same =
        add_saturating_q31(a, b, counts[0]) == saturate_to_q31(std::int64_t{a} + b, counts[1]) &&
        subtract_saturating_q31(a, b, counts[2]) ==
            saturate_to_q31(std::int64_t{a} - b, counts[3]) &&
        shifted_difference_saturating_q31(a, b, k, counts[4]) ==
            saturate_to_q31(shift_left(std::int64_t{a} - b, k), counts[5]) &&
        counts[0] == counts[1] && counts[2] == counts[3] && counts[4] == counts[5];
    if (!same) ++mismatches;
    if (counts[1] + counts[3] + counts[5] != 0) ++saturating;
  }
  board::print("  samples ");
  board::print_unsigned(kSamples);
  board::print(", saturating ");
  board::print_unsigned(saturating);
  board::print(", mismatches ");
  board::print_unsigned(mismatches);
  board::print("\n");
  NS_EXPECT(mismatches == 0);
  NS_EXPECT(saturating > kSamples / 100 && saturating < kSamples - kSamples / 100);
}

#if NANOSERVO_ARMV7EM_F32_BIQUAD
// A float of random sign and magnitude 2^[lo, hi) (exact zeros of both signs now and then).
float random_float(Random& r, int lo, int hi) {
  if (r.below(64) == 0) return (r.next() & 1U) != 0U ? 0.0F : -0.0F;
  float v = 1.0F + static_cast<float>(r.next() >> 9) * 0x1p-23F;
  for (int e = lo + r.below(hi - lo); e > 0; --e) v *= 2.0F;
  for (int e = lo + r.below(hi - lo); e < 0; ++e) v *= 0.5F;
  return (r.next() & 1U) != 0U ? v : -v;
}

std::uint32_t float_bits(float v) {
  std::uint32_t b;
  __builtin_memcpy(&b, &v, sizeof b);
  return b;
}

// Identical bits, or both NaN: which operand's NaN an operation propagates is not fixed by the
// C++ reference (GCC may swap the operands of a commutative float operation), and no consumer
// reads a NaN's payload (the controller latches nonfinite on any NaN).
bool same_float(float a, float b) {
  return float_bits(a) == float_bits(b) || (a != a && b != b);
}

// The Cortex-M4F biquad against the C++ recursion, bit for bit (outputs and both states).
void biquad_f32() {
  Random r;
  unsigned mismatches = 0;
  unsigned overflowed = 0;
  for (unsigned set = 0; set < kSamples / kSamplesPerSet; ++set) {
    PreparedSectionF32 reference{};
    for (float* c : {&reference.p0, &reference.p1, &reference.p2, &reference.q1, &reference.q2}) {
      *c = random_float(r, -12, 2);
    }
    PreparedSectionF32 fast = reference;
    for (unsigned n = 0; n < kSamplesPerSet; ++n) {
      const float x = random_float(r, -40, n % 100 < 90 ? 10 : 120);
      const float y_reference = step_biquad_f32_reference(reference, x);
      const float y_fast = step_biquad_f32_armv7em(fast, x);
      if (!same_float(y_reference, y_fast) || !same_float(reference.s1, fast.s1) ||
          !same_float(reference.s2, fast.s2)) {
        ++mismatches;
      }
      if (!(y_reference - y_reference == 0.0F)) ++overflowed;
    }
  }
  board::print("  samples ");
  board::print_unsigned(kSamples);
  board::print(", non-finite outputs ");
  board::print_unsigned(overflowed);
  board::print(", mismatches ");
  board::print_unsigned(mismatches);
  board::print("\n");
  NS_EXPECT(mismatches == 0);
  NS_EXPECT(overflowed > 0 && overflowed < kSamples / 2);
}
#endif

constexpr std::array kTests {
  target_test::TestCase{"biquad_q31", biquad_q31}, target_test::TestCase{"delta1_q31", delta1_q31},
      target_test::TestCase{"delta2_q31", delta2_q31},
      target_test::TestCase{"delta1_q31_any_exponent", delta1_q31_any_exponent},
      target_test::TestCase{"delta2_q31_any_exponent", delta2_q31_any_exponent},
      target_test::TestCase{"fixed_cascade_q31", fixed_cascade_q31},
      target_test::TestCase{"int32_saturations", int32_saturations},
#if NANOSERVO_ARMV7EM_F32_BIQUAD
      target_test::TestCase{"biquad_f32", biquad_f32},
#endif
};

}  // namespace

int main() {
  return target_test::run_tests("section_kernels", kTests);
}
