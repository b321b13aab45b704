#pragma once
// The binary codec shared by the SLAM state files (2D CAIRNS2D, 3D CAIRNS3D): a little-endian field
// writer, a bounded field reader whose first failure names the file, the field and the absolute byte
// offset, and the framing both formats use:
//   offset  0: magic, 8 bytes
//   offset  8: u32 format version
//   offset 12: u64 payload size
//   offset 20: u32 CRC-32 (IEEE) of the payload
//   offset 24: payload, ending exactly at the end of the file
// Saving writes FILE.tmp and renames it over FILE, so a crash never leaves a half-written FILE.
// Per-format encodings (poses, boxes, optional values) stay in the format's own file.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "cairn/core/result.h"

namespace cairn::mapping::state_file {

inline constexpr std::size_t kMagicBytes = 8;
inline constexpr std::size_t kHeaderBytes = kMagicBytes + 4 + 8 + 4;

// Appends fields in little-endian order; floats are stored as their IEEE-754 bit patterns.
class StateWriter {
 public:
  void u8(std::uint8_t v) { bytes_.push_back(static_cast<std::byte>(v)); }
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void f32(float v);
  void f64(double v);
  void boolean(bool v) { u8(v ? 1 : 0); }
  void size(std::size_t v) { u64(v); }
  std::vector<std::byte>& bytes() { return bytes_; }

 private:
  std::vector<std::byte> bytes_;
};

// Reads fields in order from `data`, whose first byte sits at `base_offset` in the file. The first
// failure records "<file>: <what> at offset N (field F)" and every later read returns zeros, so
// parsers stay linear and check ok() before loops and at the end. Checked reads (boolean, counts,
// indices, finite values) report the offset where the failing field starts.
class StateReader {
 public:
  StateReader(std::span<const std::byte> data, std::size_t base_offset, std::string file);

  bool ok() const { return !failed_; }
  const std::string& error() const { return error_; }
  std::size_t offset() const { return base_ + pos_; }
  bool at_end() const { return pos_ == data_.size(); }
  // Records a failure at the current offset / at `offset`; only the first failure is kept.
  void fail(std::string_view what, std::string_view field) { fail_at(offset(), what, field); }
  void fail_at(std::size_t offset, std::string_view what, std::string_view field);

  std::uint8_t u8(std::string_view field) { return static_cast<std::uint8_t>(little_endian(1, field)); }
  std::uint32_t u32(std::string_view field) { return static_cast<std::uint32_t>(little_endian(4, field)); }
  std::uint64_t u64(std::string_view field) { return little_endian(8, field); }
  std::int32_t i32(std::string_view field) { return static_cast<std::int32_t>(u32(field)); }
  std::int64_t i64(std::string_view field) { return static_cast<std::int64_t>(u64(field)); }
  float f32(std::string_view field);
  double f64(std::string_view field);
  // An f64 that must be finite.
  double finite_f64(std::string_view field);
  // A u8 that must be 0 or 1.
  bool boolean(std::string_view field);
  std::size_t size(std::string_view field) { return static_cast<std::size_t>(u64(field)); }
  // An element count, checked against the bytes left (each element needs at least min_bytes), so a
  // corrupted count never makes the caller allocate more than the file holds.
  std::size_t count(std::string_view field, std::size_t min_bytes);
  // A u64 index that must be below `limit`.
  std::size_t index(std::string_view field, std::size_t limit);

 private:
  std::uint64_t little_endian(std::size_t n, std::string_view field);

  std::span<const std::byte> data_;
  std::size_t base_;
  std::string file_;
  std::size_t pos_ = 0;
  bool failed_ = false;
  std::string error_;
};

// Writes header + payload to `path` + ".tmp", then renames it to `path`. `magic` must be kMagicBytes
// long (std::invalid_argument otherwise). Errors name `path`.
Result<void> write_state_file(const std::filesystem::path& path, std::string_view magic, std::uint32_t version,
                              std::span<const std::byte> payload);

// Reads `path`, checks magic, version (in [oldest_version, version]; oldest_version 0: exactly
// version), payload size and CRC-32, and returns the payload (which starts at offset kHeaderBytes in
// the file). `what` names the format in the bad-magic error, e.g. "cairn 3D SLAM state file". Errors
// name the file, the field and its offset.
Result<std::vector<std::byte>> read_state_file_payload(const std::filesystem::path& path, std::string_view magic,
                                                       std::uint32_t version, std::string_view what,
                                                       std::uint32_t oldest_version = 0);

// read_state_file_payload, then `decode(StateReader&)` over the payload with absolute offsets; the
// reader's first error, if any, is returned instead of the decoded state.
template <typename Decode>
auto load_state_file(const std::filesystem::path& path, std::string_view magic, std::uint32_t version,
                     std::string_view what, Decode&& decode, std::uint32_t oldest_version = 0)
    -> Result<std::invoke_result_t<Decode&, StateReader&>> {
  Result<std::vector<std::byte>> payload = read_state_file_payload(path, magic, version, what, oldest_version);
  if (!payload) return payload.error();
  StateReader reader(*payload, kHeaderBytes, path.string());
  auto state = decode(reader);
  if (!reader.ok()) return Error{reader.error()};
  return state;
}

}  // namespace cairn::mapping::state_file
