#pragma once
// The QEMU board image's ServoApp and its control step, compiled in a translation unit of their
// own (qemu_board_app.cpp), listed first so that the linker takes its copies of the step's
// functions. The image with the link and the `_nolink` image then run the same object code in
// the tick, whatever else their main translation units hold: GCC's inlining and register
// allocation follow the unit, and one more spilled register is one more instruction a tick,
// which target.qemu_board.*.isr_untouched_by_the_link would count as the link's.
#include "nanoservo/app/servo_app.hpp"
#include "nanoservo/numeric/formats.hpp"
#include "stage_board.hpp"

namespace nanoservo::board::mps2 {

#if NANOSERVO_QEMU_BOARD_Q31
using QemuBoardFormat = nanoservo::Q31;
#else
using QemuBoardFormat = nanoservo::F32;
#endif
using QemuBoardApp = app::ServoApp<StageBoard, QemuBoardFormat>;

// ServoApp::on_tick() of `app`, out of line.
void run_on_tick(QemuBoardApp& app);

}  // namespace nanoservo::board::mps2
