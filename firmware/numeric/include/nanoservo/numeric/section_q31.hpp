#pragma once
// Q31 section kernels. Input and output are Q31 fractions (value = q * 2^-31, in [-1, 1)).
// Coefficients are mantissa/exponent pairs (coefficients.hpp, numeric/quantize.hpp).
// This header holds the contract below, the MCU form of the kernels (the portable one: 32-bit
// words, branch-free clamps) and, at its end, the choice of the form a target runs; the host
// form, the same integers on 64-bit words, is section_q31_host.hpp.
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
//   (the MCU form; the host form's are predicted branches, section_q31_host.hpp).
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

// Requires validate(s) == kOk.
constexpr PreparedSectionQ31Portable prepare_portable(const SectionQ31& s) {
  PreparedSectionQ31Portable p;
  p.kind = s.kind;
  if (s.kind == SectionKind::kBiquad) {
    const int post_shift = s.exponent[0];
    for (std::size_t i = 0; i < kSectionCoefficients; ++i) p.m[i] = s.mantissa[i];
    const std::int64_t clip = std::int64_t{1} << (60 - post_shift);
    p.clip_low = -clip;
    p.clip_high = clip - 1 - (std::int64_t{1} << (28 - post_shift));
    p.state_scale = std::int64_t{1} << (post_shift + 3);
    p.output_half_lsb = std::int64_t{1} << (28 - post_shift);
    p.output_shift = static_cast<std::uint8_t>(29 - post_shift);
    return p;
  }
  std::array<std::int32_t, 5> m = s.mantissa;
  std::array<int, 5> e{s.exponent[0], s.exponent[1], s.exponent[2], s.exponent[3], s.exponent[4]};
  if (s.kind == SectionKind::kDelta1) {
    m = {s.mantissa[0], s.mantissa[1], 0, s.mantissa[2], 0};
    e = {s.exponent[0], s.exponent[1], 0, s.exponent[2], 0};
  }
  p.m = m;
  for (std::size_t i = 0; i < 3; ++i) p.shift[i] = static_cast<std::uint8_t>(4 - e[i]);
  for (std::size_t i = 3; i < 5; ++i) p.shift[i] = static_cast<std::uint8_t>(2 - e[i]);
  return p;
}

// The zero state, as after prepare.
constexpr void clear_state(PreparedSectionQ31Portable& s) {
  s.w1 = 0;
  s.w2 = 0;
  s.x1 = 0;
  s.x2 = 0;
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
// form both cascades use its *_wide kernels instead (section_q31_host.hpp: step_chained,
// step_section_chained).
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

}  // namespace nanoservo::numeric

// ---- The form this target runs --------------------------------------------------------------
// Hosts with kHostWideWords (wide_arithmetic.hpp) run the host form; ARMv7-M and ARMv7E-M
// (Cortex-M3, Cortex-M4F) run section_q31_armv7m.hpp, the same integers in assembly, checked
// against the form above on the target; every other target runs the form above. The cascades name
// PreparedSectionQ31, prepare, clear_state and the calls below; the *_inline kernels and the
// chained steps are overloaded on the prepared type.
#if NANOSERVO_HOST_WIDE_WORDS
#include "nanoservo/numeric/section_q31_host.hpp"
#elif NANOSERVO_ARMV7M_KERNELS
#include "nanoservo/numeric/section_q31_armv7m.hpp"
#endif

namespace nanoservo::numeric {

#if NANOSERVO_HOST_WIDE_WORDS
using PreparedSectionQ31 = PreparedSectionQ31Wide;
// Requires validate(s) == kOk.
constexpr PreparedSectionQ31 prepare(const SectionQ31& s) {
  return prepare_wide(s);
}
#elif NANOSERVO_ARMV7M_KERNELS
using PreparedSectionQ31 = PreparedSectionQ31Armv7m;
// Requires validate(s) == kOk.
constexpr PreparedSectionQ31 prepare(const SectionQ31& s) {
  return prepare_armv7m(s);
}
#else
using PreparedSectionQ31 = PreparedSectionQ31Portable;
// Requires validate(s) == kOk.
constexpr PreparedSectionQ31 prepare(const SectionQ31& s) {
  return prepare_portable(s);
}
#endif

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
