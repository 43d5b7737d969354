#pragma once
// From the discrete blocks of Fig. 3 (SI units) to the verified ControllerF32/ControllerQ31
// tables the firmware executes (README.md). The steps, each documented in its header:
//   1. pairing and ordering into sections          section_plan.hpp
//   2. node scaling for Q31 (and the same normalized node levels in float32)   below
//   3. structure per section and format, quantization by numeric/quantize.hpp  structure.hpp
//   4. re-verification with the dequantized coefficients; refusal with reasons  below
//
// UNITS. Blocks arrive in SI (m, V). Firmware float32 signals are µm and V; Q31 signals are
// fractions of the ControllerScaling full scales (TrackingController, coefficients.hpp).
//
// SCALING RULE (Q31). Every section output is a Q31 node with its own power-of-two full scale
// (the section gains absorb the ratios; float32 uses the same normalized node levels, so its
// nodes are O(1) too). The full scale of every internal node holds a BOUND, never only an
// observed peak:
//   (a) L1: where every pole upstream of the node (inside its block) is at least
//       kL1PoleMargin inside the unit circle, the L1 (peak-to-peak) norm from the block input
//       to the node times the input's bound. For the internal model the input u_lin − u_d is
//       saturated at the voltage full scale, so the bound holds for every input the firmware
//       can produce. For the θ blocks the input is ũ, bounded by the stated
//       saturation_excess_bound_v (θ1's output u_d could not even hold θ1 times the voltage
//       full scale). For K, e is clipped at the error full scale,
//       but K's high-frequency gain times that already exceeds u_lin's full scale, so K uses
//       the stated error bound error_bound_um (or the simulated error peak, if larger), and at
//       least node_margin times the closed-loop bound (b). Full scale = 2^ceil(log2 bound).
//   (b) CLOSED LOOP, for the nodes of K and of the internal model behind near-DC or
//       unit-circle poles (no finite open-loop L1): in the robust and W-P modes with the
//       nominal plant, Lemma 2 makes e = S (r − n) and u_lin = K e whether or not the actuator
//       saturates, so every such node is T_r r + T_n n with T the stable linear closed loop
//       (realized K and internal model, ZOH plant, computation delay). Its bound is the peak of
//       T_r r for the stated reference (double-precision runs of the whole loop: a
//       raised-cosine start and the firmware's linear start over min_linear_ramp_s, robust and
//       W-P, with saturation) plus ||T_n||_1 · n_max, n_max = one encoder count +
//       measurement_sigmas · the sensor noise RMS (any measurement perturbation of that size,
//       of any spectrum). Full scale = 2^ceil(log2(node_margin · bound)).
// The block outputs are the controller's signals, whose full scales (ControllerScaling) are the
// smallest powers of two that hold signal_margin times the simulated peaks, σ1 and σ2 (never
// below the defaults of coefficients.hpp for position and error).
// GAINS: a section whose normalized coefficients do not fit the Q31 formats (|value| < 4 for δ
// coefficients, < 256 for biquads), or whose biquad postShift costs its poles the root
// tolerance, makes its OUTPUT node coarser by powers of two (walking from the input to the
// output). Coarsening a node never overflows it; a node is never made finer than its bound.
// If the last section (whose output is the block's signal) still does not fit, the block
// cannot be scaled and realize throws. Verification then runs the firmware's own
// TrackingController<Q31> on the loop (both starts, with the encoder's quantization and noise)
// and requires zero saturation counts; design.json reports every node's bound, its kind and
// the headroom full_scale / bound.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/realize/section_plan.hpp"
#include "nanoservo/design/realize/structure.hpp"
#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::realize {

inline constexpr double kL1PoleMargin = 1e-4;  // upstream poles with |p| <= 1 − this: L1 bound

