#pragma once
// LockIn: the per-tick half of the stepped-sine measurement (firmware/identify/README.md). Each
// tick it correlates the drive u (DAC code) with cos and sin of the excitation's own phase, and
// the measured y (encoder counts) with cos and sin of the phase, twice and three times the
// phase (the 2f and 3f distortion bins): a single-bin DFT, U = (2/N)·Σ u[n]·e^{-jφ[n]}, split
// into sub-blocks of B samples that the main loop harvests one by one (their scatter is the
// noise estimate).
//
// Exact accumulation: the inputs are integers (codes < 2^20, position counts within the travel,
// |y| < 2^20 on the shipped limits) and the references are the integer unit sine
// (unit_waveforms.hpp) rounded to nearest Q23, so each product is an integer below 2^43 and a
// block of at most kMaxBlockSamples = 2^16 samples sums below 2^59: int64 sums carry no
// rounding at all (one SMLAL a bin on Cortex-M3 and M4). The only approximation is the
// reference itself: the unit sine is within 2.95e-7 of sin and the Q23 rounding adds 2^-24, so
// every bin is within 3.6e-7·Σ|x[n]| of the exact correlation with the true sine; for a
// sinusoid of amplitude X over N samples (Σ|x| ≤ N·X) that is at most 7.2e-7 of the bin
// (LockIn.BinsOfAKnownSinusoidWithinTheReferenceBound). A DC offset D adds N·D to Σ|x|
// without adding to the bin, so the caller passes u and y relative to the bias code and the
// position at the point's start (excitation.hpp). float32 accumulation of the same products
// would be bounded only by N·2^-24·Σ|x|: 1.2e-3 of the bin at N = 2·10^4, more with an offset.
//
// Harmonics: the 2f and 3f references are the sine of 2φ and 3φ, the 32-bit phase multiplied
// modulo 2^32, so they are exact multiples of the excitation's phase with no drift.
//
// Constant time: accumulate() runs the same instructions every tick (the block boundary and
// the restart of a bank are masks, no data branch).
//
// Handoff (ISR → main loop, lock-free, single producer): block j goes into bank j mod 2; when
// its last sample is in, blocks_completed() becomes j + 1. The main loop copies bank j mod 2
// (copy_block); the ISR writes that bank again only from block j + 2 on, i.e. after
// blocks_completed() reached j + 2, so a copy followed by blocks_completed() ≤ j + 1 is
// intact (copy_block checks exactly that). A block lasts at least kMinBlockSamples, so the
// main loop has that long to harvest it.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "nanoservo/reference/unit_waveforms.hpp"

namespace nanoservo::identify {

// The bins of one block: Σ u·cos φ, Σ u·sin φ, then Σ y·cos hφ, Σ y·sin hφ for h = 1, 2, 3.
enum Bin : std::size_t {
  kUCos = 0,
  kUSin,
  kY1Cos,
  kY1Sin,
  kY2Cos,
  kY2Sin,
  kY3Cos,
  kY3Sin,
  kBinCount
};

// The references are Q23: the products of a Q23 reference with a sample carry 2^23 as scale.
inline constexpr unsigned kReferenceBits = 23;
inline constexpr std::uint32_t kMaxBlockSamples = 1U << 16;
inline constexpr std::uint32_t kMinBlockSamples = 64;

using BlockSums = std::array<std::int64_t, kBinCount>;

class LockIn {
 public:
  // Between samples: the next accumulate() starts block 0 of a new measurement with blocks of
  // `block_samples` samples (kMinBlockSamples … kMaxBlockSamples, checked by the plan).
  void restart(std::uint32_t block_samples) {
    block_samples_ = block_samples;
    in_block_ = 0;
    completed_.store(0, std::memory_order_relaxed);
  }

  // Per tick while integrating: phase = the excitation's 32-bit phase of this tick, u and y
  // the tick's drive code and position counts.
  [[gnu::always_inline]] void accumulate(std::uint32_t phase, std::int32_t u, std::int32_t y) {
    constexpr std::uint32_t kQuarter = 0x40000000U;
    const std::int64_t c1 = reference_of(phase + kQuarter);
    const std::int64_t s1 = reference_of(phase);
    const std::uint32_t phase2 = phase * 2U;
    const std::uint32_t phase3 = phase * 3U;
    const std::int64_t c2 = reference_of(phase2 + kQuarter);
    const std::int64_t s2 = reference_of(phase2);
    const std::int64_t c3 = reference_of(phase3 + kQuarter);
    const std::int64_t s3 = reference_of(phase3);
    const std::uint32_t done = completed_.load(std::memory_order_relaxed);
    BlockSums& bank = banks_[done & 1U];
    // 0 on a block's first sample (the bank starts over), all ones after.
    const std::int64_t keep = -static_cast<std::int64_t>(in_block_ != 0U);
    const std::int64_t uu = u;
    const std::int64_t yy = y;
    bank[kUCos] = (bank[kUCos] & keep) + uu * c1;
    bank[kUSin] = (bank[kUSin] & keep) + uu * s1;
    bank[kY1Cos] = (bank[kY1Cos] & keep) + yy * c1;
    bank[kY1Sin] = (bank[kY1Sin] & keep) + yy * s1;
    bank[kY2Cos] = (bank[kY2Cos] & keep) + yy * c2;
    bank[kY2Sin] = (bank[kY2Sin] & keep) + yy * s2;
    bank[kY3Cos] = (bank[kY3Cos] & keep) + yy * c3;
    bank[kY3Sin] = (bank[kY3Sin] & keep) + yy * s3;
    const std::uint32_t next = in_block_ + 1U;
    const auto last = static_cast<std::uint32_t>(next == block_samples_);
    in_block_ = next & (last - 1U);  // 0 after the last sample
    completed_.store(done + last, std::memory_order_release);
  }

  // Main loop: copies block j (j < blocks_completed()); false if the ISR may have overwritten
  // it meanwhile (the main loop fell two blocks behind).
  bool copy_block(std::uint32_t j, BlockSums& out) const {
    if (completed_.load(std::memory_order_acquire) <= j) return false;
    out = banks_[j & 1U];
    return completed_.load(std::memory_order_acquire) <= j + 1U;
  }

  std::uint32_t blocks_completed() const { return completed_.load(std::memory_order_acquire); }
  std::uint32_t block_samples() const { return block_samples_; }

 private:
  // sin(2π·phase/2^32) in Q23, rounded to nearest.
  [[gnu::always_inline]] static std::int64_t reference_of(std::uint32_t phase) {
    constexpr unsigned kShift = 31U - kReferenceBits;
    const std::int64_t q31 = reference::unit_sine_q31_inline(phase);
    return (q31 + (std::int64_t{1} << (kShift - 1U))) >> kShift;
  }

  std::array<BlockSums, 2> banks_{};
  std::uint32_t block_samples_ = kMinBlockSamples;
  std::uint32_t in_block_ = 0;
  std::atomic<std::uint32_t> completed_{0};
};

}  // namespace nanoservo::identify
