#include "nanoservo/design/hinf/synthesis.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "nanoservo/design/hinf/riccati.hpp"

namespace nanoservo::design::hinf {
namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// The plant after state balancing and D12/D21 normalization, with the maps back.
struct NormalizedPlant {
  MatrixXd A, B1, B2, C1, C2, D12, D21;
  VectorXd state_scale;   // x_original = diag(state_scale) x_balanced
  MatrixXd input_scale;   // u = input_scale ũ
  MatrixXd output_scale;  // ỹ = output_scale y
};

// Osborne balancing of A by powers of two, so that the similarity is exact.
VectorXd balance_state(const MatrixXd& A) {
  const Index n = A.rows();
  VectorXd d = VectorXd::Ones(n);
  MatrixXd M = A;
  for (int sweep = 0; sweep < 60; ++sweep) {
    bool changed = false;
    for (Index i = 0; i < n; ++i) {
      const double c = M.col(i).cwiseAbs().sum() - std::abs(M(i, i));
      const double r = M.row(i).cwiseAbs().sum() - std::abs(M(i, i));
      if (c == 0.0 || r == 0.0) continue;
      const double f = std::exp2(std::round(std::log2(std::sqrt(r / c))));
      if (f == 1.0 || c * f + r / f >= 0.95 * (c + r)) continue;
      M.col(i) *= f;
      M.row(i) /= f;
      d(i) *= f;
      changed = true;
    }
    if (!changed) break;
  }
  return d;
}

MatrixXd inverse_sqrt_spd(const MatrixXd& M) {
  Eigen::SelfAdjointEigenSolver<MatrixXd> es(0.5 * (M + M.transpose()));
  return es.operatorInverseSqrt();
}

NormalizedPlant normalize(const GeneralizedPlant& plant) {
  const StateSpace& P = plant.system;
  const Index nw = plant.disturbances;
  const Index nz = plant.performances;
  const Index nu = plant.controls();
  const Index ny = plant.measurements();
  NormalizedPlant out;
  out.state_scale = balance_state(P.A);
  const VectorXd& d = out.state_scale;
  const VectorXd dinv = d.cwiseInverse();
  out.A = dinv.asDiagonal() * P.A * d.asDiagonal();
  const MatrixXd B = dinv.asDiagonal() * P.B;
  const MatrixXd C = P.C * d.asDiagonal();
  const MatrixXd D12 = P.D.topRightCorner(nz, nu);
  const MatrixXd D21 = P.D.bottomLeftCorner(ny, nw);
  out.input_scale = inverse_sqrt_spd(D12.transpose() * D12);
  out.output_scale = inverse_sqrt_spd(D21 * D21.transpose());
  out.B1 = B.leftCols(nw);
  out.B2 = B.rightCols(nu) * out.input_scale;
  out.C1 = C.topRows(nz);
  out.C2 = out.output_scale * C.bottomRows(ny);
  out.D12 = D12 * out.input_scale;
  out.D21 = out.output_scale * D21;
  return out;
}

// The stiff mixed-sensitivity plants need more than a balanced A: after the D12 normalization,
// B2 carries 1/ε and X has entries over thirty decades in the A-balanced coordinates, and the
// central-controller formula then cancels terms of 1e18. The state is therefore rescaled by the
// symplectic balancing of the X Hamiltonian at this γ, in which X is well scaled; Y and the
// controller are computed in the same coordinates.
NormalizedPlant at_gamma(const NormalizedPlant& p, double gamma) {
  const double g2 = 1.0 / (gamma * gamma);
  const Index nz = p.C1.rows();
  const MatrixXd Iz = MatrixXd::Identity(nz, nz);
  const MatrixXd Ax = p.A - p.B2 * p.D12.transpose() * p.C1;
  const MatrixXd Gx = p.B2 * p.B2.transpose() - g2 * p.B1 * p.B1.transpose();
  const MatrixXd Qx = p.C1.transpose() * (Iz - p.D12 * p.D12.transpose()) * p.C1;
  const VectorXd d = hamiltonian_balancing_scales(Ax, Gx, Qx);
  const VectorXd dinv = d.cwiseInverse();
  NormalizedPlant out = p;
  out.A = dinv.asDiagonal() * p.A * d.asDiagonal();
  out.B1 = dinv.asDiagonal() * p.B1;
  out.B2 = dinv.asDiagonal() * p.B2;
  out.C1 = p.C1 * d.asDiagonal();
  out.C2 = p.C2 * d.asDiagonal();
  out.state_scale = p.state_scale.cwiseProduct(d);
  return out;
}

GammaTest test_normalized(const NormalizedPlant& p, double gamma, double semidefinite_tolerance) {
  GammaTest t;
  const Index n = p.A.rows();
  const double g2 = 1.0 / (gamma * gamma);
  const MatrixXd Iz = MatrixXd::Identity(p.C1.rows(), p.C1.rows());
  const MatrixXd Iw = MatrixXd::Identity(p.B1.cols(), p.B1.cols());
  const MatrixXd Ax = p.A - p.B2 * p.D12.transpose() * p.C1;
  const MatrixXd Gx = p.B2 * p.B2.transpose() - g2 * p.B1 * p.B1.transpose();
  const MatrixXd Qx = p.C1.transpose() * (Iz - p.D12 * p.D12.transpose()) * p.C1;
  const RiccatiSolution xs = solve_care(Ax, Gx, Qx);
  if (!xs.ok) {
    t.reason = "X Riccati: " + xs.reason;
    return t;
  }
  const MatrixXd Ay = (p.A - p.B1 * p.D21.transpose() * p.C2).transpose();
  const MatrixXd Gy = p.C2.transpose() * p.C2 - g2 * p.C1.transpose() * p.C1;
  const MatrixXd Qy = p.B1 * (Iw - p.D21.transpose() * p.D21) * p.B1.transpose();
  const RiccatiSolution ys = solve_care(Ay, Gy, Qy);
  if (!ys.ok) {
    t.reason = "Y Riccati: " + ys.reason;
    return t;
  }
  t.X = xs.X;
  t.Y = ys.X;
  t.x_residual = xs.relative_residual;
  t.y_residual = ys.relative_residual;
  // Semidefiniteness, judged in the balanced coordinates of each Riccati solution (same inertia).
  t.x_min_eigenvalue_ratio = xs.balanced_min_eigenvalue_ratio;
  t.y_min_eigenvalue_ratio = ys.balanced_min_eigenvalue_ratio;
  if (t.x_min_eigenvalue_ratio < -semidefinite_tolerance) {
    t.reason = "X is not positive semidefinite";
    return t;
  }
  if (t.y_min_eigenvalue_ratio < -semidefinite_tolerance) {
    t.reason = "Y is not positive semidefinite";
    return t;
  }
  t.spectral_radius_xy = n == 0 ? 0.0 : (t.X * t.Y).eigenvalues().cwiseAbs().maxCoeff();
  if (!(t.spectral_radius_xy < gamma * gamma)) {
    std::ostringstream msg;
    msg << "coupling condition fails: ρ(XY) = " << t.spectral_radius_xy
        << " ≥ γ² = " << gamma * gamma;
    t.reason = msg.str();
    return t;
  }
  t.feasible = true;
  return t;
}

}  // namespace

