// The lock-in of the identify mode (firmware/identify/lock_in.hpp, point_result.hpp): bins of
// known integer sinusoids against the exact double-precision correlation, within the bound the
// header derives (3.6e-7·(2/N)·Σ|x| per component); no leakage from other whole-period
// frequencies; the distortion ratio of known 2f and 3f content; the block handoff.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <vector>

#include "nanoservo/identify/lock_in.hpp"
#include "nanoservo/identify/point_result.hpp"
#include "nanoservo/reference/phase_accumulator.hpp"

namespace nanoservo {
namespace {

using identify::BlockSums;
using identify::LockIn;

constexpr double kReferenceError = 2.95e-7 + 0x1p-24;  // unit sine + Q23 rounding

struct Signal {
  std::vector<std::int32_t> u;
  std::vector<std::int32_t> y;
};

// One block of B samples, m periods, the phases the excitation gives them.
BlockSums run_block(const Signal& s, std::uint32_t m, std::uint32_t b) {
  LockIn lock_in;
  lock_in.restart(b);
  reference::PhaseAccumulator phase;
  phase.set(0, reference::PhaseAccumulator::increment_for(static_cast<double>(m) / b));
  for (std::uint32_t n = 0; n < b; ++n) {
    lock_in.accumulate(phase.phase32(), s.u[n], s.y[n]);
    phase.step();
  }
  EXPECT_EQ(lock_in.blocks_completed(), 1U);
  BlockSums out{};
  EXPECT_TRUE(lock_in.copy_block(0, out));
  return out;
}

// (2/N)·Σ x·e^{-j·h·2πmn/B} in double, and the bound (2/N)·kReferenceError·Σ|x|.
std::complex<double> exact_bin(const std::vector<std::int32_t>& x, double h, std::uint32_t m,
                               std::uint32_t b, double* bound) {
  std::complex<double> sum{};
  double magnitude = 0.0;
  for (std::uint32_t n = 0; n < b; ++n) {
    const double phi = 2.0 * std::numbers::pi * h * m * n / b;
    sum += static_cast<double>(x[n]) * std::complex<double>(std::cos(phi), -std::sin(phi));
    magnitude += std::abs(static_cast<double>(x[n]));
  }
  *bound = 2.0 / b * kReferenceError * magnitude;
  return sum * (2.0 / b);
}

std::complex<double> firmware_bin(const BlockSums& s, std::size_t cos_bin, std::uint32_t b) {
  const double scale = 2.0 / (b * static_cast<double>(1U << identify::kReferenceBits));
  return {static_cast<double>(s[cos_bin]) * scale, -static_cast<double>(s[cos_bin + 1]) * scale};
}

std::vector<std::int32_t> sinusoid(double offset, double a1, double p1, double a2, double p2,
                                   double a3, double p3, std::uint32_t m, std::uint32_t b) {
  std::vector<std::int32_t> x(b);
  for (std::uint32_t n = 0; n < b; ++n) {
    const double phi = 2.0 * std::numbers::pi * m * n / b;
    x[n] = static_cast<std::int32_t>(std::lround(offset + a1 * std::cos(phi + p1) +
                                                 a2 * std::cos(2 * phi + p2) +
                                                 a3 * std::cos(3 * phi + p3)));
  }
  return x;
}

TEST(LockIn, BinsOfAKnownSinusoidWithinTheReferenceBound) {
  // 3 periods in 997 samples (a prime: every phase of the table visited), a 0.5 V drive in
  // codes of a 20-bit DAC over 10 V, a response of 20 000 counts with harmonics.
  constexpr std::uint32_t kM = 3;
  constexpr std::uint32_t kB = 997;
  Signal s{sinusoid(300.0, 52428.0, 0.3, 0.0, 0.0, 0.0, 0.0, kM, kB),
           sinusoid(-1500.0, 20000.0, -1.1, 700.0, 0.4, 300.0, 2.0, kM, kB)};
  const BlockSums sums = run_block(s, kM, kB);
  const struct {
    const std::vector<std::int32_t>* x;
    std::size_t bin;
    double h;
  } cases[] = {{&s.u, identify::kUCos, 1},
               {&s.y, identify::kY1Cos, 1},
               {&s.y, identify::kY2Cos, 2},
               {&s.y, identify::kY3Cos, 3}};
  for (const auto& c : cases) {
    double bound = 0.0;
    const std::complex<double> exact = exact_bin(*c.x, c.h, kM, kB, &bound);
    const std::complex<double> got = firmware_bin(sums, c.bin, kB);
    EXPECT_LE(std::abs(got.real() - exact.real()), bound) << "bin " << c.bin;
    EXPECT_LE(std::abs(got.imag() - exact.imag()), bound) << "bin " << c.bin;
  }
  // And the bins are the sinusoids' amplitudes and phases: U ≈ 52428·e^{0.3j}.
  const std::complex<double> u = firmware_bin(sums, identify::kUCos, kB);
  EXPECT_NEAR(std::abs(u), 52428.0, 1.0);
  EXPECT_NEAR(std::arg(u), 0.3, 1e-4);
}

TEST(LockIn, OtherWholePeriodFrequenciesDoNotLeak) {
  // u is a sine at 2 and 5 times the bin's frequency (whole periods in the block): the f bin
  // holds only the reference error.
  constexpr std::uint32_t kM = 2;
  constexpr std::uint32_t kB = 800;
  std::vector<std::int32_t> u(kB);
  for (std::uint32_t n = 0; n < kB; ++n) {
    const double phi = 2.0 * std::numbers::pi * kM * n / kB;
    u[n] = static_cast<std::int32_t>(
        std::lround(40000.0 * std::sin(2 * phi) + 30000.0 * std::cos(5 * phi)));
  }
  const BlockSums sums = run_block({u, u}, kM, kB);
  double bound = 0.0;
  const std::complex<double> exact = exact_bin(u, 1, kM, kB, &bound);
  // The integer rounding (±0.5 a sample) is all the f bin may hold: (2/N)·Σ0.5 = 1 count.
  EXPECT_LT(std::abs(exact), 1.0);
  const std::complex<double> got = firmware_bin(sums, identify::kUCos, kB);
  EXPECT_LE(std::abs(got.real() - exact.real()), bound);
  EXPECT_LE(std::abs(got.imag() - exact.imag()), bound);
}

TEST(LockIn, DistortionOfKnown2fAnd3fContent) {
  constexpr std::uint32_t kM = 1;
  constexpr std::uint32_t kB = 400;
  const Signal s{sinusoid(0.0, 10000.0, 0.0, 0.0, 0.0, 0.0, 0.0, kM, kB),
                 sinusoid(0.0, 8000.0, 0.2, 400.0, -0.5, 160.0, 1.0, kM, kB)};
  identify::PointAccumulator point;
  point.begin(1e-5, 1.2e-3, kM, kB);
  for (int k = 0; k < 4; ++k) point.add(run_block(s, kM, kB));
  const identify::PointResult r = point.finish(20000.0);
  // (400 + 160) / 8000, within the integer rounding of the samples (±0.5 count each: at most
  // 2·0.5 = 1 count on a bin) and the reference bound.
  EXPECT_NEAR(r.distortion, 560.0 / 8000.0, 3.0 / 8000.0);
  EXPECT_EQ(r.periods, 4U);
  EXPECT_FLOAT_EQ(r.frequency_hz, 50.0F);
  // Identical blocks: no scatter.
  EXPECT_LE(r.g_sigma, 1e-9F * std::hypot(r.y_re, r.y_im) / std::hypot(r.u_re, r.u_im));
  // Above fs/4 no harmonic is below fs/2: distortion 0 (an aliased 3f would sit on f).
  identify::PointAccumulator fast;
  fast.begin(1e-5, 1.2e-3, 100, 400);
  const Signal q{sinusoid(0.0, 10000.0, 0.0, 0.0, 0.0, 0.0, 0.0, 100, 400),
                 sinusoid(0.0, 8000.0, 0.2, 0.0, 0.0, 0.0, 0.0, 100, 400)};
  fast.add(run_block(q, 100, 400));
  fast.add(run_block(q, 100, 400));
  EXPECT_EQ(fast.finish(20000.0).distortion, 0.0F);
}

TEST(LockIn, BlocksAlternateBanksAndALateCopyIsDetected) {
  LockIn lock_in;
  lock_in.restart(identify::kMinBlockSamples);
  for (std::uint32_t n = 0; n < 3 * identify::kMinBlockSamples; ++n) {
    lock_in.accumulate(n * 0x01000000U, 1,
                       static_cast<std::int32_t>(n / identify::kMinBlockSamples));
  }
  EXPECT_EQ(lock_in.blocks_completed(), 3U);
  BlockSums sums{};
  EXPECT_FALSE(lock_in.copy_block(0, sums));  // overwritten by block 2
  EXPECT_TRUE(lock_in.copy_block(2, sums));
  EXPECT_FALSE(lock_in.copy_block(3, sums));  // not complete
}

}  // namespace
}  // namespace nanoservo
