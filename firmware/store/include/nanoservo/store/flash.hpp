#pragma once
// The flash a SlotStore writes: a run of equal erase pages, programmed one 64-bit double word at a
// time (the STM32G4's smallest program unit, RM0440 "Flash program and erase operations"), with
// NOR semantics: erase sets every bit of a page to 1, programming can only clear bits, and a
// double word may be programmed once per erase. Offsets are bytes from the start of the area the
// store owns, so the same store runs over the G474's bank 2 (hal/stm32g4/flash_pages.hpp) and over
// the fake flash of the power-cut tests (tests/store).
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>

namespace nanoservo::store {

inline constexpr std::size_t kDoubleWordBytes = 8;

template <class F>
concept Flash = requires(F& flash, const F& const_flash, std::size_t page, std::size_t offset,
                         std::uint64_t double_word, std::span<std::byte> out) {
  { F::kPageBytes } -> std::convertible_to<std::size_t>;
  { F::kPageCount } -> std::convertible_to<std::size_t>;
  requires F::kPageBytes % kDoubleWordBytes == 0;
  // Erases page `page` (0 .. kPageCount - 1); false if the flash reported an error.
  { flash.erase_page(page) } -> std::same_as<bool>;
  // Programs the 8 bytes at `offset` (a multiple of 8): byte i of the double word is bits
  // 8i .. 8i + 7 (little-endian, as the Cortex-M stores it). False if the flash refused.
  { flash.program(offset, double_word) } -> std::same_as<bool>;
  // Reads out.size() bytes from `offset`. False if the read reported an error (the G474's ECC
  // double-error flag), in which case `out` is not to be trusted.
  { const_flash.read(offset, out) } -> std::same_as<bool>;
};

}  // namespace nanoservo::store
