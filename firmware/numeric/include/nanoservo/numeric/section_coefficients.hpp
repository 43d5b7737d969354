#pragma once
// The coefficients of one section and of one cascade of sections: what the kernels execute and
// the design tool writes. Part of the coefficient contract (control/coefficients.hpp,
// kCoefficientLayoutVersion): change it only together with the design tool, the code generator,
// the coefficient blob and the kernels.
//
// A cascade has at most kMaxSections sections: 16, so that a multi-mode internal-model design
// (tools/design/README.md, "Multi-mode internal model": each further pair adds one K, one
// internal-model and one θ1 section) ships up to about seven pairs, while the largest blob
// (blob/README.md, 3902 bytes) still fits a NUCLEO store slot (4072 bytes). Only section_count
// sections are stored and executed, so a design's blob and instruction count do not depend on
// it. Each section has one of three structures, chosen by the design tool per section
// (tools/design/README.md, "Word length"):
//
//   kBiquad  H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2)
//            c = {b0, b1, b2, a1, a2}. float32: transposed direct form II.
//            Q31: direct form I, 64-bit accumulator, 64-bit feedback state
//            (arm_biquad_cas_df1_32x64_q31 style).
//   kDelta1  H(z) = (d1 (z-1) + d0) / ((z-1) + c0)             c = {d1, d0, c0, 0, 0}
//   kDelta2  H(z) = (d2 (z-1)^2 + d1 (z-1) + d0)
//                   / ((z-1)^2 + c1 (z-1) + c0)                 c = {d2, d1, d0, c1, c0}
//            The δ-operator forms store 1 - p (and its second-order analogue) directly, so a
//            pole at z = 1 - 2.5e-7 or on the unit circle at e^{±jω0T} keeps its full relative
//            precision. The 50 Hz internal model is a kDelta2 section with c1 = c0 = 2 - 2cos ω0T,
//            which puts its poles exactly on the unit circle whatever the rounding of c0.
//
// Q31 coefficients are stored as mantissa and exponent: value = mantissa * 2^(exponent - 31),
// mantissa in [-2^31, 2^31). For kBiquad all five exponents are equal (CMSIS postShift).
#include <array>
#include <cstddef>
#include <cstdint>

namespace nanoservo {

inline constexpr std::size_t kMaxSections = 16;
inline constexpr std::size_t kSectionCoefficients = 5;

enum class SectionKind : std::uint8_t { kBiquad = 0, kDelta1 = 1, kDelta2 = 2 };

struct SectionF32 {
  SectionKind kind = SectionKind::kBiquad;
  std::array<float, kSectionCoefficients> c{};
};

struct SectionQ31 {
  SectionKind kind = SectionKind::kBiquad;
  std::array<std::int32_t, kSectionCoefficients> mantissa{};
  std::array<std::int8_t, kSectionCoefficients> exponent{};
};

template <class Section>
struct CascadeCoefficients {
  std::uint8_t section_count = 0;
  std::array<Section, kMaxSections> sections{};
};

}  // namespace nanoservo
