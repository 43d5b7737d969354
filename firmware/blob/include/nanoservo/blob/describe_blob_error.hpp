#pragma once
// Host-only: one readable sentence for a blob error, naming the offending item, for tools that
// write or read controller.bin. Not for the firmware (uses std::string).
#include <string>

#include "nanoservo/blob/coefficient_blob.hpp"

namespace nanoservo::blob {

inline std::string describe(const BlobResult& result) {
  if (result.ok()) return "ok";
  std::string text = to_string(result.error);
  const BlobLocation& w = result.where;
  std::string item;
  if (w.format >= 0) item += w.format == 0 ? "f32 controller" : "q31 controller";
  if (w.block >= 0) item += std::string(", block ") + block_name(w.block);
  if (w.section >= 0) item += ", section " + std::to_string(w.section);
  if (w.coefficient >= 0) item += ", coefficient " + std::to_string(w.coefficient);
  if (w.scalar >= 0) item += std::string(", ") + scalar_name(w.scalar);
  text += " at byte offset " + std::to_string(w.offset);
  if (!item.empty()) text += " (" + item + ")";
  return text;
}

}  // namespace nanoservo::blob
