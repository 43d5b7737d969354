// The slot bytes firmware/store/README.md ("Slot layout") documents, and the wrap-safe order.
#include "nanoservo/store/slot_layout.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>

namespace {

using namespace nanoservo::store;

TEST(SlotLayout, ThePrefixIsHeaderThenCommitMarkerLittleEndian) {
  const SlotPrefix prefix = encode_slot_prefix({0x0102'0304U, 0x0000'0A0BU, 0xCAFE'F00DU});
  const std::array<std::uint8_t, 20> expected = {
      0x4E, 0x53, 0x53, 0x31,  // "NSS1"
      0x04, 0x03, 0x02, 0x01,  // sequence
      0x0B, 0x0A, 0x00, 0x00,  // length
      0x0D, 0xF0, 0xFE, 0xCA,  // record CRC
      0x43, 0x4D, 0x49, 0x54,  // "CMIT"
  };
  for (std::size_t i = 0; i < expected.size(); ++i)
    EXPECT_EQ(static_cast<std::uint8_t>(prefix[i]), expected[i]) << "byte " << i;
  const std::uint32_t header_crc =
      nanoservo::crc32(std::span<const std::byte>(prefix).first(kHeaderBytes));
  for (std::size_t i = 0; i < 4; ++i)
    EXPECT_EQ(static_cast<std::uint32_t>(prefix[20 + i]), (header_crc >> (8 * i)) & 0xFFU);
}

TEST(SlotLayout, APrefixDecodesOnlyWithBothMagicsTheHeaderCrcAndALengthInRange) {
  const SlotPrefix good = encode_slot_prefix({7, 100, 0x1234'5678U});
  const DecodedPrefix decoded = decode_slot_prefix(good, 100);
  ASSERT_TRUE(decoded.valid);
  EXPECT_EQ(decoded.header.sequence, 7U);
  EXPECT_EQ(decoded.header.length, 100U);
  EXPECT_EQ(decoded.header.record_crc, 0x1234'5678U);
  EXPECT_FALSE(decode_slot_prefix(good, 99).valid);  // longer than the store's records
  EXPECT_FALSE(decode_slot_prefix(encode_slot_prefix({7, 0, 0}), 100).valid);
  for (std::size_t byte = 0; byte < kRecordOffset; ++byte) {
    SlotPrefix bad = good;
    bad[byte] ^= std::byte{0x10};
    EXPECT_FALSE(decode_slot_prefix(bad, 100).valid) << "flipped byte " << byte;
  }
  SlotPrefix erased;
  erased.fill(std::byte{0xFF});
  EXPECT_FALSE(decode_slot_prefix(erased, 100).valid);
}

TEST(SlotLayout, TheLastDoubleWordIsPaddedWithErasedBytes) {
  const std::array<std::byte, 10> bytes = {std::byte{1}, std::byte{2}, std::byte{3}, std::byte{4},
                                           std::byte{5}, std::byte{6}, std::byte{7}, std::byte{8},
                                           std::byte{9}, std::byte{10}};
  EXPECT_EQ(double_word_at(bytes, 0), 0x0807'0605'0403'0201ULL);
  EXPECT_EQ(double_word_at(bytes, 8), 0xFFFF'FFFF'FFFF'0A09ULL);
}

TEST(SlotLayout, NewerHoldsAcrossTheSequenceWrap) {
  EXPECT_TRUE(newer(2, 1));
  EXPECT_FALSE(newer(1, 2));
  EXPECT_FALSE(newer(5, 5));
  EXPECT_TRUE(newer(0, 0xFFFF'FFFFU));
  EXPECT_FALSE(newer(0xFFFF'FFFFU, 0));
  EXPECT_TRUE(newer(0x8000'0000U, 0x7FFF'FFFFU));
}

}  // namespace
