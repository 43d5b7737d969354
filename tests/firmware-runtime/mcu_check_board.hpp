#pragma once
// A minimal board with every peripheral concept of app/board.hpp, standing in for the real
// backends in the MCU compile checks (mcu_compile_check.cpp, link_mcu_compile_check.cpp). The
// telemetry sink is the check's own: a byte sink, or a link port that is one too.
#include <cstdint>

#include "nanoservo/app/board.hpp"

namespace nanoservo::mcu_check {

struct CheckDac {
  static constexpr unsigned kBits = 20;
  std::uint32_t code = 0;
  void write(std::uint32_t c) { code = c; }
  void latch() {}
};
struct CheckEncoder {
  app::EncoderSample read() { return {}; }
};
struct CheckTick {
  std::uint32_t overrun_count() const { return 0; }
  void begin_step() {}
  void end_step() {}
};
struct CheckCycles {
  std::uint32_t now() { return 0; }
};
struct CheckPin {
  void set(bool) {}
  void toggle() {}
};

template <class Sink>
struct CheckBoard {
  CheckDac dac_;
  CheckEncoder encoder_;
  CheckTick tick_;
  CheckCycles cycles_;
  Sink sink_;
  CheckPin pin_;
  CheckPin led_;
  CheckDac& dac() { return dac_; }
  CheckEncoder& encoder() { return encoder_; }
  CheckTick& tick() { return tick_; }
  CheckCycles& cycles() { return cycles_; }
  Sink& telemetry() { return sink_; }
  CheckPin& timing_pin() { return pin_; }
  CheckPin& fault_led() { return led_; }
};

}  // namespace nanoservo::mcu_check
