// Pure-logic checks of the firmware core and the HAL, recompiled for the MCU and run under
// QEMU: the same arithmetic the host tests check, now on the Cortex-M3/M4F instruction set
// (soft-float on M3), with the expected values derived independently of the code under test.
#include <array>
#include <cstdint>
#include <cstring>

#include "nanoservo/base/crc32.hpp"
#include "nanoservo/blob/coefficient_blob.hpp"
#include "nanoservo/control/tracking_controller.hpp"
#include "nanoservo/hal/devices/ad5791.hpp"
#include "nanoservo/hal/stm32g4/quadrature_encoder.hpp"
#include "nanoservo/numeric/quantize.hpp"
#include "nanoservo/reference/unit_waveforms.hpp"
#include "nanoservo/testing/bench_controllers.hpp"
#include "target_test.hpp"

namespace {

using namespace nanoservo;

void crc32_known_answer() {
  // The CRC-32 (IEEE 802.3) check value of "123456789" is 0xCBF43926.
  const char text[] = "123456789";
  std::array<std::byte, 9> bytes{};
  std::memcpy(bytes.data(), text, 9);
  const std::uint32_t crc = nanoservo::crc32_update(nanoservo::kCrc32Init, bytes) ^ 0xFFFF'FFFFU;
  NS_EXPECT(crc == 0xCBF4'3926U);
}

void blob_round_trip_is_exact() {
  static std::array<std::byte, blob::kMaxBlobBytes> bytes{};
  const blob::BlobContents contents{&bench::kBenchControllerF32, &bench::kBenchControllerQ31};
  const blob::BlobResult written = blob::serialize_coefficient_blob(contents, bytes);
  NS_EXPECT(written.ok());
  static blob::CoefficientSet decoded;
  const blob::BlobResult read = blob::decode_coefficient_blob(
      std::span<const std::byte>(bytes.data(), written.size), &decoded);
  NS_EXPECT(read.ok());
  NS_EXPECT(decoded.has_f32 && decoded.has_q31);
  NS_EXPECT(std::memcmp(&decoded.f32.k.sections[0].c, &bench::kBenchControllerF32.k.sections[0].c,
                        sizeof(decoded.f32.k.sections[0].c)) == 0);
  NS_EXPECT(decoded.q31.theta2.sections[2].mantissa ==
            bench::kBenchControllerQ31.theta2.sections[2].mantissa);
  // One flipped bit anywhere in the payload is caught by the CRC.
  bytes[written.size / 2] ^= std::byte{0x10};
  NS_EXPECT(!blob::decode_coefficient_blob(std::span<const std::byte>(bytes.data(), written.size),
                                           &decoded)
                 .ok());
}

void encoder_count_delta_wraps_modulo_two_to_the_32() {
  NS_EXPECT(hal::stm32g4::count_delta(0xFFFF'FFFEU, 1U) == 3);
  NS_EXPECT(hal::stm32g4::count_delta(1U, 0xFFFF'FFFEU) == -3);
  NS_EXPECT(hal::stm32g4::to_signed_count(0x8000'0000U) == -2147483647 - 1);
}

void ad5791_frame_bits() {
  NS_EXPECT(hal::ad5791::write_frame(hal::ad5791::Register::kDac, 0xFFFFFU) == 0x1F'FFFFU);
  NS_EXPECT(hal::ad5791::write_frame(hal::ad5791::Register::kControl, hal::ad5791::kControlSetup) ==
            0x20'0012U);
}

void unit_sine_at_exact_points() {
  // sin(0) = 0; sin(π/2) = 1 -> the Q31 maximum; sin(3π/2) = -1.
  NS_EXPECT(reference::unit_sine_q31(0U) == 0);
  NS_EXPECT(reference::unit_sine_q31(0x4000'0000U) >= 2147483647 - 1);
  NS_EXPECT(reference::unit_sine_q31(0xC000'0000U) <= -2147483647 + 1);
  // 30 degrees: 0.5 within the documented 2.95e-7 bound.
  const double half = static_cast<double>(reference::unit_sine_q31(0x1555'5555U)) / 2147483648.0;
  NS_EXPECT_NEAR(half, 0.5, 2.95e-7 + 1e-9);
}

void quantized_delta_section_keeps_pole_precision() {
  // The δ form stores 1 - p = 2.5e-7 directly: the float32 value is within one ulp.
  numeric::SectionDouble d{SectionKind::kDelta1, {1.0, 2.5e-7, 2.5e-7, 0.0, 0.0}};
  SectionF32 f{};
  NS_EXPECT(numeric::quantize(d, f) == numeric::QuantizeStatus::kOk);
  NS_EXPECT_NEAR(static_cast<double>(f.c[2]), 2.5e-7, 2.5e-7 * 6.0e-8);
}

template <class Format, class Coefficients, class Sample>
void modes_identical_without_saturation(const Coefficients& design, Sample r, Sample y) {
  // The open-loop step response of C = K·A/Λ to a constant error swings below σ1 = 0 V within a
  // few samples; widen the bounds (inside the ±16 V Q31 voltage full scale) so that this test
  // checks what it is about: with ũ = 0 the three modes must agree bit for bit.
  static Coefficients c = design;
  c.sigma1_v = -15.0F;
  c.sigma2_v = 15.0F;
  static TrackingController<Format> a;
  static TrackingController<Format> b;
  static TrackingController<Format> n;
  NS_EXPECT(a.configure(c) == ConfigureStatus::kOk);
  NS_EXPECT(b.configure(c) == ConfigureStatus::kOk);
  NS_EXPECT(n.configure(c) == ConfigureStatus::kOk);
  a.set_mode(AntiwindupMode::kRobust);
  b.set_mode(AntiwindupMode::kWestonPostlethwaite);
  n.set_mode(AntiwindupMode::kNone);
  bool identical = true;
  bool saturated = false;
  for (int i = 0; i < 200; ++i) {
    const Sample ua = a.step(r, y);
    const Sample ub = b.step(r, y);
    const Sample un = n.step(r, y);
    identical =
        identical && std::memcmp(&ua, &ub, sizeof ua) == 0 && std::memcmp(&ua, &un, sizeof ua) == 0;
    saturated = saturated || a.signals().u_tilde != Sample{};
  }
  NS_EXPECT(!saturated);
  NS_EXPECT(identical);
}

void modes_identical_without_saturation_f32() {
  modes_identical_without_saturation<F32>(bench::kBenchControllerF32, 0.01F, 0.0F);
}
void modes_identical_without_saturation_q31() {
  modes_identical_without_saturation<Q31>(bench::kBenchControllerQ31, std::int32_t{10000},
                                          std::int32_t{0});
}

constexpr std::array kTests{
    target_test::TestCase{"crc32_known_answer", crc32_known_answer},
    target_test::TestCase{"blob_round_trip_is_exact", blob_round_trip_is_exact},
    target_test::TestCase{"encoder_count_delta_wraps",
                          encoder_count_delta_wraps_modulo_two_to_the_32},
    target_test::TestCase{"ad5791_frame_bits", ad5791_frame_bits},
    target_test::TestCase{"unit_sine_at_exact_points", unit_sine_at_exact_points},
    target_test::TestCase{"quantized_delta_section", quantized_delta_section_keeps_pole_precision},
    target_test::TestCase{"modes_identical_without_saturation_f32",
                          modes_identical_without_saturation_f32},
    target_test::TestCase{"modes_identical_without_saturation_q31",
                          modes_identical_without_saturation_q31},
};

}  // namespace

int main() {
  return target_test::run_tests("firmware_core", kTests);
}
