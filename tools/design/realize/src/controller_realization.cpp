#include "nanoservo/design/realize/controller_realization.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "block_scaling.hpp"
#include "loop_simulation.hpp"
#include "nanoservo/design/realize/delta_system.hpp"

namespace nanoservo::design::realize {
namespace {

using detail::fmt;
using detail::pow2_ceil;

constexpr std::array<const char*, 5> kBlockNames = {"k", "internal_model", "theta1", "theta2",
                                                    "theta2_wp"};
constexpr std::array<const char*, 5> kInputs = {"e", "u_lin - u_d", "u_tilde", "u_tilde",
                                                "u_tilde"};
constexpr std::array<const char*, 5> kOutputs = {"u_lin", "u", "u_d (next sample)",
                                                 "y_d (next sample)", "y_d (next sample, W-P)"};
constexpr double kMicro = 1e6;  // m -> µm
// Firmware units and the stored form (z·θ for the θ blocks).
CleanZpk prepare_block(const lti::ZeroPoleGain& zpk, std::size_t index) {
  CleanZpk c = clean_zpk(zpk, kBlockNames[index]);
  if (index == 0) c.gain /= kMicro;                // V/m -> V/µm
  if (index == 3 || index == 4) c.gain *= kMicro;  // m/V -> µm/V
  if (index >= 2) {
    if (c.delay < 1) {
      throw std::invalid_argument(std::string("block ") + kBlockNames[index] +
                                  ": not strictly proper; the firmware stores z·θ and needs θ "
                                  "strictly proper");
    }
    c.delay -= 1;
  }
  return c;
}

double frequency_hz_of(double omega, double fs) {
  return omega * fs / (2.0 * std::numbers::pi);
}

// Inside the band |f − k·f0| < fraction·k·f0 around a harmonic the internal model holds, where
// the block responses are infinite or zero and relative errors mean nothing.
bool near_internal_model(const RealizationInput& in, double hz, double fraction) {
  for (const int k : in.internal_model_harmonics) {
    const double fk = k * in.internal_model_frequency_hz;
    if (std::abs(hz - fk) < fraction * fk) return true;
  }
  return false;
}

std::vector<double> analysis_grid(double fs) {
  std::vector<double> w;
  const double lo = 2.0 * std::numbers::pi * 0.01 / fs;
  const double hi = 0.999 * std::numbers::pi;
  for (int i = 0; i < 600; ++i) w.push_back(lo * std::pow(hi / lo, i / 599.0));
  return w;
}

// Realized block as δ elements in firmware units.
std::vector<DeltaElement> realized_elements(const BlockReport& b, Format f) {
  std::vector<DeltaElement> out;
  for (const SectionReport& s : b.sections) {
    out.push_back(section_state_space(f == Format::kF32 ? s.f32.realized : s.q31.realized));
  }
  if (f == Format::kQ31 && !out.empty()) {
    out.front().b /= b.input_full_scale;
    out.front().d /= b.input_full_scale;
    out.back().c *= b.output_full_scale;
    out.back().d *= b.output_full_scale;
  }
  return out;
}

Complex realized_response(const BlockReport& b, Format f, double omega) {
  Complex h(1.0, 0.0);
  for (const SectionReport& s : b.sections) {
    h *= section_response(f == Format::kF32 ? s.f32.realized : s.q31.realized, omega);
  }
  if (f == Format::kQ31) h *= b.output_full_scale / b.input_full_scale;
  return h;
}

Complex plant_response_um(const RealizationInput& in, double omega) {
  const Complex z = std::polar(1.0, omega);
  const Eigen::Index n = in.plant.A.rows();
  Eigen::MatrixXcd m = z * Eigen::MatrixXcd::Identity(n, n) - in.plant.A.cast<Complex>();
  const Eigen::VectorXcd x = m.partialPivLu().solve(in.plant.B.cast<Complex>());
  const Complex g = (in.plant.C.cast<Complex>() * x)(0) + in.plant.D(0, 0);
  return kMicro * g * std::polar(1.0, -omega * in.computation_delay_samples);
}

struct Lemma2 {
  double excluding_band = 0.0;
  double full = 0.0;
};

// (13) as θ2 = G (1 + M θ1) with M = (1 − F)^-1 the internal-model block, G the plant with the
// computation delay; θ blocks are stored as z·θ.
template <class Response>
Lemma2 lemma2_residual(const RealizationInput& in, const RealizationOptions& o, Response&& h) {
  Lemma2 r;
  for (double w : analysis_grid(in.sample_rate_hz)) {
    const Complex zinv = std::polar(1.0, -w);
    const Complex m = h(1, w);
    const Complex theta1 = zinv * h(2, w);
    const Complex theta2 = zinv * h(3, w);
    const Complex rhs = plant_response_um(in, w) * (1.0 + m * theta1);
    const double rel = std::abs(theta2 - rhs) / std::abs(rhs);
    if (!std::isfinite(rel)) continue;
    r.full = std::max(r.full, rel);
    if (!near_internal_model(in, frequency_hz_of(w, in.sample_rate_hz), o.lemma2_band_fraction)) {
      r.excluding_band = std::max(r.excluding_band, rel);
    }
  }
  return r;
}

// The unquantized loop: the sections of K (plans[0]) and of the internal model (plans[1]) as
// exact δ-form elements, then the computation delay and the ZOH plant (µm). The first
// `plans[0].sections.size() + plans[1].sections.size()` elements are the sections.
std::vector<DeltaElement> exact_loop_chain(const RealizationInput& in,
                                           const std::array<BlockPlan, 5>& plans) {
  std::vector<DeltaElement> chain;
  for (std::size_t b = 0; b < 2; ++b) {
    for (const SectionPlan& s : plans[b].sections) {
      const bool first_order =
          s.poles.size() <= 1 && s.zeros.size() + static_cast<std::size_t>(s.delays) <= 1;
      chain.push_back(section_state_space(
          section_coefficients(s, first_order ? SectionKind::kDelta1 : SectionKind::kDelta2)));
    }
  }
  for (int d = 0; d < in.computation_delay_samples; ++d) chain.push_back(delay_element());
  chain.push_back(from_state_space(in.plant, kMicro));
  return chain;
}

double max_pole_radius(const Eigen::MatrixXd& a_delta) {
  double radius = 0.0;
  for (Complex p : delta_poles(a_delta)) radius = std::max(radius, std::abs(p));
  return radius;
}

// Largest closed-loop pole radius of the unquantized loop (exact δ-form sections).
double designed_closed_loop_radius(const RealizationInput& in,
                                   const std::array<BlockPlan, 5>& plans) {
  return max_pole_radius(interconnect(exact_loop_chain(in, plans), true).a_delta);
}

// Scaling rule (b): ||T_n||_1 from a perturbation n added to the measurement (µm) to every
// section output of K (index 0) and of the internal model (index 1), in the linear closed loop
// of the exact sections, the ZOH plant and the computation delay (impulse response in δ form
// until the slowest mode has decayed by e^-40). +inf for every node if the loop is unstable.
std::array<std::vector<double>, 2> closed_loop_measurement_l1(
    const RealizationInput& in, const std::array<BlockPlan, 5>& plans) {
  const std::vector<DeltaElement> chain = exact_loop_chain(in, plans);
  const std::size_t nodes = plans[0].sections.size() + plans[1].sections.size();
  const DeltaLoop loop = interconnect(chain, true);
  const double radius = max_pole_radius(loop.a_delta);
  std::array<std::vector<double>, 2> out;
  out[0].assign(plans[0].sections.size(), std::numeric_limits<double>::infinity());
  out[1].assign(plans[1].sections.size(), std::numeric_limits<double>::infinity());
  if (!(radius < 1.0)) return out;
  const Eigen::Index n_col = static_cast<Eigen::Index>(chain.size() - 1);
  const auto rows = static_cast<Eigen::Index>(nodes);
  Eigen::VectorXd sums = loop.d_noise.block(0, n_col, rows, 1).cwiseAbs();
  Eigen::VectorXd x = loop.b_noise.col(n_col);
  const auto samples = static_cast<std::size_t>(
      std::min(4.0e6, std::ceil(40.0 / std::max(-std::log(radius), 1e-12)) + 64.0));
  const Eigen::MatrixXd c = loop.c_out.topRows(rows);
  for (std::size_t k = 0; k < samples; ++k) {
    sums += (c * x).cwiseAbs();
    x += loop.a_delta * x;
  }
  for (std::size_t j = 0; j < nodes; ++j) {
    const std::size_t k_count = plans[0].sections.size();
    (j < k_count ? out[0][j] : out[1][j - k_count]) = sums(static_cast<Eigen::Index>(j));
  }
  return out;
}

template <class Section>
CascadeCoefficients<Section> cascade_of(const BlockReport& b, Format f) {
  CascadeCoefficients<Section> c;
  c.section_count = static_cast<std::uint8_t>(b.sections.size());
  for (std::size_t i = 0; i < b.sections.size(); ++i) {
    if constexpr (std::is_same_v<Section, SectionF32>) {
      c.sections[i] = b.sections[i].f32.f32;
    } else {
      c.sections[i] = b.sections[i].q31.q31;
    }
  }
  (void)f;
  return c;
}

// A realized δ2 internal-model pair belongs to the harmonic nearest its frequency; the
// fundamental's also fills the single-model fields.
void record_internal_model_section(FormatVerification& v, const RealizationInput& in,
                                   double realized_hz) {
  const std::vector<int>& ks = in.internal_model_harmonics;
  if (v.harmonic_hz.empty()) {
    v.harmonic_hz.assign(ks.size(), std::numeric_limits<double>::quiet_NaN());
    v.harmonic_error_hz.assign(ks.size(), std::numeric_limits<double>::quiet_NaN());
  }
  std::size_t nearest = 0;
  for (std::size_t i = 0; i < ks.size(); ++i) {
    if (std::abs(realized_hz - ks[i] * in.internal_model_frequency_hz) <
        std::abs(realized_hz - ks[nearest] * in.internal_model_frequency_hz))
      nearest = i;
  }
  v.harmonic_hz[nearest] = realized_hz;
  v.harmonic_error_hz[nearest] = realized_hz - ks[nearest] * in.internal_model_frequency_hz;
  if (ks[nearest] == 1) {
    v.internal_model_hz = realized_hz;
    v.internal_model_error_hz = v.harmonic_error_hz[nearest];
  }
}

// Every harmonic must be realized, each within the format's target (tools/design/README.md,
// "Acceptance bounds"); a missing one is a failure (NaN never passes the comparison).
void check_internal_model_frequencies(FormatVerification& v, const RealizationInput& in,
                                      double im_target, const char* name) {
  const std::vector<int>& ks = in.internal_model_harmonics;
  if (v.harmonic_hz.empty()) {
    v.harmonic_hz.assign(ks.size(), std::numeric_limits<double>::quiet_NaN());
    v.harmonic_error_hz.assign(ks.size(), std::numeric_limits<double>::quiet_NaN());
  }
  if (ks.size() == 1) {
    if (!(std::abs(v.internal_model_error_hz) <= im_target)) {
      v.failures.push_back(std::string(name) + ": realized internal-model frequency error " +
                           fmt(v.internal_model_error_hz * 1e3) + " mHz exceeds " +
                           fmt(im_target * 1e3) + " mHz");
    }
    return;
  }
  for (std::size_t i = 0; i < ks.size(); ++i) {
    if (!(std::abs(v.harmonic_error_hz[i]) <= im_target)) {
      v.failures.push_back(std::string(name) +
                           ": realized internal-model frequency error of "
                           "harmonic " +
                           std::to_string(ks[i]) + " " + fmt(v.harmonic_error_hz[i] * 1e3) +
                           " mHz exceeds " + fmt(im_target * 1e3) + " mHz");
    }
  }
}

void verify_format(ControllerRealization& out, const RealizationOptions& o, Format f,
                   const std::vector<double>& u_double,
                   const std::array<detail::ReferenceRun, 2>& starts,
                   const detail::MeasurementModel& sensor) {
  FormatVerification& v = f == Format::kF32 ? out.verify_f32 : out.verify_q31;
  const RealizationInput& in = out.input;
  const char* name = format_name(f);
  // Per section.
  for (const BlockReport& b : out.blocks) {
    for (std::size_t i = 0; i < b.sections.size(); ++i) {
      const SectionChoice& c = f == Format::kF32 ? b.sections[i].f32 : b.sections[i].q31;
      if (!c.meets)
        v.failures.push_back(std::string(name) + " " + b.name + " section " + std::to_string(i) +
                             ": " + c.failure);
      for (Complex p : section_poles(c.realized))
        v.max_section_pole_radius = std::max(v.max_section_pole_radius, std::abs(p));
      if (b.sections[i].plan.internal_model) {
        record_internal_model_section(
            v, in, delta2_unit_circle_frequency_hz(c.realized.c[4], in.sample_rate_hz));
        if (c.realized.c[3] != c.realized.c[4])
          v.failures.push_back(std::string(name) + " internal model: c1 != c0");
      }
    }
  }
  check_internal_model_frequencies(
      v, in, f == Format::kF32 ? o.im_target_hz_f32 : o.im_target_hz_q31, name);
  // Closed loop: K, internal model, delay, plant; noise injected at every K and IM section.
  std::vector<DeltaElement> chain = realized_elements(out.blocks[0], f);
  const std::size_t k_count = chain.size();
  for (DeltaElement& e : realized_elements(out.blocks[1], f)) chain.push_back(e);
  const std::size_t u_index = chain.size() - 1;
  for (int d = 0; d < in.computation_delay_samples; ++d) chain.push_back(delay_element());
  chain.push_back(from_state_space(in.plant, kMicro));
  const DeltaLoop loop = interconnect(chain, true);
  v.closed_loop_max_radius = std::max(v.closed_loop_max_radius, max_pole_radius(loop.a_delta));
  v.stable = v.closed_loop_max_radius < 1.0;
  v.slowest_time_constant_s = v.stable
                                  ? -1.0 / (in.sample_rate_hz * std::log(v.closed_loop_max_radius))
                                  : std::numeric_limits<double>::infinity();
  if (!v.stable)
    v.failures.push_back(std::string(name) + ": quantized closed loop unstable, max |z| = " +
                         fmt(v.closed_loop_max_radius));
  if (v.stable) {
    double variance = 0.0;
    for (std::size_t j = 0; j <= u_index; ++j) {
      const BlockReport& b = j < k_count ? out.blocks[0] : out.blocks[1];
      const std::size_t i = j < k_count ? j : j - k_count;
      const bool last = i + 1 == b.sections.size();
      double step;  // rounding step at this node, in the chain's units
      if (f == Format::kQ31) {
        step = 0x1p-31 * (last ? b.output_full_scale : 1.0);
      } else {
        // float32 rounds relative to the value: half an ulp of the node's simulated peak.
        const SectionReport& s = b.sections[i];
        step = 0x1p-24 * (last ? s.node_peak : s.node_peak / s.node_full_scale);
      }
      const Eigen::MatrixXd bn = loop.b_noise.col(static_cast<Eigen::Index>(j));
      const Eigen::MatrixXd cu = loop.c_out.row(static_cast<Eigen::Index>(u_index));
      const Eigen::MatrixXd du = loop.d_noise.block(static_cast<Eigen::Index>(u_index),
                                                    static_cast<Eigen::Index>(j), 1, 1);
      variance += h2_squared(loop.a_delta, bn, cu, du) * step * step / 12.0;
    }
    v.noise_u_rms_v_per_lsb = std::sqrt(variance);
  }
  // Lemma 2 with the realized blocks.
  const Lemma2 l2 = lemma2_residual(
      in, o, [&](std::size_t b, double w) { return realized_response(out.blocks[b], f, w); });
  v.lemma2_max_rel_residual = l2.excluding_band;
  v.lemma2_max_rel_residual_full = l2.full;
  // The firmware's own controller on the reference, robust and W-P: the raised-cosine start
  // with an ideal sensor (compared with the double-precision run), then the linear start with
  // the encoder's quantization and noise (the sensor's high-frequency content reaches every
  // node of K through the loop, which is what scaling rule (b) bounds).
  for (std::size_t start = 0; start < starts.size(); ++start) {
    const detail::MeasurementModel measurement = start == 0 ? detail::MeasurementModel{} : sensor;
    for (AntiwindupMode mode : {AntiwindupMode::kRobust, AntiwindupMode::kWestonPostlethwaite}) {
      const std::vector<double> no_reference;
      const std::vector<double>& u_ref = start == 0 ? u_double : no_reference;
      const detail::KernelRunResult r =
          f == Format::kF32
              ? detail::run_kernel_loop(in, out.f32, mode, u_ref, starts[start], measurement)
              : detail::run_kernel_loop(in, out.q31, mode, u_ref, starts[start], measurement);
      v.saturations += r.saturations;
      v.error_clips += r.error_clips;
      v.nonfinite = v.nonfinite || r.nonfinite;
      if (start == 0 && mode == AntiwindupMode::kRobust) {
        v.max_tracking_error_um = r.max_tracking_error_last_period_um;
        v.max_u_deviation_v = r.max_u_deviation_v;
      }
    }
  }
  if (v.saturations != 0)
    v.failures.push_back(std::string(name) + ": " + std::to_string(v.saturations) +
                         " saturations inside the Q31 kernels on the reference runs");
  if (v.error_clips != 0)
    v.failures.push_back(std::string(name) + ": error clipped at its full scale " +
                         std::to_string(v.error_clips) + " times on the reference run");
  if (v.nonfinite)
    v.failures.push_back(std::string(name) + ": non-finite values on the reference run");
}

// The input the realization needs: a sample rate, σ1 < σ2, a delay and a SISO plant.
void check_input(const RealizationInput& input) {
  if (!(input.sample_rate_hz > 0.0) || !(input.sigma1_v < input.sigma2_v) ||
      input.computation_delay_samples < 0 || input.plant.A.rows() == 0 ||
      input.plant.B.cols() != 1 || input.plant.C.rows() != 1) {
    throw std::invalid_argument("realize: bad sample rate, saturation bounds, delay or plant");
  }
}

// Every block in firmware units (prepare_block) and its sections' pairing and order.
std::array<BlockPlan, 5> plan_blocks(const RealizationInput& input, ControllerRealization& out) {
  const std::array<const lti::ZeroPoleGain*, 5> models = {
      &input.blocks.k, &input.blocks.internal_model, &input.blocks.theta1, &input.blocks.theta2,
      &input.blocks.theta2_wp};
  std::array<BlockPlan, 5> plans;
  for (std::size_t b = 0; b < 5; ++b) {
    out.blocks[b].name = kBlockNames[b];
    out.blocks[b].input_signal = kInputs[b];
    out.blocks[b].output_signal = kOutputs[b];
    out.blocks[b].model = prepare_block(*models[b], b);
    try {
      plans[b] = plan_sections(out.blocks[b].model, static_cast<int>(kMaxSections));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("block ") + kBlockNames[b] + ": " + e.what());
    }
  }
  return plans;
}

// Double-precision loop runs (robust and W-P, both starts) give the signal peaks and the
// reference part of the node bounds (b).
std::vector<detail::DoubleRunResult> double_runs(
    const RealizationInput& input, const std::array<BlockPlan, 5>& plans,
    const std::array<detail::ReferenceRun, 2>& starts) {
  std::vector<detail::DoubleRunResult> runs;
  for (const detail::ReferenceRun& start : starts) {
    for (AntiwindupMode mode : {AntiwindupMode::kRobust, AntiwindupMode::kWestonPostlethwaite}) {
      runs.push_back(detail::run_double_loop(input, plans, mode, start));
    }
  }
  return runs;
}

double peak_of(const std::vector<detail::DoubleRunResult>& runs, double detail::SignalPeaks::*m) {
  double v = 0.0;
  for (const detail::DoubleRunResult& run : runs) v = std::max(v, run.peaks.*m);
  return v;
}

// The controller's signal full scales from the runs' peaks (ControllerScaling).
ControllerScaling signal_full_scales(const RealizationInput& input,
                                     const RealizationOptions& options,
                                     const std::vector<detail::DoubleRunResult>& runs) {
  const auto peak = [&](double detail::SignalPeaks::*m) { return peak_of(runs, m); };
  ControllerScaling scaling;
  const double m = options.signal_margin;
  scaling.position_full_scale_um = static_cast<float>(std::max(
      128.0, pow2_ceil(m * std::max({peak(&detail::SignalPeaks::r), peak(&detail::SignalPeaks::y),
                                     peak(&detail::SignalPeaks::y_lin),
                                     peak(&detail::SignalPeaks::y_d)}))));
  scaling.error_full_scale_um =
      static_cast<float>(std::max(8.0, pow2_ceil(m * peak(&detail::SignalPeaks::e))));
  // σ2 must be strictly below the full scale (the firmware's Q31 range is [-1, 1)).
  const double vpeak =
      std::max({std::abs(input.sigma1_v), std::abs(input.sigma2_v), peak(&detail::SignalPeaks::u),
                peak(&detail::SignalPeaks::u_lin), peak(&detail::SignalPeaks::u_tilde),
                peak(&detail::SignalPeaks::u_d)});
  scaling.voltage_full_scale_v = static_cast<float>(pow2_ceil(m * vpeak));
  return scaling;
}

// The attempt's runs and what the node bounds take from them: the closed-loop measurement gains
// (b), the stated input bounds of (a) with their floors, and the full scales of the signals.
detail::AttemptBounds attempt_bounds(const RealizationInput& input,
                                     const RealizationOptions& options,
                                     const std::array<BlockPlan, 5>& plans,
                                     const std::array<detail::ReferenceRun, 2>& starts) {
  detail::AttemptBounds a;
  a.runs = double_runs(input, plans, starts);
  const auto peak = [&](double detail::SignalPeaks::*m) { return peak_of(a.runs, m); };
  if (!(peak(&detail::SignalPeaks::u) < 1e6) || !(peak(&detail::SignalPeaks::y) < 1e9)) {
    throw std::invalid_argument(
        "realize: the unquantized loop diverges on the reference (|u| reached " +
        fmt(peak(&detail::SignalPeaks::u)) + " V); the blocks do not form a stable loop");
  }
  a.measurement_l1 = closed_loop_measurement_l1(input, plans);
  a.measurement_bound_um = input.sensor_resolution_m * kMicro +
                           options.measurement_sigmas * input.sensor_noise_rms_m * kMicro;
  a.error_bound_floor_um =
      std::max(options.min_error_bound_um, options.signal_margin * peak(&detail::SignalPeaks::e));
  a.error_bound_um = std::max(options.error_bound_um, a.error_bound_floor_um);
  a.excess_bound_floor_v = std::max(options.min_saturation_excess_bound_v,
                                    options.signal_margin * peak(&detail::SignalPeaks::u_tilde));
  a.excess_bound_v = std::max(options.saturation_excess_bound_v, a.excess_bound_floor_v);
  a.scaling = signal_full_scales(input, options, a.runs);
  const ControllerScaling& scaling = a.scaling;
  a.in_fs = {scaling.error_full_scale_um, scaling.voltage_full_scale_v,
             scaling.voltage_full_scale_v, scaling.voltage_full_scale_v,
             scaling.voltage_full_scale_v};
  a.out_fs = {scaling.voltage_full_scale_v, scaling.voltage_full_scale_v,
              scaling.voltage_full_scale_v, scaling.position_full_scale_um,
              scaling.position_full_scale_um};
  return a;
}

// The firmware tables from the realized sections, with the saturation bounds, the sample rate
// and the signal full scales.
void store_tables(ControllerRealization& out, const RealizationInput& input,
                  const ControllerScaling& scaling) {
  // Keep the physical gain of each section (the plan), not the normalized one, in the report.
  out.f32 = {};
  out.q31 = {};
  for (ControllerF32* c : {&out.f32}) {
    c->k = cascade_of<SectionF32>(out.blocks[0], Format::kF32);
    c->internal_model = cascade_of<SectionF32>(out.blocks[1], Format::kF32);
    c->theta1 = cascade_of<SectionF32>(out.blocks[2], Format::kF32);
    c->theta2 = cascade_of<SectionF32>(out.blocks[3], Format::kF32);
    c->theta2_wp = cascade_of<SectionF32>(out.blocks[4], Format::kF32);
  }
  out.q31.k = cascade_of<SectionQ31>(out.blocks[0], Format::kQ31);
  out.q31.internal_model = cascade_of<SectionQ31>(out.blocks[1], Format::kQ31);
  out.q31.theta1 = cascade_of<SectionQ31>(out.blocks[2], Format::kQ31);
  out.q31.theta2 = cascade_of<SectionQ31>(out.blocks[3], Format::kQ31);
  out.q31.theta2_wp = cascade_of<SectionQ31>(out.blocks[4], Format::kQ31);
  for (auto* c : {&out.f32.sigma1_v}) *c = static_cast<float>(input.sigma1_v);
  out.f32.sigma2_v = out.q31.sigma2_v = static_cast<float>(input.sigma2_v);
  out.q31.sigma1_v = static_cast<float>(input.sigma1_v);
  out.f32.sample_rate_hz = out.q31.sample_rate_hz = static_cast<float>(input.sample_rate_hz);
  out.f32.scaling = out.q31.scaling = scaling;
  out.f32.adaptive = out.q31.adaptive = input.adaptive;
}

// Open-loop noise gains to the block output.
void open_loop_noise_gains(ControllerRealization& out) {
  for (BlockReport& b : out.blocks) {
    for (Format f : {Format::kF32, Format::kQ31}) {
      const std::vector<DeltaElement> elements = realized_elements(b, f);
      const DeltaLoop open = interconnect(elements, false);
      for (std::size_t i = 0; i < b.sections.size(); ++i) {
        const Eigen::Index last = static_cast<Eigen::Index>(b.sections.size() - 1);
        const Eigen::Index col = static_cast<Eigen::Index>(i);
        const double g =
            std::sqrt(h2_squared(open.a_delta, open.b_noise.col(col), open.c_out.row(last),
                                 open.d_noise.block(last, col, 1, 1)));
        (f == Format::kF32 ? b.sections[i].noise_gain_f32 : b.sections[i].noise_gain_q31) = g;
      }
    }
  }
}

// The designed (unquantized) Lemma 2 residual from the plans, and each block's realized response
// against its model outside the f0 band.
void response_errors(ControllerRealization& out, const RealizationInput& input,
                     const RealizationOptions& options, const std::array<BlockPlan, 5>& plans) {
  out.designed_lemma2_max_rel_residual =
      lemma2_residual(input, options, [&](std::size_t b, double w) {
        return evaluate(plans[b], w);
      }).excluding_band;
  for (BlockReport& b : out.blocks) {
    for (Format f : {Format::kF32, Format::kQ31}) {
      double worst = 0.0;
      for (double w : analysis_grid(input.sample_rate_hz)) {
        if (near_internal_model(input, frequency_hz_of(w, input.sample_rate_hz),
                                options.lemma2_band_fraction))
          continue;
        const Complex designed = evaluate(b.model, w);
        const double e = std::abs(realized_response(b, f, w) / designed - 1.0);
        if (std::isfinite(e)) worst = std::max(worst, e);
      }
      (f == Format::kF32 ? b.realized_max_rel_error_f32 : b.realized_max_rel_error_q31) = worst;
    }
  }
}

// Every reason to refuse the tables; accepted when there is none.
void collect_refusals(ControllerRealization& out) {
  if (!(out.designed_closed_loop_max_radius < 1.0)) {
    out.refusals.push_back("the unquantized closed loop is already unstable (max |z| = " +
                           fmt(out.designed_closed_loop_max_radius) +
                           "): the blocks do not stabilize the plant with the computation delay");
  }
  out.refusals.insert(out.refusals.end(), out.verify_f32.failures.begin(),
                      out.verify_f32.failures.end());
  out.refusals.insert(out.refusals.end(), out.verify_q31.failures.begin(),
                      out.verify_q31.failures.end());
  if (out.verify_q31.lemma2_max_rel_residual > 1e-3)
    out.refusals.push_back("q31: Lemma 2 residual " + fmt(out.verify_q31.lemma2_max_rel_residual) +
                           " > 1e-3 outside the f0 band");
  if (out.verify_f32.lemma2_max_rel_residual > 1e-3)
    out.refusals.push_back("f32: Lemma 2 residual " + fmt(out.verify_f32.lemma2_max_rel_residual) +
                           " > 1e-3 outside the f0 band");
  out.accepted = out.refusals.empty();
}

}  // namespace

