// fit_plant (plant_fit.hpp).
#include "nanoservo/identify/fit/plant_fit.hpp"

#include <cmath>

#include "nanoservo/config/toml_table_reader.hpp"
#include "nanoservo/identify/fit/linearized_fit.hpp"
#include "nanoservo/identify/fit/measured_response.hpp"
#include "nanoservo/identify/fit/output_error_fit.hpp"

namespace nanoservo::identify {
namespace {

using config::format_number;

std::vector<CoefficientEstimate> estimates(const PlantFit& fit, const OutputErrorFit& lm,
                                           double dof) {
  const ModelStructure& st = fit.options.structure;
  const Eigen::MatrixXd normal = lm.jacobian.transpose() * lm.jacobian;
  const Eigen::MatrixXd covariance =
      (lm.cost / dof) *
      normal.ldlt().solve(Eigen::MatrixXd::Identity(normal.rows(), normal.cols()));
  const Eigen::VectorXd to_si = si_per_scaled(st, fit.scaling);
  std::vector<CoefficientEstimate> out;
  const auto add = [&](const std::string& name, int index, double value) {
    const double sd = std::sqrt(std::max(covariance(index, index), 0.0)) * to_si(index);
    out.push_back({name, value, 1.96 * sd});
  };
  for (int i = st.order - 1; i >= 0; --i)
    add(coefficient_name('a', static_cast<std::size_t>(i)), i,
        fit.fitted.a[static_cast<std::size_t>(i)]);
  for (int j = st.numerator_degree(); j >= 0; --j) {
    add(coefficient_name('b', static_cast<std::size_t>(j)), st.order + j,
        fit.fitted.b[static_cast<std::size_t>(j)]);
  }
  return out;
}

void check_fitted_plant(const PlantCoefficients& c) {
  for (const Complex& p : poles(c)) {
    if (!(p.real() < 0.0)) {
      throw FitRefused("the fitted plant has a pole at s = " + format_number(p.real()) + " + j" +
                       format_number(p.imag()) +
                       " rad/s, not in the left half plane: the data do not describe a stable "
                       "plant of this structure");
    }
  }
  if (!(c.b[0] > 0.0)) {
    throw FitRefused("the fitted b0 = " + format_number(c.b[0]) +
                     " is not positive (the plant's static gain must be positive, m/V)");
  }
}

void fill_points(const FrfData& data, const MeasuredResponse& m, const Eigen::VectorXcd& model,
                 PlantFit& fit) {
  double sum = 0.0;
  for (Eigen::Index k = 0; k < m.h.size(); ++k) {
    PointResidual p;
    p.frequency_hz = data.points[static_cast<std::size_t>(k)].frequency_hz;
    p.measured = m.h(k);
    p.fitted = model(k);
    const double e = std::abs(p.measured - p.fitted);
    const double s = m.sigma(k);
    p.relative = e / std::abs(p.fitted);
    p.normalized = e / s;
    p.coherence = std::norm(p.measured) / (std::norm(p.measured) + s * s);
    p.envelope = e + 2.0 * s;
    sum += p.relative * p.relative;
    fit.points.push_back(p);
  }
  fit.rms_relative_residual = std::sqrt(sum / static_cast<double>(m.h.size()));
}

}  // namespace

std::string coefficient_name(char letter, std::size_t power) {
  // Appended, not "a" + to_string(): GCC 12 warns (-Wrestrict) on the latter, wrongly.
  std::string name(1, letter);
  name.append(std::to_string(power));
  return name;
}

void check_structure(const ModelStructure& s) {
  if (s.order < 1 || s.order > 8) {
    throw FitRefused("--order " + std::to_string(s.order) + ": must be 1 to 8");
  }
  if (s.excess < 1 || s.excess > s.order) {
    throw FitRefused("--excess " + std::to_string(s.excess) + ": must be 1 to the order (" +
                     std::to_string(s.order) + ")");
  }
}

PlantFit fit_plant(const FrfData& data, const FitOptions& options) {
  check_structure(options.structure);
  const auto parameters = static_cast<std::size_t>(options.structure.parameters());
  if (data.points.size() < parameters) {
    throw FrfError(std::to_string(data.points.size()) +
                   " frequency points, fewer than the model's " + std::to_string(parameters) +
                   " parameters");
  }
  const MeasuredResponse m = measured_response(data);
  PlantFit fit;
  fit.options = options;
  fit.scaling = scaling_for(m);
  const OutputErrorProblem problem{options.structure, fit.scaling, options.sampling, &m};
  const LinearizedFit start = linearized_fit(options.structure, fit.scaling, options.sampling, m,
                                             options.sanathanan_koerner_iterations);
  fit.sanathanan_koerner_iterations = start.iterations;
  fit.levy_cost = problem.cost(start.levy);
  fit.sanathanan_koerner_cost = problem.cost(start.sanathanan_koerner);
  const OutputErrorFit lm =
      output_error_fit(problem, start.sanathanan_koerner, options.max_iterations);
  if (!lm.converged) throw FitRefused("the fit did not converge: " + lm.failure);
  fit.lm_iterations = lm.iterations;
  fit.cost = lm.cost;
  fit.levy = si_coefficients(options.structure, start.levy, fit.scaling);
  fit.sanathanan_koerner =
      si_coefficients(options.structure, start.sanathanan_koerner, fit.scaling);
  fit.fitted = si_coefficients(options.structure, lm.theta, fit.scaling);
  check_fitted_plant(fit.fitted);
  const double dof = 2.0 * static_cast<double>(m.h.size()) - static_cast<double>(parameters);
  fit.residual_variance = dof > 0.0 ? fit.cost / dof : 0.0;
  fit.coefficients = estimates(fit, lm, dof > 0.0 ? dof : 1.0);
  fill_points(
      data, m,
      sampled_response(options.structure, lm.theta, fit.scaling, options.sampling, m.omega_rad_s),
      fit);
  std::vector<double> envelope;
  for (const PointResidual& p : fit.points) envelope.push_back(p.envelope);
  fit.weight = fit_additive_weight(m.omega_rad_s, envelope, options.alpha_s);
  return fit;
}

}  // namespace nanoservo::identify
