#include "nanoservo/design/model/pipeline.hpp"

#include "nanoservo/design/model/harmonic_modes.hpp"

#include <cmath>
#include <sstream>

namespace nanoservo::design::model {

namespace {

std::string fixed(double v, int digits = 4) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

// The discrete loop must be stable, and its slowest mode fast enough that the design is usable
// (≤ 20 ms, tools/design/README.md, "Acceptance bounds"); a K that fails either is not
// shipped.
std::string loop_problem(const LoopFigures& f) {
  if (!f.stable) {
    return "discrete closed loop unstable (largest pole radius " + fixed(f.max_pole_radius, 9) +
           ", slowest mode " + fixed(f.slowest_pole_real_rad_s) + " rad/s)";
  }
  if (!(f.slowest_time_constant_s <= kMaxSlowestTimeConstantS)) {
    return "slowest closed-loop time constant " + fixed(1e3 * f.slowest_time_constant_s) +
           " ms exceeds " + fixed(1e3 * kMaxSlowestTimeConstantS) + " ms (mode at " +
           fixed(f.slowest_pole_real_rad_s) + " rad/s)";
  }
  return {};
}

// realize's input: the discrete blocks and the loop, reference and sensor they are verified in.
realize::RealizationInput realization_input(const DesignSpec& spec, const DesignResult& r) {
  realize::RealizationInput in;
  in.blocks.internal_model = r.discrete.internal_model;
  in.blocks.theta1 = r.discrete.theta1;
  in.blocks.theta2 = r.discrete.theta2;
  in.blocks.theta2_wp = r.discrete.plant_measured;
  in.plant = cascade_state_space(r.discrete.plant);
  in.computation_delay_samples = spec.sampling.computation_delay ? 1 : 0;
  in.sample_rate_hz = spec.sampling.rate_hz;
  in.sigma1_v = spec.actuator.sigma1_v;
  in.sigma2_v = spec.actuator.sigma2_v;
  in.internal_model_frequency_hz = spec.reference.frequency_hz;
  in.internal_model_harmonics = spec.reference.harmonics;
  in.reference_frequency_hz = spec.reference.frequency_hz;
  in.reference_amplitude_m = spec.reference.amplitude_m;
  in.reference_offset_m = spec.reference.offset_m;
  in.sensor_resolution_m = spec.sensor.resolution_m;
  in.sensor_noise_rms_m = spec.sensor.noise_rms_m;
  in.adaptive = spec.adaptive;
  in.design_name = r.symbol;
  in.source_name = spec.source_name;
  in.source_hash = spec.source_hash;
  return in;
}

// A multi-mode design has no paper-shape stand-in (the printed K belongs to the single model):
// it is refused with the reason instead (tools/design/README.md, "Multi-mode internal model").
void refuse_paper_shape_with_harmonics(const DesignSpec& spec, const std::string& where) {
  if (spec.reference.harmonics.size() > 1 &&
      spec.stabilizer.method == StabilizerMethod::kPaperShape) {
    throw DesignRefused(where +
                        "the paper-shape stand-in exists for the single internal model "
                        "only ([reference] harmonics = [1])");
  }
}

void refuse_harmonic_failure(const DesignSpec& spec, const std::string& where,
                             const StabilizerResult& k, const std::string& problem) {
  if (spec.reference.harmonics.size() < 2 || problem.empty()) return;
  throw DesignRefused(
      where + "harmonic internal model: " +
      (k.fallback ? problem : "H-infinity K (gamma = " + fixed(k.gamma) + "): " + problem));
}

// Step 3: Prop. 1's θ̃1 ((37) by f (39)); with method = "optimized" the search replaces it and
// Prop. 1's is kept beside it (tools/design/README.md, "Optimized antiwindup").
void choose_antiwindup(const DesignSpec& spec, DesignResult& r,
                       const std::function<void(const std::string&)>& say) {
  r.antiwindup = design_antiwindup(spec, r.continuous);
  if (spec.antiwindup.method != AntiwindupMethod::kOptimized) return;
  say("antiwindup: minimizing the dead-zone cost over the Popov-certified set");
  r.prop1_antiwindup = r.antiwindup;
  r.optimized_antiwindup =
      optimize_antiwindup(spec, r.continuous, *r.prop1_antiwindup, &r.antiwindup);
  const OptimizedAntiwindup& o = *r.optimized_antiwindup;
  say("antiwindup: dead-zone cost " + fixed(o.cost.total) + " (Prop. 1 " +
      fixed(o.prop1_cost.total) + ", W-P 1), Popov margin " + fixed(r.antiwindup.popov.min_margin) +
      " at q = " + fixed(r.antiwindup.popov.multiplier_s) + " s, " + std::to_string(o.evaluations) +
      " evaluations");
}

}  // namespace

std::string symbol_name(const std::string& name) {
  std::string out = name;
  for (char& c : out) {
    if (c == '-') c = '_';
  }
  return out;
}

DesignResult run_design(const DesignSpec& spec, const Progress& progress) {
  const auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  DesignResult r;
  r.spec = spec;
  r.symbol = symbol_name(spec.name);
  const std::string where = spec.source_name + ": ";

  say("internal-model units F1, F2 for " + fixed(spec.reference.frequency_hz) + " Hz");
  r.continuous = make_continuous_design(spec);
  r.lemma1_residual = lemma1_residual(r.continuous);
  r.printed_k = check_printed_k(spec, r.continuous);
  if (r.printed_k.present) {
    say("printed K: closed-loop poles up to Re = " + fixed(r.printed_k.max_real_part_rad_s) +
        " rad/s -> " + (r.printed_k.stable ? "stable" : "UNSTABLE, not shipped"));
  }

  say("antiwindup: minimizing f(gamma, beta) (39)");
  choose_antiwindup(spec, r, say);
  if (!r.antiwindup.popov.satisfied_numerically || !r.antiwindup.popov.satisfied_analytically) {
    throw DesignRefused(where +
                        "the Popov condition (25) fails for gamma = " + fixed(r.antiwindup.gamma));
  }
  r.printed_theta = compare_printed_theta(spec, r.prop1_antiwindup.value_or(r.antiwindup));
  r.fig10 = fig10_curves(spec);

  say("discretizing at " + fixed(spec.sampling.rate_hz) + " Hz (ZOH plant, exact internal model)");
  r.discrete = discretize(spec, r.continuous, r.antiwindup);
  if (!(r.discrete.lemma2_max_rel_residual <= 1e-9)) {
    throw DesignRefused(where + "Lemma 2 residual " + fixed(r.discrete.lemma2_max_rel_residual) +
                        " exceeds 1e-9 in double precision");
  }

  realize::RealizationInput in = realization_input(spec, r);

  // One stabilizer through the rest of the chain; returns why it cannot be shipped, or "".
  const auto attempt = [&](const StabilizerResult& k) -> std::string {
    r.stabilizer = k;
    r.loop = analyze_loop(loop_transfer(k.discrete, r.discrete, r.discrete.plant),
                          r.continuous.omega0_rad_s);
    std::string problem = loop_problem(r.loop);
    if (!problem.empty()) return problem;
    say("discrete loop (" + k.method + "): slowest mode " + fixed(r.loop.slowest_pole_real_rad_s) +
        " rad/s, |S|max " + fixed(r.loop.max_sensitivity) + ", bandwidth " +
        fixed(r.loop.bandwidth_hz) + " Hz");
    r.noise = analyze_noise(spec, k.discrete, r.discrete);
    say("robustness grid: " + std::to_string(spec.robustness.load_points) + " loads, " +
        std::to_string(spec.robustness.resonance_points) + " resonance scales");
    r.robustness = analyze_robustness(spec, k.discrete, r.discrete);
    // A robust-mode design ships only with both certificates over its set.
    if (spec.stabilizer.hinf.mode == RobustnessMode::kRobust &&
        !(r.robustness.certified && r.robustness.small_gain_certified)) {
      return "robust mode: not certified over the [robustness] set (grid " +
             std::string(r.robustness.certified ? "stable" : "not stable") + ", max stable load " +
             fixed(1e3 * r.robustness.max_stable_load_kg) + " g, analytic bound " +
             fixed(r.robustness.small_gain_peak) + ")";
    }
    r.paper_mode_loop.reset();
    r.paper_mode_robustness.reset();
    if (k.paper_mode_discrete) {
      say("paper-weight design for comparison: loop and robustness grid");
      r.paper_mode_loop =
          analyze_loop(loop_transfer(*k.paper_mode_discrete, r.discrete, r.discrete.plant),
                       r.continuous.omega0_rad_s);
      r.paper_mode_robustness = analyze_robustness(spec, *k.paper_mode_discrete, r.discrete);
    }
    say("realizing sections, quantizing, re-verifying (float32, Q31)");
    in.blocks.k = k.discrete;
    try {
      r.realization = realize::realize_controller(in);
    } catch (const std::exception& error) {
      return std::string("realization failed: ") + error.what();
    }
    {
      const auto& k_block = r.realization.blocks[0];  // realize's block order: k first
      const double e =
          std::max(k_block.realized_max_rel_error_f32, k_block.realized_max_rel_error_q31);
      RobustnessFigures& rb = r.robustness;
      rb.k_quantization_rel_error = e;
      rb.small_gain_peak_with_k_quantization = 0.0;
      for (std::size_t i = 0; i < rb.small_gain_t.size(); ++i) {
        rb.small_gain_peak_with_k_quantization =
            std::max(rb.small_gain_peak_with_k_quantization,
                     rb.small_gain_t[i] * ((1.0 + rb.small_gain_envelope[i]) * (1.0 + e) - 1.0));
      }
    }
    if (!r.realization.accepted) {
      std::string reasons;
      for (const std::string& reason : r.realization.refusals) {
        reasons += (reasons.empty() ? "" : "; ") + reason;
      }
      return "refused after quantization: " + reasons;
    }
    return {};
  };

  say(std::string("stabilizer: ") + (spec.stabilizer.method == StabilizerMethod::kHinf
                                         ? "H-infinity mixed sensitivity (10)"
                                         : "paper-shape (requested)"));
  refuse_paper_shape_with_harmonics(spec, where);
  StabilizerResult first = design_stabilizer(spec, r.continuous, r.discrete);
  if (first.internal_model_factors) {
    r.discrete = with_internal_model_factors(r.discrete, *first.internal_model_factors,
                                             harmonic_omegas(spec.reference));
    if (!(r.discrete.lemma2_max_rel_residual <= 1e-9)) {
      throw DesignRefused(where + "Lemma 2 residual " + fixed(r.discrete.lemma2_max_rel_residual) +
                          " exceeds 1e-9 in double precision with the resonant factors");
    }
    in = realization_input(spec, r);
  }
  refuse_harmonic_failure(spec, where, first, first.fallback ? first.fallback_reason : "");
  std::string problem = attempt(first);
  refuse_harmonic_failure(spec, where, first, problem);
  if (!problem.empty() && !first.fallback) {
    r.rejected_hinf_reason = "H-infinity K (gamma = " + fixed(first.gamma) + "): " + problem;
    say("refusing the H-infinity K: " + problem);
    say("trying the paper-shape fallback (tools/design/README.md, \"Paper-shape stand-in\")");
    DesignSpec fallback_spec = spec;
    fallback_spec.stabilizer.method = StabilizerMethod::kPaperShape;
    StabilizerResult fallback = design_stabilizer(fallback_spec, r.continuous, r.discrete);
    fallback.fallback_reason = r.rejected_hinf_reason;
    problem = attempt(fallback);
  } else if (!first.fallback_reason.empty() && first.fallback &&
             spec.stabilizer.method == StabilizerMethod::kHinf) {
    r.rejected_hinf_reason = first.fallback_reason;
    say("H-infinity synthesis failed, using the paper-shape fallback: " + first.fallback_reason);
  }
  if (!problem.empty()) {
    throw DesignRefused(where + "no stabilizer can be shipped: " +
                        (r.rejected_hinf_reason.empty() ? "" : r.rejected_hinf_reason + "; ") +
                        r.stabilizer.method + ": " + problem);
  }
  return r;
}

}  // namespace nanoservo::design::model
