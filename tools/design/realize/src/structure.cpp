#include "nanoservo/design/realize/structure.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace nanoservo::design::realize {
namespace {

// Worst error after matching each designed root to its nearest unused realized root. Designed
// roots at z = 0 have no realized counterpart reported and are skipped.
double worst_root_error(const std::vector<Complex>& designed, std::vector<Complex> realized) {
  double worst = 0.0;
  for (Complex d : designed) {
    if (d == Complex(0.0, 0.0)) continue;
    std::size_t best = realized.size();
    double best_error = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < realized.size(); ++i) {
      const double e = relative_pole_error(realized[i], d);
      if (e < best_error) {
        best = i;
        best_error = e;
      }
    }
    if (best == realized.size()) return std::numeric_limits<double>::infinity();
    realized.erase(realized.begin() + static_cast<std::ptrdiff_t>(best));
    worst = std::max(worst, best_error);
  }
  return worst;
}

const char* status_text(numeric::QuantizeStatus s) {
  switch (s) {
    case numeric::QuantizeStatus::kOk:
      return "ok";
    case numeric::QuantizeStatus::kNotFinite:
      return "non-finite coefficient";
    case numeric::QuantizeStatus::kOutOfRange:
      return "coefficient out of the format's range";
    case numeric::QuantizeStatus::kBadLayout:
      return "bad section layout";
    case numeric::QuantizeStatus::kInexactExponent:
      return "bad exponent";
  }
  return "?";
}

bool near_dc_real_pair(const SectionPlan& s) {
  if (s.poles.size() != 2 || s.poles[0].imag() != 0.0) return false;
  return std::abs(1.0 - s.poles[0]) < kNearDcDistance &&
         std::abs(1.0 - s.poles[1]) < kNearDcDistance;
}

}  // namespace

const char* format_name(Format f) {
  return f == Format::kF32 ? "f32" : "q31";
}

const char* kind_name(SectionKind kind) {
  switch (kind) {
    case SectionKind::kBiquad:
      return "biquad";
    case SectionKind::kDelta1:
      return "delta1";
    case SectionKind::kDelta2:
      return "delta2";
  }
  return "?";
}

SectionChoice evaluate_structure(const SectionPlan& section, SectionKind kind, Format format,
                                 const StructureTolerance& tolerance) {
  SectionChoice c;
  c.kind = kind;
  c.exact = section_coefficients(section, kind);
  numeric::QuantizeStatus status;
  if (format == Format::kF32) {
    status = numeric::quantize(c.exact, c.f32);
    if (status == numeric::QuantizeStatus::kOk) c.realized = numeric::dequantize(c.f32);
  } else {
    status = numeric::quantize(c.exact, c.q31);
    if (status == numeric::QuantizeStatus::kOk) c.realized = numeric::dequantize(c.q31);
  }
  if (status != numeric::QuantizeStatus::kOk) {
    c.pole_error = c.zero_error = std::numeric_limits<double>::infinity();
    c.failure =
        std::string(kind_name(kind)) + " in " + format_name(format) + ": " + status_text(status);
    return c;
  }
  c.pole_error = worst_root_error(section.poles, section_poles(c.realized));
  c.zero_error = worst_root_error(section.zeros, section_zeros(c.realized));
  c.meets = c.pole_error <= tolerance.pole && c.zero_error <= tolerance.zero;
  if (!c.meets) {
    c.failure = std::string(kind_name(kind)) + " in " + format_name(format) +
                ": realized pole error " + std::to_string(c.pole_error) + ", zero error " +
                std::to_string(c.zero_error);
  }
  return c;
}

std::vector<SectionKind> candidate_structures(const SectionPlan& s) {
  if (s.internal_model) return {SectionKind::kDelta2};
  // Zeros on the unit circle (θ1's Λ_d zeros, which cancel the internal model's poles in
  // θ̃1 = θ1 (1 − F)^-1): δ form as well, so they move no more than the poles do.
  if (s.zeros.size() == 2 && s.zeros[0].imag() != 0.0 &&
      std::abs(std::abs(s.zeros[0]) - 1.0) <= kUnitCircleTolerance) {
    return {SectionKind::kDelta2};
  }
  const bool first_order =
      s.poles.size() <= 1 && s.zeros.size() + static_cast<std::size_t>(s.delays) <= 1;
  std::vector<SectionKind> out;
  if (!near_dc_real_pair(s)) out.push_back(SectionKind::kBiquad);
  out.push_back(first_order ? SectionKind::kDelta1 : SectionKind::kDelta2);
  return out;
}

std::string describe_poles(const SectionPlan& section) {
  std::ostringstream s;
  s.precision(4);
  s << "poles";
  for (Complex p : section.poles) {
    if (p.imag() < 0.0) continue;  // the conjugate says nothing new
    s << " {|p| " << std::abs(p) << ", arg " << std::arg(p) << " rad, |1-p| " << std::abs(1.0 - p)
      << "}";
  }
  if (section.poles.empty()) s << " none";
  s << ", gain " << section.gain;
  return s.str();
}

SectionChoice choose_structure(const SectionPlan& section, Format format,
                               const StructureTolerance& tolerance) {
  SectionChoice best;
  bool have = false;
  std::string tried;
  for (SectionKind kind : candidate_structures(section)) {
    SectionChoice c = evaluate_structure(section, kind, format, tolerance);
    if (c.meets) return c;
    tried += (tried.empty() ? "" : "; ") + c.failure;
    if (!have ||
        std::max(c.pole_error, c.zero_error) < std::max(best.pole_error, best.zero_error)) {
      best = c;
      have = true;
    }
  }
  // The refusal names every structure tried and what it had to hold.
  best.failure = "no structure holds the section (" + describe_poles(section) + "): " + tried;
  return best;
}

}  // namespace nanoservo::design::realize
