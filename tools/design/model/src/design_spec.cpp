#include "nanoservo/design/model/design_spec.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include "nanoservo/config/toml_table_reader.hpp"
#include "nanoservo/control/model_gain_estimator.hpp"
#include "nanoservo/design/lti/polynomial.hpp"

namespace nanoservo::design::model {
namespace {

using config::format_number;
using TableReader = config::TomlTableReader<DesignInputError>;

// Roots of a polynomial in descending powers, only to validate the weights' pole locations.
lti::ComplexVector roots_of(const std::vector<double>& descending) {
  return lti::Polynomial::from_descending(descending).roots();
}

std::size_t degree_of(const std::vector<double>& descending) {
  std::size_t first = 0;
  while (first + 1 < descending.size() && descending[first] == 0.0) ++first;
  return descending.size() - first - 1;
}

// A weight for the mixed-sensitivity problem: proper, stable, no poles on the jω axis
// (W1 (35) has its double pole at −0.01 rad/s, not at 0, for exactly this reason).
RationalWeight read_weight(TableReader reader, bool allow_improper = false) {
  RationalWeight w;
  w.gain = reader.number_value("gain");
  if (w.gain == 0.0) reader.fail("gain", "must not be zero");
  w.numerator = reader.numbers("numerator");
  w.denominator = reader.numbers("denominator");
  reader.reject_unknown_keys();
  const bool numerator_zero =
      std::all_of(w.numerator.begin(), w.numerator.end(), [](double c) { return c == 0.0; });
  if (numerator_zero) reader.fail("numerator", "is identically zero");
  const bool denominator_zero =
      std::all_of(w.denominator.begin(), w.denominator.end(), [](double c) { return c == 0.0; });
  if (denominator_zero) reader.fail("denominator", "is identically zero");
  if (!allow_improper && degree_of(w.numerator) > degree_of(w.denominator)) {
    reader.fail("numerator",
                "improper weight: numerator degree " + std::to_string(degree_of(w.numerator)) +
                    " exceeds denominator degree " + std::to_string(degree_of(w.denominator)));
  }
  double scale = 0.0;
  const auto poles = roots_of(w.denominator);
  for (const auto& p : poles) scale = std::max(scale, std::abs(p));
  for (const auto& p : poles) {
    // A pole counts as on the axis when its real part is below 1e-9 of its magnitude (or
    // exactly zero): the synthesis needs weights that are stable with margin.
    if (std::abs(p.real()) <= 1e-9 * std::max(std::abs(p), 1e-300) || p.real() == 0.0) {
      reader.fail("denominator", "pole on the jω axis at s = " + format_number(p.real()) + " + j" +
                                     format_number(p.imag()) +
                                     " rad/s (use a small negative real part)");
    }
    if (p.real() > 0.0) {
      reader.fail("denominator", "unstable pole at s = " + format_number(p.real()) + " + j" +
                                     format_number(p.imag()) + " rad/s (weights must be stable)");
    }
  }
  (void)scale;
  return w;
}

// Routh–Hurwitz for the monic cubic s³ + a2 s² + a1 s + a0.
void check_plant(TableReader& reader, const PlantSpec& p) {
  if (p.b0 == 0.0) reader.fail("b0", "must not be zero");
  if (!(p.a2 > 0.0)) reader.fail("a2", "unstable plant: a2 = " + format_number(p.a2) + " ≤ 0");
  if (!(p.a1 > 0.0)) reader.fail("a1", "unstable plant: a1 = " + format_number(p.a1) + " ≤ 0");
  if (!(p.a0 > 0.0)) reader.fail("a0", "unstable plant: a0 = " + format_number(p.a0) + " ≤ 0");
  if (!(p.a2 * p.a1 > p.a0)) {
    reader.fail("a0", "unstable plant: Routh condition a2·a1 > a0 fails (a2·a1 = " +
                          format_number(p.a2 * p.a1) + ", a0 = " + format_number(p.a0) + ")");
  }
}

// The smallest |p| over the plant's poles: the resonance pair's natural frequency for the stage
// (421 Hz for the identified (33)), in Hz.
double plant_natural_frequency_hz(const PlantSpec& p) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const lti::Complex& r : roots_of({1.0, p.a2, p.a1, p.a0})) {
    lowest = std::min(lowest, std::abs(r));
  }
  return lowest / (2.0 * M_PI);
}

