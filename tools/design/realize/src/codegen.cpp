#include "nanoservo/design/realize/codegen.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "nanoservo/blob/coefficient_blob.hpp"

namespace nanoservo::design::realize {
namespace {

std::string printf_string(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

// Exact float literal: hexfloat of the float value, e.g. 0x1.8p+1F.
std::string float_literal(float v) {
  if (v == 0.0F) return std::signbit(v) ? "-0.0F" : "0.0F";
  return printf_string("%a", static_cast<double>(v)) + "F";
}

const char* kind_enum(SectionKind kind) {
  switch (kind) {
    case SectionKind::kBiquad:
      return "::nanoservo::SectionKind::kBiquad";
    case SectionKind::kDelta1:
      return "::nanoservo::SectionKind::kDelta1";
    case SectionKind::kDelta2:
      return "::nanoservo::SectionKind::kDelta2";
  }
  return "?";
}

constexpr std::array<const char*, 5> kFields = {"k", "internal_model", "theta1", "theta2",
                                                "theta2_wp"};

void write_cascade(std::ostringstream& o, const CascadeCoefficients<SectionF32>& c) {
  o << "{" << static_cast<int>(c.section_count) << ", {{\n";
  for (std::size_t i = 0; i < c.section_count; ++i) {
    const SectionF32& s = c.sections[i];
    o << "        {" << kind_enum(s.kind) << ", {{";
    for (std::size_t k = 0; k < kSectionCoefficients; ++k) {
      o << (k ? ", " : "") << float_literal(s.c[k]);
    }
    o << "}}},  //";
    for (std::size_t k = 0; k < kSectionCoefficients; ++k) {
      o << " " << printf_string("%.9g", static_cast<double>(s.c[k]));
    }
    o << "\n";
  }
  o << "    }}}";
}

void write_cascade(std::ostringstream& o, const CascadeCoefficients<SectionQ31>& c) {
  o << "{" << static_cast<int>(c.section_count) << ", {{\n";
  for (std::size_t i = 0; i < c.section_count; ++i) {
    const SectionQ31& s = c.sections[i];
    o << "        {" << kind_enum(s.kind) << ", {{";
    for (std::size_t k = 0; k < kSectionCoefficients; ++k) {
      // INT32_MIN never occurs (quantize.hpp), so every mantissa is a plain literal.
      o << (k ? ", " : "") << s.mantissa[k];
    }
    o << "}}, {{";
    for (std::size_t k = 0; k < kSectionCoefficients; ++k) {
      o << (k ? ", " : "") << static_cast<int>(s.exponent[k]);
    }
    o << "}}},  //";
    for (std::size_t k = 0; k < kSectionCoefficients; ++k) {
      o << " "
        << printf_string("%.9g", numeric::q31_coefficient_value(s.mantissa[k], s.exponent[k]));
    }
    o << "\n";
  }
  o << "    }}}";
}

template <class Section>
void write_controller(std::ostringstream& o, const ControllerCoefficients<Section>& c,
                      const char* type, const char* name) {
  o << "inline constexpr ::nanoservo::" << type << " " << name << " = {\n";
  const std::array<const CascadeCoefficients<Section>*, 5> blocks = {
      &c.k, &c.internal_model, &c.theta1, &c.theta2, &c.theta2_wp};
  for (std::size_t b = 0; b < 5; ++b) {
    o << "    /* ." << kFields[b] << " = */ ";
    write_cascade(o, *blocks[b]);
    o << ",\n";
  }
  o << "    /* .sigma1_v = */ " << float_literal(c.sigma1_v) << ",\n";
  o << "    /* .sigma2_v = */ " << float_literal(c.sigma2_v) << ",\n";
  o << "    /* .sample_rate_hz = */ " << float_literal(c.sample_rate_hz) << ",\n";
  o << "    /* .scaling = */ {" << float_literal(c.scaling.position_full_scale_um) << ", "
    << float_literal(c.scaling.error_full_scale_um) << ", "
    << float_literal(c.scaling.voltage_full_scale_v) << "},\n";
  const AdaptiveModelParameters& a = c.adaptive;
  o << "    /* .adaptive = */ {" << float_literal(a.gain_initial) << ", "
    << float_literal(a.gain_min) << ", " << float_literal(a.gain_max) << ", "
    << float_literal(a.max_gain_step) << ", " << float_literal(a.forgetting_rate) << ", "
    << float_literal(a.step_size) << ", " << float_literal(a.power_floor_um2) << ", "
    << float_literal(a.model_input_bound_v) << "},\n";
  o << "};\n";
}

std::string hex64(std::uint64_t v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(v));
  return buffer;
}

std::string g(double v, const char* format = "%.6g") {
  return printf_string(format, v);
}

nlohmann::json roots_json(const std::vector<Complex>& roots) {
  nlohmann::json a = nlohmann::json::array();
  for (Complex r : roots) a.push_back({json_number(r.real()), json_number(r.imag())});
  return a;
}

nlohmann::json coefficients_json(const std::array<double, kSectionCoefficients>& c) {
  nlohmann::json a = nlohmann::json::array();
  for (double v : c) a.push_back(json_number(v));
  return a;
}

nlohmann::json choice_json(const SectionChoice& c, Format f) {
  nlohmann::json j;
  j["structure"] = kind_name(c.kind);
  j["exact"] = coefficients_json(c.exact.c);
  j["realized"] = coefficients_json(c.realized.c);
  j["pole_error"] = json_number(c.pole_error);
  j["zero_error"] = json_number(c.zero_error);
  j["meets_tolerance"] = c.meets;
  if (f == Format::kQ31) {
    nlohmann::json m = nlohmann::json::array();
    nlohmann::json e = nlohmann::json::array();
    for (std::size_t k = 0; k < kSectionCoefficients; ++k) {
      m.push_back(c.q31.mantissa[k]);
      e.push_back(static_cast<int>(c.q31.exponent[k]));
    }
    j["mantissa"] = m;
    j["exponent"] = e;
  }
  double radius = 0.0;
  for (Complex p : section_poles(c.realized)) radius = std::max(radius, std::abs(p));
  j["pole_radius"] = json_number(radius);
  j["realized_poles"] = roots_json(section_poles(c.realized));
  j["realized_zeros"] = roots_json(section_zeros(c.realized));
  return j;
}

}  // namespace

nlohmann::json json_number(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0.0 ? "inf" : "-inf");
}

