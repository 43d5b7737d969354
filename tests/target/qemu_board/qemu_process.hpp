#pragma once
// Launches the QEMU board image (hal/boards/mps2/qemu_board) with its UART0 on a pty and stops
// it again: the stage file it boots with, the QEMU command line, the pty path QEMU announces.
//
// Virtual time: -icount shift=0,sleep=off. Each instruction is 1 ns of virtual time, so a 50 us
// control period holds 50 000 instructions: ServoApp::on_tick takes about 830-1 070 of them and
// the simulated stage about 9 000-10 000 on an ordinary sample (its double-precision arithmetic is
// libgcc soft-float on both cores), but up to about 61 000 on the rare samples that take its
// sub-step path (a reversal, discrete_stage.hpp), more than any shift > 0 leaves in a period
// (shift=1: 25 000, one tick lost at every reversal; shift=3 overruns every tick). At shift=0 such
// a sample delays the next tick by at most a fifth of a period and no tick is lost (the image runs
// the stage after on_tick, qemu_board_main.cpp). sleep=off: while the main loop sleeps (WFI
// after each service() call) the virtual clock jumps to the next timer event instead of waiting
// in real time, so idle time costs no wall time. The virtual clock advances by instructions and
// those jumps only, not with the host's load: the tick rate, the overrun counts and the
// watchdog's sample time do not depend on how busy the host machine is.
#include <filesystem>
#include <string>
#include <vector>

namespace nanoservo::qemu_board {

inline constexpr const char* kIcount = "shift=0,sleep=off";

struct LaunchSpec {
  std::string qemu = "qemu-system-arm";
  std::string machine;  // mps2-an386 (f32) or mps2-an385 (q31)
  std::filesystem::path image;
  std::filesystem::path work;      // the stage file and qemu.log go here
  std::vector<std::string> flags;  // words of -append before the stage file ("measure")
  std::vector<std::string> extra;  // more QEMU arguments (the instruction trace)
};

// "f32" for mps2-an386, "q31" for mps2-an385 (the image's numeric format).
std::string numeric_of(const std::string& machine);

// Writes the stage file: the virtual board's default stage (the paper's, table1-50hz's
// [stage], [actuator], [sensor], seed 1) as the PIL input encoding the image decodes.
std::filesystem::path write_stage_file(const std::filesystem::path& work,
                                       const std::string& numeric);

class QemuProcess {
 public:
  // Starts QEMU and waits up to 10 s for its pty; throws std::runtime_error with QEMU's output.
  explicit QemuProcess(const LaunchSpec& spec);
  QemuProcess(const QemuProcess&) = delete;
  QemuProcess& operator=(const QemuProcess&) = delete;
  ~QemuProcess();

  [[nodiscard]] const std::string& pty() const { return pty_; }
  [[nodiscard]] bool running();
  // SIGTERM, then SIGKILL after 2 s; idempotent.
  void stop();
  [[nodiscard]] std::string log() const;

 private:
  std::filesystem::path log_path_;
  std::string pty_;
  int pid_ = -1;
};

}  // namespace nanoservo::qemu_board
