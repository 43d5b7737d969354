#pragma once
// The slew model of a triangle reference (sim/README.md, "Triangle and raster references"):
// the drive the identified linear stage needs to follow r exactly. From (31)/(33),
// Y(s)·(s³ + a2 s² + a1 s + a0) = b0·U(s), so
//   u = (a0 r + a1 r' + a2 r'' + r''') / b0.
// On a scan line r'' = r''' = 0 and u = (r + τ1 v)/g, τ1 = a1/a0 = 0.31 ms, g = b0/a0: the line
// velocity v lifts the drive above its static value at the rising line's top end and lowers it
// at the falling line's bottom end. A sharp triangle's turn-arounds need an impulse (r'' is
// one), which no actuator gives; the loop rounds them itself, outside the imaged part of the
// line, so for a sharp triangle only the lines are held to [σ1, σ2]. A rounded triangle
// (turnaround_fraction > 0) has bounded r'' and r''' and is held to [σ1, σ2] everywhere. The
// Bouc-Wen hysteresis is rate-independent and left out: its calibration keeps the static gain
// at g (sim/README.md, "Plant step"), and it shifts the drive by at most half its loop width.
#include "nanoservo/stage/stage_physics.hpp"

namespace nanoservo::sim {

struct TriangleDrive {
  double line_velocity_um_s = 0.0;      // |r'| on the lines
  double turnaround_accel_um_s2 = 0.0;  // peak |r''| in the blends (0: sharp)
  double u_min_v = 0.0;                 // the drive's range over one period (lines only when sharp)
  double u_max_v = 0.0;
};

// The triangle offset ± amplitude at frequency_hz with turnaround share ρ on `stage`.
TriangleDrive triangle_drive(double amplitude_um, double offset_um, double frequency_hz,
                             double turnaround_fraction,
                             const stage::StageCoefficients& stage = stage::kIdentifiedStage);

}  // namespace nanoservo::sim
