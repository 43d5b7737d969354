#pragma once
// Coefficient quantization: double-precision section coefficients (as the design tool computes
// them) to the float32 and Q31 tables the kernels execute, and back to the exact double values
// the kernels realize. constexpr and free of libm, so the same code runs in the design tool, in
// the code generator's self-check, in tests and on the MCU (blob validation).
//
// Q31 coefficient encoding (coefficients.hpp): value = mantissa * 2^(exponent - 31), mantissa
// in [-2^31 + 1, 2^31 - 1] (-2^31 is never produced, so negation cannot overflow). The sign is
// stored as in the contract, H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2): the
// mantissa of a1 is a1 itself, not -a1 as in CMSIS; the kernel subtracts.
//
//   kBiquad  one common exponent = CMSIS postShift, the smallest e in [0, kBiquadMaxPostShift]
//            for which all five mantissas round into range. The kernel (section_q31.hpp) sums
//            products in a 64-bit accumulator whose unit is 2^(postShift - 60), so a1 ≈ -2
//            needs postShift = 1 exactly as in CMSIS.
//   kDelta1  per-coefficient exponents, each the smallest e in [kDeltaMinExponent,
//   kDelta2  kDeltaMaxExponent] that holds the value: |mantissa| lands in [2^30, 2^31) whenever
//            the value is not below 2^(kDeltaMinExponent - 1), so c0 = 2.5e-7 (e = -21) keeps
//            31 significant bits. The kernel (section_q31.hpp) keeps its state in 64-bit words
//            with unit 2^-58 and shifts every product right by a per-coefficient amount derived
//            from the exponent (never left), so |value| < 2^kDeltaMaxExponent = 4 is a hard
//            limit of the δ formats.
//
// Rounding is to nearest, ties away from zero. Quantization error per coefficient is therefore
// at most 2^(exponent - 32) in absolute terms, i.e. 2^-31 relative for a normalized mantissa.
// float32 coefficients are the nearest float (round to nearest even), relative error <= 2^-24.
#include <array>
#include <cstdint>

#include "nanoservo/base/float_bits.hpp"
#include "nanoservo/numeric/section_coefficients.hpp"

namespace nanoservo::numeric {

inline constexpr int kBiquadMaxPostShift = 8;
inline constexpr int kDeltaMinExponent = -56;
inline constexpr int kDeltaMaxExponent = 2;
inline constexpr std::int64_t kQ31MantissaMax = 2147483647;  // 2^31 - 1

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] QuantizeStatus : std::uint8_t;
enum class QuantizeStatus : std::uint8_t {
  kOk = 0,
  kNotFinite = 1,        // a coefficient is NaN or infinite
  kOutOfRange = 2,       // a coefficient needs a larger exponent than the format allows
  kBadLayout = 3,        // kDelta1 with non-zero c[3] or c[4], or an unknown kind
  kInexactExponent = 4,  // (validation only) a stored section violates the exponent rules
};

// Section coefficients in double precision, in the order of coefficients.hpp.
struct SectionDouble {
  SectionKind kind = SectionKind::kBiquad;
  std::array<double, kSectionCoefficients> c{};
};

namespace detail {

constexpr bool is_finite(double v) {
  return v == v && v - v == 0.0;
}

// 2^k, exact for |k| <= 1022.
constexpr double pow2(int k) {
  double r = 1.0;
  const double step = k >= 0 ? 2.0 : 0.5;
  for (int i = 0; i < (k >= 0 ? k : -k); ++i) r *= step;
  return r;
}

// Round to nearest, ties away from zero; |v| must be below 2^62.
constexpr std::int64_t round_to_int64(double v) {
  const double magnitude = v < 0.0 ? -v : v;
  auto whole = static_cast<std::int64_t>(magnitude);  // truncation toward zero
  if (magnitude - static_cast<double>(whole) >= 0.5) ++whole;
  return v < 0.0 ? -whole : whole;
}

// Mantissa of v at exponent e, or a value out of range if v does not fit.
constexpr std::int64_t mantissa_at(double v, int exponent) {
  const double scaled = v * pow2(31 - exponent);
  const double limit = 4.0e18;  // keeps round_to_int64 defined; anything this large is rejected
  if (scaled > limit) return kQ31MantissaMax + 1;
  if (scaled < -limit) return -(kQ31MantissaMax + 1);
  return round_to_int64(scaled);
}

constexpr bool mantissa_fits(std::int64_t m) {
  return m <= kQ31MantissaMax && m >= -kQ31MantissaMax;
}

// Smallest exponent in [lo, hi] whose mantissa fits, or hi + 1 if none does.
constexpr int smallest_exponent(double v, int lo, int hi) {
  for (int e = lo; e <= hi; ++e) {
    if (mantissa_fits(mantissa_at(v, e))) return e;
  }
  return hi + 1;
}

constexpr bool kind_is_known(SectionKind kind) {
  return kind == SectionKind::kBiquad || kind == SectionKind::kDelta1 ||
         kind == SectionKind::kDelta2;
}

constexpr bool unused_slots_are_zero(SectionKind kind, const std::array<double, 5>& c) {
  return kind != SectionKind::kDelta1 || (c[3] == 0.0 && c[4] == 0.0);
}

}  // namespace detail

