// The mixed-sensitivity problem (10) with the paper's weights (35)–(36): its optimum, the
// printed K of section IV, and the remedies of tools/design/README.md, "Synthesis".
#include "nanoservo/design/hinf/mixed_sensitivity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "nanoservo/design/lti/conversions.hpp"
#include "nanoservo/design/lti/state_space_ops.hpp"

namespace {

using namespace nanoservo::design;
using namespace nanoservo::design::hinf;

constexpr double kB0 = 5.13e5;

MixedSensitivitySpec paper_spec(double reference_hz) {
  MixedSensitivitySpec s;
  s.plant_gain = kB0;
  s.reference_omega = 2.0 * std::numbers::pi * reference_hz;
  s.w1 = lti::TransferFunction::continuous_descending({85.0}, {1.0, 0.02, 1e-4});  // (35)
  const double k2 = 4.49e-5;                                                       // (36)
  s.w2 = lti::TransferFunction::continuous_descending({k2, k2 * 251.67, k2 * 98908.69},
                                                      {1.0, 722.57, 5.22e7});
  return s;
}

// Largest real part of the nominal loop K·G_A with the undamped G_A and no delay.
double slowest_closed_loop_real_part(const MixedSensitivitySpec& s, const StateSpace& K) {
  const StateSpace ga = lti::to_state_space(augmented_plant(s.plant_gain, s.reference_omega, 0.0));
  const StateSpace cl =
      lti::feedback(lti::series(K, ga), lti::gain_system(Eigen::MatrixXd::Identity(1, 1)));
  double worst = -1e300;
  for (const auto& p : lti::poles(cl)) worst = std::max(worst, p.real());
  return worst;
}

TEST(MixedSensitivity, GammaOptOfThePaperWeights) {
  // γ_opt ≈ 1.65e-5 with ε = 1e-11 and 1.68e-5 with ε = 1e-9 (ζ = 1e-4; tools/design/README.md,
  // "Printed K"). The bisection tolerance is 1e-4; the values are stated to 3 digits, hence 1%.
  MixedSensitivitySpec s = paper_spec(50.0);
  s.control_regularization = 1e-9;
  const auto d9 = synthesize_stabilizer(s);
  ASSERT_TRUE(d9.ok) << d9.reason;
  EXPECT_NEAR(d9.gamma_opt / 1.68e-5, 1.0, 0.01);
  s.control_regularization = 1e-11;
  const auto d11 = synthesize_stabilizer(s);
  ASSERT_TRUE(d11.ok) << d11.reason;
  EXPECT_NEAR(d11.gamma_opt / 1.65e-5, 1.0, 0.01);
  // The sweep of the synthesized closed loop lies between the proven lower bound and γ.
  EXPECT_LE(d9.achieved_norm_sweep, d9.gamma * (1 + 1e-9));
  EXPECT_GE(d9.achieved_norm_sweep, d9.gamma_opt_lower * (1 - 1e-3));
}

TEST(MixedSensitivity, PrintedKIsTheCentralControllerAtItsStatedGamma) {
  // At γ = 3.28e-5 with ε = 3.8e-9 the central controller reproduces the printed K
  // (tools/design/README.md, "Printed K").
  // The printed coefficients carry 3 significant figures (±0.5%), ε is known to 2: 1%.
  MixedSensitivitySpec s = paper_spec(50.0);
  s.control_regularization = 3.8e-9;
  s.fixed_gamma = 3.28e-5;
  const auto d = synthesize_stabilizer(s);
  ASSERT_TRUE(d.ok) << d.reason;
  const auto tf = lti::to_transfer_function(d.controller_continuous).normalized();
  const std::vector<double> printed_num{2.47e7, 5.04e10, 1.31e15, 1.70e18, 1.29e20, 1.68e23};
  const std::vector<double> printed_den{1.0, 1.19e5, 7.15e9, 5.07e13, 2.45e17, 4.90e15, 2.45e13};
  const auto num = tf.numerator().descending();
  const auto den = tf.denominator().descending();
  ASSERT_EQ(num.size(), printed_num.size());
  ASSERT_EQ(den.size(), printed_den.size());
  for (std::size_t k = 0; k < num.size(); ++k)
    EXPECT_NEAR(num[k] / printed_num[k], 1.0, 0.01) << "numerator s^" << num.size() - 1 - k;
  for (std::size_t k = 0; k < den.size(); ++k)
    EXPECT_NEAR(den[k] / printed_den[k], 1.0, 0.01) << "denominator s^" << den.size() - 1 - k;
}

TEST(MixedSensitivity, PlainDesignCancelsTheInternalModelPoles) {
  // Without the input-disturbance channel the filter Riccati is trivial and K cancels the
  // ζ-damped G_A poles: a closed-loop mode sits at −ζω0 (tools/design/README.md, "Synthesis").
  MixedSensitivitySpec s = paper_spec(50.0);
  const auto d = synthesize_stabilizer(s);
  ASSERT_TRUE(d.ok) << d.reason;
  const double zeta_omega = s.synthesis_damping * s.reference_omega;
  EXPECT_NEAR(slowest_closed_loop_real_part(s, d.controller_continuous), -zeta_omega,
              0.05 * zeta_omega);
}

TEST(MixedSensitivity, InputDisturbanceChannelDampsTheSlowPair) {
  // tools/design/README.md, "Synthesis": ρ = 0.1 gives a slowest mode near −79 rad/s at 50 Hz and
  // −159 rad/s at 5 Hz.
  for (const double hz : {50.0, 5.0}) {
    MixedSensitivitySpec s = paper_spec(hz);
    s.input_disturbance_weight = 0.1;
    const auto d = synthesize_stabilizer(s);
    ASSERT_TRUE(d.ok) << d.reason;
    const double expected = hz == 50.0 ? -79.0 : -159.0;
    EXPECT_NEAR(slowest_closed_loop_real_part(s, d.controller_continuous), expected, 5.0) << hz;
    EXPECT_LT(d.gamma_opt, 1.85e-5);  // what the channel costs: 1.68e-5 → ≈1.73e-5
  }
}

TEST(MixedSensitivity, PadeApproximantIsAllPassWithTheRightPhase) {
  const double tau = 1.5 / 20000.0;
  for (const int order : {1, 2, 3}) {
    const auto p = pade_delay(tau, order);
    for (const double w : {100.0, 1000.0, 5000.0}) {
      const auto h = p.frequency_response(w);
      EXPECT_NEAR(std::abs(h), 1.0, 1e-12);
      // Phase error of an order-N Padé approximant grows like (ωτ)^(2N+1).
      EXPECT_NEAR(std::arg(h), -w * tau, std::pow(w * tau, 2 * order + 1));
    }
  }
}

TEST(MixedSensitivity, BadSpecsAreRefusedWithAReason) {
  MixedSensitivitySpec s = paper_spec(50.0);
  s.w1 = lti::TransferFunction::continuous_descending({1.0, 0.0}, {1.0, 1.0});  // biproper
  auto d = synthesize_stabilizer(s);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("W1"), std::string::npos) << d.reason;
  s = paper_spec(50.0);
  s.w2 = lti::TransferFunction::continuous_descending({1.0}, {1.0, 0.0});  // pole at 0
  d = synthesize_stabilizer(s);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("W2"), std::string::npos) << d.reason;
  s = paper_spec(50.0);
  s.control_regularization = 0.0;  // D12 = 0 without W3
  d = synthesize_stabilizer(s);
  EXPECT_FALSE(d.ok);
  EXPECT_NE(d.reason.find("D12"), std::string::npos) << d.reason;
}

}  // namespace
