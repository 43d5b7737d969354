#include "board_capture_files.hpp"

#include <fstream>

#include "cli_support.hpp"
#include "nanoservo/plot/plot.hpp"

namespace nanoservo::cli {

std::string write_capture_files(const sim::Scenario& scenario, const board::CaptureResult& capture,
                                const board::CaptureWindow& window,
                                const board::CaptureContext& context, const std::string& out_dir,
                                bool plots, nlohmann::json* metrics_out) {
  nlohmann::json metrics;
  try {
    metrics = board::capture_metrics_json(scenario, capture, window, context);
  } catch (const board::CaptureError& e) {
    throw UserError(e.what());
  }
  StagedOutputDir out(out_dir);
  board::write_capture_trace_csv(capture, window, context, out.path("trace.csv"));
  std::ofstream(out.path("metrics.json")) << metrics.dump(2) << "\n";
  std::string written = "metrics.json, trace.csv";
  if (plots) {
    try {
      for (const std::string& f :
           board::write_capture_plots(scenario, capture, window, context, out.staging())) {
        written += ", " + f;
      }
    } catch (const plot::PlotError& e) {
      throw UserError(std::string("plot: ") + e.what());
    }
  }
  out.commit();
  if (metrics_out != nullptr) *metrics_out = metrics;
  return out_dir + "/{" + written + "}";
}

}  // namespace nanoservo::cli
