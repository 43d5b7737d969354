#include "board_upload.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "board_link.hpp"
#include "cli_support.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/blob/describe_blob_error.hpp"
#include "nanoservo/config/toml_table_reader.hpp"

namespace nanoservo::cli {
namespace {

namespace fs = std::filesystem;

// The board shows the name in hello: the design's directory, as `nanoservo design --out DIR`
// wrote it, cut to what the protocol takes (1-32 printable ASCII characters).
std::string board_name(const fs::path& file) {
  std::string name = fs::absolute(file).parent_path().filename().string();
  std::erase_if(name, [](char ch) { return ch < ' ' || ch > '~'; });
  if (name.empty()) name = "controller";
  return name.substr(0, link::kMaxNameBytes);
}

}  // namespace

ControllerFile read_controller(const std::string& dir_or_file) {
  const fs::path file = fs::is_directory(dir_or_file) ? fs::path(dir_or_file) / "controller.bin"
                                                      : fs::path(dir_or_file);
  if (!fs::is_regular_file(file)) {
    throw UserError(file.string() +
                    ": no such controller blob (give DIR with a controller.bin "
                    "written by `nanoservo design --out DIR`, or the file)");
  }
  std::ifstream in(file, std::ios::binary);
  const std::vector<char> raw((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
  ControllerFile c;
  c.path = file.string();
  c.name = board_name(file);
  c.bytes.resize(raw.size());
  std::transform(raw.begin(), raw.end(), c.bytes.begin(),
                 [](char ch) { return static_cast<std::byte>(ch); });
  if (c.bytes.size() > link::kMaxBlobBytes) {
    throw UserError(c.path + ": " + std::to_string(c.bytes.size()) +
                    " bytes, larger than any controller blob (" +
                    std::to_string(link::kMaxBlobBytes) + ")");
  }
  const blob::BlobResult result = blob::decode_coefficient_blob(c.bytes, &c.coefficients);
  if (!result.ok()) throw UserError(c.path + ": " + blob::describe(result) + "; nothing uploaded");
  return c;
}

void check_against(const ControllerFile& c, const link::HelloInfo& h) {
  const bool q31 = h.numeric == 1;
  if (q31 ? !c.coefficients.has_q31 : !c.coefficients.has_f32) {
    throw UserError(c.path + ": the blob has no " + (q31 ? "q31" : "f32") +
                    " controller, the board's format; nothing uploaded");
  }
  const float design_hz =
      q31 ? c.coefficients.q31.sample_rate_hz : c.coefficients.f32.sample_rate_hz;
  if (!same_sample_rate(h.loop_rate_hz, design_hz)) {
    throw UserError(
        c.path + ": controller designed for " +
        config::format_number(static_cast<double>(design_hz)) + " Hz, the board's loop runs at " +
        config::format_number(static_cast<double>(h.loop_rate_hz)) + " Hz; nothing uploaded");
  }
}

link::CommitInfo upload(board::BoardSession& session, const ControllerFile& c,
                        const link::HelloInfo& h,
                        const std::function<void(std::size_t, std::size_t)>& progress) {
  link::LoadBeginRequest begin;
  begin.total_bytes = static_cast<std::uint32_t>(c.bytes.size());
  begin.blob_crc = crc32(c.bytes);
  begin.name.assign(c.name);
  expect_ok(session.request(link::CommandId::kLoadBegin, begin), link::CommandId::kLoadBegin);
  const std::size_t chunk = std::clamp<std::size_t>(h.max_chunk_bytes, 1, link::kMaxChunkBytes);
  const std::span<const std::byte> all(c.bytes);
  for (std::size_t offset = 0; offset < all.size(); offset += chunk) {
    const link::LoadChunk piece{static_cast<std::uint32_t>(offset),
                                all.subspan(offset, std::min(chunk, all.size() - offset))};
    std::array<std::byte, link::kMaxPayloadBytes> payload{};
    const link::Response r =
        session.request(link::CommandId::kLoadChunk, link::encode_message(piece, payload));
    expect_ok(r, link::CommandId::kLoadChunk);
    link::ChunkAck ack;
    static_cast<void>(link::decode_message(r.payload(), ack));
    progress(ack.received, all.size());
  }
  const link::Response r = session.request(link::CommandId::kLoadCommit);
  expect_ok(r, link::CommandId::kLoadCommit);
  link::CommitInfo info;
  static_cast<void>(link::decode_message(r.payload(), info));
  return info;
}

}  // namespace nanoservo::cli
