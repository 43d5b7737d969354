#pragma once
// Q31 section kernels. Input and output are Q31 fractions (value = q * 2^-31, in [-1, 1)).
// Coefficients are mantissa/exponent pairs (coefficients.hpp, numeric/quantize.hpp).
//
// ---- kBiquad: direct form I, 64-bit accumulator, 1.63 feedback state --------------------------
// (the structure of CMSIS-DSP arm_biquad_cas_df1_32x64_q31, with saturation and rounding added)
//   acc = (b0 x + b1 x1 + b2 x2) / 4  -  floor(a1 Y1 / 2^34)  -  floor(a2 Y2 / 2^34)
//   The product terms b x are exact 62-bit integers, each divided by 4 (floor). acc's unit is
//   2^(postShift - 60), i.e. value(acc) = acc * 2^(postShift - 60); every term is below 2^60 in
//   magnitude, so five of them cannot overflow 64 bits.
//   Output clip: acc is clamped to [-2^(60 - postShift), 2^(60 - postShift) - 1 - 2^(28 -
//   postShift)], the Q31 range [-1, 1) less half an output LSB, so the rounded output never
//   exceeds INT32_MAX; each clamp counts one saturation. All clamps are branch-free selects
//   (the MCU form; the host form's are predicted branches, see "Host form").
//   Feedback state (1.63): Y = clamped acc * 2^(postShift + 3), exact.
//   Output: q = round(Y / 2^32), the high word of Y + 2^31 (floor: the high word of Y).
//   State: x1, x2 (Q31 inputs), Y1, Y2 (Q1.63 outputs before output rounding).
//   Error: per sample the accumulator carries at most 5 units of 2^(postShift - 60) (three
//   floor(/4) and two floor(/2^34)), which the recursion 1/A(z) amplifies by at most
//   ||1/A||_1; the output rounding adds 2^-32 (half a Q31 LSB) that is not fed back. Bound:
//     |y - y_exact| <= 2^-32 + 5 * 2^(postShift - 60) * ||1/A||_1,N    (value units)
//
// ---- kDelta1, kDelta2: δ-operator observer form with 64-bit state ---------------------------
//   Y  = d2 x + S1                    (kDelta1 runs as kDelta2 with {d1, d0, 0 | c0, 0})
//   S1' = S1 + S2 + d1 x - c1 Yc
//   S2' = S2 + d0 x - c0 Yc
//   Yc = Y clamped to the Q31 range. States and Y are 64-bit integers with unit 2^-58
//   (value = W * 2^-58, range of the state clamp ±4 = ±2^60 units, 5 bits above the Q31 range).
//   Per-coefficient exponents e in [kDeltaMinExponent, 2]: d x = floor(m x / 2^(4 - e)),
//   c Yc = floor(floor(m Yc / 2^29) / 2^(2 - e)). Every term is below 2^60 units and the states
//   are clamped to ±2^60, so the sums stay below 2^62: no overflow. Each clamp (Y, S1, S2)
//   counts one saturation.
//   Output: q = round(Yc / 2^27) (or floor); the clamp of Y leaves room for the rounding bias.
//   Error: per sample each state update carries at most 2 units of 2^-58 (one floor per
//   product, the nested floor of c Yc counts once); bound
//     |y - y_exact| <= 2^-32 + 2^-58 * (2 ||h_1||_1,N + 2 ||h_2||_1,N + ||h_y||_1,N)
//   with h_j the impulse response from state j to the output. For a pole at 1 - 5e-7 the
//   internal term is about 2^-58 * 4 * 2e6 = 3e-11, below the output rounding.
#include <array>
#include <concepts>
#include <cstdint>
#include <type_traits>

#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_coefficients.hpp"
#include "nanoservo/numeric/wide_arithmetic.hpp"

