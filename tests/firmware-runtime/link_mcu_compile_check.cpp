// Compiled by arm-none-eabi-g++ for Cortex-M4F and Cortex-M3 with the firmware flag set (see
// CMakeLists.txt): instantiates the link runtime for both numeric formats, and the host-side
// codec, so warnings in template code surface on the targets.
#include <array>
#include <cstddef>
#include <span>

#include "mcu_check_board.hpp"
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/link/board_runtime.hpp"
#include "nanoservo/link/controller_store.hpp"
#include "nanoservo/link/stream_splitter.hpp"

namespace {

struct CheckPort {
  std::size_t read(std::span<std::byte> into) { return into.empty() ? 0 : 1; }
  std::size_t write(std::span<const std::byte> bytes) { return bytes.size() / 2; }
};
static_assert(nanoservo::app::LinkPort<CheckPort>);
using CheckBoard = nanoservo::mcu_check::CheckBoard<CheckPort>;
static_assert(nanoservo::app::ServoBoard<CheckBoard>);

using AppF32 = nanoservo::app::ServoApp<CheckBoard, nanoservo::F32>;
using AppQ31 = nanoservo::app::ServoApp<CheckBoard, nanoservo::Q31>;
using nanoservo::link::BoardRuntime;
using nanoservo::link::NullStore;

CheckBoard g_board;
AppF32 g_app_f32(g_board);
AppQ31 g_app_q31(g_board);
NullStore g_store;
BoardRuntime<AppF32, CheckPort, NullStore> g_link_f32(g_app_f32, g_board.sink_, g_store);
BoardRuntime<AppQ31, CheckPort, NullStore> g_link_q31(g_app_q31, g_board.sink_, g_store,
                                                      "nanoservo cortex-m3");
nanoservo::link::StreamSplitter g_splitter;

}  // namespace

void mcu_check_link_boot() {
  static_cast<void>(g_link_f32.boot({}));
  static_cast<void>(g_link_q31.boot({}));
}

void mcu_check_link_service() {
  g_link_f32.service(g_app_f32.sample_index());
  g_link_q31.service(g_app_q31.sample_index());
}

int mcu_check_link_split(std::byte b) {
  return static_cast<int>(g_splitter.feed(b));
}