bool valid_symbol_name(const std::string& name) {
  if (name.empty() || name.size() > 64) return false;
  if (!std::isalpha(static_cast<unsigned char>(name[0]))) return false;
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
  });
}

// [design]: the name that names the generated files, and a description.
void read_design_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("design");
  spec.name = t.string_value("name");
  if (!valid_symbol_name(spec.name)) {
    t.fail("name", "'" + spec.name +
                       "' must start with a letter and hold only letters, digits, '-' and '_'");
  }
  spec.description = t.string_or("description", "");
  t.reject_unknown_keys();
}

// [plant]: the identified stage G(s) = b0/(s³ + a2 s² + a1 s + a0), which must be stable.
void read_plant_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("plant");
  spec.plant.a2 = t.number_value("a2");
  spec.plant.a1 = t.number_value("a1");
  spec.plant.a0 = t.number_value("a0");
  spec.plant.b0 = t.number_value("b0");
  t.reject_unknown_keys();
  check_plant(t, spec.plant);
}

// [sampling]: the loop rate and whether the computation takes one sample.
void read_sampling_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("sampling");
  spec.sampling.rate_hz = t.positive("rate_hz");
  spec.sampling.computation_delay = t.boolean_or("computation_delay", true);
  t.reject_unknown_keys();
  if (spec.sampling.rate_hz < 1000.0 || spec.sampling.rate_hz > 1.0e6) {
    t.fail("rate_hz",
           "must be between 1 kHz and 1 MHz, got " + format_number(spec.sampling.rate_hz));
  }
}

// [reference] harmonics: distinct positive integers that include 1, the reference itself
// (tools/design/README.md, "Multi-mode internal model"). Returned ascending.
std::vector<int> read_harmonics(TableReader& t, const std::vector<double>& values) {
  std::vector<int> out;
  for (const double v : values) {
    if (!(v >= 1.0) || v != std::floor(v) || v > 1000.0) {
      t.fail("harmonics", "every entry must be an integer from 1 to 1000, got " + format_number(v));
    }
    const int k = static_cast<int>(v);
    if (std::find(out.begin(), out.end(), k) != out.end()) {
      t.fail("harmonics", "harmonic " + std::to_string(k) + " is listed twice");
    }
    out.push_back(k);
  }
  if (std::find(out.begin(), out.end(), 1) == out.end()) {
    t.fail("harmonics", "must include 1: the internal model holds the reference frequency");
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every harmonic below Nyquist, and below 1.5 times the plant's lowest natural frequency: the
// 20 kHz loop of this stage crosses over near its resonance, and past it the loop has no gain
// left to place an internal-model pair with (the design refuses such a harmonic after the
// synthesis, naming it; tools/design/README.md, "Multi-mode internal model"). This is the
// coarse check that needs no synthesis. [plant] and [sampling] are read first.
constexpr double kHarmonicLimitOverResonance = 1.5;

void check_harmonic_frequencies(TableReader& t, const DesignSpec& spec) {
  const double fs = spec.sampling.rate_hz;
  const double limit_hz = kHarmonicLimitOverResonance * plant_natural_frequency_hz(spec.plant);
  for (const int k : spec.reference.harmonics) {
    const double fk = k * spec.reference.frequency_hz;
    if (fk >= 0.5 * fs) {
      t.fail("harmonics", "harmonic " + std::to_string(k) + " (" + format_number(fk) +
                              " Hz) is at or above the Nyquist frequency " +
                              format_number(0.5 * fs) + " Hz");
    }
    if (k > 1 && fk >= limit_hz) {
      t.fail("harmonics", "harmonic " + std::to_string(k) + " (" + format_number(fk) +
                              " Hz) is beyond the bandwidth the plant allows: it must lie below "
                              "1.5 times the plant's lowest natural frequency, " +
                              format_number(limit_hz) + " Hz");
    }
  }
}

// [reference]: the tracked sinusoid, within 1 Hz to 0.2·fs ([sampling] is read first).
void read_reference_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("reference");
  spec.reference.frequency_hz = t.positive("frequency_hz");
  spec.reference.amplitude_m = t.positive("amplitude_m");
  spec.reference.offset_m = t.number_value("offset_m");
  if (t.has("harmonics")) spec.reference.harmonics = read_harmonics(t, t.numbers("harmonics"));
  t.reject_unknown_keys();
  const double f = spec.reference.frequency_hz;
  const double fs = spec.sampling.rate_hz;
  if (f >= 0.5 * fs) {
    t.fail("frequency_hz", format_number(f) + " Hz is at or above the Nyquist frequency " +
                               format_number(0.5 * fs) + " Hz");
  }
  if (f < 1.0 || f > 0.2 * fs) {
    t.fail("frequency_hz", format_number(f) +
                               " Hz is outside the supported range 1 Hz to 0.2·fs = " +
                               format_number(0.2 * fs) + " Hz");
  }
  check_harmonic_frequencies(t, spec);
}

// [actuator]: the saturation bounds σ1 < σ2 and the DAC resolution.
void read_actuator_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("actuator");
  spec.actuator.sigma1_v = t.number_value("sigma1_v");
  spec.actuator.sigma2_v = t.number_value("sigma2_v");
  spec.actuator.dac_bits = static_cast<int>(t.integer_or("dac_bits", 8, 32, 20));
  t.reject_unknown_keys();
  if (!(spec.actuator.sigma1_v < spec.actuator.sigma2_v)) {
    t.fail("sigma1_v", "σ1 = " + format_number(spec.actuator.sigma1_v) +
                           " V must be below σ2 = " + format_number(spec.actuator.sigma2_v) + " V");
  }
}

