#pragma once
// The host form of the Q31 kernels (section_q31.hpp states their contract): the same integers
// on 64-bit words, for hosts with kHostWideWords (wide_arithmetic.hpp: x86-64, AArch64). It
// builds on the MCU form's prepared values, clamps and rounding, so it is read only through
// section_q31.hpp, which includes it after that form on those hosts; the MCU never reads it.
#include <array>
#include <cstdint>

#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_coefficients.hpp"
#include "nanoservo/numeric/wide_arithmetic.hpp"

static_assert(nanoservo::numeric::kHostWideWords,
              "the Q31 host form needs a 128-bit product and conditional selects");

namespace nanoservo::numeric {

// ---- Host form (kHostWideWords, wide_arithmetic.hpp) -------------------------------------------
// The same integers as the contract of section_q31.hpp, on 64-bit words: mantissas and input states
// are stored as int64 (the same values), so a product reads its operand straight from memory
// instead of through a sign-extending load, and the kernels take and return the Q31 sample as int64
// (its value always lies in [-2^31, 2^31), so the cascades pass it on without sign extension). The
// rewrites below change instructions, never values: every output, state and saturation count
// equals the portable form's for every input the contract allows
// (tests/firmware-kernels/host_kernel_equivalence_test.cpp compares the two forms over every
// postShift and δ exponent, with random and edge-value data that drives every clamp).
//   - floor(floor(p / 2^a) / 2^b) = floor(p / 2^(a + b)) for integers p and a, b >= 0, so
//     kBiquad's feedback floor(floor(a Y / 2^32) / 4) is one 128-bit shift, and δ's
//     floor(floor(c Yc / 2^29) / 2^(2 - e)) equals floor(floor(c Yc / 2^27) / 2^(4 - e)).
//   - kBiquad's feedback F(a, Y) = floor(a Y / 2^34) with Y = clipped * 2^(postShift + 3) is
//     floor((a 2^31) (clipped 2^(postShift + 2)) / 2^64), the high word of one widening
//     multiply: the host form stores the feedback mantissas times 2^31 (|a 2^31| < 2^62) and
//     shifts the clamped accumulator once for both products (|clipped 2^(postShift + 2)| <=
//     2^62), so neither product needs the double-word shift (SHRD) that floor(p / 2^31) of a
//     128-bit p costs, and the state keeps no Y.
//   - kBiquad's state is transposed: instead of x1, x2, Y1, Y2 (four loads and four stores per
//     sample, two of them the delay-line shift) it holds the terms of the coming accumulators
//     as soon as their operands are known, three words read and written once each:
//       w3 = b1 x1 (exact), w1 = P = (b2 x2 >> 2) - F(a1, Y1) - F(a2, Y2),
//       w2 = T = (b2 x1 >> 2) - F(a2, Y1)   (the part of the accumulator after next),
//     and acc = ((b0 x + w3) >> 2) + w1 is the contract's sum with its integer terms grouped
//     differently (|w1| < 3 * 2^60, so no grouping overflows). Reset (all zero) is the
//     portable form's zero state.
//   - δ's off-path right shifts (d1 x, d0 x and the two c Yc terms, none of which reaches this
//     sample's output) are floor_by_power multiplies by a precomputed power of two, which needs
//     no shift count in CL. The d2 x shift on the input-output path stays a shift (one cycle).
//   - kBiquad counts its clamp as outside(acc, clip_low, clip_span): acc - clip_low read as
//     unsigned exceeds clip_high - clip_low exactly when the clamp changes acc.
//   - kBiquad's output (clipped + bias) >> (29 - ps) is, when acc lies inside the clip range,
//     floor((t + 4 (w1 + bias)) / 2^(31 - ps)) with t = b0 x + w3 (acc = floor(t / 4) + w1 and
//     floor(floor(v / 4) / 2^k) = floor(v / 2^(k + 2))): 4 (w1 + bias) is formed from the state
//     before x arrives, so the path from x to the output is a product, an add and a shift. The
//     sum can exceed 64 bits only when acc is outside the clip range (inside, |t + 4 (w1 +
//     bias)| < 2^(62 - ps) + 4), so it is formed with wrapping unsigned adds, and a sample whose
//     accumulator the clamp changes recomputes the output from the clamped value.
//   - The clamps of the biquad accumulator and of the narrow δ kernel's output and states are
//     clamp_counted (wide_arithmetic.hpp): a predicted branch to a cold clamp64 that also
//     counts, instead of two selects on the section's input-output path. A clamp acts only in
//     a sample that saturates, which the supervisor latches as a fault; the values are the
//     selects' values in every sample.
//   - δ sections whose shifts are all at most 32 (d exponents >= -28, c exponents >= -30, which
//     every shipped design meets) run step_delta_q31_narrow: each product is the high word of
//     one widening multiply by a prescaled mantissa, with no shift and no second multiply. The
//     choice depends on the coefficients only (a prepared flag: per section in Cascade, one test
//     per cascade in FixedCascade), so every sample runs the same instructions.
struct PreparedSectionQ31Wide {
  SectionKind kind = SectionKind::kBiquad;
  // kBiquad: {b0, b1, b2, a1 * 2^31, a2 * 2^31} (the feedback mantissas scaled for a high-word
  // product, see "Host form"); δ: as the portable form.
  std::array<std::int64_t, kSectionCoefficients> m{};
  // kBiquad: postShift + 2, the left shift of the clamped accumulator for the feedback products.
  std::uint8_t feedback_shift = 0;
  std::array<std::uint8_t, kSectionCoefficients> shift{};
  // δ: the off-path products' shifts as multipliers for floor_by_power (wide_arithmetic.hpp):
  // [1], [2] = 2^(64 - shift) for d1 x, d0 x; [3], [4] = 2^(62 - shift) for floor(m Yc / 2^27).
  std::array<std::int64_t, kSectionCoefficients> power{};
  // δ with narrow exponents (every d exponent >= -28, every c exponent >= -30, i.e. every
  // shift <= 32): each product is the high word of one widening multiply, see "Host form".
  // scaled[i] = m[i] * 2^(32 - shift[i]), below 2^63.
  std::array<std::int64_t, kSectionCoefficients> scaled{};
  bool narrow = false;
  std::int64_t clip_low = 0;
  std::int64_t clip_high = 0;
  std::int64_t clip_span = 0;  // clip_high - clip_low
  std::int64_t output_half_lsb = 0;
  std::uint8_t output_shift = 0;
  // kBiquad: output_shift + 2 and 4 * output_half_lsb, the fast output's (see "Host form").
  std::uint8_t output_shift_ahead = 0;
  std::uint64_t output_bias_ahead = 0;
  // kBiquad (the transposed state, see "Host form"): w1 = P, the part of the next sample's
  // accumulator that does not depend on its input; w2 = T, the part of the accumulator two
  // samples ahead that is known now; w3 = Q = b1 x, the exact product of the last input.
  // δ: w1 = S1, w2 = S2, w3 unused.
  std::int64_t w1 = 0;
  std::int64_t w2 = 0;
  std::int64_t w3 = 0;
};

// Requires validate(s) == kOk. The portable form's values (the contract's integers), widened,
// and the host form's own precomputations from them.
constexpr PreparedSectionQ31Wide prepare_wide(const SectionQ31& s) {
  const PreparedSectionQ31Portable portable = prepare_portable(s);
  PreparedSectionQ31Wide p;
  p.kind = portable.kind;
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) p.m[i] = portable.m[i];
  p.shift = portable.shift;
  if (s.kind == SectionKind::kBiquad) {
    const int post_shift = s.exponent[0];
    p.clip_low = portable.clip_low;
    p.clip_high = portable.clip_high;
    p.clip_span = p.clip_high - p.clip_low;
    // |a| * 2^31 < 2^62 and |clipped| * 2^(postShift + 2) <= 2^62 (see "Host form").
    for (std::size_t i = 3; i < 5; ++i) p.m[i] = p.m[i] * (std::int64_t{1} << 31);
    p.feedback_shift = static_cast<std::uint8_t>(post_shift + 2);
    p.output_half_lsb = portable.output_half_lsb;
    p.output_shift = portable.output_shift;
    p.output_shift_ahead = static_cast<std::uint8_t>(31 - post_shift);
    p.output_bias_ahead = std::uint64_t{1} << (30 - post_shift);
    return p;
  }
  // shift in [2, 60] for d (i < 3), [0, 58] for c: both exponents below lie in [4, 62].
  for (std::size_t i = 1; i < 3; ++i) p.power[i] = std::int64_t{1} << (64 - p.shift[i]);
  for (std::size_t i = 3; i < 5; ++i) p.power[i] = std::int64_t{1} << (62 - p.shift[i]);
  p.narrow = true;
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) p.narrow = p.narrow && p.shift[i] <= 32;
  for (std::size_t i = 0; i < kSectionCoefficients && p.narrow; ++i) {
    p.scaled[i] = p.m[i] * (std::int64_t{1} << (32 - p.shift[i]));
  }
  return p;
}

