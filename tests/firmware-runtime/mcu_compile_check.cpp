// Compiled by arm-none-eabi-g++ for Cortex-M4F and Cortex-M3 with the firmware flag set (see
// CMakeLists.txt): instantiates every runtime template so warnings in template code surface.
#include <array>
#include <cstddef>

#include "nanoservo/blob/coefficient_blob.hpp"

namespace {

nanoservo::blob::CoefficientStore g_store;
std::array<std::byte, nanoservo::blob::kMaxBlobBytes> g_blob_buffer;

}  // namespace

std::size_t mcu_check_blob() {
  const auto result = nanoservo::blob::serialize_coefficient_blob(
      {&g_store.active().f32, &g_store.active().q31}, g_blob_buffer);
  if (!result.ok()) return 0;
  return g_store.load(std::span<const std::byte>(g_blob_buffer).first(result.size)).size;
}

#include "nanoservo/reference/reference_generator.hpp"

namespace {
nanoservo::reference::ReferenceGenerator<nanoservo::F32> g_reference_f32;
nanoservo::reference::ReferenceGenerator<nanoservo::Q31> g_reference_q31;
}  // namespace

float mcu_check_reference_f32() {
  g_reference_f32.start();
  g_reference_f32.advance(3);
  return g_reference_f32.next();
}

std::int32_t mcu_check_reference_q31(const nanoservo::reference::ReferenceConfig& config) {
  if (g_reference_q31.configure(config) != nanoservo::reference::ReferenceStatus::kOk) return 0;
  g_reference_q31.start();
  g_reference_q31.stop();
  return g_reference_q31.next();
}

#include "nanoservo/supervisor/supervisor.hpp"
#include "nanoservo/telemetry/frame_decoder.hpp"
#include "nanoservo/telemetry/telemetry_channel.hpp"

namespace {
nanoservo::telemetry::TelemetryChannel<32> g_telemetry;
nanoservo::telemetry::FrameDecoder g_decoder;
nanoservo::supervisor::Supervisor g_supervisor;

struct NullSink {
  std::size_t write(std::span<const std::byte> bytes) { return bytes.size(); }
};
NullSink g_sink;
}  // namespace

std::size_t mcu_check_telemetry(const nanoservo::telemetry::Record& record, std::byte b) {
  g_telemetry.offer(record);
  static_cast<void>(g_decoder.feed(b));
  return g_telemetry.service(g_sink);
}

std::uint32_t mcu_check_supervisor(const nanoservo::supervisor::SensorObservation& s) {
  const auto plan = g_supervisor.begin_sample(s);
  g_supervisor.check_controller({false, 3});
  return g_supervisor.dac_code(plan.run_controller ? 100U : 0U);
}

#include "mcu_check_board.hpp"
#include "nanoservo/app/servo_app.hpp"

namespace {

using CheckBoard = nanoservo::mcu_check::CheckBoard<NullSink>;
static_assert(nanoservo::app::ServoBoard<CheckBoard>);

CheckBoard g_board;
nanoservo::app::ServoApp<CheckBoard, nanoservo::F32> g_app_f32(g_board);
nanoservo::app::ServoApp<CheckBoard, nanoservo::Q31> g_app_q31(g_board);

}  // namespace

void mcu_check_app_tick() {
  g_app_f32.on_tick();
  g_app_q31.on_tick();
  static_cast<void>(g_app_f32.service_telemetry());
}

int mcu_check_app_load(std::span<const std::byte> blob) {
  static_cast<void>(g_app_f32.configure({}));
  static_cast<void>(g_app_q31.arm());
  return static_cast<int>(g_app_q31.load_coefficients(blob));
}

#include "reference_checksum.hpp"

// The cross compiler's constant evaluation of the reference sequence (and of the sine table it
// places in flash) gives the host's bits.
static_assert(nanoservo::test::reference_crc<nanoservo::F32>(1500) ==
              nanoservo::test::kReferenceCrcF32);
static_assert(nanoservo::test::reference_crc<nanoservo::Q31>(1500) ==
              nanoservo::test::kReferenceCrcQ31);

#include "nanoservo/store/null_store.hpp"
#include "nanoservo/store/slot_store.hpp"

namespace {

// A RAM-backed flash with the G474's geometry, enough to instantiate every store member.
struct CheckFlash {
  static constexpr std::size_t kPageBytes = 2048;
  static constexpr std::size_t kPageCount = 4;
  std::array<std::byte, kPageBytes * kPageCount> bytes{};
  bool erase_page(std::size_t page) {
    for (std::size_t i = 0; i < kPageBytes; ++i) bytes[page * kPageBytes + i] = std::byte{0xFF};
    return true;
  }
  bool program(std::size_t offset, std::uint64_t double_word) {
    for (std::size_t i = 0; i < 8; ++i)
      bytes[offset + i] &= static_cast<std::byte>((double_word >> (8U * i)) & 0xFFU);
    return true;
  }
  bool read(std::size_t offset, std::span<std::byte> out) const {
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = bytes[offset + i];
    return true;
  }
};
static_assert(nanoservo::store::Flash<CheckFlash>);

constexpr std::size_t kCheckRecordBytes = nanoservo::blob::kMaxBlobBytes + 64;
CheckFlash g_flash;
nanoservo::store::SlotStore<CheckFlash, kCheckRecordBytes> g_slot_store(g_flash);
nanoservo::store::NullStore<kCheckRecordBytes> g_null_store;
std::array<std::byte, kCheckRecordBytes> g_record;

}  // namespace

std::size_t mcu_check_store() {
  if (!g_slot_store.save(g_record) || !g_null_store.save(g_record)) return 0;
  return g_slot_store.load_latest(g_record) + g_null_store.load_latest(g_record);
}
