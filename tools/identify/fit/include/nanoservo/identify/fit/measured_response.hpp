#pragma once
// The measured frequency response as the fit takes it: ω, H = Y/U and its standard error,
// in SI, and the scaling that makes the fitted coefficients O(1) (plant_model.hpp).
#include <Eigen/Dense>
#include <vector>

#include "nanoservo/identify/fit/frf_csv.hpp"
#include "nanoservo/identify/fit/plant_model.hpp"

namespace nanoservo::identify {

struct MeasuredResponse {
  std::vector<double> omega_rad_s;
  Eigen::VectorXcd h;     // m/V
  Eigen::VectorXd sigma;  // m/V: E|Ĥ − H|² = σ² (the complex standard error of the csv)
};

[[nodiscard]] MeasuredResponse measured_response(const FrfData& data);

// ω0: the geometric mean of the band's ends; g0: |H| at the lowest frequency.
[[nodiscard]] ModelScaling scaling_for(const MeasuredResponse& m);

}  // namespace nanoservo::identify
