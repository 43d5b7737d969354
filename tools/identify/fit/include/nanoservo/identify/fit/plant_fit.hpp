#pragma once
// fit_plant: a measured frequency response (frf.csv) to a continuous plant G(s), the loop's
// sampling modelled (plant_model.hpp), by Levy, Sanathanan–Koerner and Levenberg–Marquardt
// (linearized_fit.hpp, output_error_fit.hpp), with its confidence intervals, per-point
// residuals and coherence, and the additive bound W(s) of (40) (additive_weight.hpp).
// tools/design/README.md, "Plant identification".
#include <stdexcept>
#include <string>
#include <vector>

#include "nanoservo/identify/fit/additive_weight.hpp"
#include "nanoservo/identify/fit/frf_csv.hpp"
#include "nanoservo/identify/fit/plant_model.hpp"

namespace nanoservo::identify {

// A fit that did not converge, or a fitted plant that is not a usable model (an unstable
// pole, b0 not positive); or options the fit cannot take. The message names the item.
class FitRefused : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FitOptions {
  ModelStructure structure;
  SamplingModel sampling;
  double alpha_s = 1.0 / (200.0 * 3.14159265358979323846);  // (40)'s α, the template's
  int sanathanan_koerner_iterations = 30;
  int max_iterations = 100;  // Levenberg–Marquardt
};

// One coefficient of G in SI with its 95 % interval (normal approximation, ±1.96 standard
// errors from s² (JᵀJ)⁻¹ at the optimum, s² = cost / (2N − p)).
struct CoefficientEstimate {
  std::string name;  // "a2", "a1", "a0", "b0", ... (powers of s)
  double value = 0.0;
  double half_width_95 = 0.0;
};

struct PointResidual {
  double frequency_hz = 0.0;
  Complex measured;
  Complex fitted;           // the sampled model H(e^{jωT}) at the optimum
  double relative = 0.0;    // |H − Ĥ| / |Ĥ|
  double normalized = 0.0;  // |H − Ĥ| / σ (≈ 1 rms when the model explains the data)
  // The lock-in's stand-in for a coherence: γ² = |H|² / (|H|² + σ²), the share of the bin's
  // power that is the response rather than its estimation error (1: noise-free; 0.5: the error
  // is as large as the response). Not Welch's coherence: no cross-spectra are averaged.
  double coherence = 0.0;
  double envelope = 0.0;  // |H − Ĥ| + 2σ, what W bounds
};

struct PlantFit {
  FitOptions options;
  ModelScaling scaling;
  PlantCoefficients levy;
  PlantCoefficients sanathanan_koerner;
  PlantCoefficients fitted;
  std::vector<CoefficientEstimate> coefficients;  // a_{n−1} … a_0, b_m … b_0
  // The weighted output error Σ r² (output_error_fit.hpp) of each stage's model: the LM cost
  // never exceeds SK's.
  double levy_cost = 0.0;
  double sanathanan_koerner_cost = 0.0;
  double cost = 0.0;
  double residual_variance = 0.0;  // s² = cost / (2N − p)
  double rms_relative_residual = 0.0;
  int sanathanan_koerner_iterations = 0;
  int lm_iterations = 0;
  std::vector<PointResidual> points;
  AdditiveWeight weight;
};

// "a2", "b0": the coefficient of s^power in A (letter 'a') or B ('b').
[[nodiscard]] std::string coefficient_name(char letter, std::size_t power);

// Throws FitRefused (see above) and FrfError for fewer points than parameters.
[[nodiscard]] PlantFit fit_plant(const FrfData& data, const FitOptions& options);

// The check behind FitRefused's options message: order 1..8, excess 1..order.
void check_structure(const ModelStructure& structure);

}  // namespace nanoservo::identify