// The zero state, as after prepare (the portable form's zero state, see "Host form").
constexpr void clear_state(PreparedSectionQ31Wide& s) {
  s.w1 = 0;
  s.w2 = 0;
  s.w3 = 0;
}

// Makes the compiler complete the stores of the section's state words at this point: an empty
// asm statement that reads and writes them in memory, so it emits no instruction and changes
// no value. Without it GCC sinks the state stores of every section of an unrolled cascade to
// the end of the block and, inside ServoApp's step, spills the pending values to the stack
// (callgrind, q31-robust-fixed: 1445 against 1380 instructions per sample). The δ kernels
// have two state words (kWords = 2), the biquad three.
template <int kWords>
[[gnu::always_inline]] inline void store_state_here(PreparedSectionQ31Wide& s) {
  if constexpr (kWords == 3) {
    asm volatile("" : "+m"(s.w1), "+m"(s.w2), "+m"(s.w3));
  } else {
    asm volatile("" : "+m"(s.w1), "+m"(s.w2));
  }
}

// Host form of kBiquad (see "Host form"): the portable kernel's integers in the
// transposed state, x and the result as int64 holding a Q31 value. The output is
// (clipped + bias) >> (29 - postShift) as in the portable kernel's 64-bit-shift path.
template <Q31Rounding kRounding = Q31Rounding::kNearest>
[[gnu::always_inline]] inline std::int64_t step_biquad_q31_wide(PreparedSectionQ31Wide& s,
                                                                std::int64_t x,
                                                                std::uint32_t& saturations) {
  // acc = ((b0 x + b1 x1) >> 2) + (b2 x2 >> 2) - F(a1, Y1) - F(a2, Y2), with w3 = b1 x1 and
  // w1 = the last three terms, both computed in the previous sample. |t| < 2^63.
  const std::int64_t t = s.m[0] * x + s.w3;
  const std::int64_t acc = (t >> 2) + s.w1;
  const std::int64_t bias = kRounding == Q31Rounding::kNearest ? s.output_half_lsb : 0;
  // The output (acc + bias) >> (29 - postShift) as floor((t + 4 (w1 + bias)) / 2^(31 -
  // postShift)) (see "Host form"): one add and one shift after the product, the second operand
  // known before x. Wrapping sums: exact whenever acc lies inside the clip range.
  const std::uint64_t bias_ahead = kRounding == Q31Rounding::kNearest ? s.output_bias_ahead : 0;
  const std::uint64_t ahead = (static_cast<std::uint64_t>(s.w1) << 2) + bias_ahead;
  std::int64_t y =
      static_cast<std::int64_t>(static_cast<std::uint64_t>(t) + ahead) >> s.output_shift_ahead;
  // Keeps the fast output ahead of the clamp test: otherwise GCC sinks it into the branch's
  // not-taken side and lays that side out of line, two taken jumps per section.
  asm volatile("" : "+r"(y));
  // |acc| < 5 * 2^60 and |clip_low| <= 2^60, so acc - clip_low cannot overflow.
  std::int64_t clipped = acc;
  if (outside(acc, s.clip_low, s.clip_span)) [[unlikely]] {
    clipped = clamp_acted(acc, s.clip_low, s.clip_high, saturations);
    y = (clipped + bias) >> s.output_shift;
  }
  // F(a, Y) = floor(a Y / 2^34) with Y = clipped * 2^(postShift + 3) is the high word of
  // (a 2^31) (clipped 2^(postShift + 2)); m[3], m[4] hold a * 2^31 (see "Host form").
  const std::int64_t feedback_operand = shift_left(clipped, s.feedback_shift);
  s.w1 = s.w2 - floor_by_power(s.m[3], feedback_operand);
  s.w2 = ((s.m[2] * x) >> 2) - floor_by_power(s.m[4], feedback_operand);
  s.w3 = s.m[1] * x;
  store_state_here<3>(s);
  return y;
}

