#pragma once
// The additive uncertainty bound of the identified plant in the form of (40),
//
//   W(s) = k0 (1 + α s) / (s³ + α2 s² + α1 s + α0),   α fixed (the design file's alpha_s),
//
// fitted over the fit's residual envelope E_k = |H_k − Ĥ_k| + 2 σ_k at the measured points
// (tools/design/README.md, "Plant identification", the bound W). The denominator is
// (s + p)(s² + 2ζω s + ω²) with p, ω, ζ > 0 (stable by construction); its shape minimizes the
// envelope-weighted mean log excess Σ E log(|W|/E) / Σ E by Nelder–Mead, as the stage
// uncertainty weight does (design/hinf/uncertainty_weight.hpp), and k0 then makes
// |W(jω_k)| ≥ overbound · E_k at every point.
#include <vector>

namespace nanoservo::identify {

struct AdditiveWeight {
  double k0 = 0.0;
  double alpha_s = 0.0;
  double alpha2 = 0.0;
  double alpha1 = 0.0;
  double alpha0 = 0.0;
  double overbound = 0.0;  // min over the points of |W(jω_k)| / E_k

  [[nodiscard]] double magnitude(double omega_rad_s) const;  // |W(jω)|
};

// omega_rad_s increasing, envelope > 0, the same size (≥ 3).
[[nodiscard]] AdditiveWeight fit_additive_weight(const std::vector<double>& omega_rad_s,
                                                 const std::vector<double>& envelope,
                                                 double alpha_s, double overbound = 1.01);

}  // namespace nanoservo::identify
