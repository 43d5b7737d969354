#pragma once
// The persistent controller record and the store the board runtime keeps it in (README.md,
// "Stored record"). The store (firmware/store on the NUCLEO's flash, NullStore where there is
// no flash) treats the record as opaque bytes; this file alone knows its layout:
//
//   offset 0   u8  record version (1)
//   offset 1   u8  name length n, 1..32
//   offset 2   32  name, n printable ASCII bytes, the rest 0
//   offset 34  …   the coefficient blob (controller.bin), 1..kMaxBlobBytes bytes
//
// The blob keeps its own CRC and is validated again by ServoApp::load_coefficients at boot.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"
#include "nanoservo/store/null_store.hpp"
#include "nanoservo/store/record_store.hpp"

namespace nanoservo::link {

inline constexpr std::uint8_t kRecordVersion = 1;
inline constexpr std::size_t kRecordHeaderBytes = 2 + kMaxNameBytes;
inline constexpr std::size_t kMaxRecordBytes = kRecordHeaderBytes + kMaxBlobBytes;

// firmware/store's record store, large enough for the biggest record this file writes.
template <class T>
concept ControllerStore = store::RecordStore<T> &&(T::kMaxRecordBytes >= kMaxRecordBytes);

// A board without persistent memory (virtual board, QEMU): saves succeed, nothing is kept, so
// every boot starts without a controller.
using NullStore = store::NullStore<kMaxRecordBytes>;
static_assert(ControllerStore<NullStore>);

// Writes the record header for `name` in front of the blob that already sits at
// record[kRecordHeaderBytes...], so the upload buffer is the record and nothing is copied.
constexpr void write_record_header(std::span<std::byte, kRecordHeaderBytes> header,
                                   const Name& name) {
  header[0] = static_cast<std::byte>(kRecordVersion);
  header[1] = static_cast<std::byte>(name.size);
  for (std::size_t i = 0; i < kMaxNameBytes; ++i) {
    header[2 + i] = i < name.size ? static_cast<std::byte>(name.chars[i]) : std::byte{0};
  }
}

struct RecordView {
  bool ok = false;
  Name name{};
  std::span<const std::byte> blob{};
};

// Reads a record back; ok only for this version with a printable name and a blob of
// 1..kMaxBlobBytes bytes.
constexpr RecordView read_record(std::span<const std::byte> record) {
  RecordView view;
  if (record.size() <= kRecordHeaderBytes || record.size() > kMaxRecordBytes) return view;
  if (static_cast<std::uint8_t>(record[0]) != kRecordVersion) return view;
  const auto size = static_cast<std::uint8_t>(record[1]);
  if (size > kMaxNameBytes) return view;
  view.name.size = size;
  for (std::size_t i = 0; i < size; ++i) view.name.chars[i] = static_cast<char>(record[2 + i]);
  if (!view.name.printable()) return view;
  view.blob = record.subspan(kRecordHeaderBytes);
  view.ok = true;
  return view;
}

}  // namespace nanoservo::link
