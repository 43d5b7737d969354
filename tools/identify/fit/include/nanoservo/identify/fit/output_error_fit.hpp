#pragma once
// The refinement (tools/design/README.md, "Plant identification", method): Levenberg–Marquardt
// on the output error of the exact sampled model (plant_model.hpp),
//
//   r = √2 · (Re(H_k − Ĥ_k(θ)), Im(H_k − Ĥ_k(θ))) / σ_k,    cost = Σ r²,
//
// so that with the csv's σ (E|Ĥ − H|² = σ²) each term has unit variance and cost/(2N − p)
// estimates the residual variance. Marquardt's diagonal scaling, λ divided by 10 on a step
// that lowers the cost and multiplied by 10 on one that does not. The Jacobian is by central
// differences in θ (O(1) by the scaling).
#include <Eigen/Dense>
#include <string>

#include "nanoservo/identify/fit/measured_response.hpp"
#include "nanoservo/identify/fit/plant_model.hpp"

namespace nanoservo::identify {

struct OutputErrorProblem {
  ModelStructure structure;
  ModelScaling scaling;
  SamplingModel sampling;
  const MeasuredResponse* measured = nullptr;

  [[nodiscard]] Eigen::VectorXd residual(const Eigen::VectorXd& theta) const;
  [[nodiscard]] Eigen::MatrixXd jacobian(const Eigen::VectorXd& theta) const;
  [[nodiscard]] double cost(const Eigen::VectorXd& theta) const {
    return residual(theta).squaredNorm();
  }
};

struct OutputErrorFit {
  Eigen::VectorXd theta;
  double start_cost = 0.0;
  double cost = 0.0;
  int iterations = 0;
  // Converged: a step changed the cost by less than 1e-10 of it or θ by less than 1e-10 of
  // its norm, or no λ up to 1e16 lowered the cost (a minimum to rounding). Otherwise the
  // iteration limit was reached, or the cost was not finite: `failure` says which.
  bool converged = false;
  std::string failure;
  Eigen::MatrixXd jacobian;  // at theta
};

[[nodiscard]] OutputErrorFit output_error_fit(const OutputErrorProblem& problem,
                                              const Eigen::VectorXd& start, int max_iterations);

}  // namespace nanoservo::identify
