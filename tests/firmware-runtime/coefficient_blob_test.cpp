// Coefficient blob: byte layout, round trip, and one rejection test per validation rule.
#include "nanoservo/blob/coefficient_blob.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "blob_test_support.hpp"
#include "test_controllers.hpp"

namespace {

using namespace nanoservo;
using blob::BlobError;
using test::reseal;
using test::serialize;
using test::serialize_set;

constexpr std::size_t kPayload = blob::kBlobHeaderBytes;
constexpr std::size_t kFirstF32Block = kPayload + 4;
// The last controller's six scalars start this far before the end: they are followed only by
// its adaptive parameters (README.md, "Controller").
constexpr std::size_t kScalarsFromEnd = 24 + blob::kAdaptiveBytes;

TEST(CoefficientBlob, HeaderLayoutIsLittleEndianAndDocumented) {
  const ControllerF32 f32 = test::sample_controller_f32();
  const auto bytes = serialize({&f32, nullptr});
  ASSERT_GE(bytes.size(), 24U);
  EXPECT_EQ(bytes[0], std::byte{'N'});
  EXPECT_EQ(bytes[1], std::byte{'S'});
  EXPECT_EQ(bytes[2], std::byte{'C'});
  EXPECT_EQ(bytes[3], std::byte{'B'});
  EXPECT_EQ(test::get_u32(bytes, 4), kCoefficientLayoutVersion);
  EXPECT_EQ(test::get_u32(bytes, 8), bytes.size() - 16);
  EXPECT_EQ(bytes[16], std::byte{blob::kContainsF32});
  EXPECT_EQ(bytes[17], std::byte{0});
  // First block k: count, then section 0: kind byte, c[0] = 0.5f = 0x3F000000 little-endian.
  EXPECT_EQ(bytes[kFirstF32Block], std::byte{3});
  EXPECT_EQ(bytes[kFirstF32Block + 1], std::byte{0});
  EXPECT_EQ(test::get_u32(bytes, kFirstF32Block + 2), 0x3F000000U);
  // Size from the README formula: header 16 + 4 + per block (1 + n * 21) + 24 scalars + 32
  // adaptive parameters, the last ones gain_initial = 1.0f ... model_input_bound_v = 1.0f.
  const std::size_t sections = 3 + 1 + 2 + 8 + 0;
  EXPECT_EQ(bytes.size(), 16U + 4U + 5U + sections * 21U + 24U + 32U);
  const std::size_t adaptive = bytes.size() - blob::kAdaptiveBytes;
  EXPECT_EQ(test::get_u32(bytes, adaptive), 0x3F800000U);       // gain_initial 1.0
  EXPECT_EQ(test::get_u32(bytes, adaptive + 16), 0x3A800000U);  // forgetting_rate 2^-10
  EXPECT_EQ(test::get_u32(bytes, adaptive + 24), 0x40000000U);  // power_floor_um2 2.0
  EXPECT_EQ(test::get_u32(bytes, adaptive + 28), 0x3F800000U);  // model_input_bound_v 1.0
}

TEST(CoefficientBlob, RoundTripIsBitExactForBothFormats) {
  const ControllerF32 f32 = test::sample_controller_f32();
  const ControllerQ31 q31 = test::sample_controller_q31();
  for (const blob::BlobContents contents :
       {blob::BlobContents{&f32, nullptr}, blob::BlobContents{nullptr, &q31},
        blob::BlobContents{&f32, &q31}}) {
    const auto bytes = serialize(contents);
    blob::CoefficientSet decoded;
    const auto result = blob::decode_coefficient_blob(bytes, &decoded);
    ASSERT_TRUE(result.ok()) << blob::to_string(result.error);
    EXPECT_EQ(result.size, bytes.size());
    EXPECT_EQ(decoded.has_f32, contents.f32 != nullptr);
    EXPECT_EQ(decoded.has_q31, contents.q31 != nullptr);
    EXPECT_EQ(serialize_set(decoded), bytes);
    if (decoded.has_f32) {
      EXPECT_EQ(decoded.f32.k.section_count, 3);
      EXPECT_EQ(decoded.f32.k.sections[2].kind, SectionKind::kDelta2);
      EXPECT_TRUE(std::signbit(decoded.f32.k.sections[2].c[1]));   // -0.0f survives
      EXPECT_EQ(decoded.f32.k.sections[2].c[2], 1.17549435e-38F);  // FLT_MIN survives
      EXPECT_EQ(decoded.f32.sigma2_v, 6.75F);
    }
    if (decoded.has_q31) {
      EXPECT_EQ(decoded.q31.k.sections[0].mantissa[1], -2147483647);
      EXPECT_EQ(decoded.q31.k.sections[1].exponent[1], -21);
      EXPECT_EQ(decoded.q31.scaling.error_full_scale_um, 0.5F);
      EXPECT_EQ(decoded.q31.adaptive.step_size, q31.adaptive.step_size);
      EXPECT_EQ(decoded.q31.adaptive.gain_max, q31.adaptive.gain_max);
    }
  }
}

TEST(CoefficientBlob, MaxSizeBlobFitsKMaxBlobBytes) {
  ControllerF32 f32 = test::sample_controller_f32();
  ControllerQ31 q31 = test::sample_controller_q31();
  for (std::size_t b = 0; b < blob::kBlockCount; ++b) {
    blob::detail::block_of(f32, b).section_count = kMaxSections;
    blob::detail::block_of(q31, b).section_count = kMaxSections;
  }
  const auto bytes = serialize({&f32, &q31});
  EXPECT_EQ(bytes.size(), blob::kMaxBlobBytes);
  // README.md's figure: 16 + 4 + (5 + 16·5·21 + 24 + 32) + (5 + 16·5·26 + 24 + 32).
  EXPECT_EQ(blob::kMaxBlobBytes, 3902U);
  std::array<std::byte, blob::kMaxBlobBytes - 1> small{};
  EXPECT_EQ(blob::serialize_coefficient_blob({&f32, &q31}, small).error,
            BlobError::kOutputTooSmall);
}

TEST(CoefficientBlob, SerializerRefusesInvalidControllers) {
  std::array<std::byte, blob::kMaxBlobBytes> buffer{};
  EXPECT_EQ(blob::serialize_coefficient_blob({}, buffer).error, BlobError::kNothingToWrite);

  ControllerF32 f32 = test::sample_controller_f32();
  f32.theta1.section_count = kMaxSections + 1;
  auto result = blob::serialize_coefficient_blob({&f32, nullptr}, buffer);
  EXPECT_EQ(result.error, BlobError::kTooManySections);
  EXPECT_EQ(result.where.block, 2);

  f32 = test::sample_controller_f32();
  f32.theta1.sections[1].c[3] = std::numeric_limits<float>::quiet_NaN();
  result = blob::serialize_coefficient_blob({&f32, nullptr}, buffer);
  EXPECT_EQ(result.error, BlobError::kNonFiniteFloat);
  EXPECT_EQ(result.where.format, 0);
  EXPECT_EQ(result.where.block, 2);
  EXPECT_EQ(result.where.section, 1);
  EXPECT_EQ(result.where.coefficient, 3);

  f32 = test::sample_controller_f32();
  f32.sigma1_v = 7.0F;
  result = blob::serialize_coefficient_blob({&f32, nullptr}, buffer);
  EXPECT_EQ(result.error, BlobError::kBadSaturationBounds);
  EXPECT_STREQ(blob::scalar_name(result.where.scalar), "sigma1_v");
}

// Tampering one field and re-sealing (length + CRC) must hit exactly the intended rule.
struct Tamper {
  const char* name;
  std::size_t offset;  // byte offset (relative to the blob start)
  std::uint8_t value;
  BlobError expected;
};

TEST(CoefficientBlob, EveryValidationRuleRejectsWithItsOwnCode) {
  const ControllerF32 f32 = test::sample_controller_f32();
  const auto good = serialize({&f32, nullptr});
  const std::size_t k0 = kFirstF32Block + 1;  // block k, section 0 (kind byte)
  const std::size_t scalars = good.size() - kScalarsFromEnd;
  const Tamper cases[] = {
      {"contents mask zero", kPayload, 0x00, BlobError::kBadContentsMask},
      {"contents mask unknown bit", kPayload, 0x05, BlobError::kBadContentsMask},
      {"reserved byte", kPayload + 2, 0x01, BlobError::kReservedNotZero},
      {"section count kMaxSections + 1", kFirstF32Block, kMaxSections + 1,
       BlobError::kTooManySections},
      {"section kind 3", k0, 3, BlobError::kBadSectionKind},
      {"section kind 255", k0, 255, BlobError::kBadSectionKind},
      {"infinite coefficient", k0 + 4, 0x7F, BlobError::kNonFiniteFloat},
      {"sigma1 NaN", scalars + 3, 0x7F, BlobError::kNonFiniteFloat},
      {"sample rate negative", scalars + 8 + 3, 0xC6, BlobError::kBadSampleRate},
      {"full scale not power of two", scalars + 12 + 0, 0x01, BlobError::kBadFullScale},
  };
  for (const Tamper& t : cases) {
    auto bytes = good;
    bytes[t.offset] = std::byte{t.value};
    if (t.offset == k0 + 4) bytes[k0 + 3] = std::byte{0x80};            // c[0] = 0x7F800000 = +inf
    if (t.offset == scalars + 3) bytes[scalars + 2] = std::byte{0xC0};  // 0x7FC00000 = NaN
    reseal(bytes);
    const auto result = blob::decode_coefficient_blob(bytes, nullptr);
    EXPECT_EQ(result.error, t.expected) << t.name << ": got " << blob::to_string(result.error);
  }
}

TEST(CoefficientBlob, SaturationBoundsAndDelta1UnusedCoefficientsAreChecked) {
  ControllerF32 f32 = test::sample_controller_f32();
  auto bytes = serialize({&f32, nullptr});
  // sigma1 := sigma2 (6.75f = 0x40D80000).
  const std::size_t scalars = bytes.size() - kScalarsFromEnd;
  test::put_u32(bytes, scalars, 0x40D80000U);
  reseal(bytes);
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kBadSaturationBounds);