ControllerRealization realize_controller(const RealizationInput& input,
                                         const RealizationOptions& options) {
  check_input(input);
  ControllerRealization out;
  out.input = input;
  detail::Replan replan;
  replan.plans = plan_blocks(input, out);
  const detail::MeasurementModel sensor{input.sensor_resolution_m * kMicro,
                                        input.sensor_noise_rms_m * kMicro, 1};
  const std::array<detail::ReferenceRun, 2> starts = {
      detail::reference_run(input, detail::RampShape::kRaisedCosine),
      detail::reference_run(input, detail::RampShape::kLinear, options.min_linear_ramp_s)};
  for (;; ++replan.attempt) {
    const detail::AttemptBounds bounds = attempt_bounds(input, options, replan.plans, starts);
    const detail::DoubleRunResult& robust = bounds.runs[0];
    out.double_max_tracking_error_um = robust.max_tracking_error_last_period_um;
    bool replanned = false;
    for (std::size_t b = 0; b < 5 && !replanned; ++b) {
      replanned = detail::scale_block(b, bounds, options, replan, out.blocks[b]);
    }
    if (replanned) continue;
    store_tables(out, input, bounds.scaling);
    open_loop_noise_gains(out);
    response_errors(out, input, options, replan.plans);
    out.designed_closed_loop_max_radius = designed_closed_loop_radius(input, replan.plans);
    verify_format(out, options, Format::kF32, robust.u, starts, sensor);
    verify_format(out, options, Format::kQ31, robust.u, starts, sensor);
    break;
  }
  collect_refusals(out);
  return out;
}

}  // namespace nanoservo::design::realize
