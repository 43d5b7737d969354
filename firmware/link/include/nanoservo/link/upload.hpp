#pragma once
// One chunked controller upload (README.md, "Load sequence"): begin announces the size, the
// CRC-32 and the name; chunks must follow each other without gap or overlap; commit hands the
// blob on only if every byte arrived and the CRC matches. Anything else abandons the upload,
// and nothing of it reaches the app. The buffer is laid out as the stored record (header, then
// the blob), so a committed upload is saved without a copy.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/base/crc32.hpp"
#include "nanoservo/link/controller_store.hpp"
#include "nanoservo/link/messages.hpp"
#include "nanoservo/link/protocol.hpp"

namespace nanoservo::link {

struct UploadStep {
  Reason reason = Reason::kNone;  // kNone: accepted
  std::uint32_t a = 0;            // the refusal's numbers (README.md, "Refusals")
  std::uint32_t b = 0;
};

class Upload {
 public:
  // The whole buffer, for reading a stored record into (boot).
  std::span<std::byte> record() { return record_; }

  // `request` is checked by the caller: printable name, 1..kMaxBlobBytes bytes.
  void begin(const LoadBeginRequest& request) {
    active_ = true;
    total_ = request.total_bytes;
    announced_crc_ = request.blob_crc;
    name_ = request.name;
    received_ = 0;
    crc_state_ = kCrc32Init;
  }

  UploadStep append(const LoadChunk& chunk) {
    if (chunk.offset != received_) {
      abandon();
      return {Reason::kUploadGap, received_, chunk.offset};
    }
    if (chunk.bytes.size() > total_ - received_) {
      abandon();
      return {Reason::kUploadTooLarge,
              chunk.offset + static_cast<std::uint32_t>(chunk.bytes.size()), total_};
    }
    for (std::size_t i = 0; i < chunk.bytes.size(); ++i) {
      record_[kRecordHeaderBytes + received_ + i] = chunk.bytes[i];
    }
    crc_state_ = crc32_update(crc_state_, chunk.bytes);
    received_ += static_cast<std::uint32_t>(chunk.bytes.size());
    return {};
  }

  // Ends the upload; kNone only when all bytes arrived and their CRC-32 is the announced one.
  UploadStep finish() {
    if (received_ != total_) {
      abandon();
      return {Reason::kUploadIncomplete, received_, total_};
    }
    const std::uint32_t crc = crc32_finish(crc_state_);
    if (crc != announced_crc_) {
      abandon();
      return {Reason::kUploadCrcMismatch, announced_crc_, crc};
    }
    active_ = false;
    return {};
  }

  // Ends an upload in progress (counted); nothing if none is.
  void abandon() {
    if (!active_) return;
    active_ = false;
    ++abandoned_;
  }

  // After a good finish(): the blob, and the record that stores it under its name.
  std::span<const std::byte> blob() const {
    return std::span<const std::byte>(record_).subspan(kRecordHeaderBytes, total_);
  }
  std::span<const std::byte> seal_record() {
    write_record_header(
        std::span<std::byte, kRecordHeaderBytes>(record_.data(), kRecordHeaderBytes), name_);
    return std::span<const std::byte>(record_).first(kRecordHeaderBytes + total_);
  }

  bool active() const { return active_; }
  std::uint32_t received() const { return active_ ? received_ : 0; }
  std::uint32_t abandoned() const { return abandoned_; }
  const Name& name() const { return name_; }
  std::uint32_t crc() const { return announced_crc_; }

 private:
  std::array<std::byte, kMaxRecordBytes> record_{};
  bool active_ = false;
  std::uint32_t total_ = 0;
  std::uint32_t received_ = 0;
  std::uint32_t announced_crc_ = 0;
  std::uint32_t crc_state_ = kCrc32Init;
  std::uint32_t abandoned_ = 0;
  Name name_{};
};

}  // namespace nanoservo::link
