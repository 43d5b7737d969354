#pragma once
// Unit waveforms of a 32-bit phase (one period = 2^32), in Q31, computed with integer arithmetic
// only, so the host and both MCUs produce bit-identical samples without libm.
//
// unit_sine_q31: sin(2π·phase/2^32) from a quarter-wave table of kQuarterSineIntervals = 1024
// intervals (4096 per period) with linear interpolation.
//   Error bound: |unit_sine_q31(p)·2^-31 − sin(2πp/2^32)| ≤ h²/8 + 2·2^-31 ≤ 2.95e-7,
//   h = 2π/4096: h²/8 = 2.94e-7 is the linear-interpolation error of a function with
//   |f''| ≤ 1, plus ½ LSB table rounding, ½ LSB interpolation rounding and 1 LSB where the
//   table value 1.0 is clipped to 2^31 − 1. Tested against double-precision sin.
// unit_triangle_q31: exact, 0 at phase 0 rising to +1 at a quarter period (in phase with the
//   sine), clipped to 2^31 − 1 at the peak.
#include <array>
#include <cstdint>

namespace nanoservo::reference {

inline constexpr std::int32_t kQ31Max = 2147483647;
inline constexpr std::size_t kQuarterSineIntervals = 1024;

namespace detail {

// sin and cos by Taylor series on [0, π/4] (terms to x^25: truncation < 1e-30). Evaluated only
// at compile time, by the compiler's exact IEEE double arithmetic, which is the same for every
// target, so the table is the same on the host and the MCUs.
constexpr double taylor_sin(double x) {
  double term = x;
  double sum = x;
  for (int n = 1; n < 13; ++n) {
    term *= -x * x / static_cast<double>((2 * n) * (2 * n + 1));
    sum += term;
  }
  return sum;
}

constexpr double taylor_cos(double x) {
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 13; ++n) {
    term *= -x * x / static_cast<double>((2 * n - 1) * (2 * n));
    sum += term;
  }
  return sum;
}

inline constexpr double kPi = 3.14159265358979323846;

// sin(π/2 · i/1024) for i in [0, 1024].
constexpr double quarter_sine(std::size_t i) {
  const std::size_t n = kQuarterSineIntervals;
  if (2 * i <= n) return taylor_sin(kPi / 2.0 * static_cast<double>(i) / static_cast<double>(n));
  return taylor_cos(kPi / 2.0 * static_cast<double>(n - i) / static_cast<double>(n));
}

// Entry i = round(2^31·sin(π/2·i/1024)), clipped to 2^31 − 1. One extra entry past the quarter
// (mirror of entry 1023) lets the interpolation read index + 1 without a branch.
constexpr std::array<std::int32_t, kQuarterSineIntervals + 2> make_quarter_sine_table() {
  std::array<std::int32_t, kQuarterSineIntervals + 2> table{};
  for (std::size_t i = 0; i <= kQuarterSineIntervals; ++i) {
    const double scaled = quarter_sine(i) * 2147483648.0 + 0.5;
    const auto rounded = static_cast<std::int64_t>(scaled);
    table[i] = static_cast<std::int32_t>(rounded > kQ31Max ? kQ31Max : rounded);
  }
  table[kQuarterSineIntervals + 1] = table[kQuarterSineIntervals - 1];
  return table;
}

inline constexpr auto kQuarterSineTable = make_quarter_sine_table();

}  // namespace detail

