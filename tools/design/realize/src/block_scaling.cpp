#include "block_scaling.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace nanoservo::design::realize::detail {
namespace {

// Re-plans of the sections (splits, gain moves, re-pairings) before realize stops trying.
constexpr int kMaxReplanAttempts = 16;

// L1 norms of every node (impulse response of the prefix) for the prefixes whose poles are all
// at least kL1PoleMargin inside the circle; -1 where not applicable.
std::vector<double> prefix_l1_norms(const BlockPlan& plan) {
  std::vector<double> l1(plan.sections.size(), -1.0);
  double rho = 0.0;
  std::size_t applicable = 0;
  for (const SectionPlan& s : plan.sections) {
    if (1.0 - unit_circle_distance(s) > 1.0 - kL1PoleMargin) break;
    rho = std::max(rho, 1.0 - unit_circle_distance(s));
    ++applicable;
  }
  if (applicable == 0) return l1;
  BlockPlan prefix;
  prefix.sections.assign(plan.sections.begin(),
                         plan.sections.begin() + static_cast<std::ptrdiff_t>(applicable));
  detail::DoubleCascade cascade = detail::exact_cascade(prefix);
  // Until the slowest mode has decayed by e^-40 (ρ^N < 4e-18), at least 64 samples.
  const std::size_t n = std::max<std::size_t>(
      64, static_cast<std::size_t>(
              std::ceil(40.0 / std::max(-std::log(std::max(rho, 1e-300)), 1e-300))) +
              8);
  std::vector<double> sums(applicable, 0.0);
  for (std::size_t k = 0; k < std::min<std::size_t>(n, 4000000); ++k) {
    double x = k == 0 ? 1.0 : 0.0;
    for (std::size_t i = 0; i < applicable; ++i) {
      x = cascade.sections[i].step(x);
      sums[i] += std::abs(x);
    }
  }
  for (std::size_t i = 0; i < applicable; ++i) l1[i] = sums[i];
  return l1;
}

// Section gains of the normalized cascade (node full scales in[0..S]) and per format.
SectionPlan normalized(const SectionPlan& s, double fs_in, double fs_out) {
  SectionPlan t = s;
  t.gain = s.gain * fs_in / fs_out;
  return t;
}

constexpr double kGainNudge = 1.0 - 0x1p-10;

// A pole- and zero-free section of unit physical gain at the end of the block: its normalized
// gain is the power of two between the node in front of it and the block output.
void append_gain_section(BlockPlan& plan) {
  SectionPlan gain;
  gain.gain = 1.0;
  plan.sections.push_back(gain);
}

// Whether some candidate structure of the section quantizes into the Q31 format's range.
bool q31_gain_fits(const SectionPlan& s) {
  for (SectionKind kind : candidate_structures(s)) {
    SectionQ31 q;
    if (numeric::quantize(section_coefficients(s, kind), q) == numeric::QuantizeStatus::kOk)
      return true;
  }
  return false;
}

// One block's scaling in progress: the node full scales and section reports for the current
// bound of its input.
struct BlockScaling {
  std::size_t b = 0;
  std::size_t count = 0;        // sections in the block's plan
  std::vector<double> l1;       // prefix_l1_norms of the plan
  double input_bound = 0.0;     // the stated bound of the block's input for rule (a)
  double floor_bound = 0.0;     // below which the bound is not halved
  std::vector<double> node_fs;  // node full scales, in[0..count]
  std::vector<SectionReport> sections;
};

// Section i's normalized plan with its output node coarsened by `factor`.
SectionPlan raised(const BlockScaling& bs, std::size_t i, double factor) {
  return normalized(bs.sections[i].plan, bs.node_fs[i], bs.node_fs[i + 1] * factor);
}

// Section i's node bound by rule (a), (b) or the simulated peak, and its output node's full
// scale (node_fs[i + 1]).
SectionReport bound_section_node(BlockScaling& bs, std::size_t i, const AttemptBounds& bounds,
                                 const RealizationOptions& options, const BlockPlan& plan) {
  const std::size_t b = bs.b;
  const std::size_t count = bs.count;
  const std::vector<double>& l1 = bs.l1;
  const double input_bound = bs.input_bound;
  std::vector<double>& node_fs = bs.node_fs;
  const std::vector<DoubleRunResult>& runs = bounds.runs;
  const std::array<std::vector<double>, 2>& measurement_l1 = bounds.measurement_l1;
  const double measurement_bound_um = bounds.measurement_bound_um;
  const std::array<double, 5>& in_fs = bounds.in_fs;
  const std::array<double, 5>& out_fs = bounds.out_fs;
  SectionReport s;
  s.plan = plan.sections[i];
  for (const detail::DoubleRunResult& run : runs)
    s.node_peak = std::max(s.node_peak, run.node_peaks[b][i]);
  s.l1_applicable = l1[i] >= 0.0;
  s.node_l1_bound = s.l1_applicable ? l1[i] * in_fs[b] : 0.0;
  s.block_output = i + 1 == count;
  if (s.l1_applicable && b == 0) {
    // K's input e is clipped only at the error full scale, and K's high-frequency gain
    // times that would already exceed u_lin's full scale; its nodes hold the L1 norm
    // times the stated error bound (or the simulated error peak, if larger), and the
    // closed-loop bound (b) with its margin if that is larger still.
    s.node_l1_bound = l1[i] * input_bound;
    s.node_measurement_l1 = measurement_l1[b][i];
    const double closed =
        s.node_peak +
        (std::isfinite(s.node_measurement_l1) ? s.node_measurement_l1 * measurement_bound_um : 0.0);
    s.node_bound = std::max(s.node_l1_bound, options.node_margin * closed);
    node_fs[i + 1] = pow2_ceil(s.node_bound);
  } else if (s.l1_applicable) {
    // Internal model: u_lin − u_d is saturated at the voltage full scale. θ blocks: ũ is
    // bounded by the stated excess bound.
    s.node_l1_bound = l1[i] * input_bound;
    s.node_bound = s.node_l1_bound;
    node_fs[i + 1] = pow2_ceil(s.node_bound);
  } else if (b < 2) {
    s.node_measurement_l1 = measurement_l1[b][i];
    // An unstable loop has no closed-loop bound; it is refused, scale by the peak.
    s.node_bound = std::isfinite(s.node_measurement_l1)
                       ? s.node_peak + s.node_measurement_l1 * measurement_bound_um
                       : s.node_peak;
    node_fs[i + 1] = pow2_ceil(options.node_margin * s.node_bound);
  } else {
    // θ blocks have stable poles (realize/README.md, rule 4): (a) applies unless a pole is within
    // kL1PoleMargin of the circle, which leaves only the simulated peak.
    s.node_bound = s.node_peak;
    node_fs[i + 1] = pow2_ceil(options.node_margin * s.node_bound);
  }
  if (s.block_output) {
    if (!s.l1_applicable || s.node_bound > out_fs[b]) s.node_bound = s.node_peak;
    node_fs[i + 1] = out_fs[b];
  }
  return s;
}

// Every node's bound and full scale for the block's current input bound.
void bound_nodes(BlockScaling& bs, const AttemptBounds& bounds, const RealizationOptions& options,
                 const BlockPlan& plan) {
  bs.node_fs.assign(bs.count + 1, 0.0);
  bs.node_fs[0] = bounds.in_fs[bs.b];
  bs.sections.clear();
  for (std::size_t i = 0; i < bs.count; ++i) {
    bs.sections.push_back(bound_section_node(bs, i, bounds, options, plan));
  }
}

enum class GainFit { kFits, kReplanned, kBoundHalved };

// The last section, whose output node is the block's signal: a re-plan, a halved input bound,
// or a throw when its gain cannot fit.
GainFit fit_last_section(BlockScaling& bs, const AttemptBounds& bounds,
                         const RealizationOptions& options, Replan& replan,
                         const std::string& block_name) {
  const std::size_t b = bs.b;
  const std::size_t count = bs.count;
  const std::size_t i = count - 1;
  const std::vector<SectionReport>& sections = bs.sections;
  const std::vector<double>& node_fs = bs.node_fs;
  double& input_bound = bs.input_bound;
  const double floor_bound = bs.floor_bound;
  const std::array<double, 5>& out_fs = bounds.out_fs;
  std::array<BlockPlan, 5>& plans = replan.plans;
  std::array<bool, 5>& nudged = replan.nudged;
  const int attempt = replan.attempt;
  const SectionPlan& plan = sections[i].plan;
  if (!q31_gain_fits(raised(bs, i, 1.0)) && plan.poles.size() == 2 && plan.poles[0].imag() == 0.0 &&
      count < kMaxSections && attempt < kMaxReplanAttempts) {
    split_section(plans[b], i);
    return GainFit::kReplanned;
  }
  // Non-first sections have unit physical gain, so the last one's normalized gain is
  // a power of two, and 2^k needs exponent k + 1 (a mantissa holds at most 2^31 − 1):
  // gain 4 is just outside the δ range |c| < 4 and costs a biquad one bit of its
  // poles. Moving a factor 1 − 2^-10 into the section in front (whose output node
  // still holds its bound / (1 − 2^-10)) takes the gain below the power of two.
  const bool meets_now =
      choose_structure(raised(bs, i, 1.0), Format::kQ31, options.tolerance).meets;
  if (!meets_now && i >= 1 && !nudged[b] && attempt < kMaxReplanAttempts) {
    SectionPlan t = raised(bs, i, 1.0);
    t.gain *= kGainNudge;
    if (choose_structure(t, Format::kQ31, options.tolerance).meets) {
      plans[b].sections[i].gain *= kGainNudge;
      plans[b].sections[i - 1].gain /= kGainNudge;
      nudged[b] = true;
      return GainFit::kReplanned;
    }
  }
  if (!q31_gain_fits(raised(bs, i, 1.0)) && b != 1 && 0.5 * input_bound >= floor_bound) {
    input_bound *= 0.5;
    return GainFit::kBoundHalved;
  }
  // The block output's full scale is fixed (ControllerScaling), so the last section
  // takes whatever gain its input node leaves it. When that gain costs its poles the
  // root tolerance (a δ coefficient reaches 4, or a biquad's postShift eats the bits of
  // a1, a2 near z = 1), a pure power-of-two gain section is appended: the section in
  // front becomes an inner one whose output node is coarsened until it meets the
  // tolerance, and the gain section, without poles or zeros, is exact in both formats.
  if (!plan.poles.empty() && count < kMaxSections && attempt < kMaxReplanAttempts && !meets_now) {
    append_gain_section(plans[b]);
    return GainFit::kReplanned;
  }
  if (!q31_gain_fits(raised(bs, i, 1.0))) {
    throw std::invalid_argument("block " + block_name +
                                ": its last section's gain does not fit "
                                "the Q31 formats with every node at its bound (output full scale " +
                                fmt(out_fs[b]) + ", input node full scale " + fmt(node_fs[i]) +
                                ", input bound " + fmt(input_bound) + ")");
  }
  return GainFit::kFits;
}

// An inner section's output node, coarsened by powers of two until the section meets the root
// tolerance in Q31 or, failing that, until its gain fits the format at all.
void coarsen_inner_node(BlockScaling& bs, std::size_t i, const RealizationOptions& options) {
  double factor = 1.0;
  while (factor < 0x1p60 &&
         !choose_structure(raised(bs, i, factor), Format::kQ31, options.tolerance).meets) {
    factor *= 2.0;
  }
  if (!(factor < 0x1p60)) {
    factor = 1.0;
    while (factor < 0x1p60 && !q31_gain_fits(raised(bs, i, factor))) factor *= 2.0;
  }
  bs.node_fs[i + 1] *= factor;
}

// Gains that do not fit the Q31 formats move toward the OUTPUT: a section whose normalized
// coefficients are out of range, or (a Q31 biquad shares one exponent, the CMSIS postShift,
// between its gain-scaled numerator and its denominator) whose poles lose the root tolerance to
// a large gain, coarsens its output node by powers of two. A coarser node cannot overflow; no
// node is made finer than its bound.
GainFit fit_gains(BlockScaling& bs, const AttemptBounds& bounds, const RealizationOptions& options,
                  Replan& replan, const std::string& block_name) {
  for (std::size_t i = 0; i + 1 < bs.count; ++i) coarsen_inner_node(bs, i, options);
  if (bs.count == 0) return GainFit::kFits;
  return fit_last_section(bs, bounds, options, replan, block_name);
}

// Node bounds and gain moves, again with a halved input bound while the last section's gain
// does not fit. Returns true when the block was re-planned.
bool scale_nodes(BlockScaling& bs, const AttemptBounds& bounds, const RealizationOptions& options,
                 Replan& replan, const std::string& block_name) {
  for (;;) {
    bound_nodes(bs, bounds, options, replan.plans[bs.b]);
    const GainFit fit = fit_gains(bs, bounds, options, replan, block_name);
    if (fit != GainFit::kBoundHalved) return fit == GainFit::kReplanned;
  }
}

// The scaled sections into the report, each with its structure in both formats; a section no
// structure holds is split or re-paired instead (returns true: the block was re-planned).
bool choose_structures(BlockReport& rep, const BlockScaling& bs, const AttemptBounds& bounds,
                       const RealizationOptions& options, Replan& replan) {
  const std::size_t b = bs.b;
  const std::size_t count = bs.count;
  const std::vector<SectionReport>& sections = bs.sections;
  const std::vector<double>& node_fs = bs.node_fs;
  const double input_bound = bs.input_bound;
  const std::array<double, 5>& in_fs = bounds.in_fs;
  std::array<BlockPlan, 5>& plans = replan.plans;
  std::array<bool, 5>& nudged = replan.nudged;
  std::array<bool, 5>& paired_apart = replan.paired_apart;
  const int attempt = replan.attempt;
  rep.input_bound = input_bound;
  std::vector<double> scales{in_fs[b]};
  for (std::size_t i = 0; i < count; ++i) {
    rep.sections.push_back(sections[i]);
    scales.push_back(node_fs[i + 1]);
  }
  const std::size_t total = rep.sections.size();
  for (std::size_t i = 0; i < total; ++i) {
    SectionReport& s = rep.sections[i];
    s.node_full_scale = scales[i + 1];
    const SectionPlan q = normalized(s.plan, scales[i], scales[i + 1]);
    SectionPlan f = q;
    if (i == 0) f.gain /= scales[0];
    if (i + 1 == total) f.gain *= scales[total];
    s.f32 = choose_structure(f, Format::kF32, options.tolerance);
    s.q31 = choose_structure(q, Format::kQ31, options.tolerance);
    const bool fails = !s.f32.meets || !s.q31.meets;
    if (fails && s.plan.poles.size() == 2 && s.plan.poles[0].imag() == 0.0 &&
        total < kMaxSections && attempt < kMaxReplanAttempts) {
      split_section(plans[b], i);
      return true;
    }
    // No section left to split into: pair each of the two poles with a distant real pole.
    if (fails && total == kMaxSections && !paired_apart[b] && attempt < kMaxReplanAttempts &&
        pair_apart(plans[b], i)) {
      paired_apart[b] = true;
      nudged[b] = false;  // the gains were reset to the front section
      return true;
    }
  }
  return false;
}

}  // namespace