std::string check_generalized_plant(const GeneralizedPlant& plant) {
  const StateSpace& P = plant.system;
  const Index n = P.states();
  if (P.is_discrete()) return "generalized plant must be continuous";
  if (P.A.cols() != n || P.B.rows() != n || P.C.cols() != n || P.D.rows() != P.C.rows() ||
      P.D.cols() != P.B.cols())
    return "generalized plant matrices have inconsistent dimensions";
  if (!P.A.allFinite() || !P.B.allFinite() || !P.C.allFinite() || !P.D.allFinite())
    return "generalized plant has non-finite entries";
  const Index nw = plant.disturbances;
  const Index nz = plant.performances;
  if (nw < 1 || nz < 1 || plant.controls() < 1 || plant.measurements() < 1)
    return "generalized plant needs at least one of each of w, u, z, y";
  const Index nu = plant.controls();
  const Index ny = plant.measurements();
  const double dscale = std::max(P.D.cwiseAbs().maxCoeff(), 1e-300);
  if (P.D.topLeftCorner(nz, nw).cwiseAbs().maxCoeff() > 1e-14 * dscale)
    return "D11 must be zero (the mixed-sensitivity weights W1 must be strictly proper)";
  if (P.D.bottomRightCorner(ny, nu).cwiseAbs().maxCoeff() > 1e-14 * dscale)
    return "D22 must be zero (the plant seen by K must be strictly proper)";
  const MatrixXd D12 = P.D.topRightCorner(nz, nu);
  const MatrixXd D21 = P.D.bottomLeftCorner(ny, nw);
  Eigen::JacobiSVD<MatrixXd> s12(D12);
  Eigen::JacobiSVD<MatrixXd> s21(D21);
  if (s12.singularValues().size() < nu ||
      s12.singularValues()(nu - 1) <= 1e-14 * s12.singularValues()(0) ||
      s12.singularValues()(0) == 0.0)
    return "D12 must have full column rank (regularize the control input, e.g. ε·u)";
  if (s21.singularValues().size() < ny ||
      s21.singularValues()(ny - 1) <= 1e-14 * s21.singularValues()(0) ||
      s21.singularValues()(0) == 0.0)
    return "D21 must have full row rank (every measurement needs noise or a reference)";
  return {};
}

GammaTest test_gamma(const GeneralizedPlant& plant, double gamma, double semidefinite_tolerance) {
  const std::string problem = check_generalized_plant(plant);
  if (!problem.empty()) {
    GammaTest t;
    t.reason = problem;
    return t;
  }
  return test_normalized(at_gamma(normalize(plant), gamma), gamma, semidefinite_tolerance);
}

