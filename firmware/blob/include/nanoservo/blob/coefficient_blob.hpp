#pragma once
// The coefficient blob: a versioned, CRC-protected binary image of one ControllerF32 and/or one
// ControllerQ31, written by `nanoservo design` (controller.bin) and loaded by the firmware.
// The byte layout is documented field by field in README.md next to this file. Every field is
// written and read through ByteWriter/ByteReader (little-endian), never by copying structs.
//
// The decoder validates everything before anything is used: magic, version, length, CRC,
// contents mask, section counts, section kinds, unused coefficients, Q31 exponents, finite and
// non-subnormal floats, sigma1 < sigma2, sample rate, Q31 full scales. It reports the first problem
// with its location, and it writes the decoded controllers only into the caller's staging object;
// CoefficientStore keeps the active set untouched unless the whole blob is valid.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "nanoservo/base/byte_order.hpp"
#include "nanoservo/base/crc32.hpp"
#include "nanoservo/base/float_bits.hpp"
#include "nanoservo/control/coefficients.hpp"
#include "nanoservo/control/model_gain_estimator.hpp"
#include "nanoservo/numeric/quantize.hpp"

namespace nanoservo::blob {

inline constexpr std::uint32_t kBlobMagic = 0x4243534EU;  // bytes "NSCB"
inline constexpr std::size_t kBlobHeaderBytes = 16;
inline constexpr std::uint8_t kContainsF32 = 0x01U;
inline constexpr std::uint8_t kContainsQ31 = 0x02U;
// Q31 coefficient value = mantissa * 2^(exponent - 31). The exponent and mantissa ranges are
// the kernels' (numeric/quantize.hpp): kBiquad exponents in [0, kBiquadMaxPostShift], δ-section
// exponents in [kDeltaMinExponent, kDeltaMaxExponent], mantissa != -2^31. The loader checks
// each rule with its own error code and then runs numeric::validate() as the final authority.
inline constexpr std::size_t kBlockCount = 5;  // k, internal_model, theta1, theta2, theta2_wp

inline constexpr std::size_t kSectionBytesF32 = 1 + 4 * kSectionCoefficients;
inline constexpr std::size_t kSectionBytesQ31 = 1 + 5 * kSectionCoefficients;
inline constexpr std::size_t kScalarBytes = 6 * 4;      // sigma1, sigma2, fs, three full scales
inline constexpr std::size_t kAdaptiveScalarCount = 8;  // AdaptiveModelParameters, in its order
inline constexpr std::size_t kAdaptiveBytes = kAdaptiveScalarCount * 4;
inline constexpr std::size_t kMaxControllerBytesF32 =
    kBlockCount * (1 + kMaxSections * kSectionBytesF32) + kScalarBytes + kAdaptiveBytes;
inline constexpr std::size_t kMaxControllerBytesQ31 =
    kBlockCount * (1 + kMaxSections * kSectionBytesQ31) + kScalarBytes + kAdaptiveBytes;
inline constexpr std::size_t kMaxBlobBytes =
    kBlobHeaderBytes + 4 + kMaxControllerBytesF32 + kMaxControllerBytesQ31;

// [[nodiscard]] on a declaration of its own: clang-format 14 misreads an attribute in the
// head of an enum definition.
enum class [[nodiscard]] BlobError : std::uint8_t;
enum class BlobError : std::uint8_t {
  kOk = 0,
  kTooShort,               // fewer bytes than the 16-byte header
  kBadMagic,               // not "NSCB"
  kBadVersion,             // format version != kCoefficientLayoutVersion
  kBadLength,              // payload length field disagrees with the byte count
  kBadCrc,                 // CRC-32 mismatch
  kBadContentsMask,        // no controller, or unknown bits, in the contents mask
  kReservedNotZero,        // reserved payload bytes are not zero
  kTruncatedPayload,       // payload ends inside a field
  kTrailingBytes,          // payload continues after the last field
  kTooManySections,        // section_count > kMaxSections
  kBadSectionKind,         // not a SectionKind value
  kUnusedCoefficientSet,   // kDelta1 coefficient 3 or 4 is not zero
  kExponentOutOfRange,     // Q31 exponent outside the kernel's range for the kind
  kBiquadExponentsDiffer,  // Q31 kBiquad exponents are not all equal (CMSIS postShift)
  kMantissaOutOfRange,     // Q31 mantissa is -2^31 (the kernels negate mantissas)
  kKernelRejected,         // numeric::validate() rejects a section the checks above passed
  kNonFiniteFloat,         // NaN or infinity in a float field
  kSubnormalFloat,         // a subnormal float field (flush-to-zero targets read it as 0)
  kBadSaturationBounds,    // not sigma1 < sigma2
  kBadSampleRate,          // sample rate not > 0
  kBadFullScale,           // a Q31 full scale is not a positive power of two
  kBadAdaptiveModel,       // the adaptive parameters fail adaptive_parameters_valid()
  kOutputTooSmall,         // serializer: output buffer too small
  kNothingToWrite,         // serializer: no controller given
};

constexpr const char* to_string(BlobError error) {
  switch (error) {
    case BlobError::kOk:
      return "ok";
    case BlobError::kTooShort:
      return "shorter than the 16-byte header";
    case BlobError::kBadMagic:
      return "bad magic (expected \"NSCB\")";
    case BlobError::kBadVersion:
      return "unsupported coefficient layout version";
    case BlobError::kBadLength:
      return "payload length field does not match the blob size";
    case BlobError::kBadCrc:
      return "CRC-32 mismatch";
    case BlobError::kBadContentsMask:
      return "contents mask names no or unknown controllers";
    case BlobError::kReservedNotZero:
      return "reserved bytes are not zero";
    case BlobError::kTruncatedPayload:
      return "payload ends inside a field";
    case BlobError::kTrailingBytes:
      return "trailing bytes after the last field";
    case BlobError::kTooManySections:
      return "section count exceeds kMaxSections";
    case BlobError::kBadSectionKind:
      return "unknown section kind";
    case BlobError::kUnusedCoefficientSet:
      return "unused coefficient of a kDelta1 section is not 0";
    case BlobError::kExponentOutOfRange:
      return "Q31 exponent out of range";
    case BlobError::kBiquadExponentsDiffer:
      return "Q31 biquad exponents differ";
    case BlobError::kMantissaOutOfRange:
      return "Q31 mantissa -2^31 is not allowed";
    case BlobError::kKernelRejected:
      return "section rejected by the kernel's validation";
    case BlobError::kNonFiniteFloat:
      return "non-finite float";
    case BlobError::kSubnormalFloat:
      return "subnormal float (flush-to-zero targets read it as 0)";
    case BlobError::kBadSaturationBounds:
      return "saturation bounds need sigma1 < sigma2";
    case BlobError::kBadSampleRate:
      return "sample rate must be > 0";
    case BlobError::kBadFullScale:
      return "Q31 full scale must be a positive power of two";
    case BlobError::kBadAdaptiveModel:
      return "adaptive model parameters out of their ranges (model_gain_estimator.hpp)";
    case BlobError::kOutputTooSmall:
      return "output buffer too small";
    case BlobError::kNothingToWrite:
      return "no controller to write";
  }
  return "unknown error";
}

// Where a problem was found. Indices are -1 where they do not apply.
struct BlobLocation {
  std::size_t offset = 0;   // byte offset in the blob of the offending field
  std::int8_t format = -1;  // 0 = f32 controller, 1 = q31 controller
  std::int8_t block = -1;   // 0..4: k, internal_model, theta1, theta2, theta2_wp
  std::int8_t section = -1;
  std::int8_t coefficient = -1;
  // 0..5: sigma1, sigma2, sample_rate, position/error/voltage full scale; 6..13: adaptive.*
  std::int8_t scalar = -1;
};

struct [[nodiscard]] BlobResult {
  BlobError error = BlobError::kOk;
  BlobLocation where{};
  std::size_t size = 0;  // bytes written (serializer) or consumed (decoder)
  constexpr bool ok() const { return error == BlobError::kOk; }
};

constexpr const char* block_name(int block) {
  constexpr const char* kNames[kBlockCount] = {"k", "internal_model", "theta1", "theta2",
                                               "theta2_wp"};
  return block >= 0 && block < static_cast<int>(kBlockCount) ? kNames[block] : "-";
}

inline constexpr std::size_t kScalarNameCount = 6 + kAdaptiveScalarCount;

constexpr const char* scalar_name(int scalar) {
  constexpr const char* kNames[kScalarNameCount] = {"sigma1_v",
                                                    "sigma2_v",
                                                    "sample_rate_hz",
                                                    "scaling.position_full_scale_um",
                                                    "scaling.error_full_scale_um",
                                                    "scaling.voltage_full_scale_v",
                                                    "adaptive.gain_initial",
                                                    "adaptive.gain_min",
                                                    "adaptive.gain_max",
                                                    "adaptive.max_gain_step",
                                                    "adaptive.forgetting_rate",
                                                    "adaptive.step_size",
                                                    "adaptive.power_floor_um2",
                                                    "adaptive.model_input_bound_v"};
  return scalar >= 0 && scalar < static_cast<int>(kScalarNameCount) ? kNames[scalar] : "-";
}

// A decoded blob. Controllers not in the blob keep their default values.
struct CoefficientSet {
  bool has_f32 = false;
  bool has_q31 = false;
  ControllerF32 f32{};
  ControllerQ31 q31{};
};

namespace detail {

template <class Controller>
constexpr auto& block_of(Controller& controller, std::size_t block) {
  switch (block) {
    case 0:
      return controller.k;
    case 1:
      return controller.internal_model;
    case 2:
      return controller.theta1;
    case 3:
      return controller.theta2;
    default:
      return controller.theta2_wp;
  }
}

// The adaptive parameters in their blob order (README.md, "Controller").
template <class Parameters>
constexpr auto adaptive_fields(Parameters& a) {
  return std::array{&a.gain_initial,    &a.gain_min,  &a.gain_max,        &a.max_gain_step,
                    &a.forgetting_rate, &a.step_size, &a.power_floor_um2, &a.model_input_bound_v};
}

constexpr void write_section(ByteWriter& out, const SectionF32& section) {
  out.u8(static_cast<std::uint8_t>(section.kind));
  for (const float c : section.c) out.f32(c);
}

constexpr void write_section(ByteWriter& out, const SectionQ31& section) {
  out.u8(static_cast<std::uint8_t>(section.kind));
  for (const std::int32_t m : section.mantissa) out.i32(m);
  for (const std::int8_t e : section.exponent) out.i8(e);
}

template <class Section>
constexpr BlobError write_controller(ByteWriter& out, const ControllerCoefficients<Section>& c,
                                     BlobLocation& where) {
  for (std::size_t block = 0; block < kBlockCount; ++block) {
    const auto& cascade = block_of(c, block);
    if (cascade.section_count > kMaxSections) {
      where.block = static_cast<std::int8_t>(block);
      return BlobError::kTooManySections;
    }
    out.u8(cascade.section_count);
    for (std::size_t s = 0; s < cascade.section_count; ++s) write_section(out, cascade.sections[s]);
  }
  out.f32(c.sigma1_v);
  out.f32(c.sigma2_v);
  out.f32(c.sample_rate_hz);
  out.f32(c.scaling.position_full_scale_um);
  out.f32(c.scaling.error_full_scale_um);
  out.f32(c.scaling.voltage_full_scale_v);
  for (const float* field : adaptive_fields(c.adaptive)) out.f32(*field);
  return BlobError::kOk;
}

constexpr bool valid_kind(std::uint8_t kind) {
  return kind <= static_cast<std::uint8_t>(SectionKind::kDelta2);
}

// The checks both formats end with: a kDelta1 section uses c0..c2 only, so c3 and c4 (their
// leading words, at start + 1 + 4·i) must be zero, and the kernel must accept the section.
template <class Section, class Word>
constexpr BlobError check_delta1_and_kernel(const Section& section,
                                            const std::array<Word, kSectionCoefficients>& words,
                                            std::size_t start, BlobLocation& where) {
  if (section.kind == SectionKind::kDelta1) {
    for (std::size_t i = 3; i < kSectionCoefficients; ++i) {
      where.coefficient = static_cast<std::int8_t>(i);
      where.offset = start + 1 + 4 * i;
      if (words[i] != Word{0}) return BlobError::kUnusedCoefficientSet;
    }
  }
  where.coefficient = -1;
  where.offset = start;
  if (numeric::validate(section) != numeric::QuantizeStatus::kOk) {
    return BlobError::kKernelRejected;
  }
  return BlobError::kOk;
}

// Reads one section into `section` (may be a scratch object) and validates it.
constexpr BlobError read_section(ByteReader& in, SectionF32& section, BlobLocation& where) {
  const std::size_t start = in.offset();
  where.offset = start;
  const std::uint8_t kind = in.u8();
  for (float& c : section.c) c = in.f32();
  if (in.truncated()) return BlobError::kTruncatedPayload;
  if (!valid_kind(kind)) return BlobError::kBadSectionKind;
  section.kind = static_cast<SectionKind>(kind);
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    where.coefficient = static_cast<std::int8_t>(i);
    where.offset = start + 1 + 4 * i;
    if (!is_finite(section.c[i])) return BlobError::kNonFiniteFloat;
    if (is_subnormal(section.c[i])) return BlobError::kSubnormalFloat;
  }
  return check_delta1_and_kernel(section, section.c, start, where);
}

constexpr BlobError read_section(ByteReader& in, SectionQ31& section, BlobLocation& where) {
  const std::size_t start = in.offset();
  where.offset = start;
  const std::uint8_t kind = in.u8();
  for (std::int32_t& m : section.mantissa) m = in.i32();
  for (std::int8_t& e : section.exponent) e = in.i8();
  if (in.truncated()) return BlobError::kTruncatedPayload;
  if (!valid_kind(kind)) return BlobError::kBadSectionKind;
  section.kind = static_cast<SectionKind>(kind);
  for (std::size_t i = 0; i < kSectionCoefficients; ++i) {
    where.coefficient = static_cast<std::int8_t>(i);
    where.offset = start + 1 + 4 * i;
    if (section.mantissa[i] < -numeric::kQ31MantissaMax) return BlobError::kMantissaOutOfRange;
    where.offset = start + 1 + 4 * kSectionCoefficients + i;
    const int e = section.exponent[i];
    if (section.kind == SectionKind::kBiquad) {
      if (e != section.exponent[0]) return BlobError::kBiquadExponentsDiffer;
      if (e < 0 || e > numeric::kBiquadMaxPostShift) return BlobError::kExponentOutOfRange;
    } else if (e < numeric::kDeltaMinExponent || e > numeric::kDeltaMaxExponent) {
      return BlobError::kExponentOutOfRange;
    }
  }
  return check_delta1_and_kernel(section, section.mantissa, start, where);
}

// The adaptive parameters after the six scalars: finite, not subnormal, and a law both formats
// can run (adaptive_parameters_valid, model_gain_estimator.hpp). Reported as scalars 6..13.
constexpr BlobError read_adaptive(ByteReader& in, AdaptiveModelParameters& a, BlobLocation& where) {
  const std::size_t start = in.offset();
  const auto fields = adaptive_fields(a);
  for (float* field : fields) *field = in.f32();
  if (in.truncated()) {
    where.offset = start;
    return BlobError::kTruncatedPayload;
  }
  for (std::size_t i = 0; i < kAdaptiveScalarCount; ++i) {
    where.scalar = static_cast<std::int8_t>(6 + i);
    where.offset = start + 4 * i;
    if (!is_finite(*fields[i])) return BlobError::kNonFiniteFloat;
    if (is_subnormal(*fields[i])) return BlobError::kSubnormalFloat;
  }
  where.scalar = 6;
  where.offset = start;
  if (!adaptive_parameters_valid(a)) return BlobError::kBadAdaptiveModel;
  where.scalar = -1;
  return BlobError::kOk;
}

template <class Section>
constexpr BlobError read_controller(ByteReader& in, ControllerCoefficients<Section>& c,
                                    BlobLocation& where) {
  for (std::size_t block = 0; block < kBlockCount; ++block) {
    where.block = static_cast<std::int8_t>(block);
    where.section = -1;
    where.offset = in.offset();
    auto& cascade = block_of(c, block);
    const std::uint8_t count = in.u8();
    if (in.truncated()) return BlobError::kTruncatedPayload;
    if (count > kMaxSections) return BlobError::kTooManySections;
    cascade.section_count = count;
    for (std::size_t s = 0; s < count; ++s) {
      where.section = static_cast<std::int8_t>(s);
      const BlobError error = read_section(in, cascade.sections[s], where);
      if (error != BlobError::kOk) return error;
    }
    for (std::size_t s = count; s < kMaxSections; ++s) cascade.sections[s] = Section{};
  }
  where.block = -1;
  where.section = -1;
  float* const scalars[6] = {&c.sigma1_v,
                             &c.sigma2_v,
                             &c.sample_rate_hz,
                             &c.scaling.position_full_scale_um,
                             &c.scaling.error_full_scale_um,
                             &c.scaling.voltage_full_scale_v};
  const std::size_t scalars_offset = in.offset();
  for (float* scalar : scalars) *scalar = in.f32();
  if (in.truncated()) {
    where.offset = scalars_offset;
    return BlobError::kTruncatedPayload;
  }
  for (std::size_t i = 0; i < 6; ++i) {
    where.scalar = static_cast<std::int8_t>(i);
    where.offset = scalars_offset + 4 * i;
    if (!is_finite(*scalars[i])) return BlobError::kNonFiniteFloat;
    if (is_subnormal(*scalars[i])) return BlobError::kSubnormalFloat;
  }
  where.scalar = 0;
  where.offset = scalars_offset;
  if (!(c.sigma1_v < c.sigma2_v)) return BlobError::kBadSaturationBounds;
  where.scalar = 2;
  where.offset = scalars_offset + 8;
  if (!(c.sample_rate_hz > 0.0F)) return BlobError::kBadSampleRate;
  for (std::size_t i = 3; i < 6; ++i) {
    where.scalar = static_cast<std::int8_t>(i);
    where.offset = scalars_offset + 4 * i;
    if (!is_positive_power_of_two(*scalars[i])) return BlobError::kBadFullScale;
  }
  where.scalar = -1;
  return read_adaptive(in, c.adaptive, where);
}

constexpr std::uint32_t blob_crc(std::span<const std::byte> header_first12,
                                 std::span<const std::byte> payload) {
  return crc32_finish(crc32_update(crc32_update(kCrc32Init, header_first12), payload));
}

}  // namespace detail

