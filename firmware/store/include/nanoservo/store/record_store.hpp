#pragma once
// What the link runtime needs from a persistent store: keep one opaque record across power
// cycles. SlotStore (slot_store.hpp) keeps it in flash; NullStore (null_store.hpp) keeps nothing,
// for boards without flash.
#include <concepts>
#include <cstddef>
#include <span>

namespace nanoservo::store {

template <class S>
concept RecordStore = requires(S& store, std::span<const std::byte> record,
                               std::span<std::byte> out) {
  { S::kMaxRecordBytes } -> std::convertible_to<std::size_t>;
  // Main loop only; may take milliseconds (flash erase). True once the record is kept.
  { store.save(record) } -> std::same_as<bool>;
  // The newest record kept, copied to `out`; its length, or 0 when there is none (or it does not
  // fit in `out`).
  { store.load_latest(out) } -> std::same_as<std::size_t>;
};

}  // namespace nanoservo::store