std::string generate_header(const ControllerRealization& r, const std::string& symbol) {
  const RealizationInput& in = r.input;
  std::ostringstream o;
  o << "// Generated by `nanoservo design` (tools/design/realize/src/codegen.cpp). Do not edit.\n";
  o << "// Design file: " << in.source_name << " (FNV-1a-64 " << hex64(in.source_hash) << ")\n";
  o << "// Design: " << in.design_name << ", fs = " << g(in.sample_rate_hz)
    << " Hz, internal model " << g(in.internal_model_frequency_hz) << " Hz, sigma = ["
    << g(in.sigma1_v) << ", " << g(in.sigma2_v) << "] V, computation delay "
    << in.computation_delay_samples << " sample(s)\n";
  for (const FormatVerification* v : {&r.verify_f32, &r.verify_q31}) {
    const char* name = v == &r.verify_f32 ? "f32" : "q31";
    o << "// " << name << ": closed loop " << (v->stable ? "stable" : "UNSTABLE") << ", max |z| "
      << g(v->closed_loop_max_radius, "%.9f") << ", slowest tau "
      << g(v->slowest_time_constant_s * 1e3) << " ms, internal model "
      << g(v->internal_model_hz, "%.9f") << " Hz (error "
      << g(v->internal_model_error_hz * 1e3, "%.3e") << " mHz), max section pole radius "
      << g(v->max_section_pole_radius, "%.9f") << ", Lemma 2 residual "
      << g(v->lemma2_max_rel_residual, "%.3e") << ", u noise "
      << g(v->noise_u_rms_v_per_lsb, "%.3e") << " V rms\n";
    // Only a multi-mode design lists its harmonics: the single model's header stays as it was.
    for (std::size_t i = 0; in.internal_model_harmonics.size() > 1 && i < v->harmonic_hz.size();
         ++i) {
      o << "// " << name << ": internal model harmonic " << in.internal_model_harmonics[i] << " "
        << g(v->harmonic_hz[i], "%.9f") << " Hz (error " << g(v->harmonic_error_hz[i] * 1e3, "%.3e")
        << " mHz)\n";
    }
  }
  o << "// Accepted: " << (r.accepted ? "yes" : "NO") << "\n";
  for (const std::string& why : r.refusals) o << "//   refused: " << why << "\n";
  for (const BlockReport& b : r.blocks) {
    o << "// " << b.name << ": " << b.input_signal << " -> " << b.output_signal << ", sections:";
    for (const SectionReport& s : b.sections)
      o << " " << kind_name(s.f32.kind) << "/" << kind_name(s.q31.kind);
    o << " (f32/q31)\n";
  }
  o << "#pragma once\n";
  o << "#include \"nanoservo/control/coefficients.hpp\"\n\n";
  o << "namespace nanoservo::generated::" << symbol << " {\n\n";
  o << "inline constexpr const char* kDesignFile = \"" << in.source_name << "\";\n";
  o << "inline constexpr unsigned long long kDesignFileFnv1a64 = 0x" << hex64(in.source_hash)
    << "ULL;\n\n";
  write_controller(o, r.f32, "ControllerF32", "kControllerF32");
  o << "\n";
  write_controller(o, r.q31, "ControllerQ31", "kControllerQ31");
  o << "\n}  // namespace nanoservo::generated::" << symbol << "\n";
  return o.str();
}

