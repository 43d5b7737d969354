#pragma once
// STM32G474 flash erase and programming (RM0440, "Flash main memory erase sequences" and "Flash
// main memory programming sequences"), in dual-bank mode only: OPTR.DBANK = 1, the
// factory setting of the 512 KB parts, gives two banks of 128 pages of 2 KB, bank 2 at
// 0x08040000. A page erase or a program stalls every read of its own bank until it ends
// (milliseconds for a page erase), while the other bank reads on (read-while-write). The control
// ISR runs from bank 1, so only bank 2 is ever written (hal/boards/nucleo_g474/memory.ld keeps all
// code and constants in bank 1).
//
// Every operation unlocks FLASH_CR with the two keys, waits for BSY to clear, clears the error
// flags a previous operation left, runs, waits for BSY again, reports and clears the error flags
// it raised, and locks FLASH_CR again, so the flash is never left writable between operations.
#include <cstddef>
#include <cstdint>

#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/registers.hpp"

namespace nanoservo::hal::stm32g4 {

inline constexpr std::uintptr_t kFlashMemoryBase = 0x0800'0000U;
inline constexpr std::size_t kFlashPageBytes =
    2048;  // dual-bank mode (RM0440 "Flash memory organization")
inline constexpr unsigned kFlashPagesPerBank = 128;
inline constexpr std::uintptr_t kFlashBank2Base =
    kFlashMemoryBase + std::uintptr_t{kFlashPagesPerBank} * kFlashPageBytes;
static_assert(kFlashBank2Base == 0x0804'0000U);

enum class FlashBank : std::uint8_t { kBank1, kBank2 };

struct FlashStatus {
  std::uint32_t errors = 0;   // the FLASH_SR error flags the operation raised (flash::kSr*)
  bool locked = false;        // the key sequence left FLASH_CR locked (a wrong key since reset)
  bool single_bank = false;   // OPTR.DBANK = 0: 4 KB pages, this page numbering does not apply
  bool no_such_page = false;  // a page number past the bank's 128
  constexpr bool ok() const { return errors == 0 && !locked && !single_bank && !no_such_page; }
};

template <RegisterBus Bus>
class FlashController {
 public:
  static bool dual_bank() { return (Bus::read(flash::kOptr) & flash::kOptrDbank) != 0U; }

  // Erases page `page` (0..127) of `bank`: PER with PNB and BKER, then STRT.
  static FlashStatus erase_page(FlashBank bank, unsigned page) {
    if (page >= kFlashPagesPerBank) return {.no_such_page = true};
    FlashStatus status = begin();
    if (!status.ok()) return end(status);
    const std::uint32_t select =
        (page << flash::kCrPnbShift) | (bank == FlashBank::kBank2 ? flash::kCrBker : 0U);
    modify<Bus>(flash::kCr, flash::kCrPg | flash::kCrPnbMask | flash::kCrBker,
                flash::kCrPer | select);
    modify<Bus>(flash::kCr, 0U, flash::kCrStrt);
    status.errors = wait_and_clear_flags();
    // STRT clears with BSY; it is cleared here too, so no read-back can start a second erase.
    modify<Bus>(flash::kCr, flash::kCrPer | flash::kCrPnbMask | flash::kCrBker | flash::kCrStrt,
                0U);
    return end(status);
  }

  // Programs the double word at `address` (8-byte aligned, erased since its page's last erase):
  // PG, the low word at `address`, the high word at `address + 4`, then BSY. The flash refuses a
  // double word that is not erased (PROGERR) or not aligned (PGAERR) and reports it here.
  static FlashStatus program_double_word(std::uintptr_t address, std::uint64_t value) {
    FlashStatus status = begin();
    if (!status.ok()) return end(status);
    modify<Bus>(flash::kCr, flash::kCrPer, flash::kCrPg);
    Bus::write(address, static_cast<std::uint32_t>(value));
    Bus::write(address + 4U, static_cast<std::uint32_t>(value >> 32U));
    status.errors = wait_and_clear_flags();
    modify<Bus>(flash::kCr, flash::kCrPg, 0U);
    return end(status);
  }

  // The data cache may still hold a line read before an erase or program: reads of written pages
  // must follow a reset (RM0440 FLASH_ACR: DCRST is writable only while DCEN = 0).
  static void reset_data_cache() {
    const std::uint32_t acr = Bus::read(flash::kAcr);
    const std::uint32_t disabled = acr & ~(flash::kAcrDCacheEnable | flash::kAcrDCacheReset);
    Bus::write(flash::kAcr, disabled);
    Bus::write(flash::kAcr, disabled | flash::kAcrDCacheReset);
    Bus::write(flash::kAcr, disabled);
    Bus::write(flash::kAcr, acr & ~flash::kAcrDCacheReset);
  }

  // For the NMI handler. Reading a double word whose programming was cut short can fail its ECC
  // with two bit errors, which sets ECCD and raises the NMI. Only the store lives in bank 2
  // (memory.ld), so an ECCD there is a store read: it is cleared and counted (the read then
  // reports failure, FlashBank2Pages::read) and the handler returns. Any other NMI: false.
  static bool absorb_bank2_ecc_error() {
    const std::uint32_t eccr = Bus::read(flash::kEccr);
    const std::uint32_t where = flash::kEccrEccd | flash::kEccrBkEcc | flash::kEccrSysfEcc;
    if ((eccr & where) != (flash::kEccrEccd | flash::kEccrBkEcc)) return false;
    Bus::write(flash::kEccr, eccr & ~flash::kEccrEccc);  // ECCD written with 1: cleared
    absorbed_ecc_errors = absorbed_ecc_errors + 1U;
    return true;
  }
  static inline volatile std::uint32_t absorbed_ecc_errors = 0;

  // Clears the ECC flags, so that a later ecc_double_error() names a read after this call.
  static void clear_ecc_flags() {
    modify<Bus>(flash::kEccr, 0U, flash::kEccrEccd | flash::kEccrEccc);
  }
  static bool ecc_double_error() { return (Bus::read(flash::kEccr) & flash::kEccrEccd) != 0U; }

 private:
  static bool unlock() {
    if ((Bus::read(flash::kCr) & flash::kCrLock) == 0U) return true;
    Bus::write(flash::kKeyr, flash::kKey1);
    Bus::write(flash::kKeyr, flash::kKey2);
    return (Bus::read(flash::kCr) & flash::kCrLock) == 0U;
  }

  static FlashStatus begin() {
    FlashStatus status;
    status.single_bank = !dual_bank();
    if (status.single_bank) return status;
    status.locked = !unlock();
    if (status.locked) return status;
    wait_until_clear<Bus>(flash::kSr, flash::kSrBsy);
    Bus::write(flash::kSr, flash::kSrErrors | flash::kSrEop);  // a previous operation's flags
    return status;
  }

  static std::uint32_t wait_and_clear_flags() {
    wait_until_clear<Bus>(flash::kSr, flash::kSrBsy);
    const std::uint32_t raised = Bus::read(flash::kSr) & (flash::kSrErrors | flash::kSrEop);
    if (raised != 0U) Bus::write(flash::kSr, raised);
    return raised & flash::kSrErrors;
  }

  static FlashStatus end(FlashStatus status) {
    modify<Bus>(flash::kCr, 0U, flash::kCrLock);
    return status;
  }
};

}  // namespace nanoservo::hal::stm32g4
