#pragma once
// Two-slot record store over a Flash (flash.hpp): keeps the newest record across power cuts.
//
// Slot 0 is pages [0, kPagesPerSlot), slot 1 the next kPagesPerSlot pages. save() writes the
// record into the slot that does NOT hold the newest valid record (erase, record, header, commit
// marker last) and reads it back; the newest valid record is never erased or programmed, so a
// power cut at any point leaves it loadable, and the new record becomes the newest only once its
// commit marker is programmed (firmware/store/README.md, "Why a power cut loses nothing"; tests
// store.PowerCut.*). load_latest() returns the valid record with the newer sequence number.
//
// Heap-free and header-only; the scan reads the flash in small chunks, so the store needs no
// record-sized buffer of its own.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "nanoservo/base/crc32.hpp"
#include "nanoservo/store/flash.hpp"
#include "nanoservo/store/slot_layout.hpp"

namespace nanoservo::store {

template <Flash F, std::size_t kMaxRecord>
class SlotStore {
 public:
  static constexpr std::size_t kMaxRecordBytes = kMaxRecord;
  static constexpr std::size_t kPageBytes = F::kPageBytes;
  static constexpr std::size_t kPagesPerSlot =
      (kRecordOffset + kMaxRecord + kPageBytes - 1) / kPageBytes;
  static constexpr std::size_t kSlotBytes = kPagesPerSlot * kPageBytes;
  static_assert(kMaxRecord > 0 && kMaxRecord <= std::numeric_limits<std::uint32_t>::max());
  static_assert(2 * kPagesPerSlot <= F::kPageCount, "SlotStore: two slots do not fit the flash");

  explicit SlotStore(F& flash) : flash_(flash) {}

  // False if the record is empty or longer than kMaxRecordBytes, if the flash reported an error,
  // or if the record did not read back bit-exact; the newest record kept before is kept either way.
  bool save(std::span<const std::byte> record) {
    if (record.empty() || record.size() > kMaxRecord) return false;
    const Scan scan = scan_slots();
    const std::size_t target = scan.newest == kNoSlot ? 0 : 1 - scan.newest;
    const SlotHeader header{scan.newest == kNoSlot ? 1U : scan.slots[scan.newest].sequence + 1U,
                            static_cast<std::uint32_t>(record.size()), crc32(record)};
    return erase_slot(target) && program_record(target, record) && program_prefix(target, header) &&
           reads_back(target, header, record);
  }

  std::size_t load_latest(std::span<std::byte> out) {
    const Scan scan = scan_slots();
    if (scan.newest == kNoSlot) return 0;
    const SlotHeader& header = scan.slots[scan.newest];
    if (header.length > out.size()) return 0;
    const auto record = out.first(header.length);
    if (!flash_.read(slot_base(scan.newest) + kRecordOffset, record)) return 0;
    return crc32(record) == header.record_crc ? record.size() : 0;
  }

 private:
  static constexpr std::size_t kNoSlot = 2;
  static constexpr std::size_t kChunkBytes = 64;

  struct Scan {
    std::array<SlotHeader, 2> slots{};
    std::size_t newest = kNoSlot;
  };

  static constexpr std::size_t slot_base(std::size_t slot) { return slot * kSlotBytes; }

  Scan scan_slots() const {
    Scan scan;
    std::array<bool, 2> valid{};
    for (std::size_t slot = 0; slot < 2; ++slot) valid[slot] = inspect(slot, scan.slots[slot]);
    if (valid[0] && valid[1]) {
      // Equal sequences cannot come from save(); slot 0 then wins, so the choice is fixed.
      scan.newest = newer(scan.slots[1].sequence, scan.slots[0].sequence) ? 1 : 0;
    } else if (valid[0] || valid[1]) {
      scan.newest = valid[0] ? 0 : 1;
    }
    return scan;
  }

  // True if `slot` holds a committed prefix and a record matching its length and CRC.
  bool inspect(std::size_t slot, SlotHeader& header) const {
    SlotPrefix prefix{};
    if (!flash_.read(slot_base(slot), prefix)) return false;
    const DecodedPrefix decoded = decode_slot_prefix(prefix, kMaxRecord);
    if (!decoded.valid) return false;
    header = decoded.header;
    std::array<std::byte, kChunkBytes> chunk{};
    std::uint32_t state = kCrc32Init;
    const std::size_t length = header.length;
    for (std::size_t done = 0; done < length;) {
      const auto part = std::span(chunk).first(std::min(kChunkBytes, length - done));
      if (!flash_.read(slot_base(slot) + kRecordOffset + done, part)) return false;
      state = crc32_update(state, part);
      done += part.size();
    }
    return crc32_finish(state) == header.record_crc;
  }

  bool erase_slot(std::size_t slot) {
    for (std::size_t page = 0; page < kPagesPerSlot; ++page)
      if (!flash_.erase_page(slot * kPagesPerSlot + page)) return false;
    return true;
  }

  bool program_record(std::size_t slot, std::span<const std::byte> record) {
    for (std::size_t offset = 0; offset < record.size(); offset += kDoubleWordBytes)
      if (!flash_.program(slot_base(slot) + kRecordOffset + offset, double_word_at(record, offset)))
        return false;
    return true;
  }

  // The two header double words, then the commit marker: the last write of a save.
  bool program_prefix(std::size_t slot, const SlotHeader& header) {
    const SlotPrefix prefix = encode_slot_prefix(header);
    for (std::size_t offset = 0; offset < kRecordOffset; offset += kDoubleWordBytes)
      if (!flash_.program(slot_base(slot) + offset, double_word_at(prefix, offset))) return false;
    return true;
  }

  bool reads_back(std::size_t slot, const SlotHeader& header,
                  std::span<const std::byte> record) const {
    SlotHeader read{};
    if (!inspect(slot, read) || read.sequence != header.sequence) return false;
    std::array<std::byte, kChunkBytes> chunk{};
    for (std::size_t done = 0; done < record.size();) {
      const auto expected = record.subspan(done, std::min(kChunkBytes, record.size() - done));
      const auto part = std::span(chunk).first(expected.size());
      if (!flash_.read(slot_base(slot) + kRecordOffset + done, part)) return false;
      if (!std::equal(part.begin(), part.end(), expected.begin())) return false;
      done += part.size();
    }
    return true;
  }

  F& flash_;
};

}  // namespace nanoservo::store
