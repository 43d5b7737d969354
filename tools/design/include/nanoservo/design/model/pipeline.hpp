#pragma once
// The whole design (tools/design/README.md): design file -> internal model, printed-K check,
// antiwindup, discretization, stabilizer, discrete loop analysis, robustness, realization and
// verification. run_design() either returns an accepted design or throws DesignRefused with the
// reason.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "nanoservo/design/model/antiwindup.hpp"
#include "nanoservo/design/model/antiwindup_search.hpp"
#include "nanoservo/design/model/continuous_design.hpp"
#include "nanoservo/design/model/design_spec.hpp"
#include "nanoservo/design/model/discrete_design.hpp"
#include "nanoservo/design/model/loop_analysis.hpp"
#include "nanoservo/design/model/stabilizer.hpp"
#include "nanoservo/design/realize/controller_realization.hpp"

namespace nanoservo::design::model {

// tools/design/README.md, "Acceptance bounds": a shipped loop's slowest mode decays with τ ≤ 20 ms;
// a K that misses it is refused.
inline constexpr double kMaxSlowestTimeConstantS = 0.020;

// The design cannot be shipped; the message says why (one line).
class DesignRefused : public DesignInputError {
 public:
  using DesignInputError::DesignInputError;
};

struct DesignResult {
  DesignSpec spec;
  ContinuousDesign continuous;
  double lemma1_residual = 0.0;
  PrintedKCheck printed_k;
  AntiwindupDesign antiwindup;  // the shipped θ̃1, θ1, θ2 (Prop. 1's unless method = "optimized")
  // [antiwindup] method = "optimized": the search and its cost; Prop. 1's design beside it.
  std::optional<OptimizedAntiwindup> optimized_antiwindup;
  std::optional<AntiwindupDesign> prop1_antiwindup;
  PrintedThetaComparison printed_theta;
  Fig10Curves fig10;
  DiscreteDesign discrete;
  StabilizerResult stabilizer;
  // When the H∞ K was synthesized but refused in the discrete loop, its figures are kept here
  // for the report (rejected_hinf_reason non-empty).
  std::string rejected_hinf_reason;
  LoopFigures loop;
  NoiseFigures noise;
  RobustnessFigures robustness;
  // mode = "robust": the paper-weight design judged the same way (loop and robustness only; it
  // is not realized), for what the robust design gives up.
  std::optional<LoopFigures> paper_mode_loop;
  std::optional<RobustnessFigures> paper_mode_robustness;
  realize::ControllerRealization realization;
  std::string symbol;  // C++ namespace of the generated tables, e.g. paper_50hz
};

using Progress = std::function<void(const std::string&)>;

[[nodiscard]] DesignResult run_design(const DesignSpec& spec, const Progress& progress = {});

// "paper-50hz" -> "paper_50hz"
[[nodiscard]] std::string symbol_name(const std::string& design_name);

}  // namespace nanoservo::design::model