CentralController central_controller(const GeneralizedPlant& plant, double gamma,
                                     double semidefinite_tolerance) {
  CentralController out;
  out.gamma = gamma;
  const std::string problem = check_generalized_plant(plant);
  if (!problem.empty()) {
    out.reason = problem;
    return out;
  }
  const NormalizedPlant p = at_gamma(normalize(plant), gamma);
  out.test = test_normalized(p, gamma, semidefinite_tolerance);
  if (!out.test.feasible) {
    out.reason = out.test.reason;
    return out;
  }
  const Index n = p.A.rows();
  const double g2 = 1.0 / (gamma * gamma);
  const MatrixXd& X = out.test.X;
  const MatrixXd& Y = out.test.Y;
  const MatrixXd F = -(p.B2.transpose() * X + p.D12.transpose() * p.C1);
  const MatrixXd L = -(Y * p.C2.transpose() + p.B1 * p.D21.transpose());
  const MatrixXd Zinv = MatrixXd::Identity(n, n) - g2 * Y * X;
  // The eigenvalues of I − γ⁻²YX are ≥ 1 − ρ(XY)/γ² > 0 (checked above); its condition number
  // is dominated by the state scaling, so rcond is no test of singularity here. Column-pivoted
  // QR is used for the solve and the result is checked for finiteness.
  const MatrixXd ZL = Zinv.colPivHouseholderQr().solve(L);
  if (!ZL.allFinite() || (Zinv * ZL - L).norm() > 1e-8 * std::max(L.norm(), 1e-300)) {
    out.reason = "I − γ⁻²YX is numerically singular: γ is too close to γ_opt";
    return out;
  }
  const MatrixXd Ak = p.A + g2 * p.B1 * p.B1.transpose() * X + p.B2 * F +
                      ZL * (p.C2 + g2 * p.D21 * p.B1.transpose() * X);
  // Undo the normalization: u = input_scale ũ, ỹ = output_scale y. The controller state is the
  // balanced plant-state estimate; its coordinates need no change.
  StateSpace& K = out.controller;
  K.A = Ak;
  K.B = -ZL * p.output_scale;
  K.C = p.input_scale * F;
  K.D = MatrixXd::Zero(F.rows(), p.output_scale.cols());
  K.sample_time = 0.0;
  out.ok = K.A.allFinite() && K.B.allFinite() && K.C.allFinite();
  if (!out.ok) out.reason = "controller matrices are not finite";
  return out;
}

GammaIteration iterate_gamma(const GeneralizedPlant& plant, const GammaIterationOptions& options) {
  GammaIteration out;
  const std::string problem = check_generalized_plant(plant);
  if (!problem.empty()) {
    out.reason = problem;
    return out;
  }
  const NormalizedPlant p = normalize(plant);
  auto feasible = [&](double g) {
    ++out.riccati_pairs_solved;
    return test_normalized(at_gamma(p, g), g, options.semidefinite_tolerance).feasible;
  };
  double hi = options.initial_gamma > 0.0 ? options.initial_gamma : 1.0;
  double lo = 0.0;
  if (feasible(hi)) {
    lo = hi / 10.0;
    int steps = 0;
    while (feasible(lo)) {
      hi = lo;
      lo /= 10.0;
      if (++steps > options.max_bracketing_steps) {
        out.reason = "γ-iteration: every γ down to the bracketing limit is achievable";
        return out;
      }
    }
  } else {
    lo = hi;
    hi *= 10.0;
    int steps = 0;
    std::string last;
    while (!feasible(hi)) {
      lo = hi;
      hi *= 10.0;
      if (++steps > options.max_bracketing_steps) {
        out.reason = "γ-iteration: no achievable γ found (" +
                     test_normalized(at_gamma(p, hi), hi, options.semidefinite_tolerance).reason +
                     ")";
        return out;
      }
    }
  }
  for (int k = 0; k < options.max_bisections && hi / lo - 1.0 > options.relative_tolerance; ++k) {
    const double mid = std::sqrt(hi * lo);
    if (feasible(mid))
      hi = mid;
    else
      lo = mid;
  }
  out.ok = true;
  out.gamma_feasible = hi;
  out.gamma_infeasible = lo;
  return out;
}

StateSpace close_loop(const GeneralizedPlant& plant, const StateSpace& K) {
  const StateSpace& P = plant.system;
  const Index n = P.states();
  const Index nk = K.states();
  const Index nw = plant.disturbances;
  const Index nz = plant.performances;
  const Index nu = plant.controls();
  const Index ny = plant.measurements();
  const MatrixXd B1 = P.B.leftCols(nw), B2 = P.B.rightCols(nu);
  const MatrixXd C1 = P.C.topRows(nz), C2 = P.C.bottomRows(ny);
  const MatrixXd D11 = P.D.topLeftCorner(nz, nw), D12 = P.D.topRightCorner(nz, nu);
  const MatrixXd D21 = P.D.bottomLeftCorner(ny, nw);
  StateSpace cl;
  cl.A.resize(n + nk, n + nk);
  cl.A << P.A + B2 * K.D * C2, B2 * K.C, K.B * C2, K.A;
  cl.B.resize(n + nk, nw);
  cl.B << B1 + B2 * K.D * D21, K.B * D21;
  cl.C.resize(nz, n + nk);
  cl.C << C1 + D12 * K.D * C2, D12 * K.C;
  cl.D = D11 + D12 * K.D * D21;
  return cl;
}

}  // namespace nanoservo::design::hinf
