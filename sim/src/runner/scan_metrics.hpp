#pragma once
// The scan indices of a triangle reference (sim/README.md, "Scan indices"): e_m and L2[e] over
// the central part of each scan line, the part a scanning-probe microscope images. A line is
// half a period of the triangle, from one turn-around to the next; its centre is the
// triangle's zero crossing (phase 0 rising, half a period falling, unit_waveforms.hpp), and a
// sample belongs to the imaged part when its reference phase lies within scan_fraction / 2 of a
// line on either side of that centre. The phase is the firmware generator's own, so the
// membership is exact, with no time bookkeeping (ramps and pauses cannot shift it).
#include <cmath>
#include <cstdint>

namespace nanoservo::sim {

// Whether the 32-bit reference phase (2^32 per period) lies in the central `scan_fraction` of
// its scan line; scan_fraction in (0, 1], 1 takes every sample.
class ScanLine {
 public:
  explicit ScanLine(double scan_fraction)
      : half_width_(static_cast<std::uint64_t>(std::llround(scan_fraction * 1073741824.0))) {}

  [[nodiscard]] bool imaged(std::uint32_t phase) const {
    // Distance to the nearest line centre (0 or 2^31): fold onto one half period around 2^30.
    const std::uint32_t folded = (phase + 0x40000000U) & 0x7FFFFFFFU;
    const std::int64_t from_centre = static_cast<std::int64_t>(folded) - 0x40000000LL;
    const auto distance = static_cast<std::uint64_t>(from_centre < 0 ? -from_centre : from_centre);
    return distance <= half_width_;
  }

 private:
  std::uint64_t half_width_;  // scan_fraction · 2^30: half a line is 2^30 phase units
};

struct ScanIndices {
  double e_m_nm = 0.0;
  double l2_nm = 0.0;
  std::int64_t samples = 0;
};

// e = r − y_true over the window's imaged samples.
class ScanAccumulator {
 public:
  ScanAccumulator(std::int64_t first, std::int64_t last, double scan_fraction)
      : first_(first), last_(last), line_(scan_fraction) {}

  void add(std::int64_t n, std::uint32_t phase, double e_um) {
    if (n < first_ || n > last_ || !line_.imaged(phase)) return;
    e_m_um_ = std::fmax(e_m_um_, std::abs(e_um));
    sum_e2_um2_ += e_um * e_um;
    ++samples_;
  }

  [[nodiscard]] ScanIndices indices() const {
    ScanIndices s;
    s.e_m_nm = e_m_um_ * 1e3;
    s.l2_nm = samples_ > 0 ? std::sqrt(sum_e2_um2_ / static_cast<double>(samples_)) * 1e3 : 0.0;
    s.samples = samples_;
    return s;
  }

 private:
  std::int64_t first_;
  std::int64_t last_;
  ScanLine line_;
  double e_m_um_ = 0.0;
  double sum_e2_um2_ = 0.0;
  std::int64_t samples_ = 0;
};

}  // namespace nanoservo::sim
