#pragma once
// A NOR flash for the store tests, with the STM32G474's rules (RM0440, "Flash program and erase
// operations"): erase sets a page to 0xFF, programming can only clear bits, and a double word is
// programmed at most once per erase (the G474 refuses a second program of a double word that is not
// erased, PROGERR). It can cut the power at the k-th write step (each page erase and each
// double-word program is one step): that step is left half done and every later step fails, until
// restore_power() (a reboot). A half-done erase leaves the page indeterminate (either each byte
// partially erased, old bits | random bits, or random bytes); a half-done program clears a random
// subset of the bits the double word was to clear.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <span>
#include <vector>

namespace nanoservo::store::test {

template <std::size_t kPages, std::size_t kPage>
class FakeNorFlash {
 public:
  static constexpr std::size_t kPageBytes = kPage;
  static constexpr std::size_t kPageCount = kPages;
  static constexpr std::size_t kBytes = kPages * kPage;
  static constexpr std::size_t kNoCut = std::numeric_limits<std::size_t>::max();

  FakeNorFlash() : bytes_(kBytes, std::byte{0xFF}), programmed_(kBytes / 8, false) {}

  bool erase_page(std::size_t page) {
    if (!begin_step() || page >= kPages) return false;
    const auto first = bytes_.begin() + static_cast<std::ptrdiff_t>(page * kPage);
    if (cut_now()) {
      const bool random_bytes = (random() & 1U) != 0U;
      for (auto it = first; it != first + kPage; ++it)
        *it = random_bytes ? random_byte() : (*it | random_byte());
      for (std::size_t dw = page * kPage / 8; dw < (page + 1) * kPage / 8; ++dw)
        programmed_[dw] = double_word(dw * 8) != ~std::uint64_t{0};
      return false;
    }
    std::fill(first, first + kPage, std::byte{0xFF});
    std::fill(programmed_.begin() + static_cast<std::ptrdiff_t>(page * kPage / 8),
              programmed_.begin() + static_cast<std::ptrdiff_t>((page + 1) * kPage / 8), false);
    return true;
  }

  bool program(std::size_t offset, std::uint64_t value) {
    if (!begin_step() || offset % 8 != 0 || offset >= kBytes || write_protected) return false;
    if (programmed_[offset / 8] || double_word(offset) != ~std::uint64_t{0}) {
      ++refused_programs;  // PROGERR: the double word is not erased
      return false;
    }
    programmed_[offset / 8] = true;
    if (cut_now()) {
      store_double_word(offset, value | random());  // some of the zero bits of `value`
      return false;
    }
    store_double_word(offset, value);
    return true;
  }

  bool read(std::size_t offset, std::span<std::byte> out) const {
    if (offset > kBytes || out.size() > kBytes - offset) return false;
    std::copy_n(bytes_.begin() + static_cast<std::ptrdiff_t>(offset), out.size(), out.begin());
    return true;
  }

  // Power fails during write step `step` (0 = the next one); kNoCut never.
  void cut_power_at(std::size_t step, std::uint32_t seed) {
    cut_at_ = steps_ + step;
    rng_.seed(seed);
  }
  void restore_power() {
    powered_ = true;
    cut_at_ = kNoCut;
  }
  std::size_t steps() const { return steps_; }

  std::span<std::byte> raw() { return bytes_; }
  std::uint64_t double_word(std::size_t offset) const {
    std::uint64_t word = 0;
    for (std::size_t i = 0; i < 8; ++i)
      word |= static_cast<std::uint64_t>(bytes_[offset + i]) << (8U * i);
    return word;
  }

  std::size_t refused_programs = 0;
  bool write_protected = false;  // every program fails, as on a WRP page (WRPERR)

 private:
  bool begin_step() {
    if (!powered_) return false;
    ++steps_;
    return true;
  }
  bool cut_now() {
    if (steps_ - 1 != cut_at_) return false;
    powered_ = false;
    return true;
  }
  std::uint64_t random() { return (std::uint64_t{rng_()} << 32U) | rng_(); }
  std::byte random_byte() { return static_cast<std::byte>(rng_() & 0xFFU); }
  void store_double_word(std::size_t offset, std::uint64_t value) {
    for (std::size_t i = 0; i < 8; ++i)
      bytes_[offset + i] &= static_cast<std::byte>((value >> (8U * i)) & 0xFFU);
  }

  std::vector<std::byte> bytes_;
  std::vector<bool> programmed_;
  std::size_t steps_ = 0;
  std::size_t cut_at_ = kNoCut;
  bool powered_ = true;
  std::mt19937 rng_{1};
};

}  // namespace nanoservo::store::test
