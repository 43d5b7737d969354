#pragma once
// The stages of the step as they ran before the ARMv7-M kernels (numeric/section_q31_armv7m.hpp,
// the Cortex-M4F biquad in section_f32.hpp): the portable reference kernels, fully unrolled for
// the layout exactly as FixedCascade unrolled them, so `nanoservo bench` measures the "before"
// of every stage and section in the same run as the "after".
#include <array>
#include <cstdint>
#include <utility>

#include "nanoservo/numeric/cascade_layout.hpp"
#include "nanoservo/numeric/section_f32.hpp"
#include "nanoservo/numeric/section_q31.hpp"

namespace nanoservo::bench {

template <numeric::CascadeLayout kLayout>
struct ReferenceStageQ31 {
  std::array<numeric::PreparedSectionQ31Portable, kLayout.count> sections{};

  void configure(const CascadeCoefficients<SectionQ31>& c) {
    for (std::size_t i = 0; i < kLayout.count; ++i) {
      sections[i] = numeric::prepare_portable(c.sections[i]);
    }
  }

  static constexpr std::size_t section_count() { return kLayout.count; }

  [[gnu::always_inline]] inline std::int32_t step(std::int32_t x, std::uint32_t& saturations) {
    return unrolled(x, saturations, std::make_index_sequence<kLayout.count>{});
  }

 private:
  template <std::size_t... I>
  [[gnu::always_inline]] inline std::int32_t unrolled(std::int32_t x, std::uint32_t& saturations,
                                                      std::index_sequence<I...>) {
    ((x = one<kLayout.kinds[I]>(sections[I], x, saturations)), ...);
    return x;
  }

  template <SectionKind kKind>
  [[gnu::always_inline]] static std::int32_t one(numeric::PreparedSectionQ31Portable& s,
                                                 std::int32_t x, std::uint32_t& saturations) {
    if constexpr (kKind == SectionKind::kBiquad) {
      return numeric::step_biquad_q31_inline(s, x, saturations);
    } else {
      return numeric::step_delta_q31_inline<numeric::Q31Rounding::kNearest,
                                            kKind == SectionKind::kDelta2>(s, x, saturations);
    }
  }
};

template <numeric::CascadeLayout kLayout>
struct ReferenceStageF32 {
  std::array<numeric::PreparedSectionF32, kLayout.count> sections{};

  void configure(const CascadeCoefficients<SectionF32>& c) {
    for (std::size_t i = 0; i < kLayout.count; ++i) sections[i] = numeric::prepare(c.sections[i]);
  }

  static constexpr std::size_t section_count() { return kLayout.count; }

  [[gnu::always_inline]] inline float step(float x) {
    return unrolled(x, std::make_index_sequence<kLayout.count>{});
  }

 private:
  template <std::size_t... I>
  [[gnu::always_inline]] inline float unrolled(float x, std::index_sequence<I...>) {
    ((x = one<kLayout.kinds[I]>(sections[I], x)), ...);
    return x;
  }

  template <SectionKind kKind>
  [[gnu::always_inline]] static float one(numeric::PreparedSectionF32& s, float x) {
    if constexpr (kKind == SectionKind::kBiquad) {
      return numeric::step_biquad_f32_reference(s, x);
    } else {
      return numeric::step_section_as<kKind>(s, x);
    }
  }
};

}  // namespace nanoservo::bench
