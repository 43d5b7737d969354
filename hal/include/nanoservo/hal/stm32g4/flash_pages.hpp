#pragma once
// Pages of the G474's flash bank 2 as a store::Flash (firmware/store/include/nanoservo/store/
// flash.hpp): kPages pages from bank-2 page kFirstPage, offsets counted from their first byte.
// Reads go through the register bus, so the host tests (tests/hal/flash_test.cpp) serve them
// from the fake register file; on target they are plain loads from 0x0804xxxx.
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/hal/register_bus.hpp"
#include "nanoservo/hal/stm32g4/flash.hpp"
#include "nanoservo/store/flash.hpp"

namespace nanoservo::hal::stm32g4 {

template <RegisterBus Bus, unsigned kFirstPage, std::size_t kPages>
class FlashBank2Pages {
 public:
  static constexpr std::size_t kPageBytes = kFlashPageBytes;
  static constexpr std::size_t kPageCount = kPages;
  static constexpr std::size_t kBytes = kPages * kPageBytes;
  static constexpr std::uintptr_t kBaseAddress =
      kFlashBank2Base + std::uintptr_t{kFirstPage} * kFlashPageBytes;
  static_assert(kPages > 0 && kFirstPage + kPages <= kFlashPagesPerBank,
                "FlashBank2Pages: the pages must lie in bank 2");

  bool erase_page(std::size_t page) {
    if (page >= kPages) return false;
    written_ = true;
    return report(
        Controller::erase_page(FlashBank::kBank2, kFirstPage + static_cast<unsigned>(page)));
  }

  bool program(std::size_t offset, std::uint64_t double_word) {
    if (offset % store::kDoubleWordBytes != 0 || offset >= kBytes) return false;
    written_ = true;
    return report(Controller::program_double_word(kBaseAddress + offset, double_word));
  }

  // False if the range leaves the pages or a read failed its ECC: either the ECCD flag is still
  // set, or the NMI handler absorbed one meanwhile (absorb_ecc_error).
  bool read(std::size_t offset, std::span<std::byte> out) const {
    if (offset > kBytes || out.size() > kBytes - offset) return false;
    if (written_) {
      Controller::reset_data_cache();
      written_ = false;
    }
    const std::uint32_t absorbed = Controller::absorbed_ecc_errors;
    Controller::clear_ecc_flags();
    std::uintptr_t word_address = 0;  // never a word of bank 2
    std::uint32_t word = 0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const std::uintptr_t address = kBaseAddress + offset + i;
      if ((address & ~std::uintptr_t{3}) != word_address) {
        word_address = address & ~std::uintptr_t{3};
        word = Bus::read(word_address);
      }
      out[i] = static_cast<std::byte>((word >> (8U * (address & 3U))) & 0xFFU);
    }
    return !Controller::ecc_double_error() && Controller::absorbed_ecc_errors == absorbed;
  }

  // The board's NMI handler calls this first: true if the NMI was an ECC double error in bank 2,
  // now cleared, so the handler may return (FlashController::absorb_bank2_ecc_error).
  static bool absorb_ecc_error() { return Controller::absorb_bank2_ecc_error(); }

  // What the last erase or program reported (errors, locked, single-bank mode).
  FlashStatus last_status() const { return last_status_; }

 private:
  using Controller = FlashController<Bus>;

  bool report(FlashStatus status) {
    last_status_ = status;
    return status.ok();
  }

  mutable bool written_ = true;  // a reset before the first read drops lines cached before boot
  FlashStatus last_status_{};
};

}  // namespace nanoservo::hal::stm32g4
