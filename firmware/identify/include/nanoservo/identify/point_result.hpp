#pragma once
// From the lock-in's block sums to one measured point (main loop, double precision): the
// complex amplitudes U and Y of the whole segment, G = Y/U, its noise estimate from the
// scatter of the per-block G_k, and the distortion ratio (firmware/identify/README.md).
//
//   U = (2/N)·Σ u[n]·e^{-jφ[n]} over the N = blocks·B integrated samples (the peak-amplitude
//   convention: u ≈ Re{U·e^{jφ}}), in volts; Y the same of y in µm.
//   g_sigma = sqrt(Σ_k |G_k − mean G|² / (K(K − 1))): the standard error of the mean of the K
//   per-block estimates, in µm/V.
//   distortion = (|Y(2f)| + |Y(3f)|) / |Y(f)|, counting only the harmonics below fs/2 (above
//   it a harmonic aliases onto another bin); 0 when none is (f ≥ fs/4).
#include <complex>
#include <cstdint>

#include "nanoservo/identify/lock_in.hpp"

namespace nanoservo::identify {

// Stored in float32 (the board keeps every point of a plan until the host has read it): the
// values carry 2^-24 relative rounding, far below their noise.
struct PointResult {
  std::uint16_t point = 0;     // index in the plan
  std::uint8_t amplitude = 0;  // 0: the first amplitude, 1: the second
  std::uint8_t blocks = 0;
  std::uint32_t periods = 0;  // periods integrated, blocks·m
  std::uint32_t block_samples = 0;
  float frequency_hz = 0.0F;  // m·fs/B (the host recomputes it from m and B in double)
  float amplitude_v = 0.0F;
  float u_re = 0.0F;  // V
  float u_im = 0.0F;
  float y_re = 0.0F;  // µm
  float y_im = 0.0F;
  float g_sigma = 0.0F;  // µm/V
  float distortion = 0.0F;
};

class PointAccumulator {
 public:
  // Scales: volts per DAC code, µm per count; harmonics h·m with 2·h·m < B count.
  void begin(double volts_per_code, double um_per_count, std::uint32_t periods_per_block,
             std::uint32_t block_samples) {
    *this = PointAccumulator{};
    volts_per_code_ = volts_per_code;
    um_per_count_ = um_per_count;
    periods_per_block_ = periods_per_block;
    block_samples_ = block_samples;
  }

  void add(const BlockSums& b) {
    const std::complex<double> u = bin(b[kUCos], b[kUSin]) * volts_per_code_;
    const std::complex<double> y1 = bin(b[kY1Cos], b[kY1Sin]) * um_per_count_;
    u_ += u;
    y_[0] += y1;
    y_[1] += bin(b[kY2Cos], b[kY2Sin]) * um_per_count_;
    y_[2] += bin(b[kY3Cos], b[kY3Sin]) * um_per_count_;
    const std::complex<double> g = y1 / u;
    g_sum_ += g;
    g_square_sum_ += std::norm(g);
    ++blocks_;
  }

  std::uint32_t blocks() const { return blocks_; }

  // The point, from the blocks added so far (at least 2).
  PointResult finish(double sample_rate_hz) const {
    PointResult r;
    const double k = blocks_;
    r.blocks = static_cast<std::uint8_t>(blocks_);
    r.block_samples = block_samples_;
    r.periods = blocks_ * periods_per_block_;
    r.frequency_hz = static_cast<float>(periods_per_block_ * sample_rate_hz / block_samples_);
    const std::complex<double> u = u_ / k;
    const std::complex<double> y = y_[0] / k;
    r.u_re = static_cast<float>(u.real());
    r.u_im = static_cast<float>(u.imag());
    r.y_re = static_cast<float>(y.real());
    r.y_im = static_cast<float>(y.imag());
    const std::complex<double> mean = g_sum_ / k;
    const double scatter = g_square_sum_ - k * std::norm(mean);  // Σ|G_k − mean|²
    r.g_sigma = static_cast<float>(std::sqrt((scatter > 0.0 ? scatter : 0.0) / (k * (k - 1.0))));
    double harmonics = 0.0;
    for (std::uint32_t h = 2; h <= 3; ++h) {
      if (2U * h * periods_per_block_ < block_samples_) harmonics += std::abs(y_[h - 1] / k);
    }
    r.distortion = static_cast<float>(harmonics / std::abs(y));
    return r;
  }

 private:
  // (2/B)·(Σ x·cos − j·Σ x·sin), the references' Q23 scale removed.
  std::complex<double> bin(std::int64_t cos_sum, std::int64_t sin_sum) const {
    const double scale = 2.0 / (block_samples_ * static_cast<double>(1U << kReferenceBits));
    return {static_cast<double>(cos_sum) * scale, -static_cast<double>(sin_sum) * scale};
  }

  double volts_per_code_ = 0.0;
  double um_per_count_ = 0.0;
  std::uint32_t periods_per_block_ = 1;
  std::uint32_t block_samples_ = kMinBlockSamples;
  std::complex<double> u_{};
  std::complex<double> y_[3]{};
  std::complex<double> g_sum_{};
  double g_square_sum_ = 0.0;
  std::uint32_t blocks_ = 0;
};

}  // namespace nanoservo::identify
