// The measured response and its scaling (measured_response.hpp).
#include "nanoservo/identify/fit/measured_response.hpp"

#include <cmath>
#include <numbers>

namespace nanoservo::identify {

MeasuredResponse measured_response(const FrfData& data) {
  MeasuredResponse m;
  const auto n = static_cast<Eigen::Index>(data.points.size());
  m.h.resize(n);
  m.sigma.resize(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const FrfPoint& p = data.points[static_cast<std::size_t>(k)];
    m.omega_rad_s.push_back(2.0 * std::numbers::pi * p.frequency_hz);
    m.h(k) = p.g;
    m.sigma(k) = p.g_sigma;
  }
  return m;
}

ModelScaling scaling_for(const MeasuredResponse& m) {
  ModelScaling s;
  s.omega0 = std::sqrt(m.omega_rad_s.front() * m.omega_rad_s.back());
  s.gain0 = std::abs(m.h(0)) > 0.0 ? std::abs(m.h(0)) : 1.0;
  return s;
}

}  // namespace nanoservo::identify
