#include "qemu_board_app.hpp"

namespace nanoservo::board::mps2 {

void run_on_tick(QemuBoardApp& app) {
  app.on_tick();
}

}  // namespace nanoservo::board::mps2
