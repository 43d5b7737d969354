#pragma once
// Records and slot images shared by the store tests.
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "fake_nor_flash.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/store/slot_layout.hpp"

namespace nanoservo::store::test {

// 256-byte pages keep the power-cut loops short and give every slot several pages.
using SmallFlash = FakeNorFlash<8, 256>;
inline constexpr std::size_t kSmallRecordBytes = 700;  // 724 bytes: three pages a slot

inline std::vector<std::byte> make_record(std::size_t size, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::byte> record(size);
  for (std::byte& b : record) b = static_cast<std::byte>(rng() & 0xFFU);
  return record;
}

// Writes a committed slot at byte `base` by the documented layout, with any sequence number:
// the wrap-around tests need sequences a test run cannot reach by saving.
template <class F>
void write_slot(F& flash, std::size_t base, std::uint32_t sequence,
                std::span<const std::byte> record) {
  const SlotPrefix prefix = encode_slot_prefix(
      {sequence, static_cast<std::uint32_t>(record.size()), nanoservo::crc32(record)});
  for (std::size_t offset = 0; offset < record.size(); offset += kDoubleWordBytes)
    flash.program(base + kRecordOffset + offset, double_word_at(record, offset));
  for (std::size_t offset = 0; offset < kRecordOffset; offset += kDoubleWordBytes)
    flash.program(base + offset, double_word_at(prefix, offset));
}

}  // namespace nanoservo::store::test
