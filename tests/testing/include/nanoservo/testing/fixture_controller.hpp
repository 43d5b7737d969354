#pragma once
// A test fixture, not a design: an integral controller u = Ki T/(z - 1) e as one kDelta1
// section in K, everything else empty, for exercising the runner and the plant with numbers
// that follow from the physics alone. Crossover about 20 Hz on the 14.57 um/V stage.
#include <cmath>
#include <stdexcept>

#include "controller_source.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::sim::testing {

inline constexpr double kIntegralGainVPerUmS = 2.0 * 3.141592653589793 * 20.0 / 14.574;

inline ControllerSet integral_controller(double sign = 1.0) {
  ControllerSet set;
  set.origin = "test integral controller";
  numeric::SectionDouble k{};
  k.kind = SectionKind::kDelta1;
  const double ki_t = sign * kIntegralGainVPerUmS / static_cast<double>(kControlRateHz);
  k.c = {0.0, ki_t, 0.0, 0.0, 0.0};  // d1, d0, c0
  ControllerF32& f = set.coefficients.f32;
  f.k.section_count = 1;
  if (numeric::quantize(k, f.k.sections[0]) != numeric::QuantizeStatus::kOk) {
    throw std::logic_error("integral_controller: the f32 gain does not quantize");
  }
  ControllerQ31& q = set.coefficients.q31;
  // Q31 K acts on e / e_fs and produces u / v_fs.
  numeric::SectionDouble kq = k;
  kq.c[1] *= static_cast<double>(q.scaling.error_full_scale_um / q.scaling.voltage_full_scale_v);
  q.k.section_count = 1;
  if (numeric::quantize(kq, q.k.sections[0]) != numeric::QuantizeStatus::kOk) {
    throw std::logic_error("integral_controller: the q31 gain does not quantize");
  }
  set.coefficients.has_f32 = true;
  set.coefficients.has_q31 = true;
  return set;
}

}  // namespace nanoservo::sim::testing
