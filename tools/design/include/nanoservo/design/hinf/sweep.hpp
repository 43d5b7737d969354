#pragma once
// Peak gain by a dense frequency sweep: the independent cross-check of an H∞ norm
// (tools/design/README.md, "Acceptance bounds"). Log grid, then golden-section refinement around
// every local maximum of the grid. A sweep is a lower bound of the true norm; with the refinement
// it matches it to the stated tolerance unless a peak is narrower than the grid spacing and missed
// entirely.
#include <vector>

#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::hinf {

struct SweepPeak {
  double peak_gain = 0.0;       // max over ω of σ̄(G(jω)) (or G(e^{jωT}))
  double peak_frequency = 0.0;  // rad/s
};

// Continuous systems: ω in [low, high] rad/s. Discrete: high is clamped to the Nyquist frequency.
[[nodiscard]] SweepPeak sweep_peak_gain(const StateSpace& sys, double low, double high,
                                        int points = 2000);

}  // namespace nanoservo::design::hinf