namespace nanoservo::numeric {

enum class Q31Rounding : std::uint8_t { kNearest, kTruncate };

// The MCU form (and the reference form of the host-form equivalence test).
struct PreparedSectionQ31Portable {
  SectionKind kind = SectionKind::kBiquad;
  // kBiquad: {b0, b1, b2, a1, a2}; δ: {d2, d1, d0, c1, c0} (kDelta1 remapped, see above).
  std::array<std::int32_t, kSectionCoefficients> m{};
  // kBiquad: unused. δ: right shift of each product after its exact part (4 - e or 2 - e).
  std::array<std::uint8_t, kSectionCoefficients> shift{};
  // kBiquad: the accumulator clamp [-2^(60 - postShift), 2^(60 - postShift) - 1 - 2^(28 -
  // postShift)] (the top leaves room for the rounding bias), precomputed so the step spends no
  // instructions on the bounds; state scale 2^(postShift + 3). δ: unused (its clamp is constant).
  std::int64_t clip_low = 0;
  std::int64_t clip_high = 0;
  std::int64_t state_scale = 0;
  // kBiquad on 64-bit hosts: the output round(Y / 2^32) computed from the clamped accumulator,
  // (acc + 2^(28 - postShift)) >> (29 - postShift), which is the same value (Y = acc *
  // 2^(postShift + 3) and postShift <= 8 < 29) without the multiply on the input-output path.
  std::int64_t output_half_lsb = 0;
  std::uint8_t output_shift = 0;
  std::int64_t w1 = 0;  // Y1 (biquad) or S1 (δ)
  std::int64_t w2 = 0;  // Y2 (biquad) or S2 (δ)
  std::int32_t x1 = 0;
  std::int32_t x2 = 0;
};

// ---- Host form (kHostWideWords, wide_arithmetic.hpp) -------------------------------------------
// The same integers as the contract above, on 64-bit words: mantissas and input states are
// stored as int64 (the same values), so a product reads its operand straight from memory instead
// of through a sign-extending load, and the kernels take and return the Q31 sample as int64 (its
// value always lies in [-2^31, 2^31), so the cascades pass it on without sign extension). The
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

using PreparedSectionQ31 =
    std::conditional_t<kHostWideWords, PreparedSectionQ31Wide, PreparedSectionQ31Portable>;

// Requires validate(s) == kOk. Prepared is PreparedSectionQ31Portable or PreparedSectionQ31Wide.
template <class Prepared>
constexpr Prepared prepare_as(const SectionQ31& s) {
  Prepared p;
  p.kind = s.kind;
  if (s.kind == SectionKind::kBiquad) {
    const int post_shift = s.exponent[0];
    for (std::size_t i = 0; i < kSectionCoefficients; ++i) p.m[i] = s.mantissa[i];
    const std::int64_t clip = std::int64_t{1} << (60 - post_shift);
    p.clip_low = -clip;
    p.clip_high = clip - 1 - (std::int64_t{1} << (28 - post_shift));
    if constexpr (std::same_as<Prepared, PreparedSectionQ31Wide>) {
      p.clip_span = p.clip_high - p.clip_low;
      // |a| * 2^31 < 2^62 and |clipped| * 2^(postShift + 2) <= 2^62 (see "Host form").
      for (std::size_t i = 3; i < 5; ++i) p.m[i] = p.m[i] * (std::int64_t{1} << 31);
      p.feedback_shift = static_cast<std::uint8_t>(post_shift + 2);
    } else {
      p.state_scale = std::int64_t{1} << (post_shift + 3);
    }
    p.output_half_lsb = std::int64_t{1} << (28 - post_shift);
    p.output_shift = static_cast<std::uint8_t>(29 - post_shift);
    if constexpr (std::same_as<Prepared, PreparedSectionQ31Wide>) {
      p.output_shift_ahead = static_cast<std::uint8_t>(31 - post_shift);
      p.output_bias_ahead = std::uint64_t{1} << (30 - post_shift);
    }
    return p;
  }
  std::array<std::int32_t, 5> m = s.mantissa;
  std::array<int, 5> e{s.exponent[0], s.exponent[1], s.exponent[2], s.exponent[3], s.exponent[4]};
  if (s.kind == SectionKind::kDelta1) {
    m = {s.mantissa[0], s.mantissa[1], 0, s.mantissa[2], 0};
    e = {s.exponent[0], s.exponent[1], 0, s.exponent[2], 0};
  }
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) p.m[i] = m[i];  // int32 or int64
  for (std::size_t i = 0; i < 3; ++i) p.shift[i] = static_cast<std::uint8_t>(4 - e[i]);
  for (std::size_t i = 3; i < 5; ++i) p.shift[i] = static_cast<std::uint8_t>(2 - e[i]);
  if constexpr (std::same_as<Prepared, PreparedSectionQ31Wide>) {
    // shift in [2, 60] for d (i < 3), [0, 58] for c: both exponents below lie in [4, 62].
    for (std::size_t i = 1; i < 3; ++i) p.power[i] = std::int64_t{1} << (64 - p.shift[i]);
    for (std::size_t i = 3; i < 5; ++i) p.power[i] = std::int64_t{1} << (62 - p.shift[i]);
    p.narrow = true;
    for (std::size_t i = 0; i < kSectionCoefficients; ++i) p.narrow = p.narrow && p.shift[i] <= 32;
    for (std::size_t i = 0; i < kSectionCoefficients && p.narrow; ++i) {
      p.scaled[i] = p.m[i] * (std::int64_t{1} << (32 - p.shift[i]));
    }
  }
  return p;
}

