#pragma once
// The rate of the control loop, one ServoApp::on_tick per period. The NUCLEO-G474RE programs
// its control tick from it (hal/boards/nucleo_g474/nucleo_board.hpp; the TIM6 set-up does not
// compile for a clock it cannot divide down to it, hal/stm32g4/control_tick.hpp), and the
// simulator's cycle counter advances by one period of it per sample (sim/sim_board.hpp).
// ReferenceConfig, InjectionConfig and ControllerCoefficients::sample_rate_hz default to it;
// ServoApp refuses coefficients designed for another rate than the configured one
// (same_sample_rate, control/coefficients.hpp). The shipped designs are discretized at it
// (tools/designs/*.toml, [sampling] rate_hz).
#include <cstdint>

namespace nanoservo {

inline constexpr std::uint32_t kControlRateHz = 20'000;

// The configurations carry the rate as float32: it must convert exactly, or a default
// configuration would state a rate the tick does not run at.
static_assert(static_cast<std::uint32_t>(static_cast<float>(kControlRateHz)) == kControlRateHz);

}  // namespace nanoservo