// [sensor], optional: the encoder count and noise.
void read_sensor_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("sensor");
  spec.sensor.resolution_m = t.positive("resolution_m");
  spec.sensor.noise_rms_m = t.number_or("noise_rms_m", 0.0);
  if (spec.sensor.noise_rms_m < 0.0) t.fail("noise_rms_m", "must not be negative");
  t.reject_unknown_keys();
}

// [weights]: the mixed-sensitivity weights W1 and W2.
void read_weights_table(TableReader& top, DesignSpec& spec) {
  TableReader weights = top.table("weights");
  spec.w1 = read_weight(weights.table("w1"));
  spec.w2 = read_weight(weights.table("w2"));
  weights.reject_unknown_keys();
}

// [uncertainty]: the multiplicative uncertainty weight (40).
void read_uncertainty_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("uncertainty");
  spec.uncertainty.k0 = t.positive("k0");
  spec.uncertainty.alpha_s = t.positive("alpha_s");
  spec.uncertainty.alpha2 = t.number_value("alpha2");
  spec.uncertainty.alpha1 = t.number_value("alpha1");
  spec.uncertainty.alpha0 = t.number_value("alpha0");
  t.reject_unknown_keys();
  // Only |W(jω)| enters (6) and (39), so W need not be stable (the paper's (40) is not:
  // α2·α1 < α0 puts a pole pair in the right half plane). Poles on the jω axis would make
  // the bound infinite there and are refused.
  const auto& u = spec.uncertainty;
  for (const auto& p : roots_of({1.0, u.alpha2, u.alpha1, u.alpha0})) {
    if (std::abs(p.real()) <= 1e-9 * std::max(std::abs(p), 1e-300)) {
      t.fail("alpha0", "W(s) (40) has a pole on the jω axis at s = " + format_number(p.real()) +
                           " + j" + format_number(p.imag()) + " rad/s");
    }
  }
}

