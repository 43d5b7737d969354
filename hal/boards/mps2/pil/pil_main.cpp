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
#include "semihosting.hpp"

namespace {

namespace semihosting = nanoservo::board::semihosting;
namespace closed_loop = nanoservo::closed_loop;
using nanoservo::board::print;

constexpr std::uint32_t kSysOpen = 0x01;
constexpr std::uint32_t kSysClose = 0x02;
constexpr std::uint32_t kSysRead = 0x06;
constexpr std::uint32_t kSysFlen = 0x0C;
constexpr std::uint32_t kSysGetCmdline = 0x15;
constexpr std::uint32_t kOpenReadBinary = 1;  // "rb"

char command_line[256];
std::byte file_bytes[closed_loop::kMaxEncodedBytes];
closed_loop::PilStorage storage;

// Reads the whole file named on the command line; returns its size or -1.
long read_input_file() {
  std::uint32_t cmdline_block[2] = {reinterpret_cast<std::uintptr_t>(command_line),
                                    sizeof command_line - 1};
  if (semihosting::call(kSysGetCmdline, cmdline_block) != 0U) return -1;
  // QEMU reports "<kernel> <-append text>": the input path is the last word (no spaces).
  std::size_t length = 0;
  std::size_t start = 0;
  while (length < sizeof command_line && command_line[length] != '\0') {
    if (command_line[length] == ' ') start = length + 1;
    ++length;
  }
  const char* path = command_line + start;
  const std::uint32_t open_block[3] = {reinterpret_cast<std::uintptr_t>(path), kOpenReadBinary,
                                       static_cast<std::uint32_t>(length - start)};
  const std::uint32_t handle = semihosting::call(kSysOpen, open_block);
  if (handle == 0xFFFF'FFFFU) return -1;
  const std::uint32_t flen_block[1] = {handle};
  const std::uint32_t size = semihosting::call(kSysFlen, flen_block);
  long result = -1;
  if (size <= sizeof file_bytes) {
    const std::uint32_t read_block[3] = {handle, reinterpret_cast<std::uintptr_t>(file_bytes),
                                         size};
    if (semihosting::call(kSysRead, read_block) == 0U) result = static_cast<long>(size);
  }
  const std::uint32_t close_block[1] = {handle};
  semihosting::call(kSysClose, close_block);
  return result;
}

// Telemetry leaves on UART1 (QEMU: the second -serial), the console stays on UART0.
using TelemetryUart = nanoservo::hal::cmsdk::Uart<nanoservo::hal::MmioBus, 0x4000'5000U>;

}  // namespace

int main() {
  const long size = read_input_file();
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
