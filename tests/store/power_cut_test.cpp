// Power cuts during save(): for several generations of records, the power fails once at every
// write step of the save (each page erase and each double-word program), the board reboots (a new
// store over the same flash), and the boot must find the previous record bit-exact, or the new one
// once the cut hit the last step (the commit marker) and left it whole; then the save is repeated
// and must succeed. The flash's own rules (fake_nor_flash.hpp) also show that no double word is
// ever programmed twice without an erase.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "nanoservo/store/slot_store.hpp"
#include "store_test_support.hpp"

namespace {

using namespace nanoservo::store;
using namespace nanoservo::store::test;
using Store = SlotStore<SmallFlash, kSmallRecordBytes>;
using Record = std::vector<std::byte>;

Record load(SmallFlash& flash) {
  Record out(Store::kMaxRecordBytes);
  out.resize(Store(flash).load_latest(out));
  return out;
}

// Cuts the power at every write step of saving `next` over `before`; `previous` is what `before`
// holds (empty: nothing). Returns the number of write steps of an uncut save.
std::size_t cut_every_step(const SmallFlash& before, const Record& previous, const Record& next) {
  SmallFlash probe = before;
  const std::size_t start = probe.steps();
  EXPECT_TRUE(Store(probe).save(next));
  const std::size_t steps = probe.steps() - start;
  for (std::size_t k = 0; k < steps; ++k) {
    SCOPED_TRACE(testing::Message() << "power cut at write step " << k << " of " << steps);
    SmallFlash flash = before;
    flash.cut_power_at(k, static_cast<std::uint32_t>(k + 1));
    EXPECT_FALSE(Store(flash).save(next));
    flash.restore_power();  // reboot
    const Record booted = load(flash);
    const bool last_step = k + 1 == steps;
    EXPECT_TRUE(booted == previous || (last_step && booted == next))
        << "booted a record of " << booted.size() << " bytes";
    EXPECT_TRUE(Store(flash).save(next)) << "the save after the cut failed";
    EXPECT_EQ(load(flash), next);
    EXPECT_EQ(flash.refused_programs, 0U);
  }
  return steps;
}

TEST(PowerCut, EveryInterruptedStepOfEveryGenerationBootsTheOldOrTheNewRecord) {
  const std::vector<Record> generations = {make_record(700, 1), make_record(1, 2),
                                           make_record(37, 3),  make_record(256, 4),
                                           make_record(699, 5), make_record(8, 6)};
  SmallFlash flash;
  ASSERT_TRUE(Store(flash).save(generations[0]));
  for (std::size_t g = 1; g < generations.size(); ++g) {
    SCOPED_TRACE(testing::Message() << "generation " << g);
    const std::size_t steps = cut_every_step(flash, generations[g - 1], generations[g]);
    // Three page erases, the record's double words, the two header words and the commit marker.
    EXPECT_EQ(steps, 3 + (generations[g].size() + 7) / 8 + 3);
    ASSERT_TRUE(Store(flash).save(generations[g]));
    ASSERT_EQ(load(flash), generations[g]);
  }
  EXPECT_EQ(flash.refused_programs, 0U);
}

TEST(PowerCut, AnInterruptedFirstSaveOnBlankFlashBootsNothingOrTheNewRecord) {
  const SmallFlash blank;
  EXPECT_EQ(cut_every_step(blank, Record{}, make_record(300, 7)), 3U + 38U + 3U);
}

TEST(PowerCut, CutsDuringSavesIntoEitherSlotAndAcrossTheSequenceWrap) {
  // The newest record in slot 1 at sequence 0xFFFFFFFF: the next save writes slot 0 with
  // sequence 0, the one after writes slot 1 with sequence 1.
  SmallFlash flash;
  const Record old = make_record(123, 8);
  write_slot(flash, 0, 0xFFFF'FFFEU, make_record(40, 9));
  write_slot(flash, Store::kSlotBytes, 0xFFFF'FFFFU, old);
  ASSERT_EQ(load(flash), old);
  const Record wrapped = make_record(500, 10);
  cut_every_step(flash, old, wrapped);
  ASSERT_TRUE(Store(flash).save(wrapped));
  const Record after = make_record(64, 11);
  cut_every_step(flash, wrapped, after);
}

}  // namespace
