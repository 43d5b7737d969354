#pragma once
// A cascade of up to kMaxSections sections in one numeric format (the compile-time policy).
// Each section's structure is chosen by its kind, i.e. by the coefficients alone: for a given
// coefficient set every step executes the same instruction path whatever the data.
// An empty cascade is the identity.
#include <array>
#include <cstdint>

#include "nanoservo/numeric/formats.hpp"
#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/numeric/section_coefficients.hpp"
#include "nanoservo/numeric/section_f32.hpp"
#include "nanoservo/numeric/section_q31.hpp"

namespace nanoservo::numeric {

template <class Section>
constexpr QuantizeStatus validate(const CascadeCoefficients<Section>& c) {
  if (c.section_count > kMaxSections) return QuantizeStatus::kBadLayout;
  for (std::size_t i = 0; i < c.section_count; ++i) {
    const QuantizeStatus status = validate(c.sections[i]);
    if (status != QuantizeStatus::kOk) return status;
  }
  return QuantizeStatus::kOk;
}

// Coefficient and prepared-section types of each format.
template <NumericFormat Format>
struct FormatTraits;

template <>
struct FormatTraits<F32> {
  using Section = SectionF32;
  using Prepared = PreparedSectionF32;
};

template <>
struct FormatTraits<Q31> {
  using Section = SectionQ31;
  using Prepared = PreparedSectionQ31;
};

// What both formats' cascades share: the sections, their configuration and their state.
// Cascade<Format> adds the format's step.
template <NumericFormat Format>
class CascadeSections {
 public:
  using Coefficients = CascadeCoefficients<typename FormatTraits<Format>::Section>;

  // Changes nothing unless every section is valid. Clears the state.
  constexpr QuantizeStatus configure(const Coefficients& c) {
    const QuantizeStatus status = validate(c);
    if (status != QuantizeStatus::kOk) return status;
    count_ = c.section_count;
    for (std::size_t i = 0; i < kMaxSections; ++i) {
      sections_[i] = i < count_ ? prepare(c.sections[i]) : Prepared{};
    }
    return QuantizeStatus::kOk;
  }

  constexpr void reset() {
    for (auto& s : sections_) clear_state(s);
  }

  constexpr std::size_t section_count() const { return count_; }

 protected:
  using Prepared = typename FormatTraits<Format>::Prepared;

  std::size_t count_ = 0;
  std::array<Prepared, kMaxSections> sections_{};
};

template <NumericFormat Format>
class Cascade;

template <>
class Cascade<F32> : public CascadeSections<F32> {
 public:
  // Always inlined: the step calls four cascades, and a call costs as much as a section's
  // loop overhead on the MCU at -Os.
  [[gnu::always_inline]] inline float step(float x) {
    const PreparedSectionF32* const end = sections_.data() + count_;
    for (PreparedSectionF32* s = sections_.data(); s != end; ++s) x = step_section(*s, x);
    return x;
  }
};

template <>
class Cascade<Q31> : public CascadeSections<Q31> {
 public:
  // Each internal clamp (section output or δ state) adds one to `saturations`.
  std::int32_t step(std::int32_t x, std::uint32_t& saturations) {
    if constexpr (kHostWideWords) {
      // Host form (section_q31_host.hpp): the sample stays int64 between sections.
      std::int64_t w = x;
      for (std::size_t i = 0; i < count_; ++i) {
        w = step_section_chained(sections_[i], w, saturations);
      }
      return static_cast<std::int32_t>(w);
    } else {
      for (std::size_t i = 0; i < count_; ++i) x = step_section(sections_[i], x, saturations);
      return x;
    }
  }
};

}  // namespace nanoservo::numeric
