// The sampled plant model (plant_model.hpp).
#include "nanoservo/identify/fit/plant_model.hpp"

#include <cmath>

#include "nanoservo/design/lti/discretize.hpp"
#include "nanoservo/design/lti/polynomial.hpp"

namespace nanoservo::identify {
namespace {

Complex horner(const std::vector<double>& ascending, Complex s) {
  Complex v = 0.0;
  for (auto c = ascending.rbegin(); c != ascending.rend(); ++c) v = v * s + *c;
  return v;
}

// Controllable canonical form of B̃/Ã in the scaled time t' = ω0 t.
design::StateSpace scaled_state_space(const ModelStructure& s, const Eigen::VectorXd& theta) {
  const int n = s.order;
  design::StateSpace sys;
  sys.A = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n; ++i) sys.A(i, i + 1) = 1.0;
  for (int i = 0; i < n; ++i) sys.A(n - 1, i) = -theta(i);
  sys.B = Eigen::MatrixXd::Zero(n, 1);
  sys.B(n - 1, 0) = 1.0;
  sys.C = Eigen::MatrixXd::Zero(1, n);
  for (int j = 0; j <= s.numerator_degree(); ++j) sys.C(0, j) = theta(n + j);
  sys.D = Eigen::MatrixXd::Zero(1, 1);
  return sys;
}

}  // namespace

Complex PlantCoefficients::denominator(Complex s) const {
  return horner(a, s) + std::pow(s, static_cast<int>(a.size()));
}

Complex PlantCoefficients::numerator(Complex s) const {
  return horner(b, s);
}

Eigen::VectorXd scaled_parameters(const PlantCoefficients& c, const ModelScaling& scaling) {
  const int n = static_cast<int>(c.a.size());
  Eigen::VectorXd theta(n + static_cast<int>(c.b.size()));
  for (int i = 0; i < n; ++i) theta(i) = c.a[i] * std::pow(scaling.omega0, i - n);
  for (std::size_t j = 0; j < c.b.size(); ++j) {
    theta(n + static_cast<int>(j)) =
        c.b[j] * std::pow(scaling.omega0, static_cast<int>(j) - n) / scaling.gain0;
  }
  return theta;
}

Eigen::VectorXd si_per_scaled(const ModelStructure& s, const ModelScaling& scaling) {
  const int n = s.order;
  Eigen::VectorXd f(s.parameters());
  for (int i = 0; i < n; ++i) f(i) = std::pow(scaling.omega0, n - i);
  for (int j = 0; j <= s.numerator_degree(); ++j) {
    f(n + j) = std::pow(scaling.omega0, n - j) * scaling.gain0;
  }
  return f;
}

PlantCoefficients si_coefficients(const ModelStructure& s, const Eigen::VectorXd& theta,
                                  const ModelScaling& scaling) {
  const Eigen::VectorXd f = si_per_scaled(s, scaling);
  PlantCoefficients c;
  for (int i = 0; i < s.order; ++i) c.a.push_back(theta(i) * f(i));
  for (int j = 0; j <= s.numerator_degree(); ++j)
    c.b.push_back(theta(s.order + j) * f(s.order + j));
  return c;
}

Eigen::VectorXcd sampled_response(const ModelStructure& s, const Eigen::VectorXd& theta,
                                  const ModelScaling& scaling, const SamplingModel& sampling,
                                  const std::vector<double>& omega_rad_s) {
  const design::StateSpace d =
      design::lti::c2d_zoh(scaled_state_space(s, theta), scaling.omega0 * sampling.sample_time_s);
  const Eigen::Index n = s.order;
  Eigen::VectorXcd h(static_cast<Eigen::Index>(omega_rad_s.size()));
  const Eigen::MatrixXcd phi = d.A.cast<Complex>();
  const Eigen::VectorXcd gamma = d.B.col(0).cast<Complex>();
  const Eigen::RowVectorXcd c = d.C.row(0).cast<Complex>();
  for (std::size_t k = 0; k < omega_rad_s.size(); ++k) {
    const double wt = omega_rad_s[k] * sampling.sample_time_s;
    const Complex z = std::polar(1.0, wt);
    const Eigen::MatrixXcd m = z * Eigen::MatrixXcd::Identity(n, n) - phi;
    const Complex g = c * m.partialPivLu().solve(gamma);
    h(static_cast<Eigen::Index>(k)) =
        scaling.gain0 * g * std::polar(1.0, -wt * sampling.delay_samples);
  }
  return h;
}

Eigen::VectorXcd sampled_response(const PlantCoefficients& c, const SamplingModel& sampling,
                                  const std::vector<double>& omega_rad_s) {
  ModelStructure s;
  s.order = static_cast<int>(c.a.size());
  s.excess = s.order - (static_cast<int>(c.b.size()) - 1);
  ModelScaling scaling;
  scaling.omega0 = 1.0 / sampling.sample_time_s;
  return sampled_response(s, scaled_parameters(c, scaling), scaling, sampling, omega_rad_s);
}

Complex sampling_factor(const SamplingModel& sampling, double omega_rad_s) {
  const double half = 0.5 * omega_rad_s * sampling.sample_time_s;
  const double sinc = half > 0.0 ? std::sin(half) / half : 1.0;
  return sinc *
         std::polar(1.0, -half - omega_rad_s * sampling.sample_time_s * sampling.delay_samples);
}

std::vector<Complex> poles(const PlantCoefficients& c) {
  std::vector<double> ascending = c.a;
  ascending.push_back(1.0);
  const auto roots = design::lti::Polynomial(ascending).roots();
  return {roots.begin(), roots.end()};
}

}  // namespace nanoservo::identify