  bytes = serialize({&f32, nullptr});
  // k section 1 is kDelta1; its c[3] must be zero.
  const std::size_t section1 = kFirstF32Block + 1 + blob::kSectionBytesF32;
  test::put_u32(bytes, section1 + 1 + 12, 0x3F800000U);
  reseal(bytes);
  const auto result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kUnusedCoefficientSet);
  EXPECT_EQ(result.where.section, 1);
  EXPECT_EQ(result.where.coefficient, 3);
  EXPECT_EQ(result.where.offset, section1 + 1 + 12);
}

// A subnormal float field is rejected by name: the FPU targets and the host run the loop with
// flush-to-zero and would read it as 0, the soft-float M3 would not (hal/float_environment.hpp),
// so the blob would not mean one controller everywhere. Zero itself stays valid.
TEST(CoefficientBlob, SubnormalFloatsAreRejected) {
  constexpr std::uint32_t kSmallestSubnormal = 0x00000001U;
  constexpr std::uint32_t kLargestSubnormal = 0x807FFFFFU;  // negative, just below -FLT_MIN
  const ControllerF32 f32 = test::sample_controller_f32();
  const std::size_t c0 = kFirstF32Block + 2;  // block k, section 0, coefficient 0
  for (const std::uint32_t bits : {kSmallestSubnormal, kLargestSubnormal}) {
    auto bytes = serialize({&f32, nullptr});
    test::put_u32(bytes, c0, bits);
    reseal(bytes);
    const auto result = blob::decode_coefficient_blob(bytes, nullptr);
    EXPECT_EQ(result.error, BlobError::kSubnormalFloat) << std::hex << bits;
    EXPECT_EQ(result.where.block, 0);
    EXPECT_EQ(result.where.section, 0);
    EXPECT_EQ(result.where.coefficient, 0);
    EXPECT_EQ(result.where.offset, c0);
  }
  // sigma1 (still below sigma2) as a subnormal.
  auto bytes = serialize({&f32, nullptr});
  const std::size_t scalars = bytes.size() - kScalarsFromEnd;
  test::put_u32(bytes, scalars, kSmallestSubnormal);
  reseal(bytes);
  const auto result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kSubnormalFloat);
  EXPECT_STREQ(blob::scalar_name(result.where.scalar), "sigma1_v");
  // The kernels' validation agrees, so the controller refuses such a section too, and the
  // serializer refuses to write one.
  ControllerF32 tiny = f32;
  tiny.k.sections[0].c[0] = std::bit_cast<float>(kSmallestSubnormal);
  EXPECT_EQ(numeric::validate(tiny.k.sections[0]), numeric::QuantizeStatus::kOutOfRange);
  std::array<std::byte, blob::kMaxBlobBytes> buffer{};
  EXPECT_EQ(blob::serialize_coefficient_blob({&tiny, nullptr}, buffer).error,
            BlobError::kSubnormalFloat);
  // Signed zeros are not subnormal.
  tiny.k.sections[0].c[0] = -0.0F;
  EXPECT_EQ(numeric::validate(tiny.k.sections[0]), numeric::QuantizeStatus::kOk);
}

