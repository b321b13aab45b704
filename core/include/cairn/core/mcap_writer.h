#pragma once
// McapWriter: cairn's recorder output. Writes a chunked, indexed MCAP file (see mcap_format.h) straight
// to a file descriptor with ::write(), no stdio buffering, so that a process killed with SIGKILL leaves
// every chunk it had closed complete on disk; only the open chunk (at most chunk_max_duration old when
// poll() is called often enough) is lost.
//
// Layout written: magic, Header, then in the data section Schema/Channel/Metadata records as they are
// added and one Chunk per chunk followed by one Message Index record per channel present in it; close()
// appends DataEnd (with the data-section CRC), the summary (schemas, channels, statistics, chunk
// indexes, metadata indexes), Summary Offset records, the Footer (with the summary CRC) and the magic.
//
// Chunk closing: a chunk is closed and written when its uncompressed size reaches chunk_size_bytes,
// or when it is chunk_max_duration old by monotonic_now() since its first message was added. Age is
// checked on every write() and by poll(); a recorder that may go quiet must call poll() periodically
// (e.g. every 50-100 ms) so that the bound holds when no more messages arrive.
//
// Messages are stored in the order given; log_time may go backwards (chunk and file time ranges are
// true min/max). Sequence numbers are assigned per channel, starting at 0.
//
// Not thread-safe: one thread (the recorder) owns the writer.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "cairn/core/time.h"

namespace cairn {

enum class McapCompression { kNone, kZstd, kLz4 };

struct McapWriterOptions {
  std::string profile = "cairn";  // Header.profile
  std::string library = "cairn";  // Header.library
  McapCompression compression = McapCompression::kZstd;  // lz4 is the LZ4 frame format, as MCAP says
  int zstd_level = 1;                                     // used when compression == kZstd
  std::uint64_t chunk_size_bytes = 4 << 20;               // close a chunk at this uncompressed size
  Duration chunk_max_duration = Duration::milliseconds(500);  // ... or at this age (monotonic clock)
};

class McapWriter {
 public:
  struct Stats {
    std::uint64_t messages = 0;      // messages accepted by write() (in closed chunks or the open one)
    std::uint64_t chunks = 0;        // chunks written to the file
    std::uint64_t bytes_written = 0;  // bytes in the file so far
    std::uint64_t write_errors = 0;   // write() calls rejected (unknown channel, closed) + failed writes
  };

  // Creates/truncates `path` and writes magic + Header. Throws std::runtime_error naming the path when
  // the file cannot be opened or written, or when the compressor cannot be created.
  explicit McapWriter(const std::filesystem::path& path, McapWriterOptions options = {});
  // Calls close() if it was not called. Never throws.
  ~McapWriter();

  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Registers a schema and writes its record to the data section now. Returns its id (1, 2, ...).
  // Throws std::runtime_error on I/O error, after close(), or past 65535 schemas.
  std::uint16_t add_schema(std::string_view name, std::string_view encoding, std::span<const std::byte> data);

  // Registers a channel (schema_id 0 = no schema, else an id from add_schema) and writes its record now.
  // Returns its id (1, 2, ...). Throws std::runtime_error on unknown schema, I/O error, after close().
  std::uint16_t add_channel(std::string_view topic, std::string_view message_encoding, std::uint16_t schema_id,
                            const std::map<std::string, std::string>& metadata = {});

  // Hot path. Appends one message to the open chunk and closes the chunk when it is full or old enough.
  // No allocation once the chunk buffers have grown to the chunk size. Returns false (and counts it in
  // write_errors) on an unknown channel, after close(), or when writing a closed chunk failed; after a
  // failed chunk write the file is truncated back to its last complete record and recording goes on.
  bool write(std::uint16_t channel_id, Time log_time, Time publish_time, std::span<const std::byte> data);

  // Writes a Metadata record now (it is indexed in the summary). Throws std::runtime_error on I/O error
  // or after close().
  void add_metadata(std::string_view name, const std::map<std::string, std::string>& entries);

  // Closes the open chunk (if any) and writes it and its message indexes. False on I/O error.
  bool flush_chunk();
  // Flushes the open chunk when its first message was added at least `max_age` ago (monotonic clock).
  // True when nothing had to be written or the write succeeded.
  bool flush_if_older_than(Duration max_age);
  // flush_if_older_than(options.chunk_max_duration): call this periodically from the recorder thread.
  bool poll();

  // Last chunk, DataEnd, summary, summary offsets, footer, magic; then closes the fd. Idempotent. I/O
  // errors are counted in write_errors (the data section already on disk stays readable).
  void close();
  bool is_closed() const;

  Stats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cairn
