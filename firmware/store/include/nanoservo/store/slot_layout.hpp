#pragma once
// The byte layout of one SlotStore slot (firmware/store/README.md, "Slot layout"). A slot starts
// with three double words, then the record:
//   0  u32 magic "NSS1"      4  u32 sequence        (double word 0: header)
//   8  u32 record length     12 u32 CRC-32 of record (double word 1: header)
//   16 u32 commit "CMIT"     20 u32 CRC-32 of bytes 0..15 (double word 2: the commit marker)
//   24 record bytes, the last double word padded with 0xFF
// All fields little-endian. The commit double word is programmed last, so a slot whose commit
// marker reads back intact had every other double word programmed before it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/store/flash.hpp"

namespace nanoservo::store {

inline constexpr std::uint32_t kSlotMagic = 0x3153534EU;    // bytes 4E 53 53 31, "NSS1"
inline constexpr std::uint32_t kCommitMagic = 0x54494D43U;  // bytes 43 4D 49 54, "CMIT"
inline constexpr std::size_t kHeaderBytes = 16;
inline constexpr std::size_t kCommitOffset = 16;
inline constexpr std::size_t kRecordOffset = 24;
static_assert(kRecordOffset == kCommitOffset + kDoubleWordBytes);

struct SlotHeader {
  std::uint32_t sequence = 0;
  std::uint32_t length = 0;
  std::uint32_t record_crc = 0;
};

using SlotPrefix = std::array<std::byte, kRecordOffset>;

// The header and the commit marker that make a slot valid for `header`.
constexpr SlotPrefix encode_slot_prefix(const SlotHeader& header) {
  SlotPrefix prefix{};
  ByteWriter writer(prefix);
  writer.u32(kSlotMagic);
  writer.u32(header.sequence);
  writer.u32(header.length);
  writer.u32(header.record_crc);
  writer.u32(kCommitMagic);
  writer.u32(crc32(std::span<const std::byte>(prefix).first(kHeaderBytes)));
  return prefix;
}

struct DecodedPrefix {
  bool valid = false;
  SlotHeader header;
};

// A prefix is valid when both magics and the header CRC hold and 0 < length <= max_record_bytes;
// the record's own CRC is checked by the caller, which reads the record.
constexpr DecodedPrefix decode_slot_prefix(std::span<const std::byte, kRecordOffset> prefix,
                                           std::size_t max_record_bytes) {
  ByteReader reader(prefix);
  const std::uint32_t magic = reader.u32();
  SlotHeader header;
  header.sequence = reader.u32();
  header.length = reader.u32();
  header.record_crc = reader.u32();
  const std::uint32_t commit = reader.u32();
  const std::uint32_t header_crc = reader.u32();
  const bool valid = magic == kSlotMagic && commit == kCommitMagic &&
                     header_crc == crc32(prefix.first(kHeaderBytes)) && header.length != 0 &&
                     header.length <= max_record_bytes;
  return {valid, header};
}

// Sequence numbers count saves modulo 2^32; `a` is newer than `b` when it is ahead by less than
// half the range, so the order survives the wrap from 0xFFFFFFFF to 0 (the two slots are always
// one save apart).
constexpr bool newer(std::uint32_t a, std::uint32_t b) {
  return static_cast<std::int32_t>(a - b) > 0;
}

// The double word of `bytes` starting at `offset`, little-endian; bytes past the end are 0xFF
// (erased flash), so padding programs no bit.
constexpr std::uint64_t double_word_at(std::span<const std::byte> bytes, std::size_t offset) {
  std::uint64_t word = 0;
  for (std::size_t i = 0; i < kDoubleWordBytes; ++i) {
    const std::size_t at = offset + i;
    const auto byte = at < bytes.size() ? static_cast<std::uint64_t>(bytes[at]) : 0xFFU;
    word |= byte << (8U * i);
  }
  return word;
}

}  // namespace nanoservo::store
