#pragma once
// The shape of one cascade (section count and the kind of every section) as a compile-time
// value: FixedCascade runs a cascade of one shape as a fully unrolled sequence of kind-specific
// kernels, with no per-section loop and no kind dispatch. The shape of a whole controller is
// control/controller_layout.hpp.
#include <array>
#include <cstdint>

#include "nanoservo/numeric/section_coefficients.hpp"

namespace nanoservo::numeric {

struct CascadeLayout {
  std::uint8_t count = 0;
  std::array<SectionKind, kMaxSections> kinds{};
};

template <class Section>
constexpr CascadeLayout layout_of(const CascadeCoefficients<Section>& c) {
  CascadeLayout l;
  l.count = c.section_count;
  for (std::size_t i = 0; i < kMaxSections && i < c.section_count; ++i) {
    l.kinds[i] = c.sections[i].kind;
  }
  return l;
}

template <class Section>
constexpr bool matches(const CascadeLayout& l, const CascadeCoefficients<Section>& c) {
  if (c.section_count != l.count) return false;
  for (std::size_t i = 0; i < l.count && i < kMaxSections; ++i) {
    if (c.sections[i].kind != l.kinds[i]) return false;
  }
  return true;
}

}  // namespace nanoservo::numeric
