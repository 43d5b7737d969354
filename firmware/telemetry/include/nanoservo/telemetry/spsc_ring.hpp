#pragma once
// Lock-free single-producer/single-consumer ring buffer with static storage. The producer (the
// control ISR) and the consumer (the main loop, or another thread on the host) each own one
// index; an index is published with a release store and read with an acquire load, so a slot is
// never read before it is completely written. Indices run freely and wrap at 2^32; Capacity is
// a power of two so the slot is index & (Capacity − 1). push() on a full ring drops the new item
// and returns false: the caller counts the drop (TelemetryChannel reports it in every frame).
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace nanoservo::telemetry {

template <class T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "power of two");
  static_assert(Capacity <= (std::size_t{1} << 31));
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

 public:
  static constexpr std::size_t kCapacity = Capacity;

  // Producer side.
  bool push(const T& item) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) return false;
    slots_[head & kMask] = item;
    head_.store(head + 1U, std::memory_order_release);
    return true;
  }

  // Consumer side.
  bool pop(T& item) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    item = slots_[tail & kMask];
    tail_.store(tail + 1U, std::memory_order_release);
    return true;
  }

  // Either side; exact only when the other side is idle.
  std::size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }

 private:
  static constexpr std::uint32_t kMask = static_cast<std::uint32_t>(Capacity - 1);
  std::array<T, Capacity> slots_{};
  std::atomic<std::uint32_t> head_{0};  // written by the producer only
  std::atomic<std::uint32_t> tail_{0};  // written by the consumer only
};

}  // namespace nanoservo::telemetry