TEST(CoefficientBlob, Q31ExponentAndMantissaRulesAreTheKernels) {
  const ControllerQ31 q31 = test::sample_controller_q31();
  const auto good = serialize({nullptr, &q31});
  const std::size_t section0 = kFirstF32Block + 1;  // Q31-only blob: block k, section 0 (biquad)
  const std::size_t exponent0 = section0 + 1 + 20;
  // Biquad postShift must lie in [0, kBiquadMaxPostShift].
  for (const int e : {-1, numeric::kBiquadMaxPostShift + 1, 127, -128}) {
    auto bytes = good;
    for (std::size_t i = 0; i < 5; ++i) bytes[exponent0 + i] = static_cast<std::byte>(e & 0xFF);
    reseal(bytes);
    const auto result = blob::decode_coefficient_blob(bytes, nullptr);
    EXPECT_EQ(result.error, BlobError::kExponentOutOfRange) << e;
    EXPECT_EQ(result.where.format, 1);
    EXPECT_EQ(result.where.offset, exponent0);
  }
  auto bytes = good;
  bytes[exponent0 + 2] = std::byte{2};  // kBiquad with exponents {1, 1, 2, 1, 1}
  reseal(bytes);
  auto result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kBiquadExponentsDiffer);
  EXPECT_EQ(result.where.coefficient, 2);

  // δ sections: exponents in [kDeltaMinExponent, kDeltaMaxExponent]. Section 1 of k is kDelta1.
  const std::size_t delta_exponent1 = section0 + blob::kSectionBytesQ31 + 1 + 20 + 1;
  for (const int e : {numeric::kDeltaMinExponent - 1, numeric::kDeltaMaxExponent + 1}) {
    bytes = good;
    bytes[delta_exponent1] = static_cast<std::byte>(e & 0xFF);
    reseal(bytes);
    result = blob::decode_coefficient_blob(bytes, nullptr);
    EXPECT_EQ(result.error, BlobError::kExponentOutOfRange) << e;
    EXPECT_EQ(result.where.section, 1);
    EXPECT_EQ(result.where.coefficient, 1);
  }
  for (const int e : {numeric::kDeltaMinExponent, numeric::kDeltaMaxExponent}) {
    bytes = good;
    bytes[delta_exponent1] = static_cast<std::byte>(e & 0xFF);
    reseal(bytes);
    EXPECT_TRUE(blob::decode_coefficient_blob(bytes, nullptr).ok()) << e;
  }

  // Mantissa -2^31 is reserved (the kernels negate mantissas).
  bytes = good;
  test::put_u32(bytes, section0 + 1 + 4, 0x80000000U);
  reseal(bytes);
  result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kMantissaOutOfRange);
  EXPECT_EQ(result.where.coefficient, 1);
}

