#include "scenario.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "builtin_scenarios.hpp"
#include "nanoservo/config/toml_table_reader.hpp"
#include "triangle_drive.hpp"

namespace nanoservo::sim {
namespace {

using config::format_number;
using Reader = config::TomlTableReader<ScenarioError>;

constexpr double kMaxLoadG = 1000.0;
constexpr double kMaxRunSamples = 2147483648.0;      // 2^31
constexpr double kMaxDisturbanceTable = 16777216.0;  // 2^24 samples, 134 MB of doubles
constexpr const char* kLabelCharacters =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789._-";

// Reader::fail's message for a check that spans tables, where the table may be absent.
[[noreturn]] void fail_in(const std::string& source, const std::string& table,
                          const std::string& key, const std::string& message) {
  throw ScenarioError(source + ": [" + table + "] " + key + ": " + message);
}

const std::set<std::string> kAwModes = {"none", "wp", "robust", "adaptive"};
const std::set<std::string> kStagePresets = {"paper", "stress", "linear"};
const std::set<std::string> kControllers = {"paper_50hz",           "paper_5hz",
                                            "paper_50hz_robust",    "paper_50hz_paper_shape",
                                            "paper_50hz_optimized", "paper_50hz_harmonic",
                                            "paper_5hz_harmonic",   "raster_10hz",
                                            "raster_25hz",          "raster_10hz_harmonic",
                                            "raster_25hz_harmonic"};

void read_stage(Reader& r, StageSpec& s) {
  s.preset = r.one_of("preset", s.preset, kStagePresets);
  s.load_g = r.non_negative_or("load_g", s.load_g);
  s.resonance_scale = r.positive_or("resonance_scale", s.resonance_scale);
  s.damping_factor = r.positive_or("damping_factor", s.damping_factor);
  s.sub_steps = static_cast<int>(r.integer_or("sub_steps", 1, 16, s.sub_steps));
  r.reject_unknown_keys();
}

// The scenario's name, title, paper figure, controller and antiwindup modes.
void read_identity(Reader& top, Scenario& s) {
  s.name = top.string_or("name", "");
  if (s.name.empty()) top.fail("name", "missing (a scenario name is required)");
  s.title = top.string_or("title", s.name);
  s.paper = top.string_or("paper", "");
  s.controller = top.one_of("controller", s.controller, kControllers);
  s.aw_modes = top.strings_or("aw_modes", s.aw_modes, kAwModes);
}

// [run] and [window]; the window must lie within the run.
void read_run_and_window(Reader& top, Scenario& s) {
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
}

void read_reference(Reader& ref, ReferenceSpec& r) {
  r.amplitude_um = ref.non_negative_or("amplitude_um", r.amplitude_um);
  r.offset_um = ref.number_or("offset_um", r.offset_um);
  r.frequency_hz = ref.positive_or("frequency_hz", r.frequency_hz);
  r.phase_rad = ref.number_or("phase_rad", r.phase_rad);
  r.ramp_s = ref.non_negative_or("ramp_s", r.ramp_s);
  r.waveform = ref.one_of("waveform", r.waveform, {"sine", "triangle"});
  const bool triangle = r.waveform == "triangle";
  if (ref.has("turnaround_fraction")) {
    if (!triangle) ref.fail("turnaround_fraction", "applies to waveform = \"triangle\" only");
    r.turnaround_fraction = ref.non_negative_or("turnaround_fraction", r.turnaround_fraction);
    if (r.turnaround_fraction > 1.0) {
      ref.fail("turnaround_fraction",
               "must lie in [0, 1] (the share of each scan line spent "
               "turning), got " +
                   format_number(r.turnaround_fraction));
    }
  }
  if (ref.has("scan_fraction")) {
    if (!triangle) ref.fail("scan_fraction", "applies to waveform = \"triangle\" only");
    r.scan_fraction = ref.number_or("scan_fraction", r.scan_fraction);
    if (!(r.scan_fraction > 0.0 && r.scan_fraction <= 1.0)) {
      ref.fail("scan_fraction",
               "must lie in (0, 1] (the central share of each scan line the "
               "scan indices measure), got " +
                   format_number(r.scan_fraction));
    }
  }
  if (r.offset_um - r.amplitude_um < kStrokeMinUm - 1e-9 ||
      r.offset_um + r.amplitude_um > kStrokeMaxUm + 1e-9) {
    ref.fail("", "reference " + format_number(r.offset_um) + " +- " +
                     format_number(r.amplitude_um) + " um leaves the stroke [0, 100] um");
  }
  ref.reject_unknown_keys();
}

// The reference and the run's length against the run's sample rate and window.
void check_reference_and_length(const Scenario& s, const std::string& source) {
  // Against [run] and [window] whether or not the file has a [reference] table: the defaults
  // (50 Hz, a 0.25 s ramp) must fit a file's own sample rate and window too.
  if (s.reference.frequency_hz >= 0.5 * s.sample_rate_hz) {
    fail_in(source, "reference", "frequency_hz",
            format_number(s.reference.frequency_hz) +
                " Hz is above Nyquist ([run] sample_rate_hz = " + format_number(s.sample_rate_hz) +
                " Hz)");
  }
  if (s.reference.ramp_s > s.t0_s) {
    fail_in(source, "reference", "ramp_s",
            "the start ramp (" + format_number(s.reference.ramp_s) +
                " s) must end before the window ([window] t0_s = " + format_number(s.t0_s) + " s)");
  }
  // Every sample of the run is stepped, and the trace holds one row per sample: a bound that no
  // study needs to reach (2^31 samples, 29.8 h at 20 kHz) keeps an extra digit from running
  // for days or asking for terabytes.
  if (s.duration_s * s.sample_rate_hz > kMaxRunSamples) {
    fail_in(source, "run", "duration_s",
            format_number(s.duration_s) + " s at " + format_number(s.sample_rate_hz) + " Hz is " +
                format_number(s.duration_s * s.sample_rate_hz) + " samples, more than the " +
                format_number(kMaxRunSamples) + " a run may have");
  }
}

// A triangle the actuator cannot drive (triangle_drive.hpp: the identified stage's exact
// drive against [sigma1, sigma2]).
void check_triangle_slew(const Scenario& s, const std::string& source) {
  const ReferenceSpec& r = s.reference;
  if (r.waveform != "triangle") return;
  const TriangleDrive d =
      triangle_drive(r.amplitude_um, r.offset_um, r.frequency_hz, r.turnaround_fraction);
  const double sigma1 = s.actuator.sigma1_v;
  const double sigma2 = s.actuator.sigma2_v;
  if (d.u_min_v >= sigma1 && d.u_max_v <= sigma2) return;
  fail_in(source, "reference", "frequency_hz",
          "the triangle " + format_number(r.offset_um) + " +- " + format_number(r.amplitude_um) +
              " um at " + format_number(r.frequency_hz) + " Hz (turnaround_fraction " +
              format_number(r.turnaround_fraction) + ") runs its lines at " +
              format_number(d.line_velocity_um_s) + " um/s; to follow it the stage needs a " +
              "drive (a0 r + a1 dr/dt + a2 d2r/dt2 + d3r/dt3)/b0 of " + format_number(d.u_min_v) +
              " to " + format_number(d.u_max_v) + " V, outside the actuator's [" +
              format_number(sigma1) + ", " + format_number(sigma2) +
              "] V (slew model: sim/README.md, \"Triangle and raster "
              "references\")");
}

void read_actuator(Reader& act, ActuatorSpec& a) {
  a.sigma1_v = act.number_or("sigma1_v", a.sigma1_v);
  a.sigma2_v = act.number_or("sigma2_v", a.sigma2_v);
  a.computation_delay = act.boolean_or("computation_delay", a.computation_delay);
  if (a.sigma1_v < 0.0 || a.sigma2_v > 10.0 || !(a.sigma1_v < a.sigma2_v)) {
    act.fail("",
             "saturation bounds must satisfy 0 <= sigma1_v < sigma2_v <= 10 V (the DAC "
             "span), got [" +
                 format_number(a.sigma1_v) + ", " + format_number(a.sigma2_v) + "]");
  }
  act.reject_unknown_keys();
}

// The encoder and its injected faults, which must fall within the run (`duration_s`).
void read_sensor(Reader& sensor, SensorSpec& e, double duration_s) {
  e.resolution_nm = sensor.positive_or("resolution_nm", e.resolution_nm);
  // A finer count models an ideal sensor (fig12); below 1 pm the travel would no longer fit
  // the firmware's count range (Q31 position clamps at 2^30 counts).
  if (e.resolution_nm < kFinestResolutionNm) {
    sensor.fail("resolution_nm", "must be at least " + format_number(kFinestResolutionNm) +
                                     " nm (the 32-bit count must span the travel), got " +
                                     format_number(e.resolution_nm));
  }
  e.noise_rms_nm = sensor.non_negative_or("noise_rms_nm", e.noise_rms_nm);
  // The encoder model rounds position plus noise to a 64-bit count; noise beyond the stroke
  // measures nothing and, large enough, would overflow that conversion.
  if (e.noise_rms_nm > kStrokeMaxUm * 1e3) {
    sensor.fail("noise_rms_nm",
                "must be at most the 100 um stroke (1e5 nm), got " + format_number(e.noise_rms_nm));
  }
  e.seed = static_cast<std::uint64_t>(sensor.integer_or("seed", 0, 1LL << 62, 1));
  e.jump_at_s = sensor.optional_non_negative("jump_at_s");
  e.jump_nm = sensor.number_or("jump_nm", e.jump_nm);
  // The jump is added to the 32-bit count (run.cpp): beyond it the jump would be lost.
  if (std::abs(e.jump_nm / e.resolution_nm) > 2147483647.0) {
    sensor.fail("jump_nm", format_number(e.jump_nm) + " nm is more than the 32-bit count spans (" +
                               format_number(2147483647.0 * e.resolution_nm) + " nm)");
  }
  e.lost_from_s = sensor.optional_non_negative("lost_from_s");
  e.lost_for_s = sensor.non_negative_or("lost_for_s", e.lost_for_s);
  // A fault injected after the run ends never happens: say so instead of running without it.
  const auto within_run = [&](const std::string& key, const std::optional<double>& at) {
    if (at && *at >= duration_s) {
      sensor.fail(key, format_number(*at) + " s lies beyond the run ([run] duration_s = " +
                           format_number(duration_s) + " s)");
    }
  };
  within_run("jump_at_s", e.jump_at_s);
  within_run("lost_from_s", e.lost_from_s);
  sensor.reject_unknown_keys();
}

void read_interference(Reader& d, InterferenceSpec& i) {
  i.enabled = d.boolean_or("enabled", i.enabled);
  i.shape = d.one_of("shape", i.shape, {"pulse", "sine"});
  i.amplitude_v = d.number_or("amplitude_v", i.amplitude_v);
  i.frequency_hz = d.positive_or("frequency_hz", i.frequency_hz);
  i.width_s = d.positive_or("width_s", i.width_s);
  i.start_s = d.non_negative_or("start_s", i.start_s);
  if (i.width_s * i.frequency_hz > 1.0) d.fail("width_s", "longer than the period");
  d.reject_unknown_keys();
}

// The output disturbance; a sine's period is played from a table at `sample_rate_hz`.
void read_output_disturbance(Reader& d, OutputDisturbanceSpec& o, double sample_rate_hz) {
  o.enabled = d.boolean_or("enabled", o.enabled);
  o.shape = d.one_of("shape", o.shape, {"step", "sine"});
  o.amplitude_um = d.number_or("amplitude_um", o.amplitude_um);
  o.frequency_hz = d.non_negative_or("frequency_hz", o.frequency_hz);
  o.start_s = d.non_negative_or("start_s", o.start_s);
  if (o.shape == "sine" && !(o.frequency_hz > 0.0)) d.fail("frequency_hz", "must be positive");
  // The sine is played from a table of one period (run.cpp): at least two samples (Nyquist),
  // at most kMaxDisturbanceTable.
  if (o.shape == "sine" && o.frequency_hz > 0.5 * sample_rate_hz) {
    d.fail("frequency_hz", format_number(o.frequency_hz) +
                               " Hz is above Nyquist ([run] sample_rate_hz = " +
                               format_number(sample_rate_hz) + " Hz)");
  }
  if (o.shape == "sine" && sample_rate_hz / o.frequency_hz > kMaxDisturbanceTable) {
    d.fail("frequency_hz", format_number(o.frequency_hz) + " Hz has a period of " +
                               format_number(sample_rate_hz / o.frequency_hz) +
                               " samples, longer than the " + format_number(kMaxDisturbanceTable) +
                               "-sample table");
  }
  // The stage leaves its travel range ([-10, 110] um) long before such a disturbance, and the
  // encoder's count conversion would overflow.
  if (std::abs(o.amplitude_um) > kStrokeMaxUm) {
    d.fail("amplitude_um",
           "must be within the 100 um stroke, got " + format_number(o.amplitude_um));
  }
  d.reject_unknown_keys();
}

void read_targets(Reader& t, TargetSpec& g) {
  if (t.has("e_m_nm")) g.e_m_nm = t.positive_or("e_m_nm", 0.0);
  if (t.has("l2_nm")) g.l2_nm = t.positive_or("l2_nm", 0.0);
  if (t.has("sat_u_m_v")) g.sat_u_m_v = t.non_negative_or("sat_u_m_v", 0.0);
  if (t.has("scan_e_m_nm")) g.scan_e_m_nm = t.positive_or("scan_e_m_nm", 0.0);
  g.aw = t.strings_or("aw", g.aw, kAwModes);
  g.diverge_aw = t.strings_or("diverge_aw", g.diverge_aw, kAwModes);
  t.reject_unknown_keys();
}

// One [[case]]: its label (unique in `labels`) and its overrides of the [stage] table.
CaseSpec read_case(Reader& c, const StageSpec& stage, std::set<std::string>& labels) {
  CaseSpec spec;
  spec.label = c.string_or("label", "");
  if (spec.label.empty()) c.fail("label", "missing (each [[case]] needs a label)");
  // The label names the case's files (LABEL-trace.csv, ...): a '/' or a leading '.' would
  // write outside --out or into a directory that is not there.
  if (spec.label.front() == '.' ||
      spec.label.find_first_not_of(kLabelCharacters) != std::string::npos) {
    c.fail("label", "'" + spec.label +
                        "' must be letters, digits, '.', '_' and '-', not starting with '.' "
                        "(it names the case's files)");
  }
  if (!labels.insert(spec.label).second) c.fail("label", "duplicate '" + spec.label + "'");
  spec.load_g = c.non_negative_or("load_g", stage.load_g);
  spec.resonance_scale = c.positive_or("resonance_scale", stage.resonance_scale);
  spec.damping_factor = c.positive_or("damping_factor", stage.damping_factor);
  if (spec.load_g > kMaxLoadG) c.fail("load_g", "above 1 kg is outside the model");
  c.reject_unknown_keys();
  return spec;
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source) {
  const toml::table root = config::parse_toml<ScenarioError>(text, source);
  Reader top(root, source, "");
  Scenario s;
  s.source = source;
  read_identity(top, s);
  read_run_and_window(top, s);
  if (auto ref = top.optional_table("reference")) read_reference(*ref, s.reference);
  check_reference_and_length(s, source);
  if (auto stage = top.optional_table("stage")) read_stage(*stage, s.stage);
  if (auto act = top.optional_table("actuator")) read_actuator(*act, s.actuator);
  check_triangle_slew(s, source);
  if (auto sensor = top.optional_table("sensor")) read_sensor(*sensor, s.sensor, s.duration_s);
  if (auto d = top.optional_table("interference")) read_interference(*d, s.interference);
  if (auto d = top.optional_table("output_disturbance")) {
    read_output_disturbance(*d, s.output_disturbance, s.sample_rate_hz);
  }
  if (auto t = top.optional_table("targets")) read_targets(*t, s.targets);
  if (const toml::array* cases = top.array_of_tables("case")) {
    std::set<std::string> labels;
    for (const toml::node& node : *cases) {
      Reader c(*node.as_table(), source, "case");
      s.cases.push_back(read_case(c, s.stage, labels));
    }
  }
  top.reject_unknown_keys();
  if (s.stage.load_g > kMaxLoadG) top.fail("stage", "load_g above 1 kg is outside the model");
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
    // A directory opens as an empty stream on Linux and would read as a file without a name.
    if (std::filesystem::is_directory(name_or_path)) {
      throw ScenarioError("scenario file " + name_or_path +
                          ": is a directory, not a scenario file");
    }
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
