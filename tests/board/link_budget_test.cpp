// The link budget's arithmetic (link_budget.hpp): 34 + 4 N line bytes a record, baud / 10
// bytes a second for 8N1, less the keepalive's 118-byte status response every 100 ms.
#include "nanoservo/board/link_budget.hpp"

#include <gtest/gtest.h>

namespace nanoservo::board {
namespace {

constexpr std::uint16_t kRYU = 0x0083;  // r, y, u: what the indices need

TEST(LinkBudget, LineBytesAreThePayloadPlusCobsAndTheDelimiter) {
  // telemetry/README.md: N = 10 -> 74 bytes, N = 16 -> 98 bytes (payload 32 + 4N, +1 +1).
  EXPECT_EQ(telemetry_line_bytes(10), 74U);
  EXPECT_EQ(telemetry_line_bytes(16), 98U);
  EXPECT_EQ(telemetry_line_bytes(3), 46U);
  // 11 520 bytes/s at 115 200 baud, less 1180 for the keepalive.
  EXPECT_DOUBLE_EQ(telemetry_capacity_bytes_per_s(115200), 11520.0 - 1180.0);
}

TEST(LinkBudget, RYUAt115200NeedsDecimation89) {
  // 20 000 / D * 46 <= 10 340  <=>  D >= 88.97.
  const LinkBudget fits = link_budget(kRYU, 89, 115200, 20000.0);
  EXPECT_TRUE(fits.fits);
  EXPECT_NEAR(fits.bytes_per_s, 20000.0 / 89.0 * 46.0, 1e-9);
  const LinkBudget refused = link_budget(kRYU, 88, 115200, 20000.0);
  EXPECT_FALSE(refused.fits);
  EXPECT_EQ(refused.smallest_decimation, 89U);
  // At 88, room for (10 340 * 88 / 20 000 - 34) / 4 = 2.87: two channels, r and y in order.
  EXPECT_EQ(refused.largest_mask, 0x0003);
}

TEST(LinkBudget, TheDefaultTenChannelsAtDecimation20NeedTwoMegabaud) {
  // The idle board's default (0x03FF at 20): 74 kB/s. At 115 200 baud decimation 144 (the
  // telemetry README's 130 before the keepalive); at 20 not even one channel: 1000 records/s
  // of at least 34 bytes exceed the 10 340 bytes/s.
  const LinkBudget b = link_budget(0x03FF, 20, 115200, 20000.0);
  EXPECT_FALSE(b.fits);
  EXPECT_EQ(b.smallest_decimation, 144U);
  EXPECT_EQ(b.largest_mask, 0);
  EXPECT_TRUE(link_budget(0x03FF, 20, 2000000, 20000.0).fits);
  // 2 Mbaud: 200 000 - 1180 bytes/s, 20 000 * 74 / 198 820 = 7.44: decimation 8, as the
  // telemetry README says.
  EXPECT_EQ(link_budget(0x03FF, 1, 2000000, 20000.0).smallest_decimation, 8U);
}

TEST(LinkBudget, TheLargestSetTakesTheMasksChannelsInChannelOrder) {
  // y, u, u_m, encoder count at decimation 90: 10 340 * 90 / 20 000 = 46.5 bytes a record,
  // room for (46.5 - 34) / 4 = 3.1 channels: the first three of the mask.
  const std::uint16_t mask = 0x0002 | 0x0080 | 0x0100 | 0x8000;
  const LinkBudget b = link_budget(mask, 90, 115200, 20000.0);
  EXPECT_FALSE(b.fits);
  EXPECT_EQ(b.largest_mask, 0x0182);
  EXPECT_EQ(channel_names(b.largest_mask), "y, u, u_m");
  EXPECT_EQ(b.smallest_decimation, 97U);  // 20 000 * 50 / 10 340 = 96.7
}

TEST(LinkBudget, NothingFitsWhereTheKeepaliveFillsTheLine) {
  // 9600 baud: 960 bytes/s, less 1180: no telemetry at all.
  const LinkBudget b = link_budget(kRYU, 1000, 9600, 20000.0);
  EXPECT_FALSE(b.fits);
  EXPECT_EQ(b.largest_mask, 0);
  EXPECT_EQ(b.smallest_decimation, 0U);
  EXPECT_NE(describe_refusal(b, 9600).find("no decimation"), std::string::npos);
}

TEST(LinkBudget, TheRefusalNamesBothWaysOut) {
  const std::string text = describe_refusal(link_budget(kRYU, 88, 115200, 20000.0), 115200);
  EXPECT_NE(text.find("r, y, u at decimation 88 needs 10455 bytes/s"), std::string::npos) << text;
  EXPECT_NE(text.find("10340 bytes/s after the keepalive's 1180"), std::string::npos) << text;
  EXPECT_NE(text.find("at decimation 88 only r, y fit (mask 0x0003)"), std::string::npos) << text;
  EXPECT_NE(text.find("all of them need decimation 89"), std::string::npos) << text;
  const std::string none = describe_refusal(link_budget(kRYU, 20, 115200, 20000.0), 115200);
  EXPECT_NE(none.find("at decimation 20 no channel fits"), std::string::npos) << none;
  EXPECT_EQ(describe_refusal(link_budget(kRYU, 89, 115200, 20000.0), 115200), "");
}

TEST(LinkBudget, ChannelNamesParse) {
  EXPECT_EQ(channel_mask("r,y,u"), kRYU);
  EXPECT_EQ(channel_mask("u_tilde,encoder_count"), 0x8200);
  EXPECT_FALSE(channel_mask("r,z").has_value());
  EXPECT_FALSE(channel_mask("").has_value());
}

}  // namespace
}  // namespace nanoservo::board
