#pragma once
// Time-domain runs of the loop of Fig. 3 used by the scaling rule and the verification:
// a double-precision run over exact sections, and runs of the firmware's TrackingController.
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/control/signals.hpp"
#include "nanoservo/design/realize/controller_realization.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::design::realize::detail {

// One section in double precision in the kernels' observer form (section_f32.hpp, with g = 0
// for kBiquad and g = 1 for the δ forms): y = p0 x + s1, s1' = g s1 + s2 + p1 x − q1 y,
// s2' = g s2 + p2 x − q2 y.
struct DoubleSection {
  std::array<double, 5> c{};
  double g = 0.0;
  double s1 = 0.0;
  double s2 = 0.0;
  double step(double x) {
    const double y = c[0] * x + s1;
    s1 = (g * s1 + s2) + c[1] * x - c[3] * y;
    s2 = (g * s2 + c[2] * x) - c[4] * y;
    return y;
  }
};
DoubleSection double_section(const numeric::SectionDouble& s);

struct DoubleCascade {
  std::vector<DoubleSection> sections;
  std::vector<double> peaks;  // per section output
  double input_peak = 0.0;
  double step(double x) {
    input_peak = std::max(input_peak, x < 0.0 ? -x : x);
    for (std::size_t i = 0; i < sections.size(); ++i) {
      x = sections[i].step(x);
      const double a = x < 0.0 ? -x : x;
      if (a > peaks[i]) peaks[i] = a;
    }
    return x;
  }
};
// Exact δ-form sections (physical gains) of a plan.
DoubleCascade exact_cascade(const BlockPlan& plan);

// How the reference starts from rest (0 µm): a raised-cosine envelope over max(0.1 s, two
// periods), or the firmware's linear envelope (reference_generator.hpp) over
// RealizationOptions::min_linear_ramp_s, the shortest start ramp the scaling is stated for.
// The linear start has a velocity step, so its error transient is the larger one.
enum class RampShape { kRaisedCosine, kLinear };

struct ReferenceRun {
  RampShape shape = RampShape::kRaisedCosine;
  double ramp_s = 0.0;
  double total_s = 0.0;
  double period_s = 0.0;
  std::size_t samples = 0;
};
ReferenceRun reference_run(const RealizationInput& input,
                           RampShape shape = RampShape::kRaisedCosine, double linear_ramp_s = 0.1);
// r in µm at sample n.
double reference_um(const RealizationInput& input, const ReferenceRun& run, std::size_t n);

struct SignalPeaks {
  double r = 0, y = 0, y_d = 0, y_lin = 0, e = 0, u_lin = 0, u_d = 0, u = 0, u_tilde = 0;
};

struct DoubleRunResult {
  std::array<std::vector<double>, 5> node_peaks;
  std::array<double, 5> input_peaks{};
  SignalPeaks peaks;
  double max_tracking_error_last_period_um = 0.0;
  std::vector<double> u;  // per sample
};

// blocks in order k, internal_model, theta1, theta2, theta2_wp (firmware units, stored form).
DoubleRunResult run_double_loop(const RealizationInput& input,
                                const std::array<BlockPlan, 5>& plans, AntiwindupMode mode,
                                const ReferenceRun& run);

struct KernelRunResult {
  std::uint32_t saturations = 0;
  std::uint32_t error_clips = 0;
  bool nonfinite = false;
  double max_tracking_error_last_period_um = 0.0;
  double max_u_deviation_v = 0.0;
};
// The measurement the kernels see: the true position, optionally with the encoder's
// quantization (round to the nearest count) and Gaussian noise from a fixed-seed generator, so
// the verification runs carry the sensor's high-frequency content as the real loop does.
struct MeasurementModel {
  double resolution_um = 0.0;  // 0: ideal
  double noise_rms_um = 0.0;
  std::uint64_t seed = 1;
};

KernelRunResult run_kernel_loop(const RealizationInput& input, const ControllerF32& c,
                                AntiwindupMode mode, const std::vector<double>& u_reference,
                                const ReferenceRun& run, const MeasurementModel& sensor);
KernelRunResult run_kernel_loop(const RealizationInput& input, const ControllerQ31& c,
                                AntiwindupMode mode, const std::vector<double>& u_reference,
                                const ReferenceRun& run, const MeasurementModel& sensor);

}  // namespace nanoservo::design::realize::detail
