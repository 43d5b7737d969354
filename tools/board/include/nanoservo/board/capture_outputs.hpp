#pragma once
// A capture's files, as `nanoservo sim` writes a run's: metrics.json with sim's keys and window
// rule (the paper's indices, Sec. V-B, through the one WindowAccumulator of the closed loop) and
// trace.csv with sim's column names where the quantity is the same. What differs, because a
// board cannot know it, is said in metrics.json (tools/board/README.md, "Capture files"):
//   - e = r - y_measured: the board has no true position, so e_m, L2[e] include the encoder's
//     quantization and noise (sim's measured_e_m_nm is the same quantity);
//   - the indices are taken over the records received, one every `decimation` samples; the
//     records missing in the window are counted (window_records_missing), never filled in.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/board/telemetry_capture.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "run.hpp"
#include "scenario.hpp"

namespace nanoservo::board {

// What the frames do not carry: the running controller's full scales (Q31) and actuator
// bounds, its mode, and the loop rate (hello reports them; controller.bin holds them).
struct CaptureContext {
  ControllerScaling scaling{};
  double sigma1_v = 0.0;  // the DAC span's bounds unless the controller says otherwise
  double sigma2_v = 10.0;
  std::string aw = "unknown";
  std::string controller_origin = "unknown";
  std::string port;
  double sample_rate_hz = static_cast<double>(kControlRateHz);
};

// sim's window rule, [origin + round(t0 fs), origin + round((t0 + tf) fs)] in samples; the
// origin is the sample the run counts from (the first record when not given), tf the whole
// capture when not given.
struct CaptureWindow {
  std::optional<std::int64_t> origin_sample;
  double t0_s = 0.0;
  std::optional<double> tf_s;
};

// The capture as sim's RunResult (its indices; no trace). Throws CaptureError when no record
// arrived or the channel mask lacks r, y or u.
sim::RunResult capture_run_result(const sim::Scenario& scenario, const CaptureResult& capture,
                                  const CaptureWindow& window, const CaptureContext& context);

// Throws CaptureError as capture_run_result.
nlohmann::json capture_metrics_json(const sim::Scenario& scenario, const CaptureResult& capture,
                                    const CaptureWindow& window, const CaptureContext& context);

// Columns t [s from the window's origin], sample, state, fault, dac_code, then the selected
// channels under sim's names (r, y_measured, y_d, y_lin, e_controller [um]; u_lin, u_d, u, u_m,
// u_tilde [V]; the cycle counts; encoder_count) and e_measured = r - y_measured [um] when both
// are selected.
void write_capture_trace_csv(const CaptureResult& capture, const CaptureWindow& window,
                             const CaptureContext& context, const std::filesystem::path& file);

// sim's figures (tracking.png, control.png) of the capture: y is the measured position, the
// drive the firmware's saturated command u_m. Returns the file names written. Throws
// CaptureError as capture_run_result, plot::PlotError when gnuplot fails.
std::vector<std::string> write_capture_plots(const sim::Scenario& scenario,
                                             const CaptureResult& capture,
                                             const CaptureWindow& window,
                                             const CaptureContext& context,
                                             const std::filesystem::path& dir);

}  // namespace nanoservo::board