// The discrete blocks as `model` computes them, SI units, z-plane zero-pole-gain form (pass
// poles mapped from continuous time, never recovered from a z-polynomial: lti/polynomial.hpp).
//   k               e [m]             -> u_lin [V]
//   internal_model  u_lin − u_d [V]   -> u [V]        A_d/Λ_d = (1 − F)^-1, causal
//   theta1          ũ [V]             -> u_d [V]      θ1, strictly proper
//   theta2          ũ [V]             -> y_d [m]      θ2, strictly proper, = G(1 + θ̃1) with G
//                                                     the plant as the loop sees it (incl. delay)
//   theta2_wp       ũ [V]             -> y_d [m]      G_m (W-P, M = I), strictly proper
// The firmware stores z·θ for the three θ blocks (coefficients.hpp); realize() does the shift.
struct BlockModels {
  lti::ZeroPoleGain k;
  lti::ZeroPoleGain internal_model;
  lti::ZeroPoleGain theta1;
  lti::ZeroPoleGain theta2;
  lti::ZeroPoleGain theta2_wp;
};

struct RealizationInput {
  BlockModels blocks;
  StateSpace plant;  // discrete ZOH model u_m [V] -> y [m], no computation delay
  int computation_delay_samples = 1;
  double sample_rate_hz = static_cast<double>(kControlRateHz);
  double sigma1_v = 0.0;
  double sigma2_v = 10.0;
  double internal_model_frequency_hz = 50.0;
  // The multiples of internal_model_frequency_hz the internal model holds ([reference]
  // harmonics), ascending; {1} is the single model.
  std::vector<int> internal_model_harmonics{1};
  double reference_frequency_hz = 50.0;
  double reference_amplitude_m = 50e-6;
  double reference_offset_m = 50e-6;
  std::string design_name;        // symbol-safe name, e.g. "paper_50hz"
  std::string source_name;        // the design file's name (no directory)
  std::uint64_t source_hash = 0;  // FNV-1a 64 of the design file's bytes
  // The position sensor (scaling rule (b) and the verification runs). Defaults: the paper's
  // 1.2 nm linear encoder with 0.3 nm RMS noise (tools/design/README.md, "Encoder").
  double sensor_resolution_m = 1.2e-9;
  double sensor_noise_rms_m = 0.3e-9;
  // The adaptive mode's gain law, copied into both controllers ([adaptive] of the design file).
  AdaptiveModelParameters adaptive{};
};

struct RealizationOptions {
  StructureTolerance tolerance;
  double node_margin = 2.0;     // headroom of every closed-loop (b) Q31 node over its bound
  double signal_margin = 1.25;  // headroom of the controller's signals over their peaks
  double im_target_hz_f32 = 1e-3;
  double im_target_hz_q31 = 1e-4;
  double lemma2_band_fraction = 0.01;  // grid excludes |f − f0| < this · f0 (see lemma2 fields)
  // Shortest linear start ramp of the reference the scaling holds for (the firmware's
  // ReferenceConfig::ramp_samples default, 2000 samples at 20 kHz).
  double min_linear_ramp_s = 0.1;
  double measurement_sigmas = 6.0;  // n_max = one encoder count + this · noise RMS
  // The largest tracking error |e| the loop is stated to run with: the largest tracking bound
  // (table2-saturation, e_m <= 1.6 µm; tools/design/README.md, "Acceptance bounds") with 25 %
  // margin. K's nodes ahead of its near-DC poles hold their L1 norm times this (or times the
  // simulated error peak, if larger); a larger error saturates a Q31 node, which the firmware
  // counts and the supervisor latches.
  double error_bound_um = 2.0;
  // The largest actuator excess |ũ| = |u − u_m| the θ filters are scaled for (10 % of the
  // paper's 0-10 V range; table2-saturation's bound is sat[u]_m <= 0.08 V). θ's nodes hold
  // their L1 norm times this (or times the simulated peak of ũ, if larger).
  double saturation_excess_bound_v = 1.0;
  // When a block's gains do not fit with these bounds, the bound is halved down to this floor
  // (or to signal_margin times the simulated peak, if larger) and the bound used is reported
  // (BlockReport::input_bound); below it realize throws.
  double min_error_bound_um = 0.25;
  double min_saturation_excess_bound_v = 0.125;
};