std::vector<std::uint8_t> generate_blob(const ControllerRealization& r) {
  std::vector<std::byte> buffer(blob::kMaxBlobBytes);
  const blob::BlobResult result = blob::serialize_coefficient_blob({&r.f32, &r.q31}, buffer);
  if (!result.ok()) {
    throw std::runtime_error(std::string("coefficient blob: ") + blob::to_string(result.error) +
                             " (block " + blob::block_name(result.where.block) + ", section " +
                             std::to_string(result.where.section) + ")");
  }
  std::vector<std::uint8_t> out(result.size);
  for (std::size_t i = 0; i < result.size; ++i) out[i] = static_cast<std::uint8_t>(buffer[i]);
  return out;
}

namespace {
// The adaptive mode's gain law; both controllers carry the same one
// (controller_realization.cpp, store_tables).
nlohmann::json adaptive_json(const AdaptiveModelParameters& a) {
  return {{"gain_initial", a.gain_initial},
          {"gain_min", a.gain_min},
          {"gain_max", a.gain_max},
          {"max_gain_step", a.max_gain_step},
          {"forgetting_rate", a.forgetting_rate},
          {"step_size", a.step_size},
          {"power_floor_um2", a.power_floor_um2},
          {"model_input_bound_v", a.model_input_bound_v}};
}
}  // namespace

nlohmann::json blocks_json(const ControllerRealization& r) {
  nlohmann::json blocks = nlohmann::json::object();
  for (const BlockReport& b : r.blocks) {
    nlohmann::json j;
    j["input"] = b.input_signal;
    j["output"] = b.output_signal;
    j["units"] =
        b.name == "k" ? "V/um" : (b.name == "theta2" || b.name == "theta2_wp" ? "um/V" : "V/V");
    j["stored_form"] =
        b.name.rfind("theta", 0) == 0 ? "z*theta (output is next sample's value)" : "as is";
    nlohmann::json tf;
    tf["form"] = "H(z) = gain * z^-delay * prod(1 - zero z^-1) / prod(1 - pole z^-1)";
    tf["gain"] = json_number(b.model.gain);
    tf["delay"] = b.model.delay;
    tf["zeros"] = roots_json(b.model.zeros);
    tf["poles"] = roots_json(b.model.poles);
    j["discrete_tf"] = tf;
    j["q31_input_full_scale"] = json_number(b.input_full_scale);
    j["q31_output_full_scale"] = json_number(b.output_full_scale);
    j["q31_input_bound"] = json_number(b.input_bound);
    j["realized_max_rel_error"] = {{"f32", json_number(b.realized_max_rel_error_f32)},
                                   {"q31", json_number(b.realized_max_rel_error_q31)}};
    nlohmann::json sections = nlohmann::json::array();
    for (const SectionReport& s : b.sections) {
      nlohmann::json sj;
      sj["poles"] = roots_json(s.plan.poles);
      sj["zeros"] = roots_json(s.plan.zeros);
      sj["delays"] = s.plan.delays;
      sj["internal_model"] = s.plan.internal_model;
      sj["node_full_scale"] = json_number(s.node_full_scale);
      sj["node_peak"] = json_number(s.node_peak);
      sj["node_l1_bound"] =
          s.l1_applicable ? json_number(s.node_l1_bound) : nlohmann::json(nullptr);
      // The Q31 scaling rule (controller_realization.hpp): which bound the node's full scale
      // holds, the bound, and the headroom full_scale / bound (>= 1 for internal nodes).
      nlohmann::json scale;
      scale["bound_kind"] = s.block_output    ? "block_output_signal"
                            : s.l1_applicable ? "l1_of_saturated_block_input"
                            : s.node_measurement_l1 > 0.0
                                ? "closed_loop_reference_peak_plus_measurement_l1"
                                : "simulated_peak";
      scale["bound"] = json_number(s.node_bound);
      scale["measurement_l1_per_um"] = s.node_measurement_l1 > 0.0
                                           ? json_number(s.node_measurement_l1)
                                           : nlohmann::json(nullptr);
      scale["headroom"] = s.node_bound > 0.0 ? json_number(s.node_full_scale / s.node_bound)
                                             : nlohmann::json(nullptr);
      sj["q31_scaling"] = scale;
      sj["f32"] = choice_json(s.f32, Format::kF32);
      sj["f32"]["noise_gain"] = json_number(s.noise_gain_f32);
      sj["q31"] = choice_json(s.q31, Format::kQ31);
      sj["q31"]["noise_gain"] = json_number(s.noise_gain_q31);
      sections.push_back(sj);
    }
    j["sections"] = sections;
    blocks[b.name] = j;
  }
  nlohmann::json wiring = nlohmann::json::array();
  wiring.push_back("y_lin = y + y_d");
  wiring.push_back("e = r - y_lin");
  wiring.push_back("u_lin = k(e)");
  wiring.push_back("u = internal_model(u_lin - u_d)");
  wiring.push_back("u_m = clamp(u, sigma1_v, sigma2_v); u_tilde = u - u_m");
  wiring.push_back("robust: u_d[n+1] = theta1(u_tilde)[n], y_d[n+1] = theta2(u_tilde)[n]");
  wiring.push_back("wp: u_d = 0, y_d[n+1] = theta2_wp(u_tilde)[n]");
  wiring.push_back("plant: y = G_d(z^-" + std::to_string(r.input.computation_delay_samples) +
                   " u_m)");
  blocks["wiring"] = wiring;
  blocks["units"] = "f32 tables: um and V; q31 tables: fractions of the full scales in `scaling`";
  const ControllerScaling& sc = r.q31.scaling;
  blocks["scaling"] = {{"position_full_scale_um", sc.position_full_scale_um},
                       {"error_full_scale_um", sc.error_full_scale_um},
                       {"voltage_full_scale_v", sc.voltage_full_scale_v}};
  blocks["adaptive"] = adaptive_json(r.q31.adaptive);
  return blocks;
}