// Validates `bytes` completely. On success, and only then, `out` holds the decoded controllers.
// On failure `out` may hold partial data: decode into a staging object (CoefficientStore does),
// never into the coefficients the controller is running.
constexpr BlobResult decode_coefficient_blob(std::span<const std::byte> bytes,
                                             CoefficientSet& out) {
  BlobResult result;
  auto fail = [&result](BlobError error, std::size_t offset) {
    result.error = error;
    result.where.offset = offset;
    return result;
  };
  if (bytes.size() < kBlobHeaderBytes) return fail(BlobError::kTooShort, bytes.size());
  ByteReader header(bytes.first(kBlobHeaderBytes));
  const std::uint32_t magic = header.u32();
  const std::uint32_t version = header.u32();
  const std::uint32_t length = header.u32();
  const std::uint32_t crc = header.u32();
  if (magic != kBlobMagic) return fail(BlobError::kBadMagic, 0);
  if (version != kCoefficientLayoutVersion) return fail(BlobError::kBadVersion, 4);
  if (length != bytes.size() - kBlobHeaderBytes) return fail(BlobError::kBadLength, 8);
  const auto payload = bytes.subspan(kBlobHeaderBytes);
  if (detail::blob_crc(bytes.first(12), payload) != crc) return fail(BlobError::kBadCrc, 12);

  ByteReader in(bytes);
  for (std::size_t i = 0; i < kBlobHeaderBytes; ++i) static_cast<void>(in.u8());
  const std::uint8_t contents = in.u8();
  const std::uint8_t reserved[3] = {in.u8(), in.u8(), in.u8()};
  if (in.truncated()) return fail(BlobError::kTruncatedPayload, kBlobHeaderBytes);
  if (contents == 0 || (contents & ~(kContainsF32 | kContainsQ31)) != 0) {
    return fail(BlobError::kBadContentsMask, kBlobHeaderBytes);
  }
  for (std::size_t i = 0; i < 3; ++i) {
    if (reserved[i] != 0) return fail(BlobError::kReservedNotZero, kBlobHeaderBytes + 1 + i);
  }
  CoefficientSet& target = out;
  target.has_f32 = (contents & kContainsF32) != 0;
  target.has_q31 = (contents & kContainsQ31) != 0;
  if (target.has_f32) {
    result.where.format = 0;
    result.error = detail::read_controller(in, target.f32, result.where);
    if (!result.ok()) return result;
  }
  if (target.has_q31) {
    result.where.format = 1;
    result.error = detail::read_controller(in, target.q31, result.where);
    if (!result.ok()) return result;
  }
  result.where = BlobLocation{};
  if (in.remaining() != 0) return fail(BlobError::kTrailingBytes, in.offset());
  result.size = in.offset();
  return result;
}

