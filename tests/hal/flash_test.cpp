// G474 flash driver against the fake register file: the key sequence, page erase in bank 2
// (PER, PNB, BKER, then STRT), double-word programming (PG, low word, high word), BSY polling,
// error flags reported and cleared, FLASH_CR locked after every operation, single-bank mode
// refused; and the bank-2 pages as a store::Flash (offsets, data cache reset, ECC errors).
#include "nanoservo/hal/stm32g4/flash.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "fake_register_bus.hpp"
#include "nanoservo/hal/stm32g4/flash_pages.hpp"
#include "nanoservo/store/flash.hpp"

namespace {

using namespace nanoservo::hal;
using fake::Access;
using fake::FakeBus;
using fake::FakeRegisterFile;
namespace flash = stm32g4::flash;
using Controller = stm32g4::FlashController<FakeBus>;
using Pages = stm32g4::FlashBank2Pages<FakeBus, 0, 4>;
static_assert(nanoservo::store::Flash<Pages>);

constexpr bool is_flash_memory(std::uintptr_t address) {
  return address >= 0x0800'0000U && address < 0x0808'0000U;
}

// The flash interface: KEY1 then KEY2 unlocks CR; STRT or the second word of a double word
// makes SR busy for two reads, then raises `error_on_done` (nothing by default) and clears STRT
// (RM0440 FLASH_CR: STRT is cleared with BSY); SR and ECCR flags clear when written with 1.
struct FlashModel {
  std::uint32_t sr = 0;
  std::uint32_t error_on_done = 0;
  bool keys_unlock = true;
  int busy_reads = 0;
  int words_written = 0;
  std::uint32_t last_key = 0;

