#pragma once
// MD5 message digest (RFC 1321). Not for security: used to compare decoded arrays with reference
// digests (e.g. ouster-sdk's *_digest.json). Incremental: update() any number of times, then
// finish(). Pure, allocation-free; one Md5 object must not be shared between threads.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace cairn {

class Md5 {
 public:
  using Digest = std::array<std::uint8_t, 16>;

  Md5();
  void update(std::span<const std::byte> data);
  void update(std::string_view text);
  // Pads, returns the digest and resets the object to the empty state.
  Digest finish();
  // finish() as 32 lowercase hex digits.
  std::string finish_hex();

  static std::string hex(const Digest& digest);
  static std::string hex_of(std::span<const std::byte> data);

 private:
  void reset();
  void process_block(const std::uint8_t* block);

  std::array<std::uint32_t, 4> state_{};
  std::array<std::uint8_t, 64> buffer_{};
  std::uint64_t length_bytes_ = 0;
  std::size_t buffered_ = 0;
};

}  // namespace cairn