// The adaptive parameters travel with every controller and are checked like the scalars: each
// field by name, then the law as a whole (adaptive_parameters_valid, model_gain_estimator.hpp).
TEST(CoefficientBlob, AdaptiveParametersRoundTripAndAreValidated) {
  ControllerF32 f32 = test::sample_controller_f32();
  ControllerQ31 q31 = test::sample_controller_q31();
  f32.adaptive.step_size = 0.25F;
  q31.adaptive.forgetting_rate = 0x1p-12F;
  q31.adaptive.power_floor_um2 = 3.5F;
  blob::CoefficientSet decoded;
  ASSERT_TRUE(blob::decode_coefficient_blob(serialize({&f32, &q31}), &decoded).ok());
  EXPECT_EQ(decoded.f32.adaptive.step_size, 0.25F);
  EXPECT_EQ(decoded.f32.adaptive.forgetting_rate, 0x1p-10F);
  EXPECT_EQ(decoded.q31.adaptive.forgetting_rate, 0x1p-12F);
  EXPECT_EQ(decoded.q31.adaptive.power_floor_um2, 3.5F);

  std::array<std::byte, blob::kMaxBlobBytes> buffer{};
  ControllerQ31 bad = q31;
  bad.adaptive.forgetting_rate = 0.001F;  // not a power of two: the Q31 law shifts by it
  auto result = blob::serialize_coefficient_blob({nullptr, &bad}, buffer);
  EXPECT_EQ(result.error, BlobError::kBadAdaptiveModel);
  EXPECT_EQ(result.where.format, 1);
  EXPECT_STREQ(blob::scalar_name(result.where.scalar), "adaptive.gain_initial");

  const auto good = serialize({nullptr, &q31});
  const std::size_t adaptive = good.size() - blob::kAdaptiveBytes;
  auto bytes = good;
  test::put_u32(bytes, adaptive + 8, 0x7FC00000U);  // gain_max NaN
  reseal(bytes);
  result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kNonFiniteFloat);
  EXPECT_STREQ(blob::scalar_name(result.where.scalar), "adaptive.gain_max");
  EXPECT_EQ(result.where.offset, adaptive + 8);
  bytes = good;
  test::put_u32(bytes, adaptive + 4, 0x3F800001U);  // gain_min just above gain_initial = 1
  reseal(bytes);
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kBadAdaptiveModel);
  bytes = good;
  bytes.resize(bytes.size() - 4);  // model_input_bound_v cut off
  reseal(bytes);
  result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kTruncatedPayload);
  EXPECT_EQ(result.where.offset, adaptive);
}

