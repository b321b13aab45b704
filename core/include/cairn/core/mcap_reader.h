#pragma once
// McapReader: reads MCAP files written by McapWriter or any conforming writer (chunks compressed with
// zstd, lz4 frame or none, messages inside or outside chunks), including files cut short by a crash.
//
// Opening checks the leading magic and Header record (throws std::runtime_error naming the path when
// they are missing or malformed). It then loads the summary section when the file ends with a valid
// Footer + magic and the summary CRC matches; otherwise it scans the data section once to collect
// schemas, channels and metadata, stopping quietly where valid data ends.
//
// Iteration never throws, never reads outside the buffer and bounds every allocation by the record
// sizes it has checked against the buffer (and max_chunk_uncompressed_bytes): garbage input ends an
// iteration with a status, it does not crash. Files are mapped read-only at their size when opened (a
// file still being written can be read; one shrunk by another process while mapped raises SIGBUS); the
// in-memory constructor copies the bytes. A reader is immutable after construction, so concurrent read_messages calls on one
// reader are safe.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/mcap_format.h"
#include "cairn/core/time.h"

namespace cairn {

struct McapReaderOptions {
  // Chunks declaring a bigger uncompressed size are treated as corrupt (guards allocation on garbage).
  std::uint64_t max_chunk_uncompressed_bytes = std::uint64_t{1} << 30;
  bool verify_crcs = true;  // chunk CRCs (and the data-section CRC at DataEnd) when non-zero
};

// One message; `data` points into the reader's buffer or a decompressed chunk and is valid only during
// the visit call.
struct McapMessageView {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  Time log_time;
  Time publish_time;
  std::span<const std::byte> data;
};

struct McapReadResult {
  std::uint64_t messages = 0;  // messages passed to the visitor
  std::uint64_t chunks = 0;    // chunks decoded
  // True when the data ended inside a record (a file cut short while it was written).
  bool truncated = false;
  // True when the end of the data section (DataEnd) was reached with everything before it valid.
  bool complete = false;
  bool crc_mismatch = false;  // a chunk (or the data section) failed its CRC check
  bool stopped_by_visitor = false;
  // File offset up to which records were complete and valid (linear read: end of the last good record).
  std::uint64_t valid_end_offset = 0;
  // Empty on success or visitor stop; otherwise why reading stopped.
  std::string error;
};

class McapReader {
 public:
  // Memory-maps `path`. Throws std::runtime_error naming the path if it cannot be read or has no
  // valid magic + Header.
  explicit McapReader(const std::filesystem::path& path, McapReaderOptions options = {});
  // Copies `bytes` (e.g. a fuzzer input). Throws std::runtime_error on bad magic/Header.
  explicit McapReader(std::span<const std::byte> bytes, McapReaderOptions options = {});
  ~McapReader();
  McapReader(const McapReader&) = delete;
  McapReader& operator=(const McapReader&) = delete;

  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::vector<McapSchema>& schemas() const { return schemas_; }
  const std::vector<McapChannel>& channels() const { return channels_; }
  const McapChannel* channel(std::uint16_t id) const;
  // Metadata records (from the summary's metadata indexes, or found by the scan without summary).
  const std::vector<McapMetadata>& metadata() const { return metadata_; }

  // True when a Footer pointed at a summary section that parsed and passed its CRC.
  bool has_summary() const { return has_summary_; }
  // The Statistics record of the summary, if there was one.
  const std::optional<McapStatistics>& statistics() const { return statistics_; }
  const std::vector<McapChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  // Why the summary was not used (empty when has_summary() or when the file simply has none).
  const std::string& summary_error() const { return summary_error_; }

  std::uint64_t size_bytes() const { return bytes_.size(); }

  // Visits every message in file order: data section records one by one, chunks decompressed and
  // CRC-checked. Stops at the first incomplete or invalid record, at DataEnd, or when `visit` returns
  // false.
  McapReadResult read_messages(const std::function<bool(const McapMessageView&)>& visit) const;

  // Visits every message in log_time order (ties in file order) using the summary's chunk indexes and
  // the message index records after each chunk. Requires has_summary(); otherwise returns at once with
  // an error. Stops at the first index entry or chunk that does not check out.
  McapReadResult read_messages_indexed(const std::function<bool(const McapMessageView&)>& visit) const;

 private:
  void open(const std::string& name);
  bool load_summary(std::string& error);
  void scan_data_section();

  McapReaderOptions options_;
  std::vector<std::byte> owned_;
  const std::byte* map_ = nullptr;
  std::size_t map_size_ = 0;
  std::span<const std::byte> bytes_;
  std::uint64_t data_start_ = 0;  // first record after the Header

  std::string profile_;
  std::string library_;
  std::vector<McapSchema> schemas_;
  std::vector<McapChannel> channels_;
  std::vector<McapMetadata> metadata_;
  bool has_summary_ = false;
  std::optional<McapStatistics> statistics_;
  std::vector<McapChunkIndex> chunk_indexes_;
  std::string summary_error_;
};

}  // namespace cairn
