#pragma once
// The continuous-time design of Sec. II–IV: plant, exosystem, internal-model units, augmented
// plant, and the printed-K check.
//
// Sign convention (tools/design/README.md, "Sign convention"): Lemma 1 needs 1 − F = Λ/A with F =
// F1·F2. With Remark 1's choice F1 = −B/A (33), this gives F2 = (Λ − A)/B. The paper prints F2 =
// −(Λ/B − 1/F1) = −(Λ + A)/B, which yields F = (Λ + A)/A and the wrong sign. F2 is a polynomial of
// degree 3: improper on its own (tools/design/README.md, "Improper F2"), so it exists here only as
// a reported polynomial; the realization uses the biproper product (1 − F)^{-1} = A/Λ.
#include <string>
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"
#include "nanoservo/design/model/design_spec.hpp"

namespace nanoservo::design::model {

struct ContinuousDesign {
  double omega0_rad_s = 0.0;      // reference frequency
  std::vector<int> harmonics{1};  // [reference] harmonics: Λ holds k·ω0 for each
  lti::Polynomial plant_a;        // A(s) = s³ + a2 s² + a1 s + a0
  lti::Polynomial plant_b;        // B(s) = b0
  lti::Polynomial lambda;         // Λ(s) = Π_k (s² + (kω0)²)   (32)
  lti::TransferFunction plant;    // G = B/A
  lti::TransferFunction f1;       // F1 = −B/A   (33)
  lti::Polynomial f2_polynomial;  // F2 = (Λ − A)/B: numerator over the constant B   (34)
  lti::TransferFunction f;        // F = F1·F2 = (A − Λ)/A, biproper, F(∞) = 1
  lti::TransferFunction one_minus_f_inverse;  // (1 − F)^{-1} = A/Λ, improper in s
  lti::TransferFunction augmented;            // G_A = G/(1 − F) = B/Λ   (5)
};

[[nodiscard]] ContinuousDesign make_continuous_design(const DesignSpec& spec);

// max over a grid of |(1 − F) − Λ/A| / |Λ/A|: Lemma 1's condition (2)/(4) in the sign convention
// above, evaluated from the F1 and F2 actually formed.
[[nodiscard]] double lemma1_residual(const ContinuousDesign& design);

// The printed K of Sec. IV closed around G_A = b0/Λ: characteristic polynomial Λ·K_den + b0·K_num.
struct PrintedKCheck {
  bool present = false;
  bool stable = false;
  lti::ComplexVector closed_loop_poles;  // rad/s, sorted by real part descending
  double max_real_part_rad_s = 0.0;
  lti::ComplexVector k_zeros;  // the near-cancelling pair sits at +0.167 ± j314.78
};

[[nodiscard]] PrintedKCheck check_printed_k(const DesignSpec& spec, const ContinuousDesign& design);

// tools/design/README.md, "Paper-shape stand-in": the printed K with its right-half-plane zero pair
// mirrored to real_part ± j·Im, a stable stand-in with the paper's loop shape. Continuous.
[[nodiscard]] lti::TransferFunction paper_shape_stabilizer(const PrintedStabilizer& printed,
                                                           double real_part_rad_s);

}  // namespace nanoservo::design::model
