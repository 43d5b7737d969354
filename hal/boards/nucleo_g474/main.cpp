// NUCLEO-G474RE firmware: ServoApp<Board, F32> in the TIM6 interrupt at 20 kHz, operated from a
// host over the command link (firmware/link/README.md) on USART2, the ST-LINK virtual COM port.
//
// Safe boot: the board comes up idle with the DAC at the safe code and never arms by itself.
// The link runtime's boot configures the app and loads the controller the NucleoControllerStore
// kept in flash bank 2 (the last one a host loaded, idle); nothing is compiled in
// (hal/boards/README.md, "NUCLEO-G474RE: safe boot"). Only an `arm` command arms.
//
// The ISR is ServoApp::on_tick() alone (firmware/app/include/nanoservo/app/servo_app.hpp): DAC
// latch of the previous code at the tick instant (LDAC), encoder, supervisor checks (including
// the TIM6 overrun count), reference, controller step, DAC write, telemetry record, with DWT
// cycle stamps between the stages. The timing pin is high while the step runs. The main loop
// runs link::BoardRuntime: commands in, responses and telemetry frames out on the same port,
// flash saves of a newly loaded controller (bank 2, while the ISR runs on from bank 1). No text
// goes to the port: the host reads frames only.
#include <new>

#include "controller_store.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/link/board_runtime.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nucleo_board.hpp"

namespace {

namespace nucleo = nanoservo::board::nucleo_g474;
using App = nanoservo::app::ServoApp<nucleo::Board, nanoservo::F32>;
using Runtime = nanoservo::link::BoardRuntime<App, nucleo::Link, nucleo::NucleoControllerStore>;

// Placement-constructed in main(), after the reset handler has run the board's init through
// early_init(): the app and the runtime keep references to the board and its port.
alignas(App) std::byte app_storage[sizeof(App)];
alignas(Runtime) std::byte runtime_storage[sizeof(Runtime)];
App* app = nullptr;
nucleo::StoreFlash store_flash;
nucleo::NucleoControllerStore store(store_flash);

// What the host may not change over the link (firmware/link/README.md, "Commands"): encoder
// scale, DAC full scale, loop rate and the safe code, which is the board's.
nanoservo::app::ServoConfig board_config() {
  nanoservo::app::ServoConfig config{};
  config.supervisor.safe_dac_code = nucleo::kDacSafeCode;
  return config;
}

}  // namespace

extern "C" void TIM6_DAC_IRQHandler() {
  nucleo::board().timing_pin().set(true);
  app->on_tick();
  nucleo::board().timing_pin().set(false);
}

int main() {
  app = new (app_storage) App(nucleo::board());
  auto* runtime =
      new (runtime_storage) Runtime(*app, nucleo::board().link(), store, "nanoservo nucleo-g474re");
  // Idle at the safe code whatever boot finds; a refused stored blob leaves no controller.
  static_cast<void>(runtime->boot(board_config()));
  nucleo::board().start_tick();
  for (;;) {
    runtime->service(app->sample_index());
    // TIM6 wakes the core every 50 µs; the receive DMA needs no interrupt and keeps filling
    // its ring meanwhile.
    __asm__ volatile("wfi");
  }
}
