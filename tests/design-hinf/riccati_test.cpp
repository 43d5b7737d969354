// ARE solver against known answers and residual checks (tools/design/README.md, "Acceptance
// bounds").
#include "nanoservo/design/hinf/riccati.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

namespace {

using Eigen::MatrixXd;
using nanoservo::design::hinf::care_relative_residual;
using nanoservo::design::hinf::solve_care;

double max_real_eigenvalue(const MatrixXd& M) {
  return M.eigenvalues().real().maxCoeff();
}

MatrixXd random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::normal_distribution<double> normal(0.0, 1.0);
  MatrixXd M(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i)
    for (Eigen::Index j = 0; j < cols; ++j) M(i, j) = normal(rng);
  return M;
}

TEST(Riccati, ScalarKnownAnswer) {
  // 2 a x − g x² + q = 0, stabilizing root x = (a + sqrt(a² + g q)) / g.
  const double a = 1.0, g = 1.0, q = 1.0;
  const auto sol = solve_care(MatrixXd::Constant(1, 1, a), MatrixXd::Constant(1, 1, g),
                              MatrixXd::Constant(1, 1, q));
  ASSERT_TRUE(sol.ok) << sol.reason;
  EXPECT_NEAR(sol.X(0, 0), 1.0 + std::sqrt(2.0), 1e-14);
}

TEST(Riccati, DoubleIntegratorKnownAnswer) {
  // LQR of ẍ = u with Q = I, R = 1: X = [√3 1; 1 √3].
  MatrixXd A(2, 2);
  A << 0, 1, 0, 0;
  MatrixXd B(2, 1);
  B << 0, 1;
  const auto sol = solve_care(A, B * B.transpose(), MatrixXd::Identity(2, 2));
  ASSERT_TRUE(sol.ok) << sol.reason;
  EXPECT_NEAR(sol.X(0, 0), std::sqrt(3.0), 1e-13);
  EXPECT_NEAR(sol.X(0, 1), 1.0, 1e-13);
  EXPECT_NEAR(sol.X(1, 1), std::sqrt(3.0), 1e-13);
}

TEST(Riccati, RandomStableAndUnstableSystemsHaveTinyResidual) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Index n = 2 + trial % 9;
    const MatrixXd A = random_matrix(rng, n, n);  // about half of these are unstable
    const MatrixXd B = random_matrix(rng, n, 2);
    const MatrixXd C = random_matrix(rng, 2, n);
    const MatrixXd G = B * B.transpose();
    const MatrixXd Q = C.transpose() * C + 1e-3 * MatrixXd::Identity(n, n);
    const auto sol = solve_care(A, G, Q);
    ASSERT_TRUE(sol.ok) << "trial " << trial << ": " << sol.reason;
    EXPECT_LT(sol.relative_residual, 1e-13) << "trial " << trial;
    EXPECT_LT(max_real_eigenvalue(A - G * sol.X), 0.0) << "trial " << trial;
    EXPECT_LT((sol.X - sol.X.transpose()).norm(), 1e-12 * sol.X.norm());
    // LQR solutions with Q > 0 are positive definite.
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatrixXd>(sol.X).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(Riccati, StiffSystemSpanningEightDecades) {
  // Modes from 1e-2 to 1e6 rad/s with strong coupling: the spread of the mixed-sensitivity
  // problems (W1 poles at −0.01, regularized controller poles above 1e5 rad/s).
  std::mt19937 rng(7);
  const Eigen::Index n = 8;
  MatrixXd A = MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) A(i, i) = -std::pow(10.0, -2.0 + static_cast<double>(i));
  A(1, 0) = 1e3;
  A(3, 2) = -5e4;
  A(6, 1) = 1e6;
  A(0, 7) = 1e-2;
  const MatrixXd T = random_matrix(rng, n, n) + 3.0 * MatrixXd::Identity(n, n);
  A = (T * A * T.inverse()).eval();  // hide the diagonal structure
  const MatrixXd B = random_matrix(rng, n, 1) * 1e4;
  const MatrixXd C = random_matrix(rng, 1, n) * 1e-3;
  const auto sol = solve_care(A, B * B.transpose(), C.transpose() * C);
  ASSERT_TRUE(sol.ok) << sol.reason;
  EXPECT_LT(sol.relative_residual, 1e-12);
  EXPECT_LT(max_real_eigenvalue(A - B * B.transpose() * sol.X), 0.0);
}

TEST(Riccati, IndefiniteGOfHinfType) {
  // G = B2 B2ᵀ − γ⁻² B1 B1ᵀ as in the H∞ state-feedback Riccati, γ large enough.
  std::mt19937 rng(99);
  const Eigen::Index n = 6;
  const MatrixXd A = random_matrix(rng, n, n) - 2.0 * MatrixXd::Identity(n, n);
  const MatrixXd B1 = random_matrix(rng, n, 2);
  const MatrixXd B2 = random_matrix(rng, n, 1);
  const MatrixXd C1 = random_matrix(rng, 2, n);
  const double gamma = 10.0;
  const MatrixXd G = B2 * B2.transpose() - B1 * B1.transpose() / (gamma * gamma);
  const auto sol = solve_care(A, G, C1.transpose() * C1);
  ASSERT_TRUE(sol.ok) << sol.reason;
  EXPECT_LT(care_relative_residual(A, G, C1.transpose() * C1, sol.X), 1e-13);
}

TEST(Riccati, ImaginaryAxisEigenvaluesAreReported) {
  // An undamped oscillator that is neither controllable nor observable: H has eigenvalues ±j.
  MatrixXd A(2, 2);
  A << 0, 1, -1, 0;
  const auto sol = solve_care(A, MatrixXd::Zero(2, 2), MatrixXd::Zero(2, 2));
  EXPECT_FALSE(sol.ok);
  EXPECT_NE(sol.reason.find("imaginary axis"), std::string::npos) << sol.reason;
}

TEST(Riccati, DimensionMismatchIsReported) {
  const auto sol = solve_care(MatrixXd::Zero(2, 2), MatrixXd::Zero(3, 3), MatrixXd::Zero(2, 2));
  EXPECT_FALSE(sol.ok);
  EXPECT_NE(sol.reason.find("dimension"), std::string::npos);
}

}  // namespace
