#include "scenario.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "builtin_scenarios.hpp"
#include "nanoservo/config/toml_table_reader.hpp"

namespace nanoservo::sim {
namespace {

using config::format_number;
using Reader = config::TomlTableReader<ScenarioError>;

const std::set<std::string> kAwModes = {"none", "wp", "robust"};
const std::set<std::string> kStagePresets = {"paper", "stress", "linear"};
const std::set<std::string> kControllers = {"paper_50hz", "paper_5hz", "paper_50hz_robust",
                                            "paper_50hz_paper_shape"};

void read_stage(Reader& r, StageSpec& s) {
  s.preset = r.one_of("preset", s.preset, kStagePresets);
  s.load_g = r.non_negative_or("load_g", s.load_g);
  s.resonance_scale = r.positive_or("resonance_scale", s.resonance_scale);
  s.damping_factor = r.positive_or("damping_factor", s.damping_factor);
  s.sub_steps = static_cast<int>(r.integer_or("sub_steps", 1, 16, s.sub_steps));
  r.reject_unknown_keys();
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source) {
  const toml::table root = config::parse_toml<ScenarioError>(text, source);
  Reader top(root, source, "");
  Scenario s;
  s.source = source;
  s.name = top.string_or("name", "");
  if (s.name.empty()) top.fail("name", "missing (a scenario name is required)");
  s.title = top.string_or("title", s.name);
  s.paper = top.string_or("paper", "");
  s.controller = top.one_of("controller", s.controller, kControllers);
  s.aw_modes = top.strings_or("aw_modes", s.aw_modes, kAwModes);

  if (auto run = top.optional_table("run")) {
    s.duration_s = run->positive_or("duration_s", s.duration_s);
    s.sample_rate_hz = run->positive_or("sample_rate_hz", s.sample_rate_hz);
    run->reject_unknown_keys();
  }
  if (auto window = top.optional_table("window")) {
    s.t0_s = window->non_negative_or("t0_s", s.t0_s);
    s.tf_s = window->positive_or("tf_s", s.tf_s);
    window->reject_unknown_keys();
  }
  if (s.t0_s + s.tf_s > s.duration_s * (1.0 + 1e-12)) {
    top.fail("window", "t0_s + tf_s = " + format_number(s.t0_s + s.tf_s) +
                           " s lies beyond the run ([run] duration_s = " +
                           format_number(s.duration_s) + " s)");
  }
  if (auto ref = top.optional_table("reference")) {
    ReferenceSpec& r = s.reference;
    r.amplitude_um = ref->non_negative_or("amplitude_um", r.amplitude_um);
    r.offset_um = ref->number_or("offset_um", r.offset_um);
    r.frequency_hz = ref->positive_or("frequency_hz", r.frequency_hz);
    r.phase_rad = ref->number_or("phase_rad", r.phase_rad);
    r.ramp_s = ref->non_negative_or("ramp_s", r.ramp_s);
    if (r.offset_um - r.amplitude_um < kStrokeMinUm - 1e-9 ||
        r.offset_um + r.amplitude_um > kStrokeMaxUm + 1e-9) {
      ref->fail("", "reference " + format_number(r.offset_um) + " +- " +
                        format_number(r.amplitude_um) + " um leaves the stroke [0, 100] um");
    }
    if (r.frequency_hz >= 0.5 * s.sample_rate_hz) ref->fail("frequency_hz", "above Nyquist");
    if (r.ramp_s > s.t0_s) ref->fail("ramp_s", "the start ramp must end before the window (t0_s)");
    ref->reject_unknown_keys();
  }
  if (auto stage = top.optional_table("stage")) read_stage(*stage, s.stage);
  if (auto act = top.optional_table("actuator")) {
    ActuatorSpec& a = s.actuator;
    a.sigma1_v = act->number_or("sigma1_v", a.sigma1_v);
    a.sigma2_v = act->number_or("sigma2_v", a.sigma2_v);
    a.computation_delay = act->boolean_or("computation_delay", a.computation_delay);
    if (a.sigma1_v < 0.0 || a.sigma2_v > 10.0 || !(a.sigma1_v < a.sigma2_v)) {
      act->fail("",
                "saturation bounds must satisfy 0 <= sigma1_v < sigma2_v <= 10 V (the DAC "
                "span), got [" +
                    format_number(a.sigma1_v) + ", " + format_number(a.sigma2_v) + "]");
    }
    act->reject_unknown_keys();
  }
  if (auto sensor = top.optional_table("sensor")) {
    SensorSpec& e = s.sensor;
    e.resolution_nm = sensor->positive_or("resolution_nm", e.resolution_nm);
    // A finer count models an ideal sensor (fig12); below 1 pm the travel would no longer fit
    // the firmware's count range (Q31 position clamps at 2^30 counts).
    if (e.resolution_nm < kFinestResolutionNm) {
      sensor->fail("resolution_nm", "must be at least " + format_number(kFinestResolutionNm) +
                                        " nm (the 32-bit count must span the travel), got " +
                                        format_number(e.resolution_nm));
    }
    e.noise_rms_nm = sensor->non_negative_or("noise_rms_nm", e.noise_rms_nm);
    e.seed = static_cast<std::uint64_t>(sensor->integer_or("seed", 0, 1LL << 62, 1));
    e.jump_at_s = sensor->optional_non_negative("jump_at_s");
    e.jump_nm = sensor->number_or("jump_nm", e.jump_nm);
    e.lost_from_s = sensor->optional_non_negative("lost_from_s");
    e.lost_for_s = sensor->non_negative_or("lost_for_s", e.lost_for_s);
    sensor->reject_unknown_keys();
  }
  if (auto d = top.optional_table("interference")) {
    InterferenceSpec& i = s.interference;
    i.enabled = d->boolean_or("enabled", i.enabled);
    i.shape = d->one_of("shape", i.shape, {"pulse", "sine"});
    i.amplitude_v = d->number_or("amplitude_v", i.amplitude_v);
    i.frequency_hz = d->positive_or("frequency_hz", i.frequency_hz);
    i.width_s = d->positive_or("width_s", i.width_s);
    i.start_s = d->non_negative_or("start_s", i.start_s);
    if (i.width_s * i.frequency_hz > 1.0) d->fail("width_s", "longer than the period");
    d->reject_unknown_keys();
  }
  if (auto d = top.optional_table("output_disturbance")) {
    OutputDisturbanceSpec& o = s.output_disturbance;
    o.enabled = d->boolean_or("enabled", o.enabled);
    o.shape = d->one_of("shape", o.shape, {"step", "sine"});
    o.amplitude_um = d->number_or("amplitude_um", o.amplitude_um);
    o.frequency_hz = d->non_negative_or("frequency_hz", o.frequency_hz);
    o.start_s = d->non_negative_or("start_s", o.start_s);
    if (o.shape == "sine" && !(o.frequency_hz > 0.0)) d->fail("frequency_hz", "must be positive");
    d->reject_unknown_keys();
  }
  if (auto t = top.optional_table("targets")) {
    TargetSpec& g = s.targets;
    if (t->has("e_m_nm")) g.e_m_nm = t->positive_or("e_m_nm", 0.0);
    if (t->has("l2_nm")) g.l2_nm = t->positive_or("l2_nm", 0.0);
    if (t->has("sat_u_m_v")) g.sat_u_m_v = t->non_negative_or("sat_u_m_v", 0.0);
    g.aw = t->strings_or("aw", g.aw, kAwModes);
    g.diverge_aw = t->strings_or("diverge_aw", g.diverge_aw, kAwModes);
    t->reject_unknown_keys();
  }
  if (const toml::array* cases = top.array_of_tables("case")) {
    std::set<std::string> labels;
    for (const toml::node& node : *cases) {
      Reader c(*node.as_table(), source, "case");
      CaseSpec spec;
      spec.label = c.string_or("label", "");
      if (spec.label.empty()) c.fail("label", "missing (each [[case]] needs a label)");
      if (!labels.insert(spec.label).second) c.fail("label", "duplicate '" + spec.label + "'");
      spec.load_g = c.non_negative_or("load_g", s.stage.load_g);
      spec.resonance_scale = c.positive_or("resonance_scale", s.stage.resonance_scale);
      spec.damping_factor = c.positive_or("damping_factor", s.stage.damping_factor);
      c.reject_unknown_keys();
      s.cases.push_back(spec);
    }
  }
  top.reject_unknown_keys();
  if (s.stage.load_g > 1000.0) top.fail("stage", "load_g above 1 kg is outside the model");
  return s;
}

std::vector<std::string> builtin_scenario_names() {
  std::vector<std::string> names;
  for (const auto& entry : kBuiltinScenarios) names.emplace_back(entry.name);
  return names;
}

Scenario load_scenario(const std::string& name_or_path) {
  const bool is_path =
      name_or_path.find('/') != std::string::npos ||
      (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".toml");
  if (is_path) {
    std::ifstream in(name_or_path, std::ios::binary);
    if (!in) throw ScenarioError("scenario file " + name_or_path + ": cannot open");
    std::ostringstream text;
    text << in.rdbuf();
    return parse_scenario(text.str(), name_or_path);
  }
  for (const auto& entry : kBuiltinScenarios) {
    if (name_or_path == entry.name) {
      Scenario s = parse_scenario(std::string(entry.text), std::string(entry.name) + ".toml");
      if (s.name != name_or_path) {
        throw ScenarioError(std::string(entry.name) + ".toml: name '" + s.name +
                            "' differs from the file name");
      }
      return s;
    }
  }
  std::string list;
  for (const auto& n : builtin_scenario_names()) list += (list.empty() ? "" : ", ") + n;
  throw ScenarioError("unknown scenario '" + name_or_path + "' (built in: " + list +
                      "; or give a path to a .toml file)");
}

}  // namespace nanoservo::sim
