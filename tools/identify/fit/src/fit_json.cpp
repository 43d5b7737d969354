// fit.json (fit_outputs.hpp).
#include <cmath>
#include <numbers>

#include "nanoservo/identify/fit/fit_outputs.hpp"

namespace nanoservo::identify {
namespace {

nlohmann::json coefficients_json(const PlantCoefficients& c) {
  nlohmann::json j = nlohmann::json::object();
  for (std::size_t i = c.a.size(); i-- > 0;) j[coefficient_name('a', i)] = c.a[i];
  for (std::size_t i = c.b.size(); i-- > 0;) j[coefficient_name('b', i)] = c.b[i];
  return j;
}

nlohmann::json points_json(const FrfData& data, const PlantFit& fit) {
  nlohmann::json points = nlohmann::json::array();
  for (std::size_t k = 0; k < fit.points.size(); ++k) {
    const PointResidual& p = fit.points[k];
    const FrfPoint& m = data.points[k];
    points.push_back(
        {{"frequency_hz", p.frequency_hz},
         {"amplitude_v", m.amplitude_v},
         {"measured", {p.measured.real(), p.measured.imag()}},
         {"fitted", {p.fitted.real(), p.fitted.imag()}},
         {"g_sigma", m.g_sigma},
         {"relative_residual", p.relative},
         {"normalized_residual", p.normalized},
         {"coherence", p.coherence},
         {"envelope", p.envelope},
         {"w_magnitude", fit.weight.magnitude(2.0 * std::numbers::pi * p.frequency_hz)},
         {"distortion", m.distortion},
         {"periods", m.periods},
         {"linearity", m.linearity ? nlohmann::json(*m.linearity) : nlohmann::json()}});
  }
  return points;
}

nlohmann::json excitation_json(const FrfData& data) {
  double low = data.points.front().amplitude_v, high = low;
  long periods = 0;
  int two_amplitudes = 0;
  double worst_linearity = 0.0;  // the largest |G(a2)|/|G(a1)| − 1 in magnitude
  for (const FrfPoint& p : data.points) {
    low = std::min(low, p.amplitude_v);
    high = std::max(high, p.amplitude_v);
    periods += p.periods;
    if (p.linearity) {
      ++two_amplitudes;
      if (std::abs(*p.linearity) > std::abs(worst_linearity)) worst_linearity = *p.linearity;
    }
  }
  return {{"comments", data.comments},
          {"points", data.points.size()},
          {"first_hz", data.points.front().frequency_hz},
          {"last_hz", data.points.back().frequency_hz},
          {"amplitude_v", {{"min", low}, {"max", high}}},
          {"periods_total", periods},
          {"points_at_two_amplitudes", two_amplitudes},
          {"largest_linearity",
           two_amplitudes > 0 ? nlohmann::json(worst_linearity) : nlohmann::json()}};
}

}  // namespace

nlohmann::json fit_json(const FrfData& data, const PlantFit& fit,
                        const std::string& template_name) {
  const ModelStructure& st = fit.options.structure;
  nlohmann::json intervals = nlohmann::json::object();
  for (const CoefficientEstimate& c : fit.coefficients) {
    intervals[c.name] = {{"low", c.value - c.half_width_95},
                         {"high", c.value + c.half_width_95},
                         {"half_width", c.half_width_95},
                         {"relative", c.half_width_95 / std::abs(c.value)}};
  }
  const double dof = 2.0 * static_cast<double>(fit.points.size()) - st.parameters();
  const auto& w = fit.weight;
  return {
      {"model",
       {{"order", st.order},
        {"excess", st.excess},
        {"form", "G(s) = (b_m s^m + ... + b0) / (s^n + a_{n-1} s^{n-1} + ... + a0), SI (m/V)"}}},
      {"sampling",
       {{"sample_time_s", fit.options.sampling.sample_time_s},
        {"computation_delay_samples", fit.options.sampling.delay_samples},
        {"measured_model", "H(e^{jwT}) = e^{-jwTd} C (zI - Phi)^{-1} Gamma, the exact ZOH of G"},
        {"from_template", template_name}}},
      {"fitted", coefficients_json(fit.fitted)},
      {"intervals_95", intervals},
      {"stages",
       {{"levy", {{"coefficients", coefficients_json(fit.levy)}, {"cost", fit.levy_cost}}},
        {"sanathanan_koerner",
         {{"coefficients", coefficients_json(fit.sanathanan_koerner)},
          {"cost", fit.sanathanan_koerner_cost},
          {"iterations", fit.sanathanan_koerner_iterations}}},
        {"levenberg_marquardt", {{"cost", fit.cost}, {"iterations", fit.lm_iterations}}}}},
      {"residual",
       {{"cost", fit.cost},
        {"degrees_of_freedom", dof},
        {"variance", fit.residual_variance},
        {"rms_relative", fit.rms_relative_residual}}},
      {"uncertainty",
       {{"form", "W(s) = k0 (1 + alpha_s s) / (s^3 + alpha2 s^2 + alpha1 s + alpha0)  (40)"},
        {"bounds", "|H - H_fit| + 2 g_sigma at every point, times overbound"},
        {"k0", w.k0},
        {"alpha_s", w.alpha_s},
        {"alpha2", w.alpha2},
        {"alpha1", w.alpha1},
        {"alpha0", w.alpha0},
        {"overbound", w.overbound}}},
      {"excitation", excitation_json(data)},
      {"points", points_json(data, fit)}};
}

}  // namespace nanoservo::identify
