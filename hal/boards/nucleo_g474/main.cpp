// NUCLEO-G474RE firmware: the firmware's ServoApp<Board, F32> in the TIM6 interrupt at 20 kHz.
//
// The ISR is ServoApp::on_tick() (firmware/app/include/nanoservo/app/servo_app.hpp): DAC latch of
// the previous code at the tick instant (LDAC), encoder, supervisor checks (including the TIM6
// overrun count), reference, controller step, DAC write, telemetry record, with DWT cycle
// stamps between the stages. The timing pin is high while the step runs, so a scope shows the
// step length and its jitter against the 50 µs period. The main loop frames telemetry onto
// USART2 (DMA) and sleeps.
#include <cstddef>
#include <cstdint>
#include <new>

#include "board_hooks.hpp"
#include "console.hpp"
#include "controller_tables.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "nucleo_board.hpp"

namespace {

using nanoservo::board::nucleo_g474::Board;
using nanoservo::board::nucleo_g474::board;
using App = nanoservo::app::ServoApp<Board, nanoservo::F32>;

alignas(App) std::byte app_storage[sizeof(App)];
App* app = nullptr;

#if NANOSERVO_HAVE_FLIGHT_CONTROLLER
std::byte blob_bytes[nanoservo::blob::kMaxBlobBytes];

bool load_flight_controller() {
  const nanoservo::blob::BlobContents contents{&nanoservo::generated::paper_50hz::kControllerF32,
                                               nullptr};
  const auto written = nanoservo::blob::serialize_coefficient_blob(contents, blob_bytes);
  return written.ok() && app->load_coefficients(std::span<const std::byte>(
                             blob_bytes, written.size)) == nanoservo::app::AppStatus::kOk;
}
#endif

}  // namespace

extern "C" void TIM6_DAC_IRQHandler() {
  board().timing_pin().set(true);
  app->on_tick();
  board().timing_pin().set(false);
}

int main() {
  app = new (app_storage) App(board());
  nanoservo::board::print("nanoservo NUCLEO-G474RE, 170 MHz, 20 kHz tick\n");
  bool armed = false;
  if (app->configure(nanoservo::app::ServoConfig{}) != nanoservo::app::AppStatus::kOk) {
    nanoservo::board::print("configuration rejected: idle at the safe DAC code\n");
  } else {
#if NANOSERVO_HAVE_FLIGHT_CONTROLLER
    armed = load_flight_controller() && app->arm();
#endif
    if (!armed) nanoservo::board::print("no controller tables: idle at the safe DAC code\n");
  }
  board().start_tick();
  for (;;) {
    app->service_telemetry();
    board().telemetry().service();
    __asm__ volatile("wfi");
  }
}
