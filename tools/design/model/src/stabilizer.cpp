#include "nanoservo/design/model/stabilizer.hpp"

#include <cmath>

#include <complex>
#include <stdexcept>

#include <Eigen/Dense>

#include "nanoservo/design/hinf/stage_designs.hpp"
#include "nanoservo/design/model/harmonic_modes.hpp"
#include "nanoservo/design/model/loop_analysis.hpp"

namespace nanoservo::design::model {

using lti::Complex;
using lti::Polynomial;
using lti::TransferFunction;

namespace {

TransferFunction weight_tf(const RationalWeight& w) {
  return w.gain * TransferFunction::continuous_descending(w.numerator, w.denominator);
}

StabilizerResult paper_shape(const DesignSpec& spec, const ContinuousDesign& design,
                             const DiscreteDesign& discrete, const std::string& reason) {
  StabilizerResult r;
  r.method = "paper-shape-fallback";
  r.fallback = true;
  r.fallback_reason = reason;
  const TransferFunction k =
      paper_shape_stabilizer(printed_stabilizer(), spec.stabilizer.paper_shape_zero_real_rad_s);
  r.continuous = lti::to_zero_pole_gain(k);
  r.continuous_order = k.denominator().degree();
  r.discrete = discretize_stabilizer(r.continuous, design, discrete);
  r.w2_used = "none (not synthesized)";
  return r;
}

// W1 = 85/(s + 0.01)² puts an exact double pole at −0.01 rad/s into the central K; the
// eigenvalue solver returns it split into a pair −0.01 ± j1.9e-5 (the O(√ε) splitting of a
// repeated root). Left complex, that pair maps to z = 1 − 5e-7 ± j1e-9, which realize must treat
// as one complex section that neither a Q31 biquad nor a δ2 section can hold; as the double real
// root it is, realize splits it into two first-order δ sections (tools/design/README.md, "Word
// length"). A pair is taken as a split repeated root only when its damping ratio exceeds 1 − 5e-5
// (|Im| ≤ 1e-2 |Re|).
int snap_split_double_roots(std::vector<Complex>& roots) {
  int snapped = 0;
  for (Complex& r : roots) {
    if (r.imag() != 0.0 && r.real() < 0.0 && std::abs(r.imag()) <= 1e-2 * std::abs(r.real())) {
      r = Complex(r.real(), 0.0);
      ++snapped;
    }
  }
  return snapped / 2;
}

// The zpk and hinf's state-space K_d must be the same system; a mismatch would mean the
// realization ships something other than what the discrete-loop figures were computed for.
void check_same_response(const Zpk& kd, const StateSpace& reference) {
  const double t = reference.sample_time;
  // Up to 0.4 fs: K_d has zeros at z = −1 (K strictly proper), where both responses vanish.
  for (double fraction : {5e-5, 5e-4, 2.5e-3, 7.5e-3, 0.025, 0.1, 0.25, 0.4}) {
    const double hz = fraction / t;
    const Complex z = std::polar(1.0, 2.0 * M_PI * fraction);
    const Complex a = evaluate(kd, z);
    const Eigen::MatrixXcd resolvent =
        (z * Eigen::MatrixXcd::Identity(reference.A.rows(), reference.A.cols()) -
         reference.A.cast<Complex>())
            .partialPivLu()
            .solve(reference.B.cast<Complex>());
    const Complex b = (reference.C.cast<Complex>() * resolvent)(0, 0) + reference.D(0, 0);
    if (!(std::abs(a - b) <= 1e-6 * std::abs(b))) {
      throw std::runtime_error("K_d zpk and hinf's state-space K_d differ at " +
                               std::to_string(hz) + " Hz");
    }
  }
}

// hinf's K_d = Tustin(K, prewarped at the crossover) / gain_ratio runs in front of the fixed
// IMU A_d/Λ_d. Its zpk is built from the continuous roots ((c + r)/(c − r)), so the near-1
// poles keep their distance to 1; it is checked against hinf's state-space K_d.
Zpk discrete_zpk(const Zpk& continuous, const hinf::DiscreteStabilizer& discrete, double t) {
  Zpk kd = tustin_zpk(continuous, t, discrete.prewarp_rad_s);
  kd.gain /= discrete.gain_ratio;
  check_same_response(kd, discrete.controller);
  return kd;
}

}  // namespace

// tools/design/README.md, "Multi-mode internal model": the H∞ K of the single model (the same
// file with harmonics = [1]), and the resonant factors Π_k N_k(z)/z² that the multi-mode IMU
// takes on, so that the controller K·IMU is C_single·Π_k R_k.
StabilizerResult multi_mode_stabilizer(const DesignSpec& spec, const DiscreteDesign& discrete) {
  DesignSpec single = spec;
  single.reference.harmonics = {1};
  StabilizerResult r = design_stabilizer(single, make_continuous_design(single), discrete);
  if (r.fallback) return r;  // refused by the pipeline with the synthesis's reason
  const ResonantFactors f =
      resonant_factors(spec.reference, loop_transfer(r.discrete, discrete, discrete.plant),
                       kResonantMaxTimeConstantS);
  if (!f.problem.empty()) {
    r.fallback = true;  // no stabilizer: the pipeline refuses the file with this reason
    r.fallback_reason = f.problem;
    return r;
  }
  r.resonant_harmonics = f.harmonics;
  r.resonant_decay_rad_s = f.decay_rad_s;
  r.internal_model_factors = f.factors;
  r.method = "hinf-mixed-sensitivity+resonant-modes";
  return r;
}

hinf::StageUncertaintySet uncertainty_set(const RobustnessSpec& set) {
  hinf::StageUncertaintySet u;
  u.load_max_kg = set.load_max_kg;
  u.resonance_scale_min = set.resonance_scale_min;
  u.resonance_scale_max = set.resonance_scale_max;
  return u;  // dense sampling (1 g, 0.002) whatever the grid's point counts
}

PrintedStabilizer printed_stabilizer() {
  PrintedStabilizer k;
  k.numerator = {2.47e7, 5.04e10, 1.31e15, 1.70e18, 1.29e20, 1.68e23};
  k.denominator = {1.0, 1.19e5, 7.15e9, 5.07e13, 2.45e17, 4.90e15, 2.45e13};
  k.gamma_opt = 3.28e-5;
  return k;
}

StabilizerResult design_stabilizer(const DesignSpec& spec, const ContinuousDesign& design,
                                   const DiscreteDesign& discrete) {
  if (spec.reference.harmonics.size() > 1) return multi_mode_stabilizer(spec, discrete);
  if (spec.stabilizer.method == StabilizerMethod::kPaperShape) {
    return paper_shape(spec, design, discrete,
                       "requested by [stabilizer] method = \"paper-shape\"");
  }
  const HinfSettings& h = spec.stabilizer.hinf;
  const double t = 1.0 / spec.sampling.rate_hz;
  hinf::StageDesignSettings settings;
  settings.epsilon = h.epsilon;
  settings.rho = h.rho;
  settings.w3 = h.w3;
  settings.zeta = h.zeta;
  settings.pade_order = h.pade_order;
  settings.gamma_factor = h.gamma_factor;
  using Mode = hinf::StageDesignSettings::Mode;
  settings.mode = h.mode == RobustnessMode::kRobust          ? Mode::kRobust
                  : h.mode == RobustnessMode::kResonanceTerm ? Mode::kResonanceTerm
                                                             : Mode::kPaper;
  settings.robust_g0 = h.robust_g0;
  settings.robust_hz = h.robust_hz;
  settings.robust_zeta = h.robust_zeta;
  settings.robust_margin = h.robust_margin;
  settings.robust_fit_sections = h.robust_fit_sections;
  settings.uncertainty = uncertainty_set(spec.robustness);
  settings.harmonic_gain = h.harmonic_gain;

  hinf::StageDesign stage;
  std::string failure;
  try {
    stage = hinf::design_stage_stabilizer(design.plant, design.omega0_rad_s, t, weight_tf(spec.w1),
                                          weight_tf(spec.w2), settings);
    if (!stage.synthesis.ok) failure = stage.synthesis.reason;
  } catch (const std::exception& error) {
    failure = error.what();
  }
  if (!failure.empty()) {
    return paper_shape(spec, design, discrete, "H-infinity synthesis failed: " + failure);
  }
  StabilizerResult r;
  r.method = "hinf-mixed-sensitivity";
  r.continuous = continuous_zpk(stage.synthesis.controller_continuous);
  r.snapped_double_poles = snap_split_double_roots(r.continuous.poles);
  r.continuous_order = static_cast<int>(stage.synthesis.controller_continuous.states());
  r.discrete = discrete_zpk(r.continuous, stage.discrete, t);
  if (stage.robust) {
    Zpk paper = continuous_zpk(stage.robust->paper_mode.controller_continuous);
    (void)snap_split_double_roots(paper.poles);
    r.paper_mode_discrete = discrete_zpk(paper, stage.robust->paper_mode_discrete, t);
  }
  r.discrete_state_space = stage.discrete.controller;
  r.gamma = stage.synthesis.gamma;
  r.gamma_opt = stage.synthesis.gamma_opt;
  r.gamma_opt_lower = stage.synthesis.gamma_opt_lower;
  r.achieved_norm = stage.synthesis.achieved_norm_sweep;
  r.sweep_norm = stage.synthesis.original_norm_sweep;
  r.gamma_factor = settings.gamma_factor;
  r.loop_delay_s = stage.match.delay_s;
  r.gain_ratio = stage.discrete.gain_ratio;
  r.prewarp_rad_s = stage.discrete.prewarp_rad_s;
  r.w2_used = h.mode == RobustnessMode::kRobust
                  ? "robust: (36), plus c·W_Δ,fit on T as its own channel"
              : h.mode == RobustnessMode::kResonanceTerm ? "resonance-term: (36) + resonance term"
                                                         : "paper (36)";
  r.robust = stage.robust;
  r.rho_used = stage.rho_used;
  r.rho_doublings = stage.rho_doublings;
  return r;
}

}  // namespace nanoservo::design::model