// Exact double value of one Q31 coefficient.
constexpr double q31_coefficient_value(std::int32_t mantissa, std::int8_t exponent) {
  return static_cast<double>(mantissa) * detail::pow2(static_cast<int>(exponent) - 31);
}

constexpr QuantizeStatus quantize(const SectionDouble& in, SectionF32& out) {
  if (!detail::kind_is_known(in.kind) || !detail::unused_slots_are_zero(in.kind, in.c)) {
    return QuantizeStatus::kBadLayout;
  }
  constexpr double kFloatMax = 3.4028234663852886e38;
  SectionF32 result;
  result.kind = in.kind;
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    if (!detail::is_finite(in.c[i])) return QuantizeStatus::kNotFinite;
    if (in.c[i] > kFloatMax || in.c[i] < -kFloatMax) return QuantizeStatus::kOutOfRange;
    result.c[i] = static_cast<float>(in.c[i]);
  }
  out = result;
  return QuantizeStatus::kOk;
}

constexpr QuantizeStatus quantize(const SectionDouble& in, SectionQ31& out) {
  if (!detail::kind_is_known(in.kind) || !detail::unused_slots_are_zero(in.kind, in.c)) {
    return QuantizeStatus::kBadLayout;
  }
  for (double v : in.c) {
    if (!detail::is_finite(v)) return QuantizeStatus::kNotFinite;
  }
  SectionQ31 result;
  result.kind = in.kind;
  std::array<int, kSectionCoefficients> exponents{};
  if (in.kind == SectionKind::kBiquad) {
    int post_shift = 0;
    for (double v : in.c) {
      const int e = detail::smallest_exponent(v, 0, kBiquadMaxPostShift);
      post_shift = e > post_shift ? e : post_shift;
    }
    if (post_shift > kBiquadMaxPostShift) return QuantizeStatus::kOutOfRange;
    exponents.fill(post_shift);
  } else {
    for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
      const int e = in.c[i] == 0.0
                        ? 0
                        : detail::smallest_exponent(in.c[i], kDeltaMinExponent, kDeltaMaxExponent);
      if (e > kDeltaMaxExponent) return QuantizeStatus::kOutOfRange;
      exponents[i] = e;
    }
  }
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    result.mantissa[i] = static_cast<std::int32_t>(detail::mantissa_at(in.c[i], exponents[i]));
    result.exponent[i] = static_cast<std::int8_t>(exponents[i]);
  }
  out = result;
  return QuantizeStatus::kOk;
}

// The exact coefficients a float32 kernel realizes.
constexpr SectionDouble dequantize(const SectionF32& in) {
  SectionDouble out;
  out.kind = in.kind;
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) out.c[i] = static_cast<double>(in.c[i]);
  return out;
}

// The exact coefficients a Q31 kernel realizes.
constexpr SectionDouble dequantize(const SectionQ31& in) {
  SectionDouble out;
  out.kind = in.kind;
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    out.c[i] = q31_coefficient_value(in.mantissa[i], in.exponent[i]);
  }
  return out;
}

// Checks a stored Q31 section (e.g. from a coefficient blob) against the rules the kernels rely
// on: known kind, kDelta1 slots 3 and 4 zero, mantissas != -2^31, biquad exponents all equal and
// in [0, kBiquadMaxPostShift], δ exponents in [kDeltaMinExponent, kDeltaMaxExponent].
constexpr QuantizeStatus validate(const SectionQ31& s) {
  if (!detail::kind_is_known(s.kind)) return QuantizeStatus::kBadLayout;
  if (s.kind == SectionKind::kDelta1 && (s.mantissa[3] != 0 || s.mantissa[4] != 0)) {
    return QuantizeStatus::kBadLayout;
  }
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    const int e = s.exponent[i];
    if (s.mantissa[i] < -kQ31MantissaMax) return QuantizeStatus::kOutOfRange;
    if (s.kind == SectionKind::kBiquad) {
      if (e != s.exponent[0] || e < 0 || e > kBiquadMaxPostShift) {
        return QuantizeStatus::kInexactExponent;
      }
    } else if (e < kDeltaMinExponent || e > kDeltaMaxExponent) {
      return QuantizeStatus::kInexactExponent;
    }
  }
  return QuantizeStatus::kOk;
}

// Checks a stored float32 section: known kind, finite coefficients that are normal or zero
// (a subnormal is below the range the flush-to-zero kernels compute with: kOutOfRange), kDelta1
// slots zero.
constexpr QuantizeStatus validate(const SectionF32& s) {
  if (!detail::kind_is_known(s.kind)) return QuantizeStatus::kBadLayout;
  for (float v : s.c) {
    if (!detail::is_finite(static_cast<double>(v))) return QuantizeStatus::kNotFinite;
    if (is_subnormal(v)) return QuantizeStatus::kOutOfRange;
  }
  if (s.kind == SectionKind::kDelta1 && (s.c[3] != 0.0F || s.c[4] != 0.0F)) {
    return QuantizeStatus::kBadLayout;
  }
  return QuantizeStatus::kOk;
}

}  // namespace nanoservo::numeric
