// CRC-32 known answers (IEEE 802.3 / zlib check values).
#include "nanoservo/base/crc32.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <string_view>

namespace {

using nanoservo::crc32;

std::uint32_t crc_of(std::string_view text) {
  return crc32(std::as_bytes(std::span<const char>(text.data(), text.size())));
}

TEST(Crc32, CheckValue) {
  EXPECT_EQ(crc_of("123456789"), 0xCBF43926U);
}

TEST(Crc32, KnownAnswers) {
  EXPECT_EQ(crc_of(""), 0x00000000U);
  EXPECT_EQ(crc_of("a"), 0xE8B7BE43U);
  EXPECT_EQ(crc_of("abc"), 0x352441C2U);
  EXPECT_EQ(crc_of("The quick brown fox jumps over the lazy dog"), 0x414FA339U);
  const std::array<std::byte, 4> zeros{};
  EXPECT_EQ(crc32(zeros), 0x2144DF1CU);
}

TEST(Crc32, EvaluatesAtCompileTime) {
  constexpr std::array<std::byte, 9> digits{std::byte{'1'}, std::byte{'2'}, std::byte{'3'},
                                            std::byte{'4'}, std::byte{'5'}, std::byte{'6'},
                                            std::byte{'7'}, std::byte{'8'}, std::byte{'9'}};
  static_assert(crc32(digits) == 0xCBF43926U);
  SUCCEED();
}

TEST(Crc32, IncrementalEqualsOneShot) {
  const std::string_view text = "The quick brown fox jumps over the lazy dog";
  const auto bytes = std::as_bytes(std::span<const char>(text.data(), text.size()));
  for (std::size_t split = 0; split <= bytes.size(); ++split) {
    const auto state = nanoservo::crc32_update(nanoservo::kCrc32Init, bytes.first(split));
    EXPECT_EQ(nanoservo::crc32_finish(nanoservo::crc32_update(state, bytes.subspan(split))),
              0x414FA339U);
  }
}

}  // namespace
