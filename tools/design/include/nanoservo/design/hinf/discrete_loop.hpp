#pragma once
// Judging a continuous stabilizer K in the loop the firmware actually runs (tools/design/README.md,
// "Computation delay"):
//
//   e = r − y,  u_lin = K_d e,  u = (A_d/Λ_d) u_lin,  plant input = z⁻¹ u,  y = G_d(plant input)
//
//   G_d    ZOH of the stage G (the nominal one, or a perturbed one for robustness checks)
//   z⁻¹    one-sample computation delay (DAC latched at the next tick)
//   A_d/Λ_d the internal-model unit: A_d = denominator of the ZOH of the NOMINAL G (z⁻¹ form),
//          Λ_d = 1 − 2cos(ω0T) z⁻¹ + z⁻² exactly on the unit circle
//   K_d    K (optionally with its modes above split_frequency residualized), Tustin prewarped
//          at prewarp_rad_s
//
// Nominally z⁻¹ G_d A_d/Λ_d = z⁻¹ B_d/Λ_d = G_A,d, the discrete augmented plant seen by K.
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::hinf {

// How the fixed discrete augmented plant G_A,d = z⁻¹B_d/Λ_d relates to the continuous
// G_A = b0/Λ that K is synthesized for. With A_d monic in z⁻¹ (the firmware's fixed
// normalization), A_d/Λ_d ≈ T·A/Λ at low frequency, so G_A,d ≈ gain_ratio · G_A · e^{−s·delay}
// with gain_ratio ≈ 0.87·T and delay ≈ 2T (one computation sample, half a sample of ZOH, and
// half a sample from the normalization of A_d/Λ_d). The synthesis models the delay by Padé and
// the discretization divides K_d by gain_ratio, so the discrete loop gain equals the designed one.
struct AugmentedPlantMatch {
  double gain_ratio = 0.0;  // G_A,d(z=1) / G_A(0)
  double delay_s = 0.0;     // −d(phase of G_A,d/G_A)/dω at low frequency
};
[[nodiscard]] AugmentedPlantMatch match_augmented_plant(const lti::TransferFunction& nominal_plant,
                                                        double omega0, double sample_time);

struct DiscretizationSettings {
  double sample_time = 1.0 / 20000.0;
  // Modes of K above this frequency are replaced by their DC gain before Tustin; 0 keeps all
  // modes (Tustin maps every stable pole, also those beyond Nyquist, inside the unit circle).
  // Residualization is NOT the default: the ε-regularized central controllers have fast and
  // slow parts of large, nearly cancelling gain (e.g. 124 V/m fast part for a 4 V/m K at ω0),
  // so dropping the fast phase ruins K in band.
  double split_frequency_rad_s = 0.0;
  double prewarp_rad_s = 0.0;  // 0: gain crossover of the continuous nominal loop
  double gain_ratio = 0.0;     // 0: from match_augmented_plant; K_d = Tustin(K) / gain_ratio
};

struct DiscreteStabilizer {
  StateSpace controller;  // K_d, shift form, sample_time set
  int continuous_order = 0;
  int residualized_modes = 0;  // fast modes replaced by their DC gain
  double split_frequency_rad_s = 0.0;
  double prewarp_rad_s = 0.0;
  double split_coupling = 0.0;  // conditioning indicator of the modal split (lti)
  double gain_ratio = 0.0;
};

[[nodiscard]] DiscreteStabilizer discretize_stabilizer(const StateSpace& k_continuous,
                                                       const lti::TransferFunction& nominal_plant,
                                                       double omega0,
                                                       const DiscretizationSettings& settings);

struct DiscreteLoopReport {
  bool stable = false;
  double max_pole_radius = 0.0;
  // Slowest closed-loop mode as a continuous-equivalent real part ln|z|/T (rad/s) and its
  // time constant −1/Re (s).
  double slowest_real_rad_s = 0.0;
  double slowest_time_constant_s = 0.0;
  double max_sensitivity = 0.0;  // ‖S‖∞ on the unit circle (sweep)
  double max_sensitivity_hz = 0.0;
  double s_at_2f = 0.0;
  double s_at_3f = 0.0;
  double bandwidth_hz = 0.0;              // first frequency where |T| drops below 1/√2
  double controller_gain_at_10khz = 0.0;  // |C(e^{jωT})|, C = K_d A_d/Λ_d, V/m
  double controller_max_gain_above_2khz = 0.0;
  // RMS of the DAC command caused by encoder quantization of q (white, q²/12), through the
  // closed-loop noise transfer −C/(1 + z⁻¹G_d C): V.
  double dac_noise_rms_v = 0.0;
  double noise_gain_h2 = 0.0;  // ‖C S‖₂ in V/m per unit white-noise RMS
};

struct LoopEvaluationOptions {
  double encoder_quantum_m = 1.2e-9;
  int sweep_points = 3000;
  bool frequency_figures = true;  // false: poles only (fast robustness grids)
};

[[nodiscard]] DiscreteLoopReport evaluate_discrete_loop(const StateSpace& k_discrete,
                                                        const lti::TransferFunction& nominal_plant,
                                                        const lti::TransferFunction& actual_plant,
                                                        double omega0,
                                                        const LoopEvaluationOptions& options = {});

// Plant b0/(s³ + a2 s² + a1 s + a0).
[[nodiscard]] lti::TransferFunction third_order_plant(double a2, double a1, double a0, double b0);

}  // namespace nanoservo::design::hinf