// The body of unit_sine_q31, always inlined: the reference generator's per-sample call site
// uses it directly, where an out-of-line call also spills and reloads the generator's live
// registers around it (about 12 instructions per sample on x86-64). Other callers keep the
// out-of-line unit_sine_q31 below.
[[gnu::always_inline]] constexpr std::int32_t unit_sine_q31_inline(std::uint32_t phase) {
  constexpr unsigned kFractionBits = 20;  // 30 bits per quadrant = 10 index + 20 fraction
  const std::uint32_t quadrant = phase >> 30U;
  std::uint32_t within = phase & 0x3FFFFFFFU;
  // Mirror in odd quadrants, sin(π − x) = sin x: within → 2^30 − within, as a mask (no branch,
  // so the sample costs the same in every quadrant; arithmetic modulo 2^32).
  const std::uint32_t odd = 0U - (quadrant & 1U);
  within += (0x40000000U - 2U * within) & odd;
  const std::uint32_t index = within >> kFractionBits;  // 0 .. 1024
  const auto fraction = static_cast<std::int64_t>(within & ((1U << kFractionBits) - 1U));
  const std::int64_t a = detail::kQuarterSineTable[index];
  const std::int64_t b = detail::kQuarterSineTable[index + 1];
  const std::int64_t value =
      a + (((b - a) * fraction + (std::int64_t{1} << (kFractionBits - 1))) >> kFractionBits);
  const auto magnitude = static_cast<std::int32_t>(value);  // 0 .. 2^31 − 1
  const std::int32_t negative = -static_cast<std::int32_t>((quadrant >> 1U) & 1U);  // 0 or −1
  return (magnitude ^ negative) - negative;  // −magnitude in the lower half period
}

constexpr std::int32_t unit_sine_q31(std::uint32_t phase) {
  return unit_sine_q31_inline(phase);
}

constexpr std::int32_t unit_triangle_q31(std::uint32_t phase) {
  const std::int64_t p = phase;
  std::int64_t value = 0;
  if (p < 0x40000000LL) {
    value = 2 * p;
  } else if (p < 0xC0000000LL) {
    value = 2 * (0x80000000LL - p);
  } else {
    value = 2 * (p - 0x100000000LL);
  }
  return static_cast<std::int32_t>(value > kQ31Max ? kQ31Max : value);
}

// The rounded triangle (Waveform::kTriangle with a turnaround share ρ > 0): the triangle's
// turn-arounds replaced by a cosine blend of the velocity, so r is twice continuously
// differentiable and the command the stage needs stays bounded at the reversal (the
// turn-around acceleration is finite: sim/README.md, "Triangle and raster references").
// With Q = 2^30 (a quarter period) and δ = ρ·Q, q = the phase's distance from the nearest
// peak or trough (0 .. Q), the upper half period is
//   g(q) = K·(Q − q)                                   for q ≥ δ (the line),
//   g(q) = 1 − A_b·(1 − cos(π q / (2δ)))               for q < δ (the blend),
//   K = 1 / (Q − δ·(1 − 2/π)),  A_b = 2Kδ/π,
// in units of the peak (so the peak stays exactly ±1: the peak-to-peak range is what was asked),
// and the lower half is −g. Velocity and value are continuous where blend and line meet: the
// blend's velocity −K·sin(π q/(2δ)) is −K at q = δ. ρ = 0 is the sharp triangle (K = 2 in Q31
// per phase unit); ρ = 1 is the sine's shape (g = cos(π q/(2Q))). ρ is the share
// of each scan line (half period) spent in the two half-blends at its ends, so the central
// 1 − ρ of every line is exactly linear. (The generator keeps unit_triangle_q31 for ρ = 0.)
struct TriangleShape {
  std::uint32_t half_blend = 0;        // δ in phase units (2^32 per period), 0 .. 2^30
  std::int64_t slope_q30 = 1LL << 31;  // K in Q31 per phase unit, times 2^30
  std::int64_t blend_depth = 0;        // A_b in Q31 (≤ 2^31)
  std::uint64_t blend_scale = 0;       // round(2^62 / δ): q·2^30/δ = (q·blend_scale) >> 32
};

