#pragma once
// A host board for ServoApp tests: every HAL concept, with knobs to inject faults and a record
// of what the app wrote. Deterministic: the cycle counter advances a fixed amount per read.
#include <cstdint>
#include <span>
#include <vector>

#include "nanoservo/app/board.hpp"

namespace nanoservo::test {

struct FakeDac {
  static constexpr unsigned kBits = 20;
  std::uint32_t pending = 0;
  std::uint32_t latched = 0;
  std::vector<std::uint32_t> writes;   // every write(), in order
  std::vector<std::uint32_t> latches;  // the code at every latch()
  void write(std::uint32_t code) {
    pending = code;
    writes.push_back(code);
  }
  void latch() {
    latched = pending;
    latches.push_back(latched);
  }
};

struct FakeEncoder {
  app::EncoderSample sample{};
  app::EncoderSample read() { return sample; }
};

struct FakeTick {
  std::uint32_t overruns = 0;
  std::uint32_t begun = 0;
  std::uint32_t ended = 0;
  std::uint32_t overrun_count() const { return overruns; }
  void begin_step() { ++begun; }
  void end_step() { ++ended; }
};

struct FakeCycles {
  std::uint32_t t = 0xFFFFFF00U;  // starts near the wrap: stage differences must survive it
  std::uint32_t now() { return t += 17U; }
};

struct FakeSink {
  std::vector<std::byte> bytes;
  std::size_t write(std::span<const std::byte> data) {
    bytes.insert(bytes.end(), data.begin(), data.end());
    return data.size();
  }
};

struct FakePin {
  bool level = false;
  std::uint32_t changes = 0;
  void set(bool l) {
    if (l != level) ++changes;
    level = l;
  }
  void toggle() { set(!level); }
};

struct FakeBoard {
  FakeDac dac_;
  FakeEncoder encoder_;
  FakeTick tick_;
  FakeCycles cycles_;
  FakeSink sink_;
  FakePin timing_;
  FakePin fault_;
  FakeDac& dac() { return dac_; }
  FakeEncoder& encoder() { return encoder_; }
  FakeTick& tick() { return tick_; }
  FakeCycles& cycles() { return cycles_; }
  FakeSink& telemetry() { return sink_; }
  FakePin& timing_pin() { return timing_; }
  FakePin& fault_led() { return fault_; }
};
static_assert(app::ServoBoard<FakeBoard>);

}  // namespace nanoservo::test
