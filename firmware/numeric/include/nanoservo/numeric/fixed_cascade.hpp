#pragma once
// A cascade whose layout (section count and kinds) is a template argument: the step is the
// fully unrolled sequence of the kind-specific kernels, with no loop counter, no pointer
// bookkeeping and no kind test. Same arithmetic, in the same order, as Cascade<Format>
// (bit-identical results). configure() returns kBadLayout for coefficients of any other layout
// and then changes nothing.
#include <array>
#include <cstdint>
#include <utility>

#include "nanoservo/numeric/cascade.hpp"
#include "nanoservo/numeric/cascade_layout.hpp"
#include "nanoservo/numeric/section_coefficients.hpp"

namespace nanoservo::numeric {

template <NumericFormat Format, CascadeLayout kLayout>
class FixedCascade {
 public:
  using Section = typename FormatTraits<Format>::Section;
  using Prepared = typename FormatTraits<Format>::Prepared;
  using Coefficients = CascadeCoefficients<Section>;
  static constexpr std::size_t kCount = kLayout.count;
  static_assert(kCount <= kMaxSections);

  constexpr QuantizeStatus configure(const Coefficients& c) {
    if (!matches(kLayout, c)) return QuantizeStatus::kBadLayout;
    const QuantizeStatus status = validate(c);
    if (status != QuantizeStatus::kOk) return status;
    for (std::size_t i = 0; i < kCount; ++i) sections_[i] = prepare(c.sections[i]);
    if constexpr (std::same_as<Format, Q31> && kHostWideWords) {
      narrow_ = true;
      for (const auto& s : sections_)
        narrow_ = narrow_ && (s.kind == SectionKind::kBiquad || s.narrow);
    } else if constexpr (std::same_as<Format, Q31> && kArmv7mKernels) {
      narrow_ = true;
      for (const auto& s : sections_) narrow_ = narrow_ && s.fast;
    }
    return QuantizeStatus::kOk;
  }

  constexpr void reset() {
    for (auto& s : sections_) clear_state(s);
  }

  [[gnu::always_inline]] inline float step(float x) requires std::same_as<Format, F32> {
    return step_f32(x, std::make_index_sequence<kCount>{});
  }

  [[gnu::always_inline]] inline std::int32_t step(
      std::int32_t x, std::uint32_t& saturations) requires std::same_as<Format, Q31> {
    return step_q31(x, saturations, std::make_index_sequence<kCount>{});
  }

  static constexpr std::size_t section_count() { return kCount; }

 private:
  // Always inlined, like every level down to the kernels: at -Os a helper with more than one
  // caller (a lambda, say) otherwise becomes one call per block.
  template <std::size_t... I>
  [[gnu::always_inline]] inline float step_f32(float x, std::index_sequence<I...>) {
    ((x = step_section_as<kLayout.kinds[I]>(sections_[I], x)), ...);
    return x;
  }

  template <std::size_t... I>
  [[gnu::always_inline]] inline std::int32_t step_q31(std::int32_t x, std::uint32_t& saturations,
                                                      std::index_sequence<I...>) {
    if constexpr (kHostWideWords) {
      // Host form (section_q31_host.hpp): the sample stays int64 from section to section.
      // One test per step picks the δ kernels: the narrow form when every δ section of the
      // cascade allows it (the generated designs do), else the general one.
      std::int64_t w = x;
      if (!kHasDelta || narrow_) {
        ((w = step_chained<kLayout.kinds[I], true>(sections_[I], w, saturations)), ...);
      } else {
        ((w = step_chained<kLayout.kinds[I], false>(sections_[I], w, saturations)), ...);
      }
      return static_cast<std::int32_t>(w);
    } else if constexpr (kArmv7mKernels) {
      // ARMv7-M kernels (section_q31_armv7m.hpp): one test per step, as above; the other form
      // out of line, so that the step's registers and its count stay as the fast form needs.
      if (kHasDelta && !narrow_) [[unlikely]] {
        return step_q31_general(x, saturations);
      }
      // The count in a local: the kernels' memory operands are reached through the walking
      // pointer, which could alias `saturations` as far as the compiler knows, so it would
      // store and reload the count around every section.
      PreparedSectionQ31* p = sections_.data();
      std::uint32_t count = saturations;
      ((x = step_fast_as<kLayout.kinds[I]>(p, x, count)), ...);
      saturations = count;
      return x;
    } else {
      ((x = step_q31_as<kLayout.kinds[I]>(sections_[I], x, saturations)), ...);
      return x;
    }
  }

  // A cascade with a δ section outside the fast kernels' range (section_q31_armv7m.hpp).
  [[gnu::noinline, gnu::cold]] std::int32_t step_q31_general(std::int32_t x,
                                                             std::uint32_t& saturations) {
    return step_q31_each(x, saturations, std::make_index_sequence<kCount>{});
  }

  template <std::size_t... I>
  [[gnu::always_inline]] inline std::int32_t step_q31_each(std::int32_t x,
                                                           std::uint32_t& saturations,
                                                           std::index_sequence<I...>) {
    ((x = step_q31_as<kLayout.kinds[I]>(sections_[I], x, saturations)), ...);
    return x;
  }

  template <SectionKind kKind>
  [[gnu::always_inline]] static std::int32_t step_q31_as(PreparedSectionQ31& s, std::int32_t x,
                                                         std::uint32_t& saturations) {
    if constexpr (kKind == SectionKind::kBiquad) {
      return step_biquad_q31_inline(s, x, saturations);
    } else {
      return step_delta_q31_inline<Q31Rounding::kNearest, kKind == SectionKind::kDelta2>(
          s, x, saturations);
    }
  }

  static constexpr bool kHasDelta = [] {
    for (std::size_t i = 0; i < kCount; ++i) {
      if (kLayout.kinds[i] != SectionKind::kBiquad) return true;
    }
    return false;
  }();

  std::array<Prepared, kCount> sections_{};
  // Host form and ARMv7-M kernels only: every δ section has narrow exponents.
  struct NoFlag {};
  [[no_unique_address]] std::conditional_t<kHostWideWords || kArmv7mKernels, bool, NoFlag>
      narrow_{};
};

// The cascade type of one block: run-time Cascade for kAnyControllerLayout, else unrolled.
template <NumericFormat Format, bool kFixed, CascadeLayout kLayout>
struct CascadeSelect {
  using type = FixedCascade<Format, kLayout>;
};
template <NumericFormat Format, CascadeLayout kLayout>
struct CascadeSelect<Format, false, kLayout> {
  using type = Cascade<Format>;
};
template <NumericFormat Format, bool kFixed, CascadeLayout kLayout>
using CascadeFor = typename CascadeSelect<Format, kFixed, kLayout>::type;

}  // namespace nanoservo::numeric
