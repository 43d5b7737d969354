#pragma once
// The paper's indices (Sec. V-B) over the window [t0, t0 + T_f], and the controller's signals
// in physical units. The tracking error is e = r - y with y the true stage position in the
// encoder's frame (what a perfect sensor would read), so the 1.2 nm quantization and the
// sensor noise do not count as tracking error. One accumulator for every run of the closed
// loop (`nanoservo sim`, the processor-in-the-loop host and target), so the indices the report
// prints are the ones the host-target comparison proves. Firmware-clean: the square root of
// L2[e] is taken by whoever prints it (sum_e2_um2 / window_samples).
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/numeric/formats.hpp"

namespace nanoservo::closed_loop {

// Physical units per controller unit: 1 for F32 (um, V); for Q31 the full scales over 2^31.
struct PhysicalScale {
  double position = 1.0;
  double error = 1.0;
  double voltage = 1.0;
};

template <NumericFormat Format>
PhysicalScale physical_scale(const ControllerScaling& scaling) {
  PhysicalScale k;
  if constexpr (std::same_as<Format, Q31>) {
    constexpr double kOne = 2147483648.0;
    k.position = static_cast<double>(scaling.position_full_scale_um) / kOne;
    k.error = static_cast<double>(scaling.error_full_scale_um) / kOne;
    k.voltage = static_cast<double>(scaling.voltage_full_scale_v) / kOne;
  }
  return k;
}

// F32 signals are in um and V already: x * 1.0 = x, so F32 converts without the multiply.
template <NumericFormat Format>
double physical_value(typename Format::Sample v, double unit) {
  if constexpr (std::same_as<Format, Q31>) {
    return static_cast<double>(v) * unit;
  } else {
    return static_cast<double>(v);
  }
}

struct WindowIndices {
  double e_m_nm = 0.0;  // max |e|
  // Where e_m was reached: the first window sample with the largest |e|, r there and e with
  // its sign (so a report can tell where the extreme sits without a trace).
  std::int64_t e_m_sample = 0;
  double e_m_r_um = 0.0;
  double e_m_signed_nm = 0.0;
  double measured_e_m_nm = 0.0;  // max |r - y_measured| (encoder incl. noise)
  double sum_e2_um2 = 0.0;       // L2[e] = sqrt(sum_e2_um2 / window_samples)
  double sat_u_m_v = 0.0;        // largest excursion of u beyond [sigma1, sigma2]
  double u_min_v = 0.0;          // over the window (0 when it is empty)
  double u_max_v = 0.0;
  std::int64_t window_samples = 0;
  std::int64_t saturated_samples = 0;    // u outside [sigma1, sigma2]
  std::int64_t clipped_low_samples = 0;  // of those, u below sigma1
};

class WindowAccumulator {
 public:
  WindowAccumulator(std::int64_t first, std::int64_t last, double sigma1_v, double sigma2_v)
      : first_(first), last_(last), sigma1_(sigma1_v), sigma2_(sigma2_v) {}

  // Sample n: the controller's r, measured y and command u, and e = r - y_true.
  [[gnu::always_inline]] void add(std::int64_t n, double r, double y, double e, double u) {
    if (n < first_ || n > last_) return;
    // The same comparison as std::max(e_m, |e|): the first sample of the largest |e|. The
    // branch is taken a few times after t0, then almost never.
    const double abs_e_nm = std::abs(e) * 1e3;
    if (w_.e_m_nm < abs_e_nm) {
      w_.e_m_nm = abs_e_nm;
      w_.e_m_sample = n;
      w_.e_m_r_um = r;
      w_.e_m_signed_nm = e * 1e3;
    }
    w_.measured_e_m_nm = std::max(w_.measured_e_m_nm, std::abs(r - y) * 1e3);
    w_.sum_e2_um2 += e * e;
    ++w_.window_samples;
    // std::max({u - sigma2, sigma1 - u, 0.0}) without the initializer list.
    const double excursion = std::max(std::max(u - sigma2_, sigma1_ - u), 0.0);
    w_.sat_u_m_v = std::max(w_.sat_u_m_v, excursion);
    if (excursion > 0.0) {
      ++w_.saturated_samples;
      if (u < sigma1_) ++w_.clipped_low_samples;  // else u > sigma2 (sigma1 < sigma2)
    }
    u_min_ = std::min(u_min_, u);
    u_max_ = std::max(u_max_, u);
  }

  [[nodiscard]] WindowIndices indices() const {
    WindowIndices w = w_;
    w.u_min_v = w.window_samples > 0 ? u_min_ : 0.0;
    w.u_max_v = w.window_samples > 0 ? u_max_ : 0.0;
    return w;
  }

 private:
  std::int64_t first_;
  std::int64_t last_;
  double sigma1_;
  double sigma2_;
  WindowIndices w_{};
  double u_min_ = 1e300;
  double u_max_ = -1e300;
};

}  // namespace nanoservo::closed_loop