// The two host δ kernels below differ only in how they form the products; the output and the
// state updates are these (the portable kernel's clamps and counts, see "Host form").

// Y = product + S1, clamped and counted (yc), and the Q31 output (yc + bias) >> 27 with S1 +
// bias formed before the product arrives (one add after the product instead of two).
template <Q31Rounding kRounding>
[[gnu::always_inline]] inline std::int64_t delta_output_wide(std::int64_t product, std::int64_t s1,
                                                             std::int64_t& yc,
                                                             std::uint32_t& saturations) {
  constexpr std::int64_t kBias = rounding_bias<kRounding>(27);
  constexpr std::int64_t kHigh = kDeltaOutputClip - 1 - kBias;
  const std::int64_t y = product + s1;
  // The empty asm keeps GCC from reassociating S1 + bias into y + bias.
  std::int64_t ahead = s1 + kBias;
  asm("" : "+r"(ahead));
  std::int64_t out = (product + ahead) >> 27;
  asm volatile("" : "+r"(out));  // as in step_biquad_q31_wide
  yc = y;
  if (outside(y, -kDeltaOutputClip, kHigh + kDeltaOutputClip)) [[unlikely]] {
    yc = clamp_acted(y, -kDeltaOutputClip, kHigh, saturations);
    out = (yc + kBias) >> 27;
  }
  return out;
}

