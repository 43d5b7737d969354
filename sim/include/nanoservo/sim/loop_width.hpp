#pragma once
// Open-loop hysteresis measurement through the simulated plant (the presets' definition,
// tools/design/README.md, "Acceptance bounds"):
// a quasi-static 1 Hz raised-cosine drive over the full stroke, loop width = the largest
// vertical gap between the descending and ascending branches at equal drive, as a fraction
// of the output range.
#include <string>
#include <vector>

namespace nanoservo::sim {

struct LoopWidthMeasurement {
  double width_fraction = 0.0;  // max gap / (y_max - y_min)
  double output_min_m = 0.0;
  double output_max_m = 0.0;
  double drive_peak_v = 0.0;
  double gain_compensation = 1.0;
  // The measured period's branches, every 10th sample, for plotting: drive (V) against the
  // output from its rest position (m).
  std::vector<double> ascending_drive_v, ascending_output_m;
  std::vector<double> descending_drive_v, descending_output_m;
};

LoopWidthMeasurement measure_open_loop_width(const std::string& preset, double drive_hz = 1.0);

}  // namespace nanoservo::sim
