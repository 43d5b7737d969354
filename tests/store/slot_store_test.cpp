// SlotStore without power cuts: blank flash, round trips across reboots, slot alternation,
// corrupt and invalid slots, bad input, flash errors, the sequence wrap, and the G474 geometry.
#include "nanoservo/store/slot_store.hpp"

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "nanoservo/store/null_store.hpp"
#include "nanoservo/store/record_store.hpp"
#include "store_test_support.hpp"

namespace {

using namespace nanoservo::store;
using namespace nanoservo::store::test;
using Store = SlotStore<SmallFlash, kSmallRecordBytes>;
using Record = std::vector<std::byte>;
static_assert(RecordStore<Store>);
static_assert(Store::kPagesPerSlot == 3 && Store::kSlotBytes == 768);

Record load(SmallFlash& flash) {
  Record out(Store::kMaxRecordBytes);
  out.resize(Store(flash).load_latest(out));
  return out;
}

std::uint32_t sequence_in(SmallFlash& flash, std::size_t slot) {
  return static_cast<std::uint32_t>(flash.double_word(slot * Store::kSlotBytes) >> 32U);
}

TEST(SlotStore, BlankFlashHoldsNoRecord) {
  SmallFlash flash;
  Record out(Store::kMaxRecordBytes);
  EXPECT_EQ(Store(flash).load_latest(out), 0U);
}

TEST(SlotStore, ARecordSurvivesARebootBitExact) {
  SmallFlash flash;
  const Record record = make_record(Store::kMaxRecordBytes, 1);
  ASSERT_TRUE(Store(flash).save(record));
  EXPECT_EQ(load(flash), record);  // a new store object: the reboot
}

TEST(SlotStore, SavesAlternateSlotsAndTheNewestSequenceWins) {
  SmallFlash flash;
  Store store(flash);
  const Record a = make_record(10, 2), b = make_record(20, 3), c = make_record(30, 4);
  ASSERT_TRUE(store.save(a));
  ASSERT_TRUE(store.save(b));
  EXPECT_EQ(sequence_in(flash, 0), 1U);
  EXPECT_EQ(sequence_in(flash, 1), 2U);
  ASSERT_TRUE(store.save(c));  // over a, the older one; b stays untouched
  EXPECT_EQ(sequence_in(flash, 0), 3U);
  EXPECT_EQ(sequence_in(flash, 1), 2U);
  EXPECT_EQ(load(flash), c);
  EXPECT_EQ(flash.refused_programs, 0U);
}

TEST(SlotStore, ACorruptNewestSlotFallsBackToTheOlderRecord) {
  const Record older = make_record(100, 5), newest = make_record(100, 6);
  // A flipped bit in the record, in the header's length, and in the commit marker.
  for (const std::size_t byte : {Store::kSlotBytes + kRecordOffset + 50, Store::kSlotBytes + 8,
                                 Store::kSlotBytes + kCommitOffset}) {
    SmallFlash flash;
    ASSERT_TRUE(Store(flash).save(older));
    ASSERT_TRUE(Store(flash).save(newest));
    flash.raw()[byte] ^= std::byte{0x04};
    EXPECT_EQ(load(flash), older) << "corrupt byte " << byte;
    // The next save goes into the corrupt slot, never over the older record.
    const Record next = make_record(77, 7);
    EXPECT_TRUE(Store(flash).save(next));
    EXPECT_EQ(load(flash), next);
    EXPECT_EQ(sequence_in(flash, 1), 2U);
  }
}

TEST(SlotStore, BothSlotsInvalidLoadNothingAndTheNextSaveWorks) {
  SmallFlash flash;
  ASSERT_TRUE(Store(flash).save(make_record(50, 8)));
  ASSERT_TRUE(Store(flash).save(make_record(60, 9)));
  flash.raw()[kRecordOffset] ^= std::byte{0x80};
  flash.raw()[Store::kSlotBytes + 4] ^= std::byte{0x01};  // slot 1's sequence: header CRC fails
  EXPECT_EQ(load(flash), Record{});
  const Record next = make_record(5, 10);
  EXPECT_TRUE(Store(flash).save(next));
  EXPECT_EQ(load(flash), next);
}

TEST(SlotStore, EmptyAndOversizedRecordsAreRefusedAndTheKeptOneStays) {
  SmallFlash flash;
  const Record kept = make_record(9, 11);
  ASSERT_TRUE(Store(flash).save(kept));
  EXPECT_FALSE(Store(flash).save(Record{}));
  EXPECT_FALSE(Store(flash).save(make_record(Store::kMaxRecordBytes + 1, 12)));
  EXPECT_EQ(load(flash), kept);
}

TEST(SlotStore, AnOutputTooSmallForTheRecordLoadsNothing) {
  SmallFlash flash;
  ASSERT_TRUE(Store(flash).save(make_record(64, 13)));
  Record out(63);
  EXPECT_EQ(Store(flash).load_latest(out), 0U);
}

TEST(SlotStore, AFlashThatRefusesToProgramFailsTheSaveAndKeepsTheRecord) {
  SmallFlash flash;
  const Record kept = make_record(40, 14);
  ASSERT_TRUE(Store(flash).save(kept));
  flash.write_protected = true;
  EXPECT_FALSE(Store(flash).save(make_record(40, 15)));
  EXPECT_EQ(load(flash), kept);
}

TEST(SlotStore, TheSequenceWrapsFromAllOnesToZero) {
  SmallFlash flash;
  const Record newest = make_record(30, 16);
  write_slot(flash, 0, 0xFFFF'FFFFU, newest);
  write_slot(flash, Store::kSlotBytes, 0xFFFF'FFFEU, make_record(30, 17));
  EXPECT_EQ(load(flash), newest);
  const Record next = make_record(31, 18);
  ASSERT_TRUE(Store(flash).save(next));
  EXPECT_EQ(sequence_in(flash, 1), 0U);
  EXPECT_EQ(load(flash), next);  // 0 is newer than 0xFFFFFFFF
}

TEST(SlotStore, TheG474GeometryKeepsTheLargestRecordInTwoPageSlots) {
  using G474Flash = FakeNorFlash<4, 2048>;
  using G474Store = SlotStore<G474Flash, 2 * 2048 - kRecordOffset>;
  static_assert(G474Store::kMaxRecordBytes == 4072 && G474Store::kPagesPerSlot == 2);
  G474Flash flash;
  for (std::uint32_t generation = 0; generation < 3; ++generation) {
    const Record record = make_record(G474Store::kMaxRecordBytes, 20 + generation);
    ASSERT_TRUE(G474Store(flash).save(record));
    Record out(G474Store::kMaxRecordBytes);
    ASSERT_EQ(G474Store(flash).load_latest(out), record.size());
    EXPECT_EQ(out, record);
  }
  EXPECT_EQ(flash.refused_programs, 0U);
}

TEST(NullStore, SavesSucceedAndNothingIsKept) {
  using Null = NullStore<2022>;
  static_assert(RecordStore<Null> && Null::kMaxRecordBytes == 2022);
  Null store;
  EXPECT_TRUE(store.save(make_record(10, 30)));
  Record out(2022);
  EXPECT_EQ(store.load_latest(out), 0U);
}

}  // namespace