  void install(FakeRegisterFile& file) {
    file.values[flash::kCr] = flash::kCrLock;
    file.values[flash::kOptr] = flash::kOptrDbank;
    file.on_write = [this, &file](std::uintptr_t address, std::uint32_t value) {
      if (address == flash::kKeyr) {
        if (keys_unlock && last_key == flash::kKey1 && value == flash::kKey2)
          file.values[flash::kCr] &= ~flash::kCrLock;
        last_key = value;
      }
      if (address == flash::kSr) sr &= ~value;
      if (address == flash::kEccr) file.values[flash::kEccr] = 0;
      if (address == flash::kCr && (value & flash::kCrStrt) != 0U) start();
      if (is_flash_memory(address) && ++words_written % 2 == 0) start();
      file.values[flash::kSr] = sr;
    };
    file.on_read = [this, &file](std::uintptr_t address) {
      if (address == flash::kSr && busy_reads > 0 && --busy_reads == 0) {
        sr = (sr & ~flash::kSrBsy) | error_on_done;
        file.values[flash::kCr] &= ~flash::kCrStrt;
      }
      file.values[flash::kSr] = sr;
    };
  }
  void start() {
    sr |= flash::kSrBsy;
    busy_reads = 2;
  }
};

struct FlashTest : ::testing::Test {
  FlashModel model;
  void SetUp() override {
    FakeRegisterFile::reset();
    model.install(FakeRegisterFile::active());
  }
  static std::vector<Access> writes() { return FakeRegisterFile::active().writes(); }
  static Access w(std::uintptr_t address, std::uint32_t value) {
    return {Access::Kind::kWrite, address, value};
  }
  static std::uint32_t cr() { return FakeRegisterFile::active().peek(flash::kCr); }
};

constexpr std::uint32_t kAllFlags = flash::kSrErrors | flash::kSrEop;

TEST_F(FlashTest, PageEraseInBankTwoUnlocksSelectsThePageStartsWaitsAndLocks) {
  const stm32g4::FlashStatus status = Controller::erase_page(stm32g4::FlashBank::kBank2, 5);
  EXPECT_TRUE(status.ok());
  const std::uint32_t select = flash::kCrPer | (5U << 3) | flash::kCrBker;
  const std::vector<Access> expected = {
      w(flash::kKeyr, 0x4567'0123U), w(flash::kKeyr, 0xCDEF'89ABU),      w(flash::kSr, kAllFlags),
      w(flash::kCr, select),         w(flash::kCr, select | (1U << 16)), w(flash::kCr, 0U),
      w(flash::kCr, 1U << 31)};
  EXPECT_EQ(writes(), expected);
  // BSY was polled until it cleared, after STRT.
  EXPECT_EQ(model.busy_reads, 0);
  EXPECT_NE(cr() & flash::kCrLock, 0U);
}

TEST_F(FlashTest, ProgrammingWritesPgThenTheLowWordThenTheHighWordAndWaitsForBsy) {
  const auto status = Controller::program_double_word(0x0804'0010U, 0x1122'3344'5566'7788ULL);
  EXPECT_TRUE(status.ok());
  const std::vector<Access> expected = {w(flash::kKeyr, flash::kKey1),
                                        w(flash::kKeyr, flash::kKey2),
                                        w(flash::kSr, kAllFlags),
                                        w(flash::kCr, flash::kCrPg),
                                        w(0x0804'0010U, 0x5566'7788U),
                                        w(0x0804'0014U, 0x1122'3344U),
                                        w(flash::kCr, 0U),
                                        w(flash::kCr, flash::kCrLock)};
  EXPECT_EQ(writes(), expected);
  EXPECT_EQ(model.busy_reads, 0);
}

TEST_F(FlashTest, AProgrammingErrorIsReportedClearedAndTheFlashLockedAgain) {
  model.error_on_done = flash::kSrProgerr | flash::kSrEop;
  const auto status = Controller::program_double_word(0x0804'0000U, 0);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.errors, flash::kSrProgerr);
  EXPECT_EQ(model.sr, 0U);  // PROGERR and EOP written back with 1: cleared
  EXPECT_NE(cr() & flash::kCrLock, 0U);
  EXPECT_EQ(cr() & flash::kCrPg, 0U);
}

TEST_F(FlashTest, FlagsAPreviousOperationLeftAreClearedBeforeTheErase) {
  model.sr = flash::kSrPgserr | flash::kSrWrperr;
  FakeRegisterFile::active().values[flash::kSr] = model.sr;
  const auto status = Controller::erase_page(stm32g4::FlashBank::kBank2, 0);
  EXPECT_TRUE(status.ok());
  EXPECT_EQ(status.errors, 0U);
}

TEST_F(FlashTest, AFailedUnlockIsReportedAndNothingIsErasedOrProgrammed) {
  model.keys_unlock = false;
  EXPECT_TRUE(Controller::erase_page(stm32g4::FlashBank::kBank2, 1).locked);
  EXPECT_TRUE(Controller::program_double_word(0x0804'0000U, 0).locked);
  for (const Access& access : writes()) {
    EXPECT_FALSE(is_flash_memory(access.address));
    if (access.address == flash::kCr) {
      EXPECT_EQ(access.value & (flash::kCrPer | flash::kCrPg | flash::kCrStrt), 0U);
    }
  }
}

TEST_F(FlashTest, APageNumberPastTheBankIsRefusedWithoutTouchingTheFlash) {
  EXPECT_TRUE(Controller::erase_page(stm32g4::FlashBank::kBank2, 128).no_such_page);
  EXPECT_TRUE(writes().empty());
}

TEST_F(FlashTest, SingleBankModeIsRefusedBeforeTheKeys) {
  FakeRegisterFile::active().values[flash::kOptr] = 0;
  EXPECT_TRUE(Controller::erase_page(stm32g4::FlashBank::kBank2, 1).single_bank);
  for (const Access& access : writes()) EXPECT_NE(access.address, flash::kKeyr);
}

TEST_F(FlashTest, StorePagesMapToBankTwoPagesAndAddresses) {
  Pages pages;
  EXPECT_TRUE(pages.erase_page(3));
  EXPECT_EQ(writes()[3].value, flash::kCrPer | (3U << 3) | flash::kCrBker);
  FakeRegisterFile::active().log.clear();
  EXPECT_TRUE(pages.program(0x808, 0xAAAA'BBBB'CCCC'DDDDULL));
  EXPECT_EQ(writes()[4], w(0x0804'0808U, 0xCCCC'DDDDU));
  EXPECT_EQ(writes()[5], w(0x0804'080CU, 0xAAAA'BBBBU));
  FakeRegisterFile::active().log.clear();
  EXPECT_FALSE(pages.erase_page(4));       // past the four pages
  EXPECT_FALSE(pages.program(0x804, 0));   // not a double word
  EXPECT_FALSE(pages.program(0x2000, 0));  // past the end
  EXPECT_TRUE(writes().empty());
}

TEST_F(FlashTest, StoreReadsResetTheDataCacheOnceAfterWritesAndReportEccErrors) {
  auto& file = FakeRegisterFile::active();
  const std::uint32_t acr =
      4U | flash::kAcrPrefetchEnable | flash::kAcrICacheEnable | flash::kAcrDCacheEnable;
  file.values[flash::kAcr] = acr;
  file.values[0x0804'0100U] = 0x4433'2211U;
  file.values[0x0804'0104U] = 0x8877'6655U;
  Pages pages;
  ASSERT_TRUE(pages.program(0x200, 0));
  file.log.clear();
  std::array<std::byte, 6> out{};
  ASSERT_TRUE(pages.read(0x101, out));
  const std::array<std::byte, 6> expected = {std::byte{0x22}, std::byte{0x33}, std::byte{0x44},
                                             std::byte{0x55}, std::byte{0x66}, std::byte{0x77}};
  EXPECT_EQ(out, expected);
  const std::uint32_t off = acr & ~flash::kAcrDCacheEnable;
  const std::vector<Access> cache_reset = {w(flash::kAcr, off),
                                           w(flash::kAcr, off | flash::kAcrDCacheReset),
                                           w(flash::kAcr, off), w(flash::kAcr, acr)};
  const auto all = writes();
  ASSERT_GE(all.size(), 4U);
  EXPECT_EQ(std::vector<Access>(all.begin(), all.begin() + 4), cache_reset);
  file.log.clear();
  ASSERT_TRUE(pages.read(0x100, out));
  for (const Access& access : writes()) EXPECT_NE(access.address, flash::kAcr);
  file.forced_ones[flash::kEccr] = flash::kEccrEccd;
  EXPECT_FALSE(pages.read(0x100, out));
  EXPECT_FALSE(pages.read(0x1FFE, out));  // past the end
}

TEST_F(FlashTest, AnEccErrorInBankTwoIsAbsorbedAndFailsTheStoreRead) {
  auto& file = FakeRegisterFile::active();
  Pages pages;
  std::array<std::byte, 16> out{};
  ASSERT_TRUE(pages.read(0, out));
  // The NMI: taken while the read loads the double word at 0x08040008, whose ECC fails.
  file.on_read = [&file](std::uintptr_t address) {
    if (address != 0x0804'0008U) return;
    file.values[flash::kEccr] = flash::kEccrEccd | flash::kEccrBkEcc | 0x8U;
    EXPECT_TRUE(Pages::absorb_ecc_error());
    const Access clear = file.log.back();  // ECCD written with 1, the rc_w1 clear
    EXPECT_EQ(clear.address, flash::kEccr);
    EXPECT_EQ(clear.value & flash::kEccrEccd, flash::kEccrEccd);
  };
  EXPECT_FALSE(pages.read(0, out));
  file.on_read = nullptr;
  EXPECT_TRUE(pages.read(0, out));  // the next read starts clean
  // Not the store's: bank 1, or system flash, is left for the fault latch.
  file.values[flash::kEccr] = flash::kEccrEccd;
  EXPECT_FALSE(Pages::absorb_ecc_error());
  file.values[flash::kEccr] = flash::kEccrEccd | flash::kEccrBkEcc | flash::kEccrSysfEcc;
  EXPECT_FALSE(Pages::absorb_ecc_error());
  file.values[flash::kEccr] = flash::kEccrBkEcc;
  EXPECT_FALSE(Pages::absorb_ecc_error());
}

}  // namespace