// A version-1 blob (no adaptive parameters) is refused, not read with defaults: README.md,
// "Controller", a blob has one encoding.
TEST(CoefficientBlob, Version1IsRefused) {
  const ControllerF32 f32 = test::sample_controller_f32();
  auto bytes = serialize({&f32, nullptr});
  bytes.resize(bytes.size() - blob::kAdaptiveBytes);
  test::put_u32(bytes, 4, 1);
  reseal(bytes);
  const auto result = blob::decode_coefficient_blob(bytes, nullptr);
  EXPECT_EQ(result.error, BlobError::kBadVersion);
  EXPECT_EQ(result.where.offset, 4U);
}

// Every section the loader accepts also passes the kernels' own validate().
TEST(CoefficientBlob, AcceptedSectionsPassKernelValidation) {
  const ControllerQ31 q31 = test::sample_controller_q31();
  const ControllerF32 f32 = test::sample_controller_f32();
  blob::CoefficientSet decoded;
  ASSERT_TRUE(blob::decode_coefficient_blob(serialize({&f32, &q31}), &decoded).ok());
  for (std::size_t b = 0; b < blob::kBlockCount; ++b) {
    const auto& cq = blob::detail::block_of(decoded.q31, b);
    for (std::size_t s = 0; s < cq.section_count; ++s) {
      EXPECT_EQ(numeric::validate(cq.sections[s]), numeric::QuantizeStatus::kOk);
    }
    const auto& cf = blob::detail::block_of(decoded.f32, b);
    for (std::size_t s = 0; s < cf.section_count; ++s) {
      EXPECT_EQ(numeric::validate(cf.sections[s]), numeric::QuantizeStatus::kOk);
    }
  }
}

