#include "triangle_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace nanoservo::sim {
namespace {

// The unit waveform near a peak as a function of q, the distance from the peak in periods
// (0 .. 1/4), and its first three q-derivatives (unit_rounded_triangle_q31's g).
struct Unit {
  double g, g1, g2, g3;
};

Unit unit_near_peak(double q, double delta, double slope) {
  if (q >= delta) return {slope * (0.25 - q), -slope, 0.0, 0.0};
  const double c = std::numbers::pi / (2.0 * delta);
  const double depth = 2.0 * slope * delta / std::numbers::pi;
  const double cq = c * q;
  return {1.0 - depth * (1.0 - std::cos(cq)), -depth * c * std::sin(cq),
          -depth * c * c * std::cos(cq), depth * c * c * c * std::sin(cq)};
}

}  // namespace

TriangleDrive triangle_drive(double amplitude_um, double offset_um, double frequency_hz,
                             double turnaround_fraction, const stage::StageCoefficients& stage) {
  const double delta = turnaround_fraction * 0.25;
  const double slope = 1.0 / (0.25 - delta * (1.0 - 2.0 / std::numbers::pi));  // K, per period
  const double f = frequency_hz;
  TriangleDrive d;
  d.line_velocity_um_s = amplitude_um * slope * f;
  d.turnaround_accel_um_s2 =
      delta > 0.0 ? amplitude_um * slope * std::numbers::pi / (2.0 * delta) * f * f : 0.0;
  d.u_min_v = 1e300;
  d.u_max_v = -1e300;
  // Around a peak (sign +1) and a trough (−1), before (dq/dt = −f) and after (+f) it: the
  // blend finely, and the line at its two ends, where the drive is extreme (u is affine in q on
  // a line). A sharp triangle (δ = 0) has q = 0 as its line's end at the corner.
  constexpr int kPoints = 4096;
  for (int i = 0; i <= kPoints + 1; ++i) {
    const double q = i > kPoints ? 0.25 : delta * i / kPoints;
    const Unit w = unit_near_peak(q, delta, slope);
    for (const double sign : {1.0, -1.0}) {
      for (const double direction : {-1.0, 1.0}) {
        const double a = sign * amplitude_um * 1e-6;  // m
        const double r = offset_um * 1e-6 + a * w.g;
        const double r1 = a * w.g1 * direction * f;
        const double r2 = a * w.g2 * f * f;
        const double r3 = a * w.g3 * direction * f * f * f;
        const double u = (stage.a0 * r + stage.a1 * r1 + stage.a2 * r2 + r3) / stage.b0;
        d.u_min_v = std::min(d.u_min_v, u);
        d.u_max_v = std::max(d.u_max_v, u);
      }
    }
  }
  return d;
}

}  // namespace nanoservo::sim
