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

void show_point(std::size_t index, std::size_t count, const identify::FrfPoint& p) {
  const double degrees = std::arg(p.g) * 180.0 / std::numbers::pi;
  std::fprintf(
      stderr, "point %2zu/%zu  %8.2f Hz  |G| %9.4f um/V  phase %7.1f deg  distortion %6.3f %%\n",
      index + 1, count, p.frequency_hz, std::abs(p.g) * 1e6, degrees, 100.0 * p.distortion);
}

void show_summary(const identify::BoardMeasurement& m, const identify::Excitation& e) {
  for (const identify::LinearityPoint& l : m.linearity) {
    std::fprintf(
        stderr, "linearity %2zu/%zu  %8.2f Hz  %g V against %g V  %+6.2f %%  (5 sigma %.3f %%)%s\n",
        l.point + 1, m.data.points.size(), m.data.points[l.point].frequency_hz, e.amplitude2_v,
        e.amplitude_v, 100.0 * l.change, 100.0 * identify::kLinearitySigmas * l.sigma,
        l.flagged ? "  FLAGGED" : "");
  }
  std::printf("identify: %zu points measured on the board, board time %.1f s (%.3f s a point)\n",
              m.data.points.size(), m.board_time_s, m.board_time_s / e.points);
  if (e.amplitude2_v > 0.0) std::printf("  %s\n", identify::linearity_summary(e, m).c_str());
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
                  "second amplitude for the linearity check [V] over the points below the "
                  "resonance, 0: none")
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
                show_point(i, n, p);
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
