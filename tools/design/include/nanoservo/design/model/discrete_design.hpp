#pragma once
// The discrete realization of Fig. 3 at fs (tools/design/README.md, "Discrete realization"), all
// blocks as z-plane zero-pole-gain models so that poles near z = 1 and on the unit circle keep
// their full precision (they are mapped from the continuous poles, never recovered from a
// z-polynomial):
//
//   G_d   = ZOH(G) = B_d/A_d                      exact at the sampling instants
//   G_m   = z^-1 G_d                              with the one-sample computation delay
//   Λ_d   = 1 − 2cos(ω0T) z^-1 + z^-2             internal model exactly at e^{±jω0T}
//   1 − F_d = Λ_d/A_d,  F_d = (A_d − Λ_d)/A_d     strictly causal
//   IMU   = (1 − F_d)^-1 = A_d/Λ_d                biproper: u = IMU (u_lin − u_d)
//   G_A,d = G_m · IMU = z^-1 B_d/Λ_d
//   θ̃1_d = ZOH(θ̃1) (37), strictly proper
//   θ1_d  = θ̃1_d Λ_d/A_d,   θ2_d = G_m (1 + θ̃1_d)  (26) in z, so Lemma 2 (13) holds exactly
//   W-P (M = I): θ1 = 0, θ2 = G_m
// Firmware runs z·θ1_d, z·θ2_d and z·G_m (proper), evaluated at the end of a step for the next.
#include <string>
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/model/antiwindup.hpp"
#include "nanoservo/design/model/continuous_design.hpp"
#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::model {

using Zpk = lti::ZeroPoleGain;

// Zero-order-hold equivalent of a strictly proper continuous SISO system: poles e^{pT} from the
// continuous eigenvalues, zeros and gain from the discretized state space.
[[nodiscard]] Zpk zoh_zpk(const StateSpace& continuous, double sample_time);
[[nodiscard]] Zpk zoh_zpk(const lti::TransferFunction& continuous, double sample_time);

// Tustin with prewarping at ω_p: s = c (z − 1)/(z + 1), c = ω_p / tan(ω_p T/2); roots map by
// (c + r)/(c − r), roots at infinity to z = −1.
[[nodiscard]] Zpk tustin_zpk(const Zpk& continuous, double sample_time, double prewarp_rad_s);

// Continuous zpk of a SISO state space (eigenvalues and structure-exploiting zeros).
[[nodiscard]] Zpk continuous_zpk(const StateSpace& system);

// Helpers on z-plane zpk models.
[[nodiscard]] lti::Complex evaluate(const Zpk& h, lti::Complex point);
[[nodiscard]] lti::Complex frequency_response(const Zpk& h, double omega_rad_s);
[[nodiscard]] Zpk multiply(const Zpk& a, const Zpk& b);
// 1/h: zeros and poles exchanged, the reciprocal gain.
[[nodiscard]] Zpk reciprocal(const Zpk& h);
[[nodiscard]] Zpk delay(double sample_time);  // z^-1
// A well-conditioned state-space realization: a cascade of first- and second-order real
// sections, one per real pole or conjugate pair.
[[nodiscard]] StateSpace cascade_state_space(const Zpk& h);
// Polynomial (in z^-1) form, for reports and for realize's inputs that want it.
[[nodiscard]] lti::TransferFunction to_transfer_function(const Zpk& h);

struct DiscreteDesign {
  double sample_time = 0.0;
  bool computation_delay = true;
  double omega0_rad_s = 0.0;
  Zpk plant;                // G_d
  Zpk plant_measured;       // G_m (= z^-1 G_d with the delay)
  Zpk lambda;               // Λ_d as a zpk "numerator" (gain 1, zeros e^{±jω0T}, no poles)
  Zpk internal_model;       // A_d/Λ_d
  Zpk augmented;            // G_A,d = G_m A_d/Λ_d (formed with the cancellation done exactly)
  Zpk theta1_tilde;         // θ̃1_d
  Zpk theta1;               // θ̃1_d Λ_d/A_d
  Zpk theta2;               // G_m (1 + θ̃1_d)
  Zpk z_theta1;             // z·θ1_d   (firmware block theta1)
  Zpk z_theta2;             // z·θ2_d   (firmware block theta2)
  Zpk z_plant_measured;     // z·G_m    (firmware block theta2_wp)
  lti::TransferFunction f;  // F_d = (A_d − Λ_d)/A_d, in z^-1
  double lemma2_max_rel_residual = 0.0;  // |θ2/(1−F+θ1) − G_m/(1−F)| / |G_m/(1−F)| on a grid
  double augmented_max_rel_residual = 0.0;  // |G_m/(1−F) − z^-1 B_d/Λ_d| / |...|
};

// The stabilizer block the firmware runs in front of IMU = A_d/Λ_d. The continuous controller
// from e to u is C = K·A/Λ (biproper); its Tustin image, prewarped at ω0, is C_d and
// K_d = C_d·Λ_d/A_d, so that the cascade IMU·K_d is exactly Tustin(K·A/Λ). Prewarping puts
// Tustin's image of ±jω0 exactly on e^{±jω0T}, which cancels against Λ_d symbolically; the
// pole Tustin gives A/Λ at z = −1 cancels K's zero at infinity (K must be strictly proper).
[[nodiscard]] Zpk discretize_stabilizer(const Zpk& k_continuous, const ContinuousDesign& design,
                                        const DiscreteDesign& discrete);

// tools/design/README.md, "Multi-mode internal model": the internal-model unit takes on the
// resonant factors Π_k N_k(z)/z² of the extra pairs, IMU = A_d·Π_k N_k/(z^{…}Λ_d), and θ1 =
// θ̃1/IMU follows it, so that Lemma 2 holds for the new unit as for A_d/Λ_d; F_d, G_A,d and
// both residuals are recomputed.
[[nodiscard]] DiscreteDesign with_internal_model_factors(const DiscreteDesign& design,
                                                         const Zpk& factors,
                                                         const std::vector<double>& omegas);

[[nodiscard]] DiscreteDesign discretize(const DesignSpec& spec, const ContinuousDesign& design,
                                        const AntiwindupDesign& antiwindup);

}  // namespace nanoservo::design::model
