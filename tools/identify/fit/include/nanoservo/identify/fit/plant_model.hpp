#pragma once
// The model the fit adjusts: a continuous plant G(s) = B(s)/A(s) as the board samples it
// (tools/design/README.md, "Plant identification", the sampling model): u[k] is the drive the
// firmware computed at tick k, y[k] the encoder sample of tick k, and the code of tick k is
// held by the DAC over [(k+1)T, (k+2)T) (one computation sample, then the ZOH), so
//
//   H(e^{jωT}) = Y/U = e^{-jωT d} · G_zoh(e^{jωT}),   G_zoh(z) = C (zI − Φ)^{-1} Γ,
//
// Φ, Γ the exact ZOH of G over T, d the computation delay in samples (1 on the board).
//
// Coefficients span 1e3..1e10 in SI, so the fit works on a scaled plant: s = ω0 σ and
// G = g0 · B̃(σ)/Ã(σ), ã_i = a_i ω0^{i−n}, b̃_j = b_j ω0^{j−n}/g0, which are O(1) for ω0 near the
// measured band and g0 near the measured gain.
#include <Eigen/Dense>
#include <complex>
#include <cstddef>
#include <vector>

namespace nanoservo::identify {

using Complex = std::complex<double>;

// G(s) = (b_m s^m + … + b_0) / (s^n + a_{n−1} s^{n−1} + … + a_0), m = order − excess.
struct ModelStructure {
  int order = 3;   // n, poles
  int excess = 3;  // n − m, the pole-zero excess (≥ 1: G is strictly proper)

  [[nodiscard]] int numerator_degree() const { return order - excess; }
  [[nodiscard]] int parameters() const { return order + numerator_degree() + 1; }
};

// How the loop samples the plant between u[k] and y[k].
struct SamplingModel {
  double sample_time_s = 5.0e-5;
  int delay_samples = 1;  // the computation delay d; 0 without it
};

// SI coefficients, ascending powers: a = {a_0 … a_{n−1}} (A monic), b = {b_0 … b_m}.
struct PlantCoefficients {
  std::vector<double> a;
  std::vector<double> b;

  [[nodiscard]] Complex denominator(Complex s) const;
  [[nodiscard]] Complex numerator(Complex s) const;
  [[nodiscard]] Complex response(double omega_rad_s) const {  // G(jω)
    const Complex s(0.0, omega_rad_s);
    return numerator(s) / denominator(s);
  }
};

struct ModelScaling {
  double omega0 = 1.0;  // rad/s
  double gain0 = 1.0;   // m/V
};

// θ = {ã_0 … ã_{n−1}, b̃_0 … b̃_m}.
[[nodiscard]] Eigen::VectorXd scaled_parameters(const PlantCoefficients& c,
                                                const ModelScaling& scaling);
[[nodiscard]] PlantCoefficients si_coefficients(const ModelStructure& structure,
                                                const Eigen::VectorXd& theta,
                                                const ModelScaling& scaling);
// ∂(SI coefficient i)/∂θ_i, the same order as θ (the map is diagonal).
[[nodiscard]] Eigen::VectorXd si_per_scaled(const ModelStructure& structure,
                                            const ModelScaling& scaling);

// H(e^{jωT}) of the scaled model θ at each ω (rad/s): the response the board measures.
[[nodiscard]] Eigen::VectorXcd sampled_response(const ModelStructure& structure,
                                                const Eigen::VectorXd& theta,
                                                const ModelScaling& scaling,
                                                const SamplingModel& sampling,
                                                const std::vector<double>& omega_rad_s);

// The same for SI coefficients.
[[nodiscard]] Eigen::VectorXcd sampled_response(const PlantCoefficients& c,
                                                const SamplingModel& sampling,
                                                const std::vector<double>& omega_rad_s);

// What the sampling does to a continuous G at ω without aliasing: e^{-jωTd} · e^{-jωT/2}
// sin(ωT/2)/(ωT/2). The linearized fits divide the measurement by it (an approximation: the
// ZOH's aliased images are left in, which the output-error refinement then models exactly).
[[nodiscard]] Complex sampling_factor(const SamplingModel& sampling, double omega_rad_s);

// The roots of A(s) (the plant's poles), rad/s.
[[nodiscard]] std::vector<Complex> poles(const PlantCoefficients& c);

}  // namespace nanoservo::identify