// The same with `out` null: validation only. The fields need somewhere to go, a CoefficientSet
// (4.6 KB with 16 sections a cascade) in this frame; the firmware's loads take the form above,
// so the main loop's stack does not carry it (hal/boards/README.md, "NUCLEO-G474RE: size and
// stack").
constexpr BlobResult decode_coefficient_blob(std::span<const std::byte> bytes,
                                             CoefficientSet* out) {
  if (out != nullptr) return decode_coefficient_blob(bytes, *out);
  CoefficientSet scratch{};
  return decode_coefficient_blob(bytes, scratch);
}

// The controllers to serialize; either may be null, not both.
struct BlobContents {
  const ControllerF32* f32 = nullptr;
  const ControllerQ31* q31 = nullptr;
};

// Writes a blob into `out` and validates it by decoding it back, so a controller that the
// firmware would reject is never written. result.size is the byte count on success.
constexpr BlobResult serialize_coefficient_blob(BlobContents contents, std::span<std::byte> out) {
  BlobResult result;
  if (contents.f32 == nullptr && contents.q31 == nullptr) {
    result.error = BlobError::kNothingToWrite;
    return result;
  }
  ByteWriter writer(out);
  writer.u32(kBlobMagic);
  writer.u32(kCoefficientLayoutVersion);
  writer.u32(0);  // payload length, patched below
  writer.u32(0);  // CRC, patched below
  const auto mask = static_cast<std::uint8_t>((contents.f32 != nullptr ? kContainsF32 : 0U) |
                                              (contents.q31 != nullptr ? kContainsQ31 : 0U));
  writer.u8(mask);
  writer.u8(0);
  writer.u8(0);
  writer.u8(0);
  if (contents.f32 != nullptr) {
    result.where.format = 0;
    result.error = detail::write_controller(writer, *contents.f32, result.where);
    if (!result.ok()) return result;
  }
  if (contents.q31 != nullptr) {
    result.where.format = 1;
    result.error = detail::write_controller(writer, *contents.q31, result.where);
    if (!result.ok()) return result;
  }
  if (writer.overflowed()) {
    result.error = BlobError::kOutputTooSmall;
    result.where = BlobLocation{};
    return result;
  }
  const std::size_t total = writer.size();
  writer.patch_u32(8, static_cast<std::uint32_t>(total - kBlobHeaderBytes));
  const auto written = writer.written();
  writer.patch_u32(12, detail::blob_crc(written.first(12), written.subspan(kBlobHeaderBytes)));
  result = decode_coefficient_blob(writer.written(), nullptr);
  if (result.ok()) result.size = total;
  return result;
}

// Active coefficients plus a staging area. load() decodes into staging and copies to active
// only if the whole blob is valid, so a bad blob never replaces what is running. Call it
// between samples (not from the control ISR): it costs a CRC over up to kMaxBlobBytes.
class CoefficientStore {
 public:
  BlobResult load(std::span<const std::byte> bytes) {
    staging_ = CoefficientSet{};
    const BlobResult result = decode_coefficient_blob(bytes, staging_);
    if (result.ok()) {
      active_ = staging_;
      ++generation_;
    } else {
      ++rejected_count_;
      last_rejection_ = result;
    }
    return result;
  }

  const CoefficientSet& active() const { return active_; }
  bool loaded() const { return generation_ != 0; }
  std::uint32_t generation() const { return generation_; }  // successful loads so far
  std::uint32_t rejected_count() const { return rejected_count_; }
  const BlobResult& last_rejection() const { return last_rejection_; }

 private:
  CoefficientSet active_{};
  CoefficientSet staging_{};
  std::uint32_t generation_ = 0;
  std::uint32_t rejected_count_ = 0;
  BlobResult last_rejection_{};
};

}  // namespace nanoservo::blob
