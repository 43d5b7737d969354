#include "loop_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numbers>
#include <random>

#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/design/realize/section_math.hpp"

namespace nanoservo::design::realize::detail {
namespace {

// The ZOH plant with the computation delay: v[n] = u_m[n − d], x' = A x + B v, y = C x + D v.
class PlantRun {
 public:
  PlantRun(const StateSpace& plant, int delay)
      : plant_(plant),
        x_(Eigen::VectorXd::Zero(plant.A.rows())),
        line_(static_cast<std::size_t>(std::max(delay, 0)), 0.0) {}
  // Output at this sample in µm (before this sample's command is known when delay >= 1).
  double output_um() const {
    const double v = line_.empty() ? 0.0 : line_.front();
    return 1e6 * ((plant_.C * x_)(0) + plant_.D(0, 0) * v);
  }
  void advance(double u_m) {
    double v = u_m;
    if (!line_.empty()) {
      v = line_.front();
      line_.pop_front();
      line_.push_back(u_m);
    }
    x_ = plant_.A * x_ + plant_.B * v;
  }

 private:
  const StateSpace& plant_;
  Eigen::VectorXd x_;
  std::deque<double> line_;
};

double absd(double v) {
  return v < 0.0 ? -v : v;
}

}  // namespace

DoubleSection double_section(const numeric::SectionDouble& s) {
  DoubleSection d;
  const auto& c = s.c;
  switch (s.kind) {
    case SectionKind::kBiquad:
      d.c = c;
      d.g = 0.0;
      break;
    case SectionKind::kDelta1:
      d.c = {c[0], c[1], 0.0, c[2], 0.0};
      d.g = 1.0;
      break;
    case SectionKind::kDelta2:
      d.c = c;
      d.g = 1.0;
      break;
  }
  return d;
}

DoubleCascade exact_cascade(const BlockPlan& plan) {
  DoubleCascade cascade;
  for (const SectionPlan& s : plan.sections) {
    const bool first_order =
        s.poles.size() <= 1 && s.zeros.size() + static_cast<std::size_t>(s.delays) <= 1;
    cascade.sections.push_back(double_section(
        section_coefficients(s, first_order ? SectionKind::kDelta1 : SectionKind::kDelta2)));
  }
  cascade.peaks.assign(cascade.sections.size(), 0.0);
  return cascade;
}

ReferenceRun reference_run(const RealizationInput& input, RampShape shape, double linear_ramp_s) {
  ReferenceRun run;
  run.shape = shape;
  run.period_s = 1.0 / input.reference_frequency_hz;
  run.ramp_s = shape == RampShape::kLinear ? linear_ramp_s : std::max(0.1, 2.0 * run.period_s);
  run.total_s = run.ramp_s + std::max(0.2, 4.0 * run.period_s);
  run.samples = static_cast<std::size_t>(std::ceil(run.total_s * input.sample_rate_hz));
  return run;
}

double reference_um(const RealizationInput& input, const ReferenceRun& run, std::size_t n) {
  const double t = static_cast<double>(n) / input.sample_rate_hz;
  double w = 1.0;
  if (t < run.ramp_s) {
    w = run.shape == RampShape::kLinear ? t / run.ramp_s
                                        : 0.5 - 0.5 * std::cos(std::numbers::pi * t / run.ramp_s);
  }
  const double phase =
      2.0 * std::numbers::pi * input.reference_frequency_hz * t + 0.5 * std::numbers::pi;
  return 1e6 * w * (input.reference_offset_m + input.reference_amplitude_m * std::sin(phase));
}

DoubleRunResult run_double_loop(const RealizationInput& input,
                                const std::array<BlockPlan, 5>& plans, AntiwindupMode mode,
                                const ReferenceRun& run) {
  std::array<DoubleCascade, 5> blocks;
  for (std::size_t b = 0; b < 5; ++b) blocks[b] = exact_cascade(plans[b]);
  const std::size_t last_period_start =
      run.samples - static_cast<std::size_t>(run.period_s * input.sample_rate_hz);
  PlantRun plant(input.plant, input.computation_delay_samples);
  DoubleRunResult out;
  out.u.reserve(run.samples);
  SignalPeaks& p = out.peaks;
  double u_d = 0.0;
  double y_d = 0.0;
  for (std::size_t n = 0; n < run.samples; ++n) {
    const double r = reference_um(input, run, n);
    const double y = plant.output_um();
    const double y_lin = y + y_d;
    const double e = r - y_lin;
    const double u_lin = blocks[0].step(e);
    const double u = blocks[1].step(u_lin - u_d);
    const double u_m = std::clamp(u, input.sigma1_v, input.sigma2_v);
    const double u_tilde = u - u_m;
    p.r = std::max(p.r, absd(r));
    p.y = std::max(p.y, absd(y));
    p.y_d = std::max(p.y_d, absd(y_d));
    p.y_lin = std::max(p.y_lin, absd(y_lin));
    p.e = std::max(p.e, absd(e));
    p.u_lin = std::max(p.u_lin, absd(u_lin));
    p.u_d = std::max(p.u_d, absd(u_d));
    p.u = std::max(p.u, absd(u));
    p.u_tilde = std::max(p.u_tilde, absd(u_tilde));
    if (n >= last_period_start) {
      out.max_tracking_error_last_period_um =
          std::max(out.max_tracking_error_last_period_um, absd(r - y));
    }
    out.u.push_back(u);
    if (mode == AntiwindupMode::kRobust) {
      u_d = blocks[2].step(u_tilde);
      y_d = blocks[3].step(u_tilde);
    } else if (mode == AntiwindupMode::kWestonPostlethwaite) {
      u_d = 0.0;
      y_d = blocks[4].step(u_tilde);
    } else {
      u_d = y_d = 0.0;
    }
    plant.advance(u_m);
  }
  for (std::size_t b = 0; b < 5; ++b) {
    out.node_peaks[b] = blocks[b].peaks;
    out.input_peaks[b] = blocks[b].input_peak;
  }
  return out;
}

namespace {

template <class Format, class Controller>
KernelRunResult run_kernel(const RealizationInput& input, const Controller& c, AntiwindupMode mode,
                           const std::vector<double>& u_reference, const ReferenceRun& run,
                           const MeasurementModel& sensor) {
  TrackingController<Format> controller;
  KernelRunResult out;
  if (controller.configure(c) != ConfigureStatus::kOk) {
    out.nonfinite = true;
    out.saturations = 0xFFFFFFFFU;
    return out;
  }
  controller.set_mode(mode);
  std::mt19937_64 generator(sensor.seed);
  std::normal_distribution<double> gaussian(0.0, 1.0);
  const std::size_t last_period_start =
      run.samples - static_cast<std::size_t>(run.period_s * input.sample_rate_hz);
  PlantRun plant(input.plant, input.computation_delay_samples);
  const double pfs = static_cast<double>(c.scaling.position_full_scale_um);
  const double vfs = static_cast<double>(c.scaling.voltage_full_scale_v);
  auto to_q31 = [](double fraction) {
    const double s = std::round(fraction * 2147483648.0);
    return static_cast<std::int32_t>(std::clamp(s, -2147483648.0, 2147483647.0));
  };
  for (std::size_t n = 0; n < run.samples; ++n) {
    const double r = reference_um(input, run, n);
    const double y = plant.output_um();
    double y_measured = y;
    if (sensor.noise_rms_um > 0.0) y_measured += sensor.noise_rms_um * gaussian(generator);
    if (sensor.resolution_um > 0.0) {
      y_measured = sensor.resolution_um * std::round(y_measured / sensor.resolution_um);
    }
    double u_m = 0.0;
    double u = 0.0;
    if constexpr (std::is_same_v<Format, Q31>) {
      const std::int32_t cmd = controller.step(to_q31(r / pfs), to_q31(y_measured / pfs));
      u_m = static_cast<double>(cmd) * vfs / 2147483648.0;
      u = static_cast<double>(controller.signals().u) * vfs / 2147483648.0;
    } else {
      u_m = static_cast<double>(
          controller.step(static_cast<float>(r), static_cast<float>(y_measured)));
      u = static_cast<double>(controller.signals().u);
    }
    if (n >= last_period_start) {
      out.max_tracking_error_last_period_um =
          std::max(out.max_tracking_error_last_period_um, absd(r - y));
    }
    if (n < u_reference.size()) {
      out.max_u_deviation_v = std::max(out.max_u_deviation_v, absd(u - u_reference[n]));
    }
    plant.advance(u_m);
  }
  if constexpr (std::is_same_v<Format, Q31>) {
    out.saturations = controller.saturation_count();
    out.error_clips = controller.error_clip_count();
  } else {
    out.nonfinite = controller.nonfinite();
  }
  return out;
}

}  // namespace

KernelRunResult run_kernel_loop(const RealizationInput& input, const ControllerF32& c,
                                AntiwindupMode mode, const std::vector<double>& u_reference,
                                const ReferenceRun& run, const MeasurementModel& sensor) {
  return run_kernel<F32>(input, c, mode, u_reference, run, sensor);
}

KernelRunResult run_kernel_loop(const RealizationInput& input, const ControllerQ31& c,
                                AntiwindupMode mode, const std::vector<double>& u_reference,
                                const ReferenceRun& run, const MeasurementModel& sensor) {
  return run_kernel<Q31>(input, c, mode, u_reference, run, sensor);
}

}  // namespace nanoservo::design::realize::detail
