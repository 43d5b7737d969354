// QEMU board image: the CI stand-in for a real board (hal/boards/README.md, "The QEMU board
// image"). The firmware's ServoApp on the simulated stage of the processor-in-the-loop run,
// operated over UART0 by the command link (firmware/link/README.md): boots idle with no
// controller (NullStore) and waits for a host.
//
// The stage is the one the host names on the QEMU command line (the last word of -append: a
// PIL input file, closed_loop/wire_format.hpp, of which the image uses the stage, actuator,
// sensor and supervisor limits, and ignores the run and its blob). mps2-an386 runs the float32
// build, mps2-an385 the Q31 build.
//
// Control: SysTick at the loop rate; its handler runs ServoApp::on_tick() and steps the stage
// (stage_board.hpp). Main loop: BoardRuntime::service() over UART0, then sleep until the next
// interrupt, forever.
//
// The word `measure` in -append brackets every service() call with the markers
// link_service_begin/link_service_end and masks interrupts over it, so that an instruction trace
// (`-singlestep -d exec,nochain`, as `nanoservo bench` counts) holds the call's own instructions
// only (tests/target/qemu_board, the service bound). In every mode the tick handler is bracketed
// by control_tick_begin/control_tick_end and ServoApp::on_tick() within it by
// servo_tick_begin/servo_tick_end.
//
// Built with NANOSERVO_QEMU_BOARD_WITHOUT_LINK (the `_nolink` image) the main loop has no link:
// it loads the stage file's blob, configures and arms as the PIL run does (closed_loop.hpp,
// start_loop), drains the telemetry onto UART0, and ends after kWithoutLinkTicks ticks. The same
// tick handler, so that its per-tick instruction counts with and without the link compiled in
// can be compared (target.qemu_board.*.isr_untouched_by_the_link).
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>

#include "console.hpp"
#include "nanoservo/base/control_rate.hpp"
#include "nanoservo/closed_loop/closed_loop.hpp"
#include "nanoservo/closed_loop/loop_setup.hpp"
#include "nanoservo/closed_loop/wire_format.hpp"
#include "nanoservo/link/board_runtime.hpp"
#include "nanoservo/link/controller_store.hpp"
#include "qemu_board_app.hpp"
#include "semihosting_input.hpp"
#include "stage_board.hpp"

extern "C" {
__attribute__((noinline, used)) void link_service_begin() {
  __asm__ volatile("" ::: "memory");
}
__attribute__((noinline, used)) void link_service_end() {
  __asm__ volatile("" ::: "memory");
}
__attribute__((noinline, used)) void control_tick_begin() {
  __asm__ volatile("" ::: "memory");
}
__attribute__((noinline, used)) void control_tick_end() {
  __asm__ volatile("" ::: "memory");
}
__attribute__((noinline, used)) void servo_tick_begin() {
  __asm__ volatile("" ::: "memory");
}
__attribute__((noinline, used)) void servo_tick_end() {
  __asm__ volatile("" ::: "memory");
}
}

namespace {

namespace mps2 = nanoservo::board::mps2;
namespace closed_loop = nanoservo::closed_loop;
namespace link = nanoservo::link;

#if NANOSERVO_QEMU_BOARD_Q31
constexpr const char* kFirmwareId = "nanoservo qemu mps2-an385";
#else
constexpr const char* kFirmwareId = "nanoservo qemu mps2-an386";
#endif
constexpr std::uint32_t kLinkBaud = 115'200;

using App = mps2::QemuBoardApp;
using Runtime = link::BoardRuntime<App, mps2::LinkUart, link::NullStore>;

std::byte file_bytes[closed_loop::kMaxEncodedBytes];
closed_loop::LoopInput stage_input;
alignas(mps2::StageBoard) std::byte board_storage[sizeof(mps2::StageBoard)];
alignas(App) std::byte app_storage[sizeof(App)];
mps2::StageBoard* board = nullptr;
App* servo = nullptr;

#if !NANOSERVO_QEMU_BOARD_WITHOUT_LINK
link::NullStore store;
alignas(Runtime) std::byte runtime_storage[sizeof(Runtime)];
Runtime* runtime = nullptr;

void service_measured() {
  __asm__ volatile("cpsid i" ::: "memory");
  link_service_begin();
  runtime->service(servo->sample_index());
  link_service_end();
  __asm__ volatile("cpsie i" ::: "memory");
}
#endif

}  // namespace

