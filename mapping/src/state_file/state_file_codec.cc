#include "state_file_codec.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <ios>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "cairn/core/crc32.h"

namespace cairn::mapping::state_file {

void StateWriter::u32(std::uint32_t v) {
  for (int k = 0; k < 4; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
}

void StateWriter::u64(std::uint64_t v) {
  for (int k = 0; k < 8; ++k) u8(static_cast<std::uint8_t>(v >> (8 * k)));
}

void StateWriter::f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }

void StateWriter::f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }

StateReader::StateReader(std::span<const std::byte> data, std::size_t base_offset, std::string file)
    : data_(data), base_(base_offset), file_(std::move(file)) {}

void StateReader::fail_at(std::size_t offset, std::string_view what, std::string_view field) {
  if (failed_) return;
  failed_ = true;
  error_ = file_ + ": " + std::string(what) + " at offset " + std::to_string(offset) + " (field " + std::string(field) +
           ")";
}

std::uint64_t StateReader::little_endian(std::size_t n, std::string_view field) {
  if (failed_) return 0;
  if (data_.size() - pos_ < n) {
    fail("truncated", field);
    return 0;
  }
  std::uint64_t v = 0;
  for (std::size_t k = 0; k < n; ++k) v |= static_cast<std::uint64_t>(data_[pos_ + k]) << (8 * k);
  pos_ += n;
  return v;
}

float StateReader::f32(std::string_view field) { return std::bit_cast<float>(u32(field)); }

double StateReader::f64(std::string_view field) { return std::bit_cast<double>(u64(field)); }

double StateReader::finite_f64(std::string_view field) {
  const std::size_t at = offset();
  const double v = f64(field);
  if (!std::isfinite(v)) fail_at(at, "non-finite value", field);
  return v;
}

bool StateReader::boolean(std::string_view field) {
  const std::size_t at = offset();
  const std::uint8_t v = u8(field);
  if (v > 1) fail_at(at, "bad boolean", field);
  return v == 1;
}

std::size_t StateReader::count(std::string_view field, std::size_t min_bytes) {
  const std::size_t at = offset();
  const std::uint64_t n = u64(field);
  if (failed_) return 0;
  if (n > (data_.size() - pos_) / std::max<std::size_t>(min_bytes, 1)) {
    fail_at(at, "count larger than the remaining file", field);
    return 0;
  }
  return static_cast<std::size_t>(n);
}

std::size_t StateReader::index(std::string_view field, std::size_t limit) {
  const std::size_t at = offset();
  const std::uint64_t v = u64(field);
  if (failed_) return 0;
  if (v >= limit) {
    fail_at(at, "index " + std::to_string(v) + " out of range (count " + std::to_string(limit) + ")", field);
    return 0;
  }
  return static_cast<std::size_t>(v);
}

Result<void> write_state_file(const std::filesystem::path& path, std::string_view magic, std::uint32_t version,
                              std::span<const std::byte> payload) {
  if (magic.size() != kMagicBytes) throw std::invalid_argument("write_state_file: magic must be 8 bytes");
  StateWriter header;
  for (const char c : magic) header.u8(static_cast<std::uint8_t>(c));
  header.u32(version);
  header.u64(payload.size());
  header.u32(crc32_ieee(payload));
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error{path.string() + ": cannot open " + tmp.string() + " for writing"};
    out.write(reinterpret_cast<const char*>(header.bytes().data()), static_cast<std::streamsize>(header.bytes().size()));
    out.write(reinterpret_cast<const char*>(payload.data()), static_cast<std::streamsize>(payload.size()));
    out.flush();
    if (!out) return Error{path.string() + ": write to " + tmp.string() + " failed"};
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return Error{path.string() + ": rename from " + tmp.string() + " failed: " + ec.message()};
  return {};
}

Result<std::vector<std::byte>> read_state_file_payload(const std::filesystem::path& path, std::string_view magic,
                                                       std::uint32_t version, std::string_view what,
                                                       std::uint32_t oldest_version) {
  if (magic.size() != kMagicBytes) throw std::invalid_argument("read_state_file_payload: magic must be 8 bytes");
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Error{path.string() + ": cannot open for reading"};
  const std::streamoff file_size = in.tellg();
  if (file_size < 0) return Error{path.string() + ": read failed"};
  std::vector<std::byte> bytes(static_cast<std::size_t>(file_size));
  in.seekg(0);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) return Error{path.string() + ": read failed"};

  StateReader header(std::span<const std::byte>(bytes).first(std::min(bytes.size(), kHeaderBytes)), 0, path.string());
  std::string found_magic;
  for (std::size_t k = 0; k < kMagicBytes; ++k) found_magic.push_back(static_cast<char>(header.u8("magic")));
  if (!header.ok()) return Error{header.error()};
  if (found_magic != magic) {
    return Error{path.string() + ": not a " + std::string(what) + " (bad magic at offset 0, field magic)"};
  }
  const std::uint32_t found_version = header.u32("format_version");
  const std::uint32_t oldest = oldest_version == 0 ? version : std::min(oldest_version, version);
  if (header.ok() && (found_version < oldest || found_version > version)) {
    const std::string readable =
        oldest == version ? std::to_string(version) : std::to_string(oldest) + " to " + std::to_string(version);
    return Error{path.string() + ": format version " + std::to_string(found_version) +
                 " at offset 8 (field format_version), this build reads " + readable};
  }
  const std::uint64_t payload_size = header.u64("payload_size");
  const std::uint32_t crc = header.u32("payload_crc32");
  if (!header.ok()) return Error{header.error()};
  if (bytes.size() - kHeaderBytes != payload_size) {
    return Error{path.string() + ": payload size " + std::to_string(payload_size) +
                 " at offset 12 (field payload_size) but the file holds " + std::to_string(bytes.size() - kHeaderBytes) +
                 " bytes after the header (truncated or extended)"};
  }
  if (crc32_ieee(std::span<const std::byte>(bytes).subspan(kHeaderBytes)) != crc) {
    return Error{path.string() + ": CRC-32 mismatch over the payload at offsets " + std::to_string(kHeaderBytes) + ".." +
                 std::to_string(bytes.size()) + " (field payload_crc32 at offset 20): the file is corrupted"};
  }
  // Drop the header in place rather than copying a payload that may be hundreds of megabytes.
  bytes.erase(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(kHeaderBytes));
  return bytes;
}

}  // namespace cairn::mapping::state_file
