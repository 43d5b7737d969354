#pragma once
// Pole/zero pairing and ordering of one block into second-order sections (README.md, rules 1-2).
//
// A block arrives as a discrete zero-pole-gain model in the z-plane (lti::ZeroPoleGain,
// H(z) = k Π(z − q)/Π(z − p), relative degree >= 0). Written in z^-1,
//   H = k · z^-d · Π(1 − q z^-1) / Π(1 − p z^-1),   d = #poles − #zeros,
// so every factor is one numerator or denominator "slot" of a section and the pure delays d
// fill numerator slots. Roots at z = 0 are factors equal to 1 and only change d.
//
// PAIRING RULE (documented in README.md of tools/design/realize):
//  1. Complex poles stay with their conjugate. Real poles are paired with the real pole next to
//     them in distance to the unit circle (the two closest together, as in zp2sos).
//  2. Pole groups are visited from the one closest to the unit circle outward; each takes the
//     still unused zeros nearest to its poles (a complex zero brings its conjugate, a real zero
//     may be joined by the next nearest real zero). Close pole/zero pairs keep the peak gain and
//     the roundoff gain of the critical sections small.
//  3. Zeros left over form pole-free sections; delays fill the free numerator slots of the
//     earliest sections, then pole-free {0, 1, 0} sections.
//  4. ORDER: pole-free sections first, then by decreasing distance of the poles from the unit
//     circle, so the sections closest to the circle (near-DC poles, the internal model) come
//     last. With peak (L1) scaling this keeps the large-gain sections at the end, where their
//     output is the block output itself (Jackson's ordering rule for L-infinity scaling).
//  Two real poles within kNearDcDistance of z = 1 are never realized as one direct-form
//  section (tools/design/README.md, "Word length"): see structure.hpp.
#include <complex>
#include <vector>

#include "nanoservo/design/lti/transfer_function.hpp"

namespace nanoservo::design::realize {

using Complex = std::complex<double>;

// One section in double precision, before any structure is chosen:
//   H_i(z) = gain · z^-delays · Π(1 − q z^-1) / Π(1 − p z^-1)
// poles: 0, 1 or 2 (a conjugate pair or real); zeros + delays <= 2.
struct SectionPlan {
  std::vector<Complex> poles;
  std::vector<Complex> zeros;
  int delays = 0;
  double gain = 1.0;
  bool internal_model = false;  // a pole pair on the unit circle (exactly, within 1e-9)
};

struct BlockPlan {
  std::vector<SectionPlan> sections;  // in cascade order
};

// A block's pole-zero model with the roots cleaned: exact conjugate pairs, real roots real,
// unit-circle pairs snapped to |p| = 1, roots at z = 0 removed (kept in `delay`).
struct CleanZpk {
  double gain = 0.0;  // the z^-1-form leading coefficient k
  int delay = 0;      // d = #poles − #zeros (counting the removed roots at z = 0)
  std::vector<Complex> zeros;
  std::vector<Complex> poles;
};

inline constexpr double kUnitCircleTolerance = 1e-9;
inline constexpr double kNearDcDistance = 1e-3;  // |1 − p| below this: "near-DC" pole

// Throws std::invalid_argument (naming `block`) for an improper model, unmatched conjugates,
// non-finite values or a pole outside the unit circle.
CleanZpk clean_zpk(const lti::ZeroPoleGain& zpk, const char* block);

// The pairing and ordering rule above. Throws std::invalid_argument if more than
// `max_sections` sections would be needed.
BlockPlan plan_sections(const CleanZpk& zpk, int max_sections);

// Splits section `index` (two real poles) into two first-order sections, each pole taking its
// nearest zero/delay slot; used when no structure holds the pair (structure.hpp).
void split_section(BlockPlan& plan, std::size_t index);

// For a full block (no section left to split into): section `index` holds two real poles that
// no structure holds together (a double pole near z = 1 keeps only √u of its relative precision
// in any second-order form, 2.4e-4 in float32); its pole nearer the circle trades places with
// the block's real pole farthest from the circle, so each section has two well-separated
// roots. The sections are ordered again and the block gain goes to the front section. Returns
// false (plan unchanged) when there is no such partner.
bool pair_apart(BlockPlan& plan, std::size_t index);

// H(e^{jω}) of the plan, or of one section, evaluated from the roots (ω in rad/sample).
Complex evaluate(const SectionPlan& section, double omega);
Complex evaluate(const BlockPlan& plan, double omega);
Complex evaluate(const CleanZpk& zpk, double omega);

// Distance of a section's poles from the unit circle (1 − max|p|); 1 for a pole-free section.
double unit_circle_distance(const SectionPlan& section);

}  // namespace nanoservo::design::realize