// One control tick: the firmware step of tick n, then the stage's period n and its instant
// n + 1 (the lockstep order of sim_board.hpp, begin_tick(n) having run at the end of the last
// tick, or in main for n = 0). The stage runs after ServoApp::on_tick(), so on_tick's overrun
// detection (SysTick COUNTFLAG between its begin_step and end_step) sees the firmware's own
// step, not the simulated plant's, which a real board does not compute: the stage's rare
// sub-step path (discrete_stage.hpp) takes up to about 61 000 instructions, more than a period
// at the launcher's -icount shift=0, and delays the next tick's start by up to a fifth of a
// period but loses none (tests/target/qemu_board/qemu_process.hpp).
extern "C" void SysTick_Handler() {
  control_tick_begin();
  // QEMU's SysTick holds 0 for one count of its 25 MHz clock (40 instructions at shift=0) before
  // it reloads, and the exception is taken at once: on_tick's stage stamps (now() = reload - CVR)
  // would see that 0 as a full period. A board's SysTick counts at the core clock, where the 0
  // lasts one cycle, shorter than the exception entry.
  while ((nanoservo::hal::MmioBus::read(nanoservo::hal::cortex_m::kSysTickCvr) & 0x00FF'FFFFU) ==
         0U) {
  }
  servo_tick_begin();
  mps2::run_on_tick(*servo);
  servo_tick_end();
  board->stage().end_tick();
  board->stage().begin_tick();
  control_tick_end();
}

namespace {

// The stage file (-append), decoded into stage_input; the exit status if it is unusable, else 0.
int read_stage(const mps2::CommandLine& line) {
  const long size = mps2::read_input_file(line, file_bytes);
  if (size < 0) {
    nanoservo::board::print("qemu board: cannot read the stage file named by -append\n");
    return 2;
  }
  if (!closed_loop::decode(std::span<const std::byte>(file_bytes, static_cast<std::size_t>(size)),
                           stage_input)) {
    nanoservo::board::print("qemu board: the stage file is not a PIL input (magic, version)\n");
    return 3;
  }
  if (stage_input.run.sample_rate_hz != static_cast<double>(nanoservo::kControlRateHz)) {
    nanoservo::board::print("qemu board: the stage file's loop rate is not 20 kHz\n");
    return 4;
  }
  return 0;
}

#if NANOSERVO_QEMU_BOARD_WITHOUT_LINK
constexpr std::uint32_t kWithoutLinkTicks = 500;

int run_without_link() {
  if (closed_loop::start_loop(stage_input, *servo).step != closed_loop::StartStep::kStarted) {
    return 5;
  }
  board->stage().begin_tick();
  board->tick().start(mps2::kCoreClockHz, nanoservo::kControlRateHz, true);
  while (servo->sample_index() < kWithoutLinkTicks) {
    static_cast<void>(servo->service_telemetry(board->link(), 4));
    __asm__ volatile("wfi");
  }
  return 0;
}
#endif

}  // namespace

int main() {
  const mps2::CommandLine line = mps2::read_command_line();
  if (const int status = read_stage(line); status != 0) return status;
  board = new (board_storage)
      mps2::StageBoard(closed_loop::plant_setup(stage_input), closed_loop::dac_latch(stage_input));
  servo = new (app_storage) App(*board);
  mps2::LinkUart::init(kLinkBaud);
#if NANOSERVO_QEMU_BOARD_WITHOUT_LINK
  return run_without_link();
#else
  const bool measure = line.has_flag("measure");
  runtime = new (runtime_storage) Runtime(*servo, board->link(), store, kFirmwareId);
  static_cast<void>(runtime->boot(closed_loop::servo_config(stage_input)));
  board->stage().begin_tick();
  board->tick().start(mps2::kCoreClockHz, nanoservo::kControlRateHz, true);
  // One service() per tick, as on the NUCLEO (its main loop sleeps until the next interrupt):
  // the UART holds one received byte, and QEMU hands it the next only between two of its own
  // main-loop rounds, which happen at the timer events anyway (the flood's byte rate).
  for (;;) {
    if (measure) {
      service_measured();
    } else {
      runtime->service(servo->sample_index());
    }
    __asm__ volatile("wfi");
  }
#endif
}
