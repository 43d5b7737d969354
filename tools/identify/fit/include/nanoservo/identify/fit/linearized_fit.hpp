#pragma once
// The start of the fit (tools/design/README.md, "Plant identification", method): the
// measurement divided by the sampling factor (plant_model.hpp) as an estimate Ĝ(jω) of the
// continuous plant, then
//   Levy:  min Σ |A(jω) Ĝ − B(jω)|² / σ_G²                    (linear in the coefficients)
//   Sanathanan–Koerner: the same with the weight 1/|A_prev(jω)|², iterated, which turns Levy's
//          equation error A·(Ĝ − B/A) into the output error Ĝ − B/A at convergence.
// Both in the scaled coefficients θ (plant_model.hpp).
#include <Eigen/Dense>

#include "nanoservo/identify/fit/measured_response.hpp"
#include "nanoservo/identify/fit/plant_model.hpp"

namespace nanoservo::identify {

struct LinearizedFit {
  Eigen::VectorXd levy;
  Eigen::VectorXd sanathanan_koerner;
  int iterations = 0;  // SK iterations run
};

[[nodiscard]] LinearizedFit linearized_fit(const ModelStructure& structure,
                                           const ModelScaling& scaling,
                                           const SamplingModel& sampling,
                                           const MeasuredResponse& measured,
                                           int max_iterations = 30);

}  // namespace nanoservo::identify
