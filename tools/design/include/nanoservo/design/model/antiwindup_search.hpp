#pragma once
// [antiwindup] method = "optimized" (tools/design/README.md, "Optimized antiwindup"): θ̃1 one
// order richer than (37), searched over the set the Popov condition (25) certifies with a stated
// margin, minimizing the dead-zone cost J (dead_zone_cost.hpp) instead of f (39).
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/model/antiwindup.hpp"
#include "nanoservo/design/model/continuous_design.hpp"
#include "nanoservo/design/model/dead_zone_cost.hpp"
#include "nanoservo/design/model/design_spec.hpp"

namespace nanoservo::design::model {

// θ̃1(s) = (γ0 + g s/ω) / (1 + 2ζ s/ω + s²/ω²): the numerator one order above (37)'s, the
// denominator any stable quadratic ((37)'s (1 + αs)(1 + βs) is ζ ≥ 1, ω = 1/√(αβ), with g = 0).
// γ0 is the DC gain and g/(2ζ) the real part at ω. The shape that matters on this stage:
// M = 1 + θ̃1 with a zero pair on the plant's lightly damped resonance makes G·M well damped, so
// the deficit the saturation leaves, G M ũ, no longer rings (tools/design/README.md, "Optimized
// antiwindup").
struct Theta1Parameters {
  double gamma0 = 0.0;
  double mid_gain = 0.0;
  double omega_rad_s = 0.0;
  double zeta = 0.0;
};
[[nodiscard]] lti::TransferFunction theta1_tilde_of(const Theta1Parameters& p);

// The search accepts only θ̃1 whose Popov margin max_q min_ω Re[(1 + jqω) θ̃1(jω)] + 1/k,
// k = 1, is at least this: (25) then holds for every dead-zone slope up to 1/(1 − 0.1).
inline constexpr double kPopovMarginFloor = 0.1;

// Popov (25) for any stable strictly proper θ̃1, the multiplier q ≥ 0 chosen to maximize the
// smallest margin over the grid (the margin is concave in q: a minimum of affine functions).
[[nodiscard]] PopovCheck popov_certificate(const lti::TransferFunction& theta1_tilde);

// min over 0 < ω ≤ π/T of Re θ̃1_d(e^{jωT}) + 1: the circle criterion (q = 0) on the ZOH image
// the firmware runs; positive is a discrete-time certificate for the sector [0, 1] on its own.
[[nodiscard]] double discrete_circle_margin(const lti::TransferFunction& theta1_tilde,
                                            double sample_time);

struct OptimizedAntiwindup {
  Theta1Parameters parameters;
  std::vector<SaturationEvent> events;
  std::vector<EventResponse> wp;  // W-P (θ̃1 = 0): J = 1
  SaturationCost cost;            // the optimized θ̃1
  SaturationCost prop1_cost;      // Prop. 1's θ̃1 on the same cost
  double prop1_f = 0.0;           // f (39) of Prop. 1's θ̃1
  double f = 0.0;                 // f (39) of the optimized θ̃1, reported only
  double discrete_circle_margin = 0.0;
  int starts = 0;
  int iterations_per_start = 0;
  int evaluations = 0;
};

// Deterministic: Nelder–Mead from a fixed list of start points (one of them Prop. 1's θ̃1), a
// fixed number of iterations each, inside the [antiwindup] boxes and the certified set.
// Returns the θ̃1, θ1, θ2 and certificate in `design`; its γ, α, β and f stay Prop. 1's (the
// Fig. 10 procedure is still reported), and `OptimizedAntiwindup` holds the optimized figures.
[[nodiscard]] OptimizedAntiwindup optimize_antiwindup(const DesignSpec& spec,
                                                      const ContinuousDesign& continuous,
                                                      const AntiwindupDesign& prop1,
                                                      AntiwindupDesign* design);

// θ̃1 = num/den of any order: θ1 = θ̃1 Λ/A and θ2 = G (1 + θ̃1) (26).
[[nodiscard]] AntiwindupDesign antiwindup_of(const ContinuousDesign& continuous,
                                             const lti::TransferFunction& theta1_tilde);

}  // namespace nanoservo::design::model
