#pragma once
// The firmware app types the runner puts on the SimBoard. AnyLayoutApp runs the run-time
// cascades that take any controller shape. FixedLayoutApp is built for the layout of the
// generated paper_50hz design (controller_layout_of, control/controller_layout.hpp): every block runs as an
// unrolled sequence of kind-specific kernels, with the same results and fewer instructions, the
// way the MCU image is built. It accepts only coefficients of exactly that layout, so the runner
// picks it when runs_fixed_layout() says the controller has it (the paper_5hz design and blobs
// written for the same shape do), and AnyLayoutApp otherwise.
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/numeric/cascade_layout.hpp"
#include "nanoservo/sim/sim_board.hpp"

#if __has_include("nanoservo/generated/paper_50hz.hpp")
#include "nanoservo/generated/paper_50hz.hpp"
#define NANOSERVO_SIM_FIXED_LAYOUT 1
#endif

namespace nanoservo::sim {

template <NumericFormat Format>
using AnyLayoutApp = app::ServoApp<SimBoard, Format>;

#ifdef NANOSERVO_SIM_FIXED_LAYOUT
template <NumericFormat Format>
inline constexpr ControllerLayout kFixedLayout =
    std::same_as<Format, Q31> ? controller_layout_of(generated::paper_50hz::kControllerQ31)
                              : ControllerLayout{};
template <>
inline constexpr ControllerLayout kFixedLayout<F32> =
    controller_layout_of(generated::paper_50hz::kControllerF32);
#else
template <NumericFormat Format>
inline constexpr ControllerLayout kFixedLayout = kAnyControllerLayout;
#endif

template <NumericFormat Format>
using FixedLayoutApp =
    app::ServoApp<SimBoard, Format, TrackingController<Format, kFixedLayout<Format>>>;

// True when FixedLayoutApp<Format> runs these coefficients (same count and kind of every section).
template <class Section>
constexpr bool runs_fixed_layout(const ControllerLayout& layout,
                                 const ControllerCoefficients<Section>& c) {
  return layout.fixed && numeric::matches(layout.k, c.k) &&
         numeric::matches(layout.internal_model, c.internal_model) &&
         numeric::matches(layout.theta1, c.theta1) && numeric::matches(layout.theta2, c.theta2) &&
         numeric::matches(layout.theta2_wp, c.theta2_wp);
}

}  // namespace nanoservo::sim
