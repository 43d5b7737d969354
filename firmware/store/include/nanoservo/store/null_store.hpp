#pragma once
// A store that keeps nothing, for boards without flash (the virtual board, the QEMU images): every
// save succeeds and every boot starts without a record. kMaxRecord is the record size the caller
// would keep in a real store, so code written against one compiles against the other.
#include <cstddef>
#include <span>

#include "nanoservo/store/record_store.hpp"

namespace nanoservo::store {

template <std::size_t kMaxRecord>
struct NullStore {
  static constexpr std::size_t kMaxRecordBytes = kMaxRecord;
  bool save(std::span<const std::byte> /*record*/) { return true; }
  std::size_t load_latest(std::span<std::byte> /*out*/) { return 0; }
};

}  // namespace nanoservo::store