double pow2_ceil(double v) {
  if (!(v > 0.0)) return 1.0;
  return std::exp2(std::ceil(std::log2(v)));
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}

bool scale_block(std::size_t b, const AttemptBounds& bounds, const RealizationOptions& options,
                 Replan& replan, BlockReport& rep) {
  rep.input_full_scale = bounds.in_fs[b];
  rep.output_full_scale = bounds.out_fs[b];
  rep.sections.clear();
  BlockScaling bs;
  bs.b = b;
  bs.l1 = prefix_l1_norms(replan.plans[b]);
  bs.count = replan.plans[b].sections.size();
  // The stated bound of the block's input for rule (a): K's error and θ's excess start at the
  // options (or the simulated peaks, if larger) and are halved while the block's gains do not
  // fit, down to the floor; the bound used is reported (design.json).
  bs.input_bound = b == 0   ? bounds.error_bound_um
                   : b == 1 ? bounds.in_fs[b]
                            : bounds.excess_bound_v;
  bs.floor_bound = b == 0   ? bounds.error_bound_floor_um
                   : b == 1 ? bounds.in_fs[b]
                            : bounds.excess_bound_floor_v;
  if (scale_nodes(bs, bounds, options, replan, rep.name)) return true;
  return choose_structures(rep, bs, bounds, options, replan);
}

}  // namespace nanoservo::design::realize::detail