// The zero state (of either form), as after prepare.
constexpr void clear_state(PreparedSectionQ31Portable& s) {
  s.w1 = 0;
  s.w2 = 0;
  s.x1 = 0;
  s.x2 = 0;
}

constexpr void clear_state(PreparedSectionQ31Wide& s) {
  s.w1 = 0;
  s.w2 = 0;
  s.w3 = 0;
}

// Requires validate(s) == kOk.
constexpr PreparedSectionQ31 prepare(const SectionQ31& s) {
  return prepare_as<PreparedSectionQ31>(s);
}

// δ clamps (header contract): Y to ±2^58 units (the Q31 range), the states to ±2^60.
inline constexpr std::int64_t kDeltaOutputClip = std::int64_t{1} << 58;
inline constexpr std::int64_t kDeltaStateClip = std::int64_t{1} << 60;

template <Q31Rounding kRounding>
constexpr std::int64_t rounding_bias(unsigned shift) {
  return kRounding == Q31Rounding::kNearest ? (std::int64_t{1} << (shift - 1)) : 0;
}

// The *_inline kernels are always inlined, for the unrolled FixedCascade: as calls (GCC keeps
// them out of line at -O3 on x86-64, with 9 biquads and 4 δ sections per step) the call, the
// spills and the reloads of the section's fields cost about as much as the arithmetic. The
// run-time Cascade calls step_biquad_q31 / step_delta_q31, which the compiler may keep out of
// line (one copy each, which is smaller and, in its loop, no slower). On hosts with the host
// form both cascades use the *_wide kernels instead (step_chained, step_section_chained).
template <Q31Rounding kRounding = Q31Rounding::kNearest>
[[gnu::always_inline]] inline std::int32_t step_biquad_q31_inline(PreparedSectionQ31Portable& s,
                                                                  std::int32_t x,
                                                                  std::uint32_t& saturations) {
  // Two exact 62-bit products sum without overflow, so the /4 is applied per pair. The terms
  // that do not depend on x are summed first (integer sums below 2^62, so the order does not
  // change the value): only b0 x lies on the path from the input to the output.
  const std::int64_t past = ((static_cast<std::int64_t>(s.m[2]) * s.x2) >> 2) -
                            (mul_32x64_floor<32>(s.m[3], s.w1) >> 2) -
                            (mul_32x64_floor<32>(s.m[4], s.w2) >> 2);
  const std::int64_t acc =
      ((static_cast<std::int64_t>(s.m[0]) * x + static_cast<std::int64_t>(s.m[1]) * s.x1) >> 2) +
      past;
  // The top of the clip range leaves room for the rounding bias, so the rounded output never
  // exceeds INT32_MAX and Y + 2^31 never overflows.
  const std::int64_t clipped = clamp64(acc, s.clip_low, s.clip_high);
  saturations += differs(clipped, acc);
  s.x2 = s.x1;
  s.x1 = x;
  s.w2 = s.w1;
  // Y = clipped * 2^(postShift + 3), exact; as a multiply it costs two instructions on the MCU.
  const std::int64_t y = clipped * s.state_scale;
  s.w1 = y;
  if constexpr (kNative64BitShift) {
    const std::int64_t bias = kRounding == Q31Rounding::kNearest ? s.output_half_lsb : 0;
    return static_cast<std::int32_t>((clipped + bias) >> s.output_shift);
  }
  // Q31 output = Y / 2^32 rounded: the high word of Y + 2^31 (or of Y for truncation).
  const std::uint64_t rounded =
      static_cast<std::uint64_t>(y) + (kRounding == Q31Rounding::kNearest ? 0x80000000U : 0U);
  return static_cast<std::int32_t>(static_cast<std::int64_t>(rounded) >> 32);
}

