#pragma once
// The shape of a controller (section count and kind of every section of every block), as a
// compile-time value. A TrackingController built for one layout runs each block as a fully
// unrolled sequence of kind-specific kernels: no per-section loop, no kind dispatch. Its
// configure() accepts only coefficients of exactly that layout (kBadLayout otherwise), so a blob
// of another shape is rejected before it can become active.
//
// kAnyControllerLayout (the default) keeps the run-time cascade that takes any shape.
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/numeric/cascade_layout.hpp"

namespace nanoservo {

struct ControllerLayout {
  bool fixed = false;  // false: any layout, run-time cascades
  numeric::CascadeLayout k{};
  numeric::CascadeLayout internal_model{};
  numeric::CascadeLayout theta1{};
  numeric::CascadeLayout theta2{};
  numeric::CascadeLayout theta2_wp{};
};

inline constexpr ControllerLayout kAnyControllerLayout{};

template <class Section>
constexpr ControllerLayout controller_layout_of(const ControllerCoefficients<Section>& c) {
  return {true,
          numeric::layout_of(c.k),
          numeric::layout_of(c.internal_model),
          numeric::layout_of(c.theta1),
          numeric::layout_of(c.theta2),
          numeric::layout_of(c.theta2_wp)};
}

}  // namespace nanoservo
