// Levy and Sanathanan–Koerner (linearized_fit.hpp).
#include "nanoservo/identify/fit/linearized_fit.hpp"

#include <cmath>

namespace nanoservo::identify {
namespace {

struct ContinuousEstimate {
  Eigen::VectorXcd s;     // jω/ω0
  Eigen::VectorXcd g;     // Ĝ/g0
  Eigen::VectorXd sigma;  // its standard error, scaled alike
};

ContinuousEstimate continuous_estimate(const ModelScaling& scaling, const SamplingModel& sampling,
                                       const MeasuredResponse& m) {
  const Eigen::Index n = m.h.size();
  ContinuousEstimate e{Eigen::VectorXcd(n), Eigen::VectorXcd(n), Eigen::VectorXd(n)};
  for (Eigen::Index k = 0; k < n; ++k) {
    const double w = m.omega_rad_s[static_cast<std::size_t>(k)];
    const Complex f = sampling_factor(sampling, w) * scaling.gain0;
    e.s(k) = Complex(0.0, w / scaling.omega0);
    e.g(k) = m.h(k) / f;
    e.sigma(k) = m.sigma(k) / std::abs(f);
  }
  return e;
}

Complex scaled_denominator(const ModelStructure& st, const Eigen::VectorXd& theta, Complex s) {
  Complex v = 1.0;
  for (int i = st.order - 1; i >= 0; --i) v = v * s + theta(i);
  return v;
}

// One weighted linear least-squares solve: rows Re and Im of
//   Σ ã_i s^i Ĝ − Σ b̃_j s^j = −s^n Ĝ, each point weighted by weight(k).
Eigen::VectorXd solve_equation_error(const ModelStructure& st, const ContinuousEstimate& e,
                                     const Eigen::VectorXd& weight) {
  const Eigen::Index points = e.g.size();
  const int p = st.parameters();
  Eigen::MatrixXcd rows(points, p);
  Eigen::VectorXcd rhs(points);
  for (Eigen::Index k = 0; k < points; ++k) {
    Complex power = 1.0;
    for (int i = 0; i < st.order; ++i, power *= e.s(k)) rows(k, i) = power * e.g(k);
    rhs(k) = -power * e.g(k);
    power = 1.0;
    for (int j = 0; j <= st.numerator_degree(); ++j, power *= e.s(k))
      rows(k, st.order + j) = -power;
    rows.row(k) *= weight(k);
    rhs(k) *= weight(k);
  }
  Eigen::MatrixXd real_rows(2 * points, p);
  real_rows << rows.real(), rows.imag();
  Eigen::VectorXd real_rhs(2 * points);
  real_rhs << rhs.real(), rhs.imag();
  // Columns of s^i span several decades: equilibrate them before the QR.
  const Eigen::VectorXd norms = real_rows.colwise().norm().transpose();
  const Eigen::VectorXd x =
      (real_rows * norms.cwiseInverse().asDiagonal()).colPivHouseholderQr().solve(real_rhs);
  return x.cwiseQuotient(norms);
}

}  // namespace

LinearizedFit linearized_fit(const ModelStructure& st, const ModelScaling& scaling,
                             const SamplingModel& sampling, const MeasuredResponse& m,
                             int max_iterations) {
  const ContinuousEstimate e = continuous_estimate(scaling, sampling, m);
  LinearizedFit fit;
  const Eigen::VectorXd inverse_sigma = e.sigma.cwiseInverse();
  fit.levy = solve_equation_error(st, e, inverse_sigma);
  fit.sanathanan_koerner = fit.levy;
  for (int it = 0; it < max_iterations; ++it) {
    Eigen::VectorXd weight(e.g.size());
    for (Eigen::Index k = 0; k < e.g.size(); ++k) {
      weight(k) =
          inverse_sigma(k) / std::abs(scaled_denominator(st, fit.sanathanan_koerner, e.s(k)));
    }
    const Eigen::VectorXd next = solve_equation_error(st, e, weight);
    const double change = (next - fit.sanathanan_koerner).norm() / next.norm();
    fit.sanathanan_koerner = next;
    fit.iterations = it + 1;
    if (!std::isfinite(change) || change < 1e-12) break;
  }
  return fit;
}

}  // namespace nanoservo::identify
