// Levenberg–Marquardt on the sampled model's output error (output_error_fit.hpp).
#include "nanoservo/identify/fit/output_error_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace nanoservo::identify {

Eigen::VectorXd OutputErrorProblem::residual(const Eigen::VectorXd& theta) const {
  const Eigen::VectorXcd model =
      sampled_response(structure, theta, scaling, sampling, measured->omega_rad_s);
  const Eigen::Index n = model.size();
  const Eigen::VectorXd weight = std::numbers::sqrt2 * measured->sigma.cwiseInverse();
  const Eigen::VectorXcd e = (measured->h - model).cwiseProduct(weight.cast<Complex>());
  Eigen::VectorXd r(2 * n);
  r << e.real(), e.imag();
  return r;
}

Eigen::MatrixXd OutputErrorProblem::jacobian(const Eigen::VectorXd& theta) const {
  Eigen::MatrixXd j(2 * static_cast<Eigen::Index>(measured->omega_rad_s.size()), theta.size());
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double h = 1e-6 * std::max(std::abs(theta(i)), 1e-3);
    Eigen::VectorXd up = theta, down = theta;
    up(i) += h;
    down(i) -= h;
    j.col(i) = (residual(up) - residual(down)) / (2.0 * h);
  }
  return j;
}

OutputErrorFit output_error_fit(const OutputErrorProblem& problem, const Eigen::VectorXd& start,
                                int max_iterations) {
  OutputErrorFit fit;
  fit.theta = start;
  Eigen::VectorXd r = problem.residual(start);
  fit.start_cost = fit.cost = r.squaredNorm();
  if (!std::isfinite(fit.cost)) {
    fit.failure = "the starting model's output error is not finite";
    return fit;
  }
  double lambda = 1e-3;
  while (fit.iterations < max_iterations && !fit.converged) {
    ++fit.iterations;
    const Eigen::MatrixXd j = problem.jacobian(fit.theta);
    const Eigen::MatrixXd normal = j.transpose() * j;
    const Eigen::VectorXd gradient = j.transpose() * r;
    if (!gradient.allFinite()) {
      fit.failure = "the output error's Jacobian is not finite";
      return fit;
    }
    bool lowered = false;
    while (!lowered && lambda <= 1e16) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() *= 1.0 + lambda;
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      const Eigen::VectorXd next = fit.theta + step;
      const Eigen::VectorXd next_r = problem.residual(next);
      const double next_cost = next_r.squaredNorm();
      if (std::isfinite(next_cost) && next_cost < fit.cost) {
        lowered = true;
        fit.converged =
            fit.cost - next_cost <= 1e-10 * fit.cost || step.norm() <= 1e-10 * fit.theta.norm();
        fit.theta = next;
        fit.cost = next_cost;
        r = next_r;
        lambda = std::max(lambda / 10.0, 1e-12);
      } else {
        lambda *= 10.0;
      }
    }
    if (!lowered) fit.converged = true;  // no step lowers the cost: a minimum to rounding
  }
  if (!fit.converged) {
    fit.failure =
        "Levenberg-Marquardt did not converge in " + std::to_string(max_iterations) + " iterations";
  }
  fit.jacobian = problem.jacobian(fit.theta);
  return fit;
}

}  // namespace nanoservo::identify
