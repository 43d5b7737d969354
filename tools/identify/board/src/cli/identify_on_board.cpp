#include "identify_on_board.hpp"

#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>

#include "board_link.hpp"
#include "board_options.hpp"
#include "cli_support.hpp"

namespace nanoservo::cli {
namespace {

void show_point(std::size_t index, std::size_t count, const identify::FrfPoint& p,
                double threshold) {
  const double degrees = std::arg(p.g) * 180.0 / std::numbers::pi;
  char linearity[48] = "";
  if (p.linearity) {
    std::snprintf(linearity, sizeof linearity, "  linearity %+6.2f %%%s", 100.0 * *p.linearity,
                  std::abs(*p.linearity) > threshold ? "  FLAGGED" : "");
  }
  std::fprintf(stderr,
               "point %2zu/%zu  %8.2f Hz  |G| %9.4f um/V  phase %7.1f deg  distortion %6.3f %%%s\n",
               index + 1, count, p.frequency_hz, std::abs(p.g) * 1e6, degrees, 100.0 * p.distortion,
               linearity);
}

void show_summary(const identify::BoardMeasurement& m, const identify::Excitation& e) {
  std::printf("identify: %zu points measured on the board, board time %.1f s (%.3f s a point)\n",
              m.data.points.size(), m.board_time_s, m.board_time_s / e.points);
  if (e.amplitude2_v > 0.0) {
    std::printf(
        "  linearity: %zu of %zu points change gain by more than %.1f %% between %g V and %g V "
        "(hysteresis: the small-signal gain depends on the amplitude); the model is valid for "
        "%g V about %g V\n",
        m.flagged, m.data.points.size(), 100.0 * e.linearity_threshold, e.amplitude_v,
        e.amplitude2_v, e.amplitude_v, e.closed_loop ? 0.0 : e.bias_v);
  }
}

}  // namespace

void add_board_identify_options(CLI::App& identify, BoardIdentifyOptions& o) {
  identify::Excitation& e = o.excitation;
  identify.add_option("--port", o.port,
                      "measure on the board at this serial device or pty (instead of --frf)");
  identify.add_option("--baud", o.baud, "baud rate of --port")->capture_default_str();
  identify.add_option("--points", e.points, "frequencies, log-spaced")->capture_default_str();
  identify.add_option("--f-min", e.f_min_hz, "lowest frequency [Hz]")->capture_default_str();
  identify.add_option("--f-max", e.f_max_hz, "highest frequency [Hz], at most fs/4")
      ->capture_default_str();
  identify.add_option("--amplitude", e.amplitude_v, "sine amplitude [V]")->capture_default_str();
  identify
      .add_option("--amplitude2", e.amplitude2_v,
                  "second amplitude for the linearity check [V], 0: none")
      ->capture_default_str();
  identify.add_option("--bias", e.bias_v, "open loop: the drive the sine is about [V]")
      ->capture_default_str();
  identify.add_flag("--closed-loop", e.closed_loop,
                    "excite at the plant input under the board's controller (it must have one)");
  identify.add_option("--blocks", e.blocks, "lock-in blocks a point (the noise estimate)")
      ->capture_default_str();
  identify
      .add_option("--linearity-threshold", e.linearity_threshold,
                  "gain change between the amplitudes that flags a point")
      ->capture_default_str();
}

identify::FrfData identify_on_board(const BoardIdentifyOptions& o,
                                    const identify::PlantGuess& plant) {
  try {
    static_cast<void>(identify::plan_frames(o.excitation, plant));
  } catch (const std::invalid_argument& e) {
    throw UserError(e.what());
  }
  BoardOptions board{o.port, o.baud};
  identify::BoardMeasurement m;
  const InterruptCatcher interrupts;  // Ctrl-C stops the board, then leaves
  with_board(
      board,
      [&](board::BoardSession& s) {
        try {
          m = identify::measure_on_board(
              s, o.excitation, plant,
              [&](std::size_t i, std::size_t n, const identify::FrfPoint& p, double) {
                show_point(i, n, p, o.excitation.linearity_threshold);
              },
              [] { return InterruptCatcher::caught(); });
        } catch (const identify::PlanRefused& e) {
          throw UserError(std::string(e.what()) + "; nothing moved, nothing written");
        } catch (const identify::RunAborted& e) {
          throw DeviceLost(std::string(e.what()) + "; nothing written");
        } catch (const identify::RunInterrupted& e) {
          throw Interrupted(std::string(e.what()) + "; nothing written");
        }
      },
      "; nothing written");
  show_summary(m, o.excitation);
  return m.data;
}

}  // namespace nanoservo::cli