// [antiwindup]: the Popov search ranges (38) and the β of Fig. 10 ([uncertainty] is read
// first: the two α_s must agree).
void read_antiwindup_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("antiwindup");
  spec.antiwindup.alpha_s = t.positive("alpha_s");
  spec.antiwindup.gamma_min = t.number_value("gamma_min");
  spec.antiwindup.gamma_max = t.number_value("gamma_max");
  spec.antiwindup.beta_min_s = t.positive("beta_min_s");
  spec.antiwindup.beta_max_s = t.positive("beta_max_s");
  spec.antiwindup.fig10_betas_s = t.numbers("fig10_betas_s");
  const std::string method = t.string_or("method", "prop1");
  if (method == "prop1") {
    spec.antiwindup.method = AntiwindupMethod::kProp1;
  } else if (method == "optimized") {
    spec.antiwindup.method = AntiwindupMethod::kOptimized;
  } else {
    t.fail("method", "'" + method + "' is not one of: prop1, optimized");
  }
  spec.antiwindup.dead_zone_ratio_max = t.positive_or("dead_zone_ratio_max", 0.9);
  t.reject_unknown_keys();
  const auto& a = spec.antiwindup;
  // (38): Popov holds for the form (37) iff γ > −1/k, k = 1.
  if (!(a.gamma_min > -1.0)) {
    t.fail("gamma_min", "must exceed −1/k = −1 so that the Popov condition (38) can hold");
  }
  if (!(a.gamma_max > a.gamma_min)) t.fail("gamma_max", "must exceed gamma_min");
  if (!(a.beta_max_s > a.beta_min_s)) t.fail("beta_max_s", "must exceed beta_min_s");
  for (double b : a.fig10_betas_s) {
    if (!(b > 0.0)) t.fail("fig10_betas_s", "every β must be positive, got " + format_number(b));
  }
  if (std::abs(a.alpha_s - spec.uncertainty.alpha_s) > 1e-12 * a.alpha_s) {
    t.fail("alpha_s", "must equal [uncertainty] alpha_s: (40) is chosen so that 1 + αs cancels");
  }
}

// [stabilizer]: the method and, for H∞, its settings ([sampling] is read first).
void read_stabilizer_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("stabilizer");
  const std::string method = t.string_value("method");
  if (method == "hinf") {
    spec.stabilizer.method = StabilizerMethod::kHinf;
  } else if (method == "paper-shape") {
    spec.stabilizer.method = StabilizerMethod::kPaperShape;
  } else {
    t.fail("method", "'" + method + "' is not one of: hinf, paper-shape");
  }
  spec.stabilizer.paper_shape_zero_real_rad_s = t.number_or("paper_shape_zero_real_rad_s", -50.0);
  if (!(spec.stabilizer.paper_shape_zero_real_rad_s < 0.0)) {
    t.fail("paper_shape_zero_real_rad_s", "must be negative (a left-half-plane zero pair)");
  }
  HinfSettings& s = spec.stabilizer.hinf;
  const std::string mode = t.string_or("mode", "paper");
  if (mode == "paper") {
    s.mode = RobustnessMode::kPaper;
  } else if (mode == "robust") {
    s.mode = RobustnessMode::kRobust;
  } else if (mode == "resonance-term") {
    s.mode = RobustnessMode::kResonanceTerm;
  } else {
    t.fail("mode", "'" + mode + "' is not one of: paper, robust, resonance-term");
  }
  s.epsilon = t.positive_or("epsilon", s.epsilon);
  s.rho = t.number_or("rho", s.rho);
  if (s.rho < 0.0) t.fail("rho", "must not be negative, got " + format_number(s.rho));
  s.w3 = t.number_or("w3", s.w3);
  if (s.w3 < 0.0) t.fail("w3", "must not be negative, got " + format_number(s.w3));
  s.zeta = t.positive_or("zeta", s.zeta);
  if (!(s.zeta < 1.0)) t.fail("zeta", "must be below 1 (a light synthesis-only damping of Λ)");
  s.pade_order = static_cast<int>(t.integer_or("pade_order", 1, 6, s.pade_order));
  s.gamma_factor = t.number_or("gamma_factor", s.gamma_factor);
  if (!(s.gamma_factor >= 1.0) || !(s.gamma_factor <= 10.0)) {
    t.fail("gamma_factor", "must be in [1, 10] (γ ≥ γ_opt), got " + format_number(s.gamma_factor));
  }
  s.robust_g0 = t.positive_or("robust_g0", s.robust_g0);
  s.robust_hz = t.positive_or("robust_hz", s.robust_hz);
  if (!(s.robust_hz < 0.5 * spec.sampling.rate_hz)) {
    t.fail("robust_hz", "must be below the Nyquist frequency, got " + format_number(s.robust_hz));
  }
  s.robust_zeta = t.positive_or("robust_zeta", s.robust_zeta);
  s.robust_margin = t.positive_or("robust_margin", s.robust_margin);
  if (!(s.robust_margin <= 1.0)) {
    t.fail("robust_margin",
           "must be in (0, 1] (the synthesis bound ‖W_Δ T‖∞ ≤ 1/(1 + margin)), got " +
               format_number(s.robust_margin));
  }
  s.robust_fit_sections =
      static_cast<int>(t.integer_or("robust_fit_sections", 1, 3, s.robust_fit_sections));
  s.harmonic_gain = t.number_or("harmonic_gain", s.harmonic_gain);
  if (!(s.harmonic_gain >= 0.0) || !(s.harmonic_gain <= 100.0)) {
    t.fail("harmonic_gain", "must be in [0, 100] (0 switches the harmonic weight off), got " +
                                format_number(s.harmonic_gain));
  }
  t.reject_unknown_keys();
}