TEST(CoefficientBlob, HeaderChecksInOrder) {
  const ControllerF32 f32 = test::sample_controller_f32();
  const auto good = serialize({&f32, nullptr});
  auto bytes = good;
  bytes[0] = std::byte{'X'};
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kBadMagic);
  bytes = good;
  test::put_u32(bytes, 4, kCoefficientLayoutVersion + 1);
  reseal(bytes);  // a correct CRC over the wrong version still fails on the version
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kBadVersion);
  bytes = good;
  test::put_u32(bytes, 8, test::get_u32(bytes, 8) + 1);
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kBadLength);
  bytes = good;
  test::put_u32(bytes, 12, test::get_u32(bytes, 12) ^ 1U);
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kBadCrc);
  bytes = good;
  bytes.push_back(std::byte{0});
  reseal(bytes);
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kTrailingBytes);
  bytes = good;
  bytes.pop_back();
  reseal(bytes);
  EXPECT_EQ(blob::decode_coefficient_blob(bytes, nullptr).error, BlobError::kTruncatedPayload);
}

TEST(CoefficientStore, BadBlobKeepsPreviousCoefficientsActive) {
  const ControllerF32 f32 = test::sample_controller_f32();
  const ControllerQ31 q31 = test::sample_controller_q31();
  const auto first = serialize({&f32, &q31});
  static blob::CoefficientStore store;  // static: the store is 6 KB, as on the target
  ASSERT_TRUE(store.load(first).ok());
  EXPECT_TRUE(store.loaded());
  EXPECT_EQ(store.generation(), 1U);

  auto bad = first;
  bad[40] ^= std::byte{0x10};
  const auto result = store.load(bad);
  EXPECT_EQ(result.error, BlobError::kBadCrc);
  EXPECT_EQ(store.generation(), 1U);
  EXPECT_EQ(store.rejected_count(), 1U);
  EXPECT_EQ(store.last_rejection().error, BlobError::kBadCrc);
  EXPECT_EQ(serialize_set(store.active()), first);

  // A blob that passes CRC but fails deep inside (Q31 part) must not leave a half-loaded F32.
  ControllerF32 other = f32;
  other.sigma2_v = 9.0F;
  auto second = serialize({&other, &q31});
  second[second.size() - blob::kAdaptiveBytes - 2] =
      std::byte{0x81};  // voltage fs 16 -> 0x41810000
  reseal(second);
  EXPECT_FALSE(store.load(second).ok());
  EXPECT_EQ(store.active().f32.sigma2_v, 6.75F);
  EXPECT_EQ(serialize_set(store.active()), first);

  const auto third = serialize({&other, nullptr});
  ASSERT_TRUE(store.load(third).ok());
  EXPECT_EQ(store.generation(), 2U);
  EXPECT_FALSE(store.active().has_q31);
  EXPECT_EQ(store.active().f32.sigma2_v, 9.0F);
}

}  // namespace

#include "nanoservo/blob/describe_blob_error.hpp"

namespace {

TEST(CoefficientBlob, DescribeNamesTheOffendingItem) {
  using namespace nanoservo;
  ControllerF32 f32 = test::sample_controller_f32();
  f32.theta1.sections[1].c[3] = std::numeric_limits<float>::infinity();
  std::array<std::byte, blob::kMaxBlobBytes> buffer{};
  const auto result = blob::serialize_coefficient_blob({&f32, nullptr}, buffer);
  EXPECT_EQ(blob::describe(result),
            "non-finite float at byte offset " + std::to_string(result.where.offset) +
                " (f32 controller, block theta1, section 1, coefficient 3)");
  EXPECT_EQ(blob::describe(blob::BlobResult{}), "ok");
}

// Each error has its own sentence, so a rejected controller.bin names the rule it broke (the
// biquad-exponent rule once printed the mantissa rule's text).
TEST(CoefficientBlob, EveryErrorHasItsOwnMessage) {
  using blob::BlobError;
  constexpr auto kLast = static_cast<int>(BlobError::kNothingToWrite);
  std::set<std::string> seen;
  for (int e = 0; e <= kLast; ++e) {
    const std::string text = blob::to_string(static_cast<BlobError>(e));
    EXPECT_NE(text, "unknown error") << "error " << e;
    EXPECT_TRUE(seen.insert(text).second) << "error " << e << " repeats \"" << text << "\"";
  }
  EXPECT_STREQ(blob::to_string(BlobError::kBiquadExponentsDiffer), "Q31 biquad exponents differ");
}

}  // namespace