// S1' = S1 + S2 + s1_terms, S2' = S2 + s2_terms (kSecondState), else S1' = S1 + s1_terms;
// each clamped to ±2^60 and counted.
template <bool kSecondState>
[[gnu::always_inline]] inline void update_delta_states_wide(PreparedSectionQ31Wide& s,
                                                            std::int64_t s1_terms,
                                                            std::int64_t s2_terms,
                                                            std::uint32_t& saturations) {
  constexpr std::int64_t kSpan = 2 * kDeltaStateClip;
  const std::int64_t s1_feed = s.w1 + s1_terms;
  if constexpr (kSecondState) {
    const std::int64_t s1 = s1_feed + s.w2;
    const std::int64_t s2 = s.w2 + s2_terms;
    s.w1 = clamp_counted(s1, -kDeltaStateClip, kSpan, kDeltaStateClip, saturations);
    s.w2 = clamp_counted(s2, -kDeltaStateClip, kSpan, kDeltaStateClip, saturations);
  } else {
    s.w1 = clamp_counted(s1_feed, -kDeltaStateClip, kSpan, kDeltaStateClip, saturations);
  }
  store_state_here<2>(s);
}

// Host form of kDelta1 / kDelta2 for a section with narrow exponents (s.narrow): every product
// is the high word of one widening multiply instead of a product and a floor_by_power (or a
// shift). d x = floor(m x / 2^s) = high(m 2^(32 - s) * x 2^32) for s <= 32 (|x 2^32| <= 2^63),
// and c Yc = floor(m Yc / 2^(29 + k)) = high(m 2^(32 - k) * 8 Yc) for k <= 32 (|8 Yc| <= 2^61).
template <Q31Rounding kRounding = Q31Rounding::kNearest, bool kSecondState = true>
[[gnu::always_inline]] inline std::int64_t step_delta_q31_narrow(PreparedSectionQ31Wide& s,
                                                                 std::int64_t x,
                                                                 std::uint32_t& saturations) {
  const std::int64_t xw = x * (std::int64_t{1} << 32);
  std::int64_t yc = 0;
  const std::int64_t out =
      delta_output_wide<kRounding>(floor_by_power(s.scaled[0], xw), s.w1, yc, saturations);
  const std::int64_t ycw = yc * 8;
  const std::int64_t s1_terms = floor_by_power(s.scaled[1], xw) - floor_by_power(s.scaled[3], ycw);
  const std::int64_t s2_terms =
      kSecondState ? floor_by_power(s.scaled[2], xw) - floor_by_power(s.scaled[4], ycw) : 0;
  update_delta_states_wide<kSecondState>(s, s1_terms, s2_terms, saturations);
  return out;
}