struct SectionReport {
  SectionPlan plan;                  // roots and the physical (firmware-unit) gain
  int gain_log2 = 0;                 // > 0: a pure-gain section of 2^gain_log2 (not produced now)
  double node_full_scale = 1.0;      // of this section's output node, in the block's plan units
  double node_l1_bound = 0.0;        // (a), 0 when not applicable
  double node_peak = 0.0;            // largest |node| over the double-precision reference runs
  double node_measurement_l1 = 0.0;  // (b) ||T_n||_1 from the measurement (µm) to the node
  double node_bound = 0.0;           // the bound the full scale holds: (a), or (b) peak + L1 n_max
  bool l1_applicable = false;        // (a) applies; else (b) (K and internal model)
  bool block_output = false;         // the node is the block's signal (ControllerScaling)
  SectionChoice f32;
  SectionChoice q31;
  double noise_gain_f32 = 0.0;  // H2 from an injection at this output to the block output
  double noise_gain_q31 = 0.0;  // (open loop; +inf behind the internal model)
};

struct BlockReport {
  std::string name;
  std::string input_signal;
  std::string output_signal;
  double input_full_scale = 1.0;  // firmware units (µm or V)
  double input_bound = 0.0;  // the input bound rule (a) holds (error, ũ; u_lin − u_d: its FS)
  double output_full_scale = 1.0;
  CleanZpk model;  // firmware units, in the stored form (z·θ for θ blocks)
  std::vector<SectionReport> sections;
  double realized_max_rel_error_f32 = 0.0;  // |H_realized/H − 1| on the grid (excluding f0 band)
  double realized_max_rel_error_q31 = 0.0;
};

struct FormatVerification {
  bool stable = false;  // linear closed loop, realized K and IM, ZOH plant, delay
  double closed_loop_max_radius = 0.0;
  double slowest_time_constant_s = 0.0;
  double max_section_pole_radius = 0.0;  // over every realized section of every block
  double internal_model_hz = 0.0;        // the fundamental's realized frequency
  double internal_model_error_hz = 0.0;
  // Every harmonic held, in the order of RealizationInput::internal_model_harmonics.
  std::vector<double> harmonic_hz;
  std::vector<double> harmonic_error_hz;
  double lemma2_max_rel_residual = 0.0;       // grid excluding the f0 band
  double lemma2_max_rel_residual_full = 0.0;  // grid including it
  double noise_u_rms_v_per_lsb = 0.0;         // closed loop: RMS of u in volts from the roundoff at
                                       // every K and internal-model section output, uniform over
                                       // one step (Q31: the LSB; f32: 2^-24 of the node's peak)
  std::uint32_t saturations = 0;  // TrackingController counts, robust + W-P runs
  std::uint32_t error_clips = 0;
  bool nonfinite = false;
  double max_tracking_error_um = 0.0;  // |r − y| over the last reference period, robust run
  double max_u_deviation_v = 0.0;      // |u − u_double| over the robust run
  std::vector<std::string> failures;
};

struct ControllerRealization {
  ControllerF32 f32;
  ControllerQ31 q31;
  std::array<BlockReport, 5> blocks;  // k, internal_model, theta1, theta2, theta2_wp
  FormatVerification verify_f32;
  FormatVerification verify_q31;
  double double_max_tracking_error_um = 0.0;  // last period, robust mode, unquantized
  double designed_lemma2_max_rel_residual = 0.0;
  double designed_closed_loop_max_radius = 0.0;  // unquantized K and IM, plant, delay
  bool accepted = false;
  std::vector<std::string> refusals;  // why not accepted (empty when accepted)
  RealizationInput input;
};

// Throws std::invalid_argument for malformed input (names the block), for a loop that diverges
// already in double precision, and for a block whose gain cannot be held in Q31. A design that
// fails after quantization is returned with accepted = false and the reasons in `refusals`.
ControllerRealization realize_controller(const RealizationInput& input,
                                         const RealizationOptions& options = {});

}  // namespace nanoservo::design::realize