// kSecondState = false is the kDelta1 path when the kind is known at compile time (FixedCascade):
// with d0 = c0 = 0 the S2 update is S2 + floor(0) - floor(0), so S2 stays at its reset value 0,
// its clamp never acts, and S1' = S1 + S2 + ... equals S1 + ... exactly. Dropping the S2 work
// is bit-identical to the kDelta2 form the run-time cascade executes (same saturation count).
template <Q31Rounding kRounding = Q31Rounding::kNearest, bool kSecondState = true>
[[gnu::always_inline]] inline std::int32_t step_delta_q31_inline(PreparedSectionQ31Portable& s,
                                                                 std::int32_t x,
                                                                 std::uint32_t& saturations) {
  constexpr std::int64_t kOutputClip = kDeltaOutputClip;
  constexpr std::int64_t kStateClip = kDeltaStateClip;
  constexpr std::int64_t kBias = rounding_bias<kRounding>(27);
  const std::int64_t y = ((static_cast<std::int64_t>(s.m[0]) * x) >> s.shift[0]) + s.w1;
  const std::int64_t yc = clamp64(y, -kOutputClip, kOutputClip - 1 - kBias);
  const std::int64_t s1_feed = s.w1 + ((static_cast<std::int64_t>(s.m[1]) * x) >> s.shift[1]) -
                               (mul_32x64_floor<29>(s.m[3], yc) >> s.shift[3]);
  std::uint32_t clamps = differs(yc, y);
  if constexpr (kSecondState) {
    const std::int64_t s1 = s1_feed + s.w2;
    const std::int64_t s2 = s.w2 + ((static_cast<std::int64_t>(s.m[2]) * x) >> s.shift[2]) -
                            (mul_32x64_floor<29>(s.m[4], yc) >> s.shift[4]);
    s.w1 = clamp64(s1, -kStateClip, kStateClip);
    s.w2 = clamp64(s2, -kStateClip, kStateClip);
    clamps += differs(s.w1, s1) + differs(s.w2, s2);
  } else {
    s.w1 = clamp64(s1_feed, -kStateClip, kStateClip);
    clamps += differs(s.w1, s1_feed);
  }
  saturations += clamps;
  return static_cast<std::int32_t>((yc + kBias) >> 27);
}

#if defined(__SIZEOF_INT128__)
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

// Host form of kBiquad (see "Host form" above): the portable kernel's integers in the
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
#endif

// The portable form of the chained steps, so the cascades' host path names one call on every
// target. The MCU cascades keep their int32 loop and never call these; they are templates so
// that, unused, they do not exist for the compiler either (as plain inline functions they
// changed GCC's inlining of the run-time Cascade on the MCU).
template <SectionKind kKind, class Prepared>
requires std::same_as<Prepared, PreparedSectionQ31Portable>
[[gnu::always_inline]] inline std::int64_t step_chained(Prepared& s, std::int64_t x,
                                                        std::uint32_t& saturations) {
  const auto q = static_cast<std::int32_t>(x);
  if constexpr (kKind == SectionKind::kBiquad) {
    return step_biquad_q31_inline(s, q, saturations);
  } else {
    return step_delta_q31_inline<Q31Rounding::kNearest, kKind == SectionKind::kDelta2>(s, q,
                                                                                       saturations);
  }
}

template <class Prepared>
requires std::same_as<Prepared, PreparedSectionQ31Portable>
inline std::int64_t step_section_chained(Prepared& s, std::int64_t x, std::uint32_t& saturations) {
  const auto q = static_cast<std::int32_t>(x);
  return s.kind == SectionKind::kBiquad ? step_biquad_q31_inline(s, q, saturations)
                                        : step_delta_q31_inline(s, q, saturations);
}

template <Q31Rounding kRounding = Q31Rounding::kNearest>
inline std::int32_t step_biquad_q31(PreparedSectionQ31& s, std::int32_t x,
                                    std::uint32_t& saturations) {
  return step_biquad_q31_inline<kRounding>(s, x, saturations);
}

template <Q31Rounding kRounding = Q31Rounding::kNearest>
inline std::int32_t step_delta_q31(PreparedSectionQ31& s, std::int32_t x,
                                   std::uint32_t& saturations) {
  return step_delta_q31_inline<kRounding>(s, x, saturations);
}

template <Q31Rounding kRounding = Q31Rounding::kNearest>
inline std::int32_t step_section(PreparedSectionQ31& s, std::int32_t x,
                                 std::uint32_t& saturations) {
  return s.kind == SectionKind::kBiquad ? step_biquad_q31<kRounding>(s, x, saturations)
                                        : step_delta_q31<kRounding>(s, x, saturations);
}

}  // namespace nanoservo::numeric