// Host form of kDelta1 / kDelta2 for any exponents: the portable kernel with 64-bit operands.
template <Q31Rounding kRounding = Q31Rounding::kNearest, bool kSecondState = true>
[[gnu::always_inline]] inline std::int64_t step_delta_q31_general(PreparedSectionQ31Wide& s,
                                                                  std::int64_t x,
                                                                  std::uint32_t& saturations) {
  std::int64_t yc = 0;
  const std::int64_t out =
      delta_output_wide<kRounding>((s.m[0] * x) >> s.shift[0], s.w1, yc, saturations);
  const std::int64_t s1_terms = floor_by_power(s.m[1] * x, s.power[1]) -
                                floor_by_power(mul_wide_floor<27>(s.m[3], yc), s.power[3]);
  const std::int64_t s2_terms = kSecondState
                                    ? floor_by_power(s.m[2] * x, s.power[2]) -
                                          floor_by_power(mul_wide_floor<27>(s.m[4], yc), s.power[4])
                                    : 0;
  update_delta_states_wide<kSecondState>(s, s1_terms, s2_terms, saturations);
  return out;
}

// Host form of kDelta1 / kDelta2: the section's own form, chosen by its coefficients (the same
// instruction path for every sample).
template <Q31Rounding kRounding = Q31Rounding::kNearest, bool kSecondState = true>
[[gnu::always_inline]] inline std::int64_t step_delta_q31_wide(PreparedSectionQ31Wide& s,
                                                               std::int64_t x,
                                                               std::uint32_t& saturations) {
  if (s.narrow) return step_delta_q31_narrow<kRounding, kSecondState>(s, x, saturations);
  return step_delta_q31_general<kRounding, kSecondState>(s, x, saturations);
}

// The host form behind the portable kernels' interface (int32 in and out).
template <Q31Rounding kRounding = Q31Rounding::kNearest>
[[gnu::always_inline]] inline std::int32_t step_biquad_q31_inline(PreparedSectionQ31Wide& s,
                                                                  std::int32_t x,
                                                                  std::uint32_t& saturations) {
  return static_cast<std::int32_t>(step_biquad_q31_wide<kRounding>(s, x, saturations));
}

template <Q31Rounding kRounding = Q31Rounding::kNearest, bool kSecondState = true>
[[gnu::always_inline]] inline std::int32_t step_delta_q31_inline(PreparedSectionQ31Wide& s,
                                                                 std::int32_t x,
                                                                 std::uint32_t& saturations) {
  return static_cast<std::int32_t>(step_delta_q31_wide<kRounding, kSecondState>(s, x, saturations));
}

// One section in the host form with the sample kept as int64 from section to section (the
// cascades' host path): kKind fixed at compile time (FixedCascade; kDelta1 skips S2 as in the
// portable FixedCascade) or the section's own kind (kind_at_run_time, Cascade).
// kNarrow (FixedCascade, when every δ section of the cascade has narrow exponents) runs the
// narrow δ kernel without testing each section's flag.
template <SectionKind kKind, bool kNarrow = false>
[[gnu::always_inline]] inline std::int64_t step_chained(PreparedSectionQ31Wide& s, std::int64_t x,
                                                        std::uint32_t& saturations) {
  constexpr bool kSecondState = kKind == SectionKind::kDelta2;
  if constexpr (kKind == SectionKind::kBiquad) {
    return step_biquad_q31_wide(s, x, saturations);
  } else if constexpr (kNarrow) {
    return step_delta_q31_narrow<Q31Rounding::kNearest, kSecondState>(s, x, saturations);
  } else {
    return step_delta_q31_general<Q31Rounding::kNearest, kSecondState>(s, x, saturations);
  }
}

// kDelta1 takes the kSecondState = false path here too (its S2 work is provably a no-op, see
// step_delta_q31_inline), which saves more than the extra kind test costs. Always inlined into
// the cascade's loop: as a call (GCC's choice in ServoApp's step) the call, the saved registers
// and the reloads cost more than the host form saves.
[[gnu::always_inline]] inline std::int64_t step_section_chained(PreparedSectionQ31Wide& s,
                                                                std::int64_t x,
                                                                std::uint32_t& saturations) {
  if (s.kind == SectionKind::kBiquad) return step_biquad_q31_wide(s, x, saturations);
  if (s.kind == SectionKind::kDelta1) {
    return step_delta_q31_wide<Q31Rounding::kNearest, false>(s, x, saturations);
  }
  return step_delta_q31_wide(s, x, saturations);
}

}  // namespace nanoservo::numeric