nlohmann::json quantized_json(const ControllerRealization& r) {
  nlohmann::json q;
  for (const FormatVerification* v : {&r.verify_f32, &r.verify_q31}) {
    nlohmann::json j;
    j["stable"] = v->stable;
    j["closed_loop_max_radius"] = json_number(v->closed_loop_max_radius);
    j["slowest_time_constant_s"] = json_number(v->slowest_time_constant_s);
    j["max_pole_radius"] = json_number(v->max_section_pole_radius);
    j["internal_model_hz"] = json_number(v->internal_model_hz);
    j["internal_model_error_mhz"] = json_number(v->internal_model_error_hz * 1e3);
    nlohmann::json harmonics = nlohmann::json::array();
    for (std::size_t i = 0; i < v->harmonic_hz.size(); ++i) {
      harmonics.push_back({{"harmonic", r.input.internal_model_harmonics[i]},
                           {"realized_hz", json_number(v->harmonic_hz[i])},
                           {"error_mhz", json_number(v->harmonic_error_hz[i] * 1e3)}});
    }
    j["internal_model_harmonics"] = harmonics;
    j["lemma2_max_rel_residual"] = json_number(v->lemma2_max_rel_residual);
    j["lemma2_max_rel_residual_including_f0_band"] = json_number(v->lemma2_max_rel_residual_full);
    j["noise_u_rms_v"] = json_number(v->noise_u_rms_v_per_lsb);
    j["kernel_saturations"] = v->saturations;
    j["kernel_error_clips"] = v->error_clips;
    j["nonfinite"] = v->nonfinite;
    j["max_tracking_error_um"] = json_number(v->max_tracking_error_um);
    j["max_u_deviation_from_double_v"] = json_number(v->max_u_deviation_v);
    j["failures"] = v->failures;
    q[v == &r.verify_f32 ? "f32" : "q31"] = j;
  }
  q["accepted"] = r.accepted;
  q["refusals"] = r.refusals;
  q["double_max_tracking_error_um"] = json_number(r.double_max_tracking_error_um);
  q["designed_lemma2_max_rel_residual"] = json_number(r.designed_lemma2_max_rel_residual);
  q["designed_closed_loop_max_radius"] = json_number(r.designed_closed_loop_max_radius);
  return q;
}

}  // namespace nanoservo::design::realize
