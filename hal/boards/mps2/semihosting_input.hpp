#pragma once
// The input file of an MPS2 image that QEMU names on its command line: the path is the last
// word of -append (QEMU reports "<kernel> <-append text>" through SYS_GET_CMDLINE), read whole
// through semihosting. The processor-in-the-loop image and the QEMU board image read their
// run or stage description this way.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "semihosting.hpp"

namespace nanoservo::board::mps2 {

inline constexpr std::uint32_t kSysOpen = 0x01;
inline constexpr std::uint32_t kSysClose = 0x02;
inline constexpr std::uint32_t kSysRead = 0x06;
inline constexpr std::uint32_t kSysFlen = 0x0C;
inline constexpr std::uint32_t kSysGetCmdline = 0x15;
inline constexpr std::uint32_t kOpenReadBinary = 1;  // "rb"

struct CommandLine {
  char text[256]{};
  bool ok = false;
  // true if `word` is one of the words of -append before the last (the path).
  bool has_flag(const char* word) const {
    const std::size_t n = std::strlen(word);
    for (const char* p = text; *p != '\0'; ++p) {
      const bool starts = p == text || p[-1] == ' ';
      if (starts && std::strncmp(p, word, n) == 0 && p[n] == ' ') return true;
    }
    return false;
  }
  // The last word: the input path (no spaces).
  const char* last_word() const {
    const char* start = text;
    for (const char* p = text; *p != '\0'; ++p)
      if (*p == ' ') start = p + 1;
    return start;
  }
};

inline CommandLine read_command_line() {
  CommandLine line;
  std::uint32_t block[2] = {reinterpret_cast<std::uintptr_t>(line.text), sizeof line.text - 1};
  line.ok = semihosting::call(kSysGetCmdline, block) == 0U;
  return line;
}

// Reads the whole file at `path` into `out`; returns its size, or -1 if it cannot be read or
// is larger than `out`.
inline long read_file(const char* path, std::span<std::byte> out) {
  const std::uint32_t open_block[3] = {reinterpret_cast<std::uintptr_t>(path), kOpenReadBinary,
                                       static_cast<std::uint32_t>(std::strlen(path))};
  const std::uint32_t handle = semihosting::call(kSysOpen, open_block);
  if (handle == 0xFFFF'FFFFU) return -1;
  const std::uint32_t flen_block[1] = {handle};
  const std::uint32_t size = semihosting::call(kSysFlen, flen_block);
  long result = -1;
  if (size <= out.size()) {
    const std::uint32_t read_block[3] = {handle, reinterpret_cast<std::uintptr_t>(out.data()),
                                         size};
    if (semihosting::call(kSysRead, read_block) == 0U) result = static_cast<long>(size);
  }
  const std::uint32_t close_block[1] = {handle};
  semihosting::call(kSysClose, close_block);
  return result;
}

// The file named by the last word of -append; -1 if there is none or it cannot be read.
inline long read_input_file(const CommandLine& line, std::span<std::byte> out) {
  if (!line.ok) return -1;
  return read_file(line.last_word(), out);
}

}  // namespace nanoservo::board::mps2
