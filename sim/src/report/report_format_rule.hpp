#pragma once
// The rule for the fixed-point build (tools/design/README.md, "Acceptance bounds"), "the Q31
// figures must be within 10 % (or 1 nm) of the float32 ones", applied to e_m and L2[e] of every
// (scenario, case, antiwindup mode, stage) that `nanoservo sim --all` runs in both formats, and the
// report section that shows it with the evidence of each miss (where e_m sits, how many window
// samples clipped).
#include <string>
#include <vector>

#include "report_runs.hpp"
#include "run.hpp"

namespace nanoservo::sim::report {

inline constexpr double kFormatRuleRelative = 0.10;  // "within 10 %"
inline constexpr double kFormatRuleFloorNm = 1.0;    // "(or 1 nm)"

// One index of one pair: met when |q31 - f32| <= max(0.10 |f32|, 1 nm). A non-finite value
// never meets it.
struct FormatRuleCheck {
  double f32_nm = 0.0;
  double q31_nm = 0.0;
  double difference_nm = 0.0;  // q31 - f32
  double relative = 0.0;       // (q31 - f32) / |f32|; infinite or NaN when f32 is 0
  double allowed_nm = 0.0;     // max(0.10 |f32|, 1 nm)
  bool met = false;
};
FormatRuleCheck apply_format_rule(double f32_nm, double q31_nm);

// Why a pair's indices cannot be compared ("q31 diverged: ...", "f32 supervisor fault ...",
// "q31 non-finite controller state"), empty when both runs ran their window normally.
std::string not_comparable_reason(const Metrics& f32, const Metrics& q31);

struct FormatPair {
  Key f32_key;  // the q31 run has the same key with numeric "q31"
  const RunResult* f32 = nullptr;
  const RunResult* q31 = nullptr;
  std::string not_comparable;  // empty when comparable
  FormatRuleCheck e_m;
  FormatRuleCheck l2;
  bool met() const { return not_comparable.empty() && e_m.met && l2.met; }
};

// Every key run in both formats, in the table's order.
std::vector<FormatPair> format_pairs(const RunTable& runs);

// The report's "Q31 against float32" section.
std::string format_rule_markdown(const RunTable& runs);

}  // namespace nanoservo::sim::report
