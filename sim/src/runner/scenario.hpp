#pragma once
// A simulation scenario (sim/scenarios/*.toml): what runs, on which stage, with which
// disturbances, and over which window the paper's indices are computed (Sec. V-B).
// Parsing is strict: unknown keys, wrong types, negative durations, a window beyond the run or
// a reference beyond the stroke throw ScenarioError naming the file, table and key.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "nanoservo/base/control_rate.hpp"

namespace nanoservo::sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReferenceSpec {
  double amplitude_um = 50.0;
  double offset_um = 50.0;
  double frequency_hz = 50.0;
  double phase_rad = 1.5707963267948966;  // r = 50 sin(2 pi f t + pi/2) + 50 (Tables I, II)
  double ramp_s = 0.25;                   // linear start of amplitude and offset (firmware)
  // sine | triangle (peak to peak 2·amplitude_um; sim/README.md, "Triangle and raster
  // references"), with the share of each scan line spent rounding its turn-arounds and the
  // central share of each line the scan indices measure (scan_metrics.hpp).
  std::string waveform = "sine";
  double turnaround_fraction = 0.0;
  double scan_fraction = 0.8;
};

struct StageSpec {
  std::string preset = "paper";  // paper | stress | linear
  double load_g = 0.0;
  double resonance_scale = 1.0;
  double damping_factor = 1.0;
  int sub_steps = 4;
};

struct ActuatorSpec {
  double sigma1_v = 0.0;
  double sigma2_v = 10.0;
  bool computation_delay = true;
};

// The finest encoder count a scenario may ask for: 1 pm, an ideal sensor for the controller
// (f32 resolves about 7.6 pm at 100 um; the 1.2 nm encoder's quantization is 1200 times
// coarser) while 120 um of travel stays below 2^30 counts.
inline constexpr double kFinestResolutionNm = 0.001;

struct SensorSpec {
  double resolution_nm = 1.2;  // encoder count; the MicroE encoder of the paper
  double noise_rms_nm = 0.3;
  std::uint64_t seed = 1;
  std::optional<double> jump_at_s;
  double jump_nm = 0.0;
  std::optional<double> lost_from_s;
  double lost_for_s = 0.0;
};

// The periodic interference of Figs. 13, 17, 18, added to the command before the saturation.
struct InterferenceSpec {
  bool enabled = false;
  std::string shape = "pulse";  // pulse (raised-cosine bump once per period) | sine
  double amplitude_v = 0.5;
  double frequency_hz = 5.0;
  double width_s = 0.004;  // pulse only
  double start_s = 0.0;
};

struct OutputDisturbanceSpec {
  bool enabled = false;
  std::string shape = "step";  // step | sine
  double amplitude_um = 0.0;
  double frequency_hz = 0.0;  // sine only
  double start_s = 0.0;
};

// One point of a sweep (fig14, fig19): overrides of the stage.
struct CaseSpec {
  std::string label = "nominal";
  double load_g = 0.0;
  double resonance_scale = 1.0;
  double damping_factor = 1.0;
};

// The tracking targets for this scenario (printed as met / missed, asserted by tests).
struct TargetSpec {
  std::optional<double> e_m_nm;
  std::optional<double> l2_nm;
  std::optional<double> sat_u_m_v;
  std::optional<double> scan_e_m_nm;  // a triangle's scan e_m (scan_metrics.hpp)
  std::vector<std::string> aw = {"none", "wp", "robust"};  // modes the targets apply to
  std::vector<std::string> diverge_aw;                     // modes expected to diverge
};

struct Scenario {
  std::string name;
  std::string title;
  std::string paper;   // which figure / table it reproduces
  std::string source;  // file it came from
  std::string controller = "paper_50hz";
  std::vector<std::string> aw_modes = {"robust"};  // modes `--all` runs
  double duration_s = 2.0;
  double t0_s = 1.0;
  double tf_s = 1.0;
  double sample_rate_hz = static_cast<double>(kControlRateHz);
  ReferenceSpec reference;
  StageSpec stage;
  ActuatorSpec actuator;
  SensorSpec sensor;
  InterferenceSpec interference;
  OutputDisturbanceSpec output_disturbance;
  TargetSpec targets;
  std::vector<CaseSpec> cases;  // empty: one run with the stage spec as it is
};

inline constexpr double kStrokeMinUm = 0.0;
inline constexpr double kStrokeMaxUm = 100.0;

// Parses TOML text; `source` names the file in messages.
Scenario parse_scenario(const std::string& text, const std::string& source);

// Built-in scenarios (sim/scenarios/*.toml, compiled in) by name, and their names.
std::vector<std::string> builtin_scenario_names();
// NAME of a built-in scenario, or a path to a .toml file.
Scenario load_scenario(const std::string& name_or_path);

}  // namespace nanoservo::sim