// [robustness], optional: the load and resonance grid of the robustness check.
void read_robustness_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("robustness");
  RobustnessSpec& r = spec.robustness;
  r.load_max_kg = t.number_or("load_max_kg", r.load_max_kg);
  if (r.load_max_kg < 0.0 || r.load_max_kg > 10.0) t.fail("load_max_kg", "must be in [0, 10] kg");
  r.resonance_scale_min = t.positive_or("resonance_scale_min", r.resonance_scale_min);
  r.resonance_scale_max = t.positive_or("resonance_scale_max", r.resonance_scale_max);
  if (!(r.resonance_scale_min <= 1.0 && r.resonance_scale_max >= 1.0)) {
    t.fail("resonance_scale_min", "the range must contain 1 (the nominal stage)");
  }
  r.load_points = static_cast<int>(t.integer_or("load_points", 2, 1000, r.load_points));
  r.resonance_points =
      static_cast<int>(t.integer_or("resonance_points", 2, 1000, r.resonance_points));
  t.reject_unknown_keys();
}

// One [adaptive] value as the float the blob stores, within [low, high] (and a power of two when
// the Q31 law shifts by it: model_gain_estimator.hpp).
float adaptive_value(TableReader& t, const std::string& key, float fallback, double low,
                     double high, bool power_of_two) {
  const double v = t.number_or(key, static_cast<double>(fallback));
  const auto f = static_cast<float>(v);
  if (!(v >= low) || !(v <= high)) {
    t.fail(key, "must be in [" + format_number(low) + ", " + format_number(high) + "], got " +
                    format_number(v));
  }
  if (power_of_two && !is_positive_power_of_two(f)) {
    t.fail(key, "must be a power of two (the Q31 law shifts by it), got " + format_number(v));
  }
  return f;
}

// [adaptive], optional: the adaptive mode's gain law; the ranges are adaptive_parameters_valid's.
void read_adaptive_table(TableReader& top, DesignSpec& spec) {
  TableReader t = top.table("adaptive");
  AdaptiveModelParameters& a = spec.adaptive;
  a.gain_initial = adaptive_value(t, "gain_initial", a.gain_initial, 1e-3, 2.0, false);
  a.gain_min = adaptive_value(t, "gain_min", a.gain_min, 1e-3, 2.0, false);
  a.gain_max = adaptive_value(t, "gain_max", a.gain_max, 1e-3, 2.0, false);
  if (!(a.gain_min <= a.gain_initial && a.gain_initial <= a.gain_max)) {
    t.fail("gain_initial", "must lie in [gain_min, gain_max]");
  }
  a.max_gain_step = adaptive_value(t, "max_gain_step", a.max_gain_step, 1e-9, 0x1p-6, false);
  a.forgetting_rate = adaptive_value(t, "forgetting_rate", a.forgetting_rate, 0x1p-20, 0.5, true);
  a.step_size = adaptive_value(t, "step_size", a.step_size, 0x1p-8, 1.0, true);
  a.power_floor_um2 = adaptive_value(t, "power_floor_um2", a.power_floor_um2, 1e-9, 1e5, false);
  a.model_input_bound_v =
      adaptive_value(t, "model_input_bound_v", a.model_input_bound_v, 1e-6, 1e5, false);
  t.reject_unknown_keys();
  if (!adaptive_parameters_valid(a)) t.fail("gain_initial", "the law is not valid");
}

