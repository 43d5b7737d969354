#pragma once
// The design file (tools/designs/*.toml) as data. Units are SI throughout: m, V, s, rad/s, Hz.
// parse_design_text() validates every field; a bad or inconsistent file raises DesignInputError
// with one message that names the file, the table and the key.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "nanoservo/control/coefficients.hpp"

namespace nanoservo::design::model {

class DesignInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// gain · numerator(s) / denominator(s), coefficients in descending powers of s.
struct RationalWeight {
  double gain = 1.0;
  std::vector<double> numerator;
  std::vector<double> denominator;
};

// G(s) = b0 / (s^3 + a2 s^2 + a1 s + a0)   (31), identified values (33).
struct PlantSpec {
  double a2 = 0.0;
  double a1 = 0.0;
  double a0 = 0.0;
  double b0 = 0.0;
};

// r(t) = offset + amplitude · sin(2π f t + π/2)   (Table I caption); Λ(s) = Π_k (s² + (kω0)²)
// over the harmonics held (32); the default {1} is the paper's single internal model.
struct ReferenceSpec {
  double frequency_hz = 0.0;
  double amplitude_m = 0.0;
  double offset_m = 0.0;
  std::vector<int> harmonics{1};  // ascending, distinct, includes 1
};

struct SamplingSpec {
  double rate_hz = 0.0;
  bool computation_delay = true;  // one sample: the DAC latches u at the next tick
};

struct ActuatorSpec {
  double sigma1_v = 0.0;  // (11), DAC volts
  double sigma2_v = 0.0;
  int dac_bits = 20;
};

struct SensorSpec {
  double resolution_m = 1.2e-9;  // linear encoder quantization step
  double noise_rms_m = 0.0;      // white noise added to the reading
};

// W(s) = k0 (1 + α s) / (s³ + α2 s² + α1 s + α0)   (40): the additive uncertainty bound.
struct AdditiveUncertaintySpec {
  double k0 = 0.0;
  double alpha_s = 0.0;
  double alpha2 = 0.0;
  double alpha1 = 0.0;
  double alpha0 = 0.0;
};

// How θ̃1 is chosen (tools/design/README.md, "Antiwindup" and "Optimized antiwindup").
enum class AntiwindupMethod {
  kProp1,      // "prop1": the form (37), γ and β minimizing f (39) as in Fig. 10
  kOptimized,  // "optimized": one order richer, minimizing the dead-zone cost, Popov-certified
};

// θ̃1 = γ / ((1 + α s)(1 + β s))   (37); γ and β minimize f (39) inside the given boxes.
struct AntiwindupSpec {
  AntiwindupMethod method = AntiwindupMethod::kProp1;
  double alpha_s = 0.0;
  double gamma_min = 0.0;
  double gamma_max = 0.0;
  double beta_min_s = 0.0;
  double beta_max_s = 0.0;
  std::vector<double> fig10_betas_s;  // β values drawn as curves f(γ) (Fig. 10)
  // method = "optimized" only: the dead-zone output ũ may peak at most this fraction of W-P's
  // on every sinusoidal saturation event (dead_zone_cost.hpp).
  double dead_zone_ratio_max = 0.9;
};

enum class StabilizerMethod {
  kHinf,        // H∞ mixed-sensitivity synthesis (10) by tools/design/hinf
  kPaperShape,  // paper-shape stand-in: printed K with its RHP zero pair mirrored; fallback only
};

// Settings of hinf::design_stage_stabilizer (keys of [stabilizer]; see
// tools/design/include/nanoservo/design/hinf/stage_designs.hpp for their meaning, and
// tools/design/README.md, "Synthesis" and "Resonance term", for why).
// [stabilizer] mode: which robustness requirement the synthesis carries.
enum class RobustnessMode {
  kPaper,          // "paper": W2 of (36) only
  kRobust,         // "robust": plus c·W_Δ,fit on T, W_Δ from the [robustness] set (hinf)
  kResonanceTerm,  // "resonance-term": W2 + g0 s²/(s² + 2ζp ωp s + ωp²)
};

// "paper", "robust" or "resonance-term".
[[nodiscard]] const char* robustness_mode_name(RobustnessMode mode);

struct HinfSettings {
  RobustnessMode mode = RobustnessMode::kPaper;
  double epsilon = 1e-9;        // ε·u regularization of D12
  double rho = 0.1;             // ρ: weighted input disturbance at the plant input
  double w3 = 7e-8;             // constant W3 on K·S (sensor-noise / control-effort roll-off)
  double zeta = 1e-4;           // ζ on Λ, synthesis only
  int pade_order = 2;           // Padé model of the ≈2T delay of G_A,d
  double gamma_factor = 1.01;   // central controller at gamma_factor · γ_opt (≥ 1)
  double robust_g0 = 3e-5;      // resonance-term: g0 of the W2 term
  double robust_hz = 400.0;     // resonance-term: ωp/2π
  double robust_zeta = 0.25;    // resonance-term: ζp
  double robust_margin = 0.1;   // robust: synthesis enforces ‖W_Δ,fit T‖∞ ≤ 1/(1 + margin)
  int robust_fit_sections = 2;  // robust: second-order factors of W_Δ,fit
  // > 0: extra weight on S at 2f and 3f (hinf/stage_designs.hpp harmonic_gain); 0 = off, as
  // in the paper designs.
  double harmonic_gain = 0.0;
};

struct StabilizerSpec {
  StabilizerMethod method = StabilizerMethod::kHinf;
  HinfSettings hinf;
  // The paper-shape fallback: real part (rad/s) the printed K's RHP zero pair is moved to.
  double paper_shape_zero_real_rad_s = -50.0;
};

// The uncertainty set the robustness grid and the robust mode cover.
struct RobustnessSpec {
  double load_max_kg = 0.2;
  double resonance_scale_min = 0.8;
  double resonance_scale_max = 1.2;
  int load_points = 41;
  int resonance_points = 41;
};

// The stabilizer printed in the paper (Sec. IV), for the printed-K check only.
struct PrintedStabilizer {
  std::vector<double> numerator;
  std::vector<double> denominator;
  double gamma_opt = 0.0;
};

// The paper's printed θ1 and θ2 (Sec. IV), for the comparison report.
struct PrintedAntiwindup {
  double theta1_gain = 0.0;  // θ1 = gain · numerator / denominator
  std::vector<double> theta1_numerator;
  std::vector<double> theta2_numerator;
  std::vector<double> denominator;
};

struct DesignSpec {
  std::string name;  // [design] name, used for file and symbol names
  std::string description;
  std::string source_name;        // the file name without its directory (goes into generated files)
  std::uint64_t source_hash = 0;  // FNV-1a 64 of the file bytes
  PlantSpec plant;
  ReferenceSpec reference;
  SamplingSpec sampling;
  ActuatorSpec actuator;
  SensorSpec sensor;
  RationalWeight w1;  // (35)
  RationalWeight w2;  // (36)
  AdditiveUncertaintySpec uncertainty;
  AntiwindupSpec antiwindup;
  StabilizerSpec stabilizer;
  RobustnessSpec robustness;
  // [adaptive], optional: the gain law of the `adaptive` antiwindup mode, written into the blob
  // (tools/design/README.md, "Adaptive internal-model control"); absent keys keep these defaults.
  AdaptiveModelParameters adaptive;
  std::optional<PrintedStabilizer> printed_k;
  std::optional<PrintedAntiwindup> printed_theta;
};

// Parses and validates. `label` prefixes every message; spec.source_name is its file name part.
[[nodiscard]] DesignSpec parse_design_text(const std::string& text, const std::string& label);
[[nodiscard]] DesignSpec parse_design_file(const std::filesystem::path& file);

[[nodiscard]] std::uint64_t fnv1a64(const std::string& bytes);

}  // namespace nanoservo::design::model
