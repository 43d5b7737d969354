#pragma once
// Additive split of a continuous system into slow and fast modes, G = G_slow + G_fast.
// Use: the ε-regularization of the H∞ synthesis leaves controller poles above 1.5e4 rad/s,
// some beyond the 10 kHz Nyquist frequency (tools/design/README.md, "Synthesis"); split them off
// before Tustin and either drop them or replace them by their DC gain (residualize_fast).
#include "nanoservo/design/state_space.hpp"

namespace nanoservo::design::lti {

struct ModalSplit {
  StateSpace slow;  // poles with |p| < split_frequency, carries the full D
  StateSpace fast;  // poles with |p| >= split_frequency, D = 0
  // ||off-diagonal blocks|| / ||A|| of the computed block-diagonal form: rounding-level when
  // the two groups are well separated, larger when they are close (ill-conditioned split).
  double coupling = 0.0;
};

// Ordered complex Schur form (Givens swaps), a triangular Sylvester equation to decouple the
// blocks, then real orthonormal bases of the two (real) invariant subspaces. Defective and
// repeated eigenvalues (W1's double pole) are fine as long as the two groups are separated.
ModalSplit modal_split(const StateSpace& sys, double split_frequency_rad_s);

// The slow part with the fast part's DC gain added to D (singular perturbation): keeps the
// DC gain of the full system, drops the fast dynamics. Throws if the fast part has a pole at 0.
StateSpace residualize_fast(const ModalSplit& split);

}  // namespace nanoservo::design::lti
