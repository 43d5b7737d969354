#pragma once
// Structure choice per section and per numeric format, by a measured criterion (README.md rule 3,
// tools/design/README.md, "Word length"): quantize the candidate with the kernels' own quantizer
// (numeric/quantize.hpp), dequantize, solve for the realized poles and zeros and compare them with
// the designed ones.
//
// ERROR MEASURE: relative error of the continuous-time equivalent root, |ln p̂ − ln p| / |ln p|.
// For a pole near z = 1 this is the relative error of 1 − p (of the time constant); on the unit
// circle it is the relative frequency error; it is scale-free over the whole z-plane.
//
// RULE: candidates in order of kernel cost, the first whose worst pole and zero errors are both
// within tolerance wins:
//   internal-model pair (on the unit circle)   kDelta2 only (c1 = c0 exactly)
//   zero pair on the unit circle (θ1's Λ_d)     kDelta2 only
//   at most one pole and one numerator slot    kBiquad, kDelta1
//   otherwise                                   kBiquad, kDelta2
// kBiquad is never a candidate for two real poles within kNearDcDistance of z = 1
// (tools/design/README.md, "Word length": 1 + a1 + a2 rounds to a root outside the circle),
// whatever the measurement says. If no candidate meets the tolerance the most accurate one is
// returned with meets = false; the caller splits two real poles into first-order sections or
// refuses the design.
#include <string>

#include "nanoservo/design/realize/section_math.hpp"
#include "nanoservo/design/realize/section_plan.hpp"

namespace nanoservo::design::realize {

enum class Format { kF32 = 0, kQ31 = 1 };
const char* format_name(Format f);
const char* kind_name(SectionKind kind);

struct StructureTolerance {
  double pole = 1e-4;  // relative error of ln p
  double zero = 1e-4;  // relative error of ln q
};

struct SectionChoice {
  SectionKind kind = SectionKind::kBiquad;
  numeric::SectionDouble exact;     // coefficients before quantization
  SectionF32 f32;                   // valid when format == kF32
  SectionQ31 q31;                   // valid when format == kQ31
  numeric::SectionDouble realized;  // dequantized: what the kernel computes with
  double pole_error = 0.0;          // worst relative ln-error over the poles
  double zero_error = 0.0;
  bool meets = false;
  std::string failure;  // why, when !meets or quantization failed
};

// Quantizes one candidate structure and measures it.
SectionChoice evaluate_structure(const SectionPlan& section, SectionKind kind, Format format,
                                 const StructureTolerance& tolerance);

std::vector<SectionKind> candidate_structures(const SectionPlan& section);

// Radius, angle and distance to z = 1 of the section's poles, and its gain (refusal reasons).
std::string describe_poles(const SectionPlan& section);

// The rule above. When nothing meets the tolerance, `failure` lists every structure tried.
SectionChoice choose_structure(const SectionPlan& section, Format format,
                               const StructureTolerance& tolerance);

}  // namespace nanoservo::design::realize
