#include <gtest/gtest.h>

#include <cstdio>
#include <stdexcept>

#include "nanoservo/design/lti/balanced_truncation.hpp"
#include "nanoservo/design/lti/balancing.hpp"
#include "nanoservo/design/lti/conversions.hpp"
#include "nanoservo/design/lti/discretize.hpp"
#include "nanoservo/design/lti/lyapunov.hpp"
#include "nanoservo/design/lti/modal_split.hpp"
#include "nanoservo/design/lti/norms.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"
#include "test_support.hpp"

namespace nanoservo::design::lti {
namespace {

using testing::kPi;
using testing::relative_error;

StateSpace from_descending(const std::vector<double>& num, const std::vector<double>& den) {
  return to_state_space(TransferFunction::continuous_descending(num, den));
}

// A controller-like stiff system: W1-like slow double pole, a 50 Hz lightly damped pair, a
// mid-band lead and two ε-regularization-like fast poles (2e4 and 8e4 rad/s,
// tools/design/README.md, "Synthesis").
StateSpace stiff_controller_like() {
  const double w0 = 100.0 * kPi;
  StateSpace sys = from_descending({85.0}, {1.0, 0.02, 1e-4});
  sys = parallel(sys, from_descending({50.0, 0.0}, {1.0, 2.0 * 0.05 * w0, w0 * w0}));
  sys = parallel(sys, from_descending({3e3}, {1.0, 3e3}));
  sys = parallel(sys, from_descending({0.3 * 2e4}, {1.0, 2e4}));
  sys = parallel(sys, from_descending({0.01 * 8e4}, {1.0, 8e4}));
  return sys;
}

StateSpace difference(const StateSpace& a, const StateSpace& b) {
  StateSpace minus_b = b;
  minus_b.C = -b.C;
  minus_b.D = -b.D;
  return parallel(a, minus_b);
}

TEST(BalancedTruncation, FirstOrderHankelSingularValue) {
  // 1/(s+1): P = Q = 1/2 -> σ = 1/2.
  const Eigen::VectorXd hsv = hankel_singular_values(from_descending({1.0}, {1.0, 1.0}));
  ASSERT_EQ(hsv.size(), 1);
  EXPECT_NEAR(hsv(0), 0.5, 1e-15);
}

TEST(BalancedTruncation, ErrorLiesBetweenFirstDiscardedValueAndTwiceTheTail) {
  const StateSpace sys = stiff_controller_like();
  const Eigen::VectorXd hsv = hankel_singular_values(sys);
  for (Eigen::Index order = 1; order < sys.states(); ++order) {
    const BalancedTruncation bt = balanced_truncation(sys, order);
    ASSERT_EQ(bt.reduced.states(), order);
    const StateSpace error = difference(sys, bt.reduced);
    const double actual = hinf_norm(error).value;
    std::printf("order %ld: sigma_{r+1} %.4e <= error %.4e <= bound %.4e\n",
                static_cast<long>(order), hsv(order), actual, bt.error_bound);
    EXPECT_LE(actual, bt.error_bound * (1.0 + 1e-6)) << order;
    EXPECT_GE(actual, hsv(order) * (1.0 - 1e-6)) << order;
  }
}

TEST(BalancedTruncation, ReducedSystemIsBalanced) {
  const BalancedTruncation bt = balanced_truncation(stiff_controller_like(), 4);
  const Eigen::MatrixXd P = controllability_gramian(bt.reduced);
  const Eigen::MatrixXd Q = observability_gramian(bt.reduced);
  const Eigen::MatrixXd S = bt.hankel_singular_values.head(4).asDiagonal();
  EXPECT_LT((P - S).norm() / S.norm(), 1e-8);
  EXPECT_LT((Q - S).norm() / S.norm(), 1e-8);
}

TEST(BalancedTruncation, DropsNearlyUnobservableFastModesToBound) {
  const StateSpace sys = stiff_controller_like();
  const BalancedTruncation bt = balanced_truncation_to_bound(sys, 0.05);
  EXPECT_LE(bt.error_bound, 0.05);
  EXPECT_LT(bt.reduced.states(), sys.states());
  EXPECT_LE(hinf_norm(difference(sys, bt.reduced)).value, bt.error_bound * (1.0 + 1e-6));
}

TEST(BalancedTruncation, DiscreteBoundHolds) {
  const StateSpace d = c2d_zoh(stiff_controller_like(), 5e-5);
  const BalancedTruncation bt = balanced_truncation(d, 3);
  EXPECT_LE(hinf_norm(difference(d, bt.reduced)).value, bt.error_bound * (1.0 + 1e-6));
  EXPECT_TRUE(bt.reduced.is_discrete());
}

TEST(BalancedTruncation, RejectsUnstable) {
  EXPECT_THROW((void)balanced_truncation(from_descending({1.0}, {1.0, -1.0}), 1),
               std::domain_error);
}

TEST(ModalSplit, SeparatesFastRegularizationPolesAndSumsBack) {
  const StateSpace sys = stiff_controller_like();  // hidden structure: one balanced realization
  const ModalSplit split = modal_split(sys, 1e4);
  EXPECT_EQ(split.slow.states(), 5);  // double pole at -0.01, 50 Hz pair, -3e3
  EXPECT_EQ(split.fast.states(), 2);  // -2e4, -8e4
  EXPECT_LT(split.coupling, 1e-12);
  for (const Complex& p : poles(split.slow)) EXPECT_LT(std::abs(p), 1e4);
  EXPECT_TRUE(testing::same_roots(poles(split.fast), {-2e4, -8e4}, 1e-10));
  const StateSpace sum = parallel(split.slow, split.fast);
  for (double w : log_space(1e-3, 1e6, 37)) {
    EXPECT_LT(relative_error(frequency_response(sum, w)(0, 0), frequency_response(sys, w)(0, 0)),
              1e-10)
        << w;
  }
  // The defective double pole (W1) stays intact in the slow part.
  EXPECT_LT(testing::distance_to_set(Complex(-0.01, 0.0), poles(split.slow)), 1e-9);
}

TEST(ModalSplit, ResidualizationKeepsDcGain) {
  const StateSpace sys = stiff_controller_like();
  const StateSpace reduced = residualize_fast(modal_split(sys, 1e4));
  EXPECT_EQ(reduced.states(), 5);
  EXPECT_LT(std::abs(dc_gain(reduced)(0, 0) / dc_gain(sys)(0, 0) - 1.0), 1e-12);
  // Below the fast poles the residualized system follows the full one closely:
  // error of a pole at -a replaced by its DC gain is about (ω/a) of its weight.
  const double w = 2.0 * kPi * 50.0;
  EXPECT_LT(std::abs(frequency_response(reduced, w)(0, 0) - frequency_response(sys, w)(0, 0)),
            0.3 * w / 2e4 + 0.01 * w / 8e4);
}

TEST(ModalSplit, AllSlowOrAllFast) {
  const StateSpace sys = from_descending({1.0}, {1.0, 1.0});
  EXPECT_EQ(modal_split(sys, 10.0).slow.states(), 1);
  EXPECT_EQ(modal_split(sys, 10.0).fast.states(), 0);
  EXPECT_EQ(modal_split(sys, 0.5).fast.states(), 1);
}

}  // namespace
}  // namespace nanoservo::design::lti