// The shape for a turnaround share ρ in [0, 1]; configure time only (double arithmetic).
constexpr TriangleShape triangle_shape(double rho) {
  TriangleShape shape;
  constexpr double kQuarter = 1073741824.0;  // 2^30
  const double delta = rho * kQuarter;
  shape.half_blend = static_cast<std::uint32_t>(delta + 0.5);
  if (shape.half_blend == 0U) return shape;
  const double d = static_cast<double>(shape.half_blend);
  const double slope = 2147483648.0 / (kQuarter - d * (1.0 - 2.0 / detail::kPi));  // Q31/unit
  shape.slope_q30 = static_cast<std::int64_t>(slope * kQuarter + 0.5);
  const double depth = 2.0 * slope * d / detail::kPi;
  shape.blend_depth = static_cast<std::int64_t>(depth + 0.5);
  shape.blend_scale = static_cast<std::uint64_t>(4611686018427387904.0 / d + 0.5);
  return shape;
}

// The rounded triangle of `shape` at `phase` (in phase with the sine, like unit_triangle_q31).
// Both the line and the blend are computed and one is selected by a mask: the same instructions
// in every sample. Error against the exact g: the line rounds once (½ LSB, plus K's rounding to
// 2^-30, at most 2^-30·2^30 = 1 LSB over a quarter period), the blend adds A_b times the unit
// sine's 2.95e-7 (unit_waveforms.hpp, above) and its 1-phase-unit argument rounding: ≤ 3.0e-7
// of the peak (test UnitWaveforms.RoundedTriangleMatchesItsFormula).
constexpr std::int32_t unit_rounded_triangle_q31(std::uint32_t phase, const TriangleShape& shape) {
  constexpr std::int64_t kQuarter = 1LL << 30;
  const std::uint32_t half = phase & 0x7FFFFFFFU;  // position within the half period
  const std::int64_t from_peak = static_cast<std::int64_t>(half) - kQuarter;
  const std::int64_t q = from_peak < 0 ? -from_peak : from_peak;  // 0 .. 2^30
  const std::int64_t line = (shape.slope_q30 * (kQuarter - q) + (1LL << 29)) >> 30;
  const std::int64_t in_blend = -static_cast<std::int64_t>(q < shape.half_blend);  // 0 or −1
  // In the blend q < δ ≤ 2^30, so q·blend_scale < 2^62; outside it the product is discarded.
  const std::uint64_t scaled = static_cast<std::uint64_t>(q & in_blend) * shape.blend_scale;
  const auto argument = static_cast<std::uint32_t>(scaled >> 32U);    // q/(4δ) of a period
  const std::int64_t cosine = unit_sine_q31(argument + 0x40000000U);  // (0, 2^31 − 1]
  const std::int64_t lowered =
      (shape.blend_depth * ((1LL << 31) - cosine) + (1LL << 30)) >> 31;  // A_b·(1 − cos)
  const std::int64_t blend = (1LL << 31) - lowered;
  std::int64_t value = (blend & in_blend) | (line & ~in_blend);
  value = value > kQ31Max ? kQ31Max : value;
  const std::int64_t negative = -static_cast<std::int64_t>(phase >> 31U);  // lower half: −g
  return static_cast<std::int32_t>((value ^ negative) - negative);
}

// Periodic table of n points spread evenly over one period, linear interpolation between them
// (wrapping from the last point to the first). n in [2, 2^16].
constexpr std::int32_t unit_table_q31(const std::int32_t* points, std::uint32_t n,
                                      std::uint32_t phase) {
  const std::uint64_t position = static_cast<std::uint64_t>(phase) * n;  // 32.32 fixed point
  const auto index = static_cast<std::uint32_t>(position >> 32U);
  const std::uint32_t next = index + 1U == n ? 0U : index + 1U;
  const auto fraction = static_cast<std::int64_t>((position >> 12U) & 0xFFFFFU);  // 20 bits
  const std::int64_t a = points[index];
  const std::int64_t b = points[next];
  return static_cast<std::int32_t>(a + (((b - a) * fraction + (std::int64_t{1} << 19)) >> 20));
}

}  // namespace nanoservo::reference
