#pragma once
// The signals of Fig. 3, readable after every step for telemetry and tests.
#include <cstdint>

namespace nanoservo {

enum class AntiwindupMode : std::uint8_t {
  kNone = 0,                 // internal-model tracking controller alone (Fig. 17 baseline)
  kWestonPostlethwaite = 1,  // M = I: y_d = G_m ũ, no θ1 term
  kRobust = 2,               // the paper's θ1, θ2 (26), (37)
  kAdaptive = 3,  // adaptive internal-model control: y_d = ĝ·G_m ũ, u = ĝ⁻¹·(...)
};

template <class Sample>
struct LoopSignals {
  Sample r{};        // reference
  Sample y{};        // measured position
  Sample y_d{};      // disturbance-filter output θ2 ũ
  Sample y_lin{};    // y + y_d
  Sample e{};        // r - y_lin
  Sample u_lin{};    // K e
  Sample u_d{};      // θ1 ũ
  Sample u{};        // controller output before saturation
  Sample u_m{};      // sat(u), the plant input
  Sample u_tilde{};  // u - u_m, the dead zone (12)
};

}  // namespace nanoservo
