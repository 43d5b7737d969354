#pragma once
// Launches the QEMU board image (hal/boards/mps2/qemu_board) with its UART0 on a pty and stops
// it again: the stage file it boots with, the QEMU command line, the pty path QEMU announces.
//
// Virtual time: -icount shift=1, one instruction = 2 ns, so a 50 us control period holds 25 000
// instructions. The tick's handler (stage step + ServoApp::on_tick) takes about 10 300 of them
// idle (the simulated stage's double-precision arithmetic is libgcc soft-float on both cores),
// so it fits with the main loop keeping more than half of every period; shift=2 (12 500 per
// period) would leave the main loop under a fifth, shift=3 (6 250) overruns every tick. With
// -icount the virtual clock advances by instructions only, not with the host's load: the tick
// rate, the overrun counts and the watchdog's sample time do not depend on how busy the host
// machine is (hal/boards/README.md, "The QEMU board image").
#include <filesystem>
#include <string>
#include <vector>

namespace nanoservo::qemu_board {

inline constexpr int kIcountShift = 1;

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
