// Processor-in-the-loop image: reads a PIL input file through semihosting (its path is the
// QEMU -append command line), runs the closed loop with the simulated stage on the target,
// streams the firmware's telemetry frames out of UART1, prints the result line on the console
// (UART0); the host compares it with its own run of the same input. Exit status 0 if the run
// completed, non-zero otherwise.
#include <cstddef>
#include <cstdint>

#include "console.hpp"
#include "mps2_board.hpp"
#include "nanoservo/closed_loop/pil_run.hpp"
#include "nanoservo/closed_loop/wire_format.hpp"
#include "nanoservo/hal/cmsdk/uart.hpp"
#include "semihosting_input.hpp"

namespace {

namespace closed_loop = nanoservo::closed_loop;
using nanoservo::board::print;

std::byte file_bytes[closed_loop::kMaxEncodedBytes];
closed_loop::PilStorage storage;

// Telemetry leaves on UART1 (QEMU: the second -serial), the console stays on UART0.
using TelemetryUart = nanoservo::hal::cmsdk::Uart<nanoservo::hal::MmioBus, 0x4000'5000U>;

}  // namespace

int main() {
  const long size = nanoservo::board::mps2::read_input_file(
      nanoservo::board::mps2::read_command_line(), file_bytes);
  if (size < 0) {
    print("pil: cannot read the input file named by -append\n");
    return 2;
  }
  if (!closed_loop::decode(std::span<const std::byte>(file_bytes, static_cast<std::size_t>(size)),
                           storage.input)) {
    print("pil: input file is not a valid PIL input (magic, version or length)\n");
    return 3;
  }
  TelemetryUart::init(nanoservo::board::mps2::kCoreClockHz, 115200U);
  TelemetryUart uart;
  const closed_loop::PilResult result = closed_loop::run_decoded(
      storage, nanoservo::hal::kFirmwareUnderflow,
      [&uart](std::span<const std::byte> bytes) { static_cast<void>(uart.write(bytes)); });
  const bool q31 = storage.input.run.numeric == closed_loop::LoopNumeric::kQ31;
  char line[512];
  closed_loop::format_result(q31 ? "q31" : "f32", result, line, sizeof line);
  print(line);
  return result.status == 0U ? 0 : 4;
}