// [paper], optional: the paper's printed K and θ blocks, for comparison.
void read_paper_table(TableReader& top, DesignSpec& spec) {
  TableReader paper = top.table("paper");
  if (paper.has("printed_k")) {
    TableReader t = paper.table("printed_k");
    PrintedStabilizer k;
    k.numerator = t.numbers("numerator");
    k.denominator = t.numbers("denominator");
    k.gamma_opt = t.positive("gamma_opt");
    t.reject_unknown_keys();
    if (degree_of(k.numerator) > degree_of(k.denominator)) t.fail("numerator", "improper K");
    spec.printed_k = k;
  }
  if (paper.has("printed_theta")) {
    TableReader t = paper.table("printed_theta");
    PrintedAntiwindup p;
    p.theta1_gain = t.number_value("theta1_gain");
    p.theta1_numerator = t.numbers("theta1_numerator");
    p.theta2_numerator = t.numbers("theta2_numerator");
    p.denominator = t.numbers("denominator");
    t.reject_unknown_keys();
    spec.printed_theta = p;
  }
  paper.reject_unknown_keys();
}
}  // namespace

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

const char* robustness_mode_name(RobustnessMode mode) {
  switch (mode) {
    case RobustnessMode::kRobust:
      return "robust";
    case RobustnessMode::kResonanceTerm:
      return "resonance-term";
    case RobustnessMode::kPaper:
      break;
  }
  return "paper";
}

DesignSpec parse_design_text(const std::string& text, const std::string& label) {
  const std::string& source_name = label;
  const toml::table root = config::parse_toml<DesignInputError>(text, source_name);
  DesignSpec spec;
  spec.source_name = std::filesystem::path(label).filename().string();
  spec.source_hash = fnv1a64(text);
  TableReader top(root, source_name, "");
  const auto fail_top = [&](const std::string& key, const std::string& message) {
    throw DesignInputError(source_name + ": " + key + ": " + message);
  };
  for (const auto& [key, node] : root) {
    static const std::set<std::string> known = {
        "design",      "plant",      "reference",  "sampling",   "actuator", "sensor", "weights",
        "uncertainty", "antiwindup", "stabilizer", "robustness", "adaptive", "paper"};
    if (known.count(std::string(key.str())) == 0) fail_top(std::string(key.str()), "unknown table");
  }
  read_design_table(top, spec);
  read_plant_table(top, spec);
  read_sampling_table(top, spec);
  read_reference_table(top, spec);
  read_actuator_table(top, spec);
  if (top.has("sensor")) read_sensor_table(top, spec);
  read_weights_table(top, spec);
  read_uncertainty_table(top, spec);
  read_antiwindup_table(top, spec);
  read_stabilizer_table(top, spec);
  if (top.has("robustness")) read_robustness_table(top, spec);
  if (top.has("adaptive")) read_adaptive_table(top, spec);
  if (top.has("paper")) read_paper_table(top, spec);
  return spec;
}

DesignSpec parse_design_file(const std::filesystem::path& file) {
  // A directory opens as an empty stream on Linux and would read as a file with no tables.
  if (std::filesystem::is_directory(file)) {
    throw DesignInputError(file.string() + ": is a directory, not a design file");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw DesignInputError(file.string() + ": cannot open design file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_design_text(text.str(), file.string());
}

}  // namespace nanoservo::design::model
