#include "virtual_board.hpp"

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "board_loop.hpp"
#include "command_link.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "pty_port.hpp"
#include "wall_pacer.hpp"

namespace nanoservo::sim {
namespace {

volatile std::sig_atomic_t g_stop = 0;

void request_stop(int) {
  g_stop = 1;
}

// Without SA_RESTART: the pacer's sleep returns at once, and the loop sees the request.
void install_stop_handlers() {
  g_stop = 0;
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  for (const int signal : {SIGINT, SIGTERM, SIGHUP}) sigaction(signal, &action, nullptr);
}

// Written beside and renamed into place: a script waiting for the file never reads half a path.
void write_link_file(const std::string& file, const std::string& path) {
  const std::string temporary = file + ".tmp";
  std::ofstream(temporary) << path << "\n";
  std::filesystem::rename(temporary, file);
}

constexpr double kLagWarningS = 0.1;

template <NumericFormat Format>
BoardLoopStats serve(const VirtualStage& stage, PtyPort& port, double speed, std::FILE* log) {
  const closed_loop::LoopInput& in = stage.loop.input;
  SimBoard board(stage.loop.plant_setup(), false, hal::kFirmwareUnderflow,
                 closed_loop::dac_latch(in));
  auto servo = std::make_unique<app::ServoApp<SimBoard, Format>>(board);
  // The board's configuration is the scenario's, as `nanoservo sim` configures the app
  // (loop_setup.hpp): the encoder and DAC scales, latch timing, loop rate and safe code the
  // host may not change; the reference and limits are the host's to configure.
  auto runtime = std::make_unique<CommandLink<app::ServoApp<SimBoard, Format>, PtyPort>>(
      *servo, port, "nanoservo virtual-board");
  const link::BootReport boot = runtime->boot(closed_loop::servo_config(in));
  if (boot.configure != app::AppStatus::kOk) {
    std::fprintf(log, "virtual board: the stage's configuration was refused (app status %d)\n",
                 static_cast<int>(boot.configure));
  }
  WallPacer pacer(in.run.sample_rate_hz, speed);
  return run_board_loop(board, *servo, *runtime, pacer, g_stop, kLagWarningS, [&](double lag_s) {
    std::fprintf(log,
                 "virtual board: the host cannot keep up: %.0f ms behind the wall clock at "
                 "speed %g (simulated time stays exact; the board runs late)\n",
                 lag_s * 1e3, speed);
  });
}

}  // namespace

void run_virtual_board(const VirtualBoardOptions& options, std::FILE* out, std::FILE* log) {
  const VirtualStage stage = describe_virtual_stage(options.stage);
  install_stop_handlers();
  PtyPort port;
  std::fprintf(out, "%s%s\n", kAnnouncement, port.path().c_str());
  std::fflush(out);
  if (!options.link_file.empty()) write_link_file(options.link_file, port.path());
  std::fprintf(log,
               "virtual board: %s; idle, no controller (it never arms by itself); lockstep-"
               "simulated time paced to the wall clock at speed %g\n",
               describe(stage, options.stage).c_str(), options.speed);
  std::fflush(log);
  const BoardLoopStats stats = options.stage.numeric == "q31"
                                   ? serve<Q31>(stage, port, options.speed, log)
                                   : serve<F32>(stage, port, options.speed, log);
  if (!options.link_file.empty()) std::filesystem::remove(options.link_file);
  const double simulated_s = static_cast<double>(stats.ticks) / stage.loop.input.run.sample_rate_hz;
  std::fprintf(log,
               "virtual board: stopped; simulated %.3f s in %.3f s wall (%.2fx), at most %.1f ms "
               "behind the wall clock\n",
               simulated_s, stats.wall_s, stats.wall_s > 0 ? simulated_s / stats.wall_s : 0.0,
               stats.max_lag_s * 1e3);
}

}  // namespace nanoservo::sim
