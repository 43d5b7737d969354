#pragma once
// High-precision reference realizations of the firmware sections and cascades (host only).
// Each reference runs the exact transfer function of the *dequantized* coefficients, i.e. what
// the kernel realizes, so a comparison measures arithmetic error alone.
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::testing {

// The uniform recursion of section_f32.hpp in type T: y = p0 x + s1,
// s1' = g s1 + s2 + p1 x - q1 y, s2' = g s2 + p2 x - q2 y. It realizes all three kinds exactly.
template <class T>
struct UniformSection {
  T p0{}, p1{}, p2{}, q1{}, q2{}, g{};
  T s1{}, s2{};

  static UniformSection from(const numeric::SectionDouble& d) {
    UniformSection u;
    const auto& c = d.c;
    switch (d.kind) {
      case SectionKind::kBiquad:
        u = {c[0], c[1], c[2], c[3], c[4], 0};
        break;
      case SectionKind::kDelta1:
        u = {c[0], c[1], 0, c[2], 0, 1};
        break;
      case SectionKind::kDelta2:
        u = {c[0], c[1], c[2], c[3], c[4], 1};
        break;
    }
    return u;
  }

  T step(T x) {
    const T y = p0 * x + s1;
    const T n1 = g * s1 + s2 + p1 * x - q1 * y;
    const T n2 = g * s2 + p2 * x - q2 * y;
    s1 = n1;
    s2 = n2;
    return y;
  }
};

template <class T>
struct ReferenceCascade {
  std::vector<UniformSection<T>> sections;

  ReferenceCascade() = default;
  explicit ReferenceCascade(const std::vector<numeric::SectionDouble>& s) {
    for (const auto& d : s) sections.push_back(UniformSection<T>::from(d));
  }
  template <class Section>
  explicit ReferenceCascade(const CascadeCoefficients<Section>& c) {
    for (std::size_t i = 0; i < c.section_count; ++i) {
      sections.push_back(UniformSection<T>::from(numeric::dequantize(c.sections[i])));
    }
  }
  T step(T x) {
    for (auto& s : sections) x = s.step(x);
    return x;
  }
  void reset() {
    for (auto& s : sections) s.s1 = s.s2 = 0;
  }
};

// Where a rounding error enters a uniform section: its output y, or its state s1 or s2.
enum class Injection { kOutput, kState1, kState2 };

// sum_{k<n} |h[k]| for the response of a section's output to a unit error injected at `where`
// in sample 0 (input zero), computed in long double.
inline long double injection_l1(const numeric::SectionDouble& d, Injection where, std::size_t n) {
  auto s = UniformSection<long double>::from(d);
  long double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    long double y = s.s1;
    if (k == 0 && where == Injection::kOutput) y += 1;
    const long double n1 = s.g * s.s1 + s.s2 - s.q1 * y;
    const long double n2 = s.g * s.s2 - s.q2 * y;
    s.s1 = n1 + ((k == 0 && where == Injection::kState1) ? 1 : 0);
    s.s2 = n2 + ((k == 0 && where == Injection::kState2) ? 1 : 0);
    sum += std::fabs(y);
  }
  return sum;
}

// sum_{k<n} |h[k]| of the section's own impulse response.
inline long double impulse_l1(const numeric::SectionDouble& d, std::size_t n) {
  auto s = UniformSection<long double>::from(d);
  long double sum = 0;
  for (std::size_t k = 0; k < n; ++k) sum += std::fabs(s.step(k == 0 ? 1 : 0));
  return sum;
}

}  // namespace nanoservo::testing
