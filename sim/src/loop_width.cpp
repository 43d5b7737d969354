#include "nanoservo/sim/loop_width.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "nanoservo/sim/plant_setup.hpp"

namespace nanoservo::sim {
namespace {

// y at drive v on a branch sampled with monotonic v (linear interpolation).
double interpolate(const std::vector<double>& v, const std::vector<double>& y, double at) {
  const bool rising = v.back() > v.front();
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double lo = rising ? v[i - 1] : v[i];
    const double hi = rising ? v[i] : v[i - 1];
    if (at >= lo && at <= hi && hi > lo) {
      const double t = (at - v[i - 1]) / (v[i] - v[i - 1]);
      return y[i - 1] + t * (y[i] - y[i - 1]);
    }
  }
  return rising ? y.back() : y.front();
}

}  // namespace

LoopWidthMeasurement measure_open_loop_width(const std::string& preset, double drive_hz) {
  constexpr double kSampleTime = 5.0e-5;
  const BoucWenParameters bw = hysteresis_preset(preset);
  const HysteresisCalibration cal = calibrate_hysteresis(bw, stage::kIdentifiedPhysics);
  const PlantSetup setup = homed_identified_stage(bw, kSampleTime, 4);
  DiscreteStage stage(setup.matrices, bw, setup.initial);

  const double peak = cal.full_stroke_drive_v;
  const auto samples_per_period = static_cast<long>(std::lround(1.0 / (drive_hz * kSampleTime)));
  constexpr int kPeriods = 3;  // the last one is measured
  std::vector<double> v_up, y_up, v_down, y_down;
  for (long n = 0; n < kPeriods * samples_per_period; ++n) {
    const double phase = 2.0 * std::numbers::pi * static_cast<double>(n % samples_per_period) /
                         static_cast<double>(samples_per_period);
    const double v = 0.5 * peak * (1.0 - std::cos(phase));
    const double y = stage.position_m() - cal.zero_offset_m;
    if (n >= (kPeriods - 1) * samples_per_period) {
      // The drive sampled at n acts from n on; the output answers one period later.
      const bool ascending = (n % samples_per_period) < samples_per_period / 2;
      (ascending ? v_up : v_down).push_back(v);
      (ascending ? y_up : y_down).push_back(y);
    }
    stage.step(v);
  }
  // Output at sample n belongs to the drive held before it: shift by one sample.
  auto shift = [](std::vector<double>& v, std::vector<double>& y) {
    v.pop_back();
    y.erase(y.begin());
  };
  shift(v_up, y_up);
  shift(v_down, y_down);

  LoopWidthMeasurement m{};
  m.output_min_m = std::min(*std::min_element(y_up.begin(), y_up.end()),
                            *std::min_element(y_down.begin(), y_down.end()));
  m.output_max_m = std::max(*std::max_element(y_up.begin(), y_up.end()),
                            *std::max_element(y_down.begin(), y_down.end()));
  double gap = 0.0;
  constexpr int kBins = 400;
  for (int i = 1; i < kBins; ++i) {
    const double at = peak * i / kBins;
    gap = std::max(gap, interpolate(v_down, y_down, at) - interpolate(v_up, y_up, at));
  }
  m.width_fraction = gap / (m.output_max_m - m.output_min_m);
  m.drive_peak_v = peak;
  m.gain_compensation = cal.gain_compensation;
  constexpr std::size_t kPlotStride = 10;
  for (std::size_t i = 0; i < v_up.size(); i += kPlotStride) {
    m.ascending_drive_v.push_back(v_up[i]);
    m.ascending_output_m.push_back(y_up[i]);
  }
  for (std::size_t i = 0; i < v_down.size(); i += kPlotStride) {
    m.descending_drive_v.push_back(v_down[i]);
    m.descending_output_m.push_back(y_down[i]);
  }
  return m;
}

}  // namespace nanoservo::sim
