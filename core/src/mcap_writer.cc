#include "cairn/core/mcap_writer.h"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include <lz4frame.h>
#include <zstd.h>

#include "cairn/core/crc32.h"
#include "cairn/core/mcap_format.h"

namespace cairn {
namespace {

// ---- explicit little-endian stores -------------------------------------------------------------

inline void store_u16(std::byte* p, std::uint16_t v) {
  p[0] = static_cast<std::byte>(v);
  p[1] = static_cast<std::byte>(v >> 8);
}
inline void store_u32(std::byte* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::byte>(v >> (8 * i));
}
inline void store_u64(std::byte* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) p[i] = static_cast<std::byte>(v >> (8 * i));
}
inline std::uint64_t to_timestamp(Time t) { return static_cast<std::uint64_t>(t.ns()); }

// Appends little-endian fields to a growing buffer; used off the per-message path.
class ByteSink {
 public:
  explicit ByteSink(std::vector<std::byte>& out) : out_(out) {}
  void u8(std::uint8_t v) { out_.push_back(static_cast<std::byte>(v)); }
  void u16(std::uint16_t v) { store_u16(grow(2), v); }
  void u32(std::uint32_t v) { store_u32(grow(4), v); }
  void u64(std::uint64_t v) { store_u64(grow(8), v); }
  void bytes(std::span<const std::byte> b) {
    if (!b.empty()) std::memcpy(grow(b.size()), b.data(), b.size());
  }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    bytes(std::as_bytes(std::span<const char>(s.data(), s.size())));
  }
  void string_map(const std::map<std::string, std::string>& m) {
    const std::size_t length_at = size();
    u32(0);
    for (const auto& [k, v] : m) {
      string(k);
      string(v);
    }
    patch_u32(length_at, static_cast<std::uint32_t>(size() - length_at - 4));
  }
  // Starts a record and returns the position to pass to end_record().
  std::size_t begin_record(McapOpcode op) {
    u8(static_cast<std::uint8_t>(op));
    const std::size_t at = size();
    u64(0);
    return at;
  }
  void end_record(std::size_t length_at) { store_u64(out_.data() + length_at, size() - length_at - 8); }
  void patch_u32(std::size_t at, std::uint32_t v) { store_u32(out_.data() + at, v); }
  std::size_t size() const { return out_.size(); }

 private:
  std::byte* grow(std::size_t n) {
    const std::size_t at = out_.size();
    out_.resize(at + n);
    return out_.data() + at;
  }
  std::vector<std::byte>& out_;
};

struct ZstdCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};

iovec make_iov(const std::byte* p, std::size_t n) {
  return iovec{const_cast<void*>(static_cast<const void*>(p)), n};
}

}  // namespace

struct McapWriter::Impl {
  struct ChannelState {
    McapChannel info;
    std::uint32_t next_sequence = 0;
    std::uint64_t messages_on_disk = 0;
    // (log_time, offset of the message record in the open chunk's uncompressed records)
    std::vector<std::pair<std::uint64_t, std::uint64_t>> chunk_index;
  };

  McapWriterOptions options;
  std::string path;
  int fd = -1;
  bool closed = false;
  // Set when a failed write could not be rolled back; the file then only grows no more.
  bool broken = false;
  std::unique_ptr<ZSTD_CCtx, ZstdCtxDeleter> zstd;

  std::uint64_t file_offset = 0;
  std::uint32_t data_crc = 0;  // running CRC of every byte written before DataEnd

  std::vector<McapSchema> schemas;
  std::vector<ChannelState> channels;  // channel id = index + 1

  // Open chunk: uncompressed records in chunk_buf[0, chunk_len).
  std::vector<std::byte> chunk_buf;
  std::size_t chunk_len = 0;
  Time chunk_start_time;
  Time chunk_end_time;
  Time chunk_opened_at;  // monotonic_now() when its first message was added
  std::vector<std::uint16_t> chunk_channels;
  std::vector<std::byte> compressed_buf;
  std::vector<std::byte> index_buf;
  std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;

  // Summary material accumulated while recording.
  std::vector<std::byte> chunk_index_records;
  std::vector<std::byte> metadata_index_records;
  std::uint32_t chunk_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint64_t messages_on_disk = 0;
  bool have_time_range = false;
  Time file_start_time;
  Time file_end_time;

  std::uint64_t messages_accepted = 0;
  std::uint64_t write_errors = 0;

  // Writes every iovec fully at file_offset. On failure truncates the file back to file_offset so the
  // next record starts on a record boundary again.
  bool write_all(std::span<iovec> iov, bool in_data_section) {
    if (broken || fd < 0) return false;
    std::size_t total = 0;
    for (const iovec& v : iov) total += v.iov_len;
    std::array<iovec, 4> work{};
    if (iov.size() > work.size()) return false;
    std::copy(iov.begin(), iov.end(), work.begin());
    std::size_t first = 0;
    std::size_t remaining = total;
    while (remaining > 0) {
      while (first < iov.size() && work[first].iov_len == 0) ++first;
      const ssize_t n = ::writev(fd, work.data() + first, static_cast<int>(iov.size() - first));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        rollback();
        return false;
      }
      std::size_t advanced = static_cast<std::size_t>(n);
      remaining -= advanced;
      while (advanced > 0) {
        const std::size_t take = std::min(advanced, work[first].iov_len);
        work[first].iov_base = static_cast<char*>(work[first].iov_base) + take;
        work[first].iov_len -= take;
        advanced -= take;
        if (work[first].iov_len == 0) ++first;
      }
    }
    if (in_data_section) {
      for (const iovec& v : iov) {
        data_crc = crc32_ieee(std::span<const std::byte>(static_cast<const std::byte*>(v.iov_base), v.iov_len), data_crc);
      }
    }
    file_offset += total;
    return true;
  }

  bool write_buffer(const std::vector<std::byte>& b, bool in_data_section) {
    std::array<iovec, 1> iov{make_iov(b.data(), b.size())};
    return write_all(iov, in_data_section);
  }

  void rollback() {
    const auto offset = static_cast<off_t>(file_offset);
    if (::ftruncate(fd, offset) != 0 || ::lseek(fd, offset, SEEK_SET) != offset) broken = true;
  }

  void ensure_chunk_capacity(std::size_t extra) {
    const std::size_t needed = chunk_len + extra;
    if (needed <= chunk_buf.size()) return;
    chunk_buf.resize(std::max({needed, chunk_buf.size() * 2, std::size_t{64} << 10}));
  }

  // Compresses chunk_buf into compressed_buf; falls back to storing the records uncompressed when the
  // compressor fails. Returns the stored bytes and sets `name` to the MCAP compression string.
  std::span<const std::byte> compress_chunk(const char*& name) {
    const std::span<const std::byte> raw(chunk_buf.data(), chunk_len);
    name = "";
    if (options.compression == McapCompression::kZstd) {
      const std::size_t bound = ZSTD_compressBound(raw.size());
      if (compressed_buf.size() < bound) compressed_buf.resize(bound);
      const std::size_t n = ZSTD_compress2(zstd.get(), compressed_buf.data(), compressed_buf.size(), raw.data(), raw.size());
      if (ZSTD_isError(n)) return raw;
      name = "zstd";
      return {compressed_buf.data(), n};
    }
    if (options.compression == McapCompression::kLz4) {
      LZ4F_preferences_t prefs;
      std::memset(&prefs, 0, sizeof(prefs));
      prefs.frameInfo.contentSize = raw.size();
      const std::size_t bound = LZ4F_compressFrameBound(raw.size(), &prefs);
      if (compressed_buf.size() < bound) compressed_buf.resize(bound);
      const std::size_t n = LZ4F_compressFrame(compressed_buf.data(), compressed_buf.size(), raw.data(), raw.size(), &prefs);
      if (LZ4F_isError(n)) return raw;
      name = "lz4";
      return {compressed_buf.data(), n};
    }
    return raw;
  }

  void reset_chunk() {
    for (std::uint16_t id : chunk_channels) channels[id - 1].chunk_index.clear();
    chunk_channels.clear();
    chunk_len = 0;
  }

  bool flush_chunk() {
    if (chunk_len == 0) return true;
    const std::span<const std::byte> raw(chunk_buf.data(), chunk_len);
    const std::uint32_t crc = crc32_ieee(raw);
    const char* name = "";
    const std::span<const std::byte> stored = compress_chunk(name);
    const std::size_t name_len = std::strlen(name);

    // Chunk record prefix and fixed fields, up to and including the records length.
    std::array<std::byte, 64> head{};
    const std::uint64_t content_len = 8 + 8 + 8 + 4 + 4 + name_len + 8 + stored.size();
    head[0] = static_cast<std::byte>(McapOpcode::kChunk);
    store_u64(&head[1], content_len);
    store_u64(&head[9], to_timestamp(chunk_start_time));
    store_u64(&head[17], to_timestamp(chunk_end_time));
    store_u64(&head[25], chunk_len);
    store_u32(&head[33], crc);
    store_u32(&head[37], static_cast<std::uint32_t>(name_len));
    std::memcpy(&head[41], name, name_len);
    store_u64(&head[41 + name_len], stored.size());
    const std::size_t head_len = 49 + name_len;

    const std::uint64_t chunk_start = file_offset;
    const std::uint64_t chunk_record_len = kMcapRecordPrefixBytes + content_len;

    // One Message Index record per channel in the chunk, by channel id.
    std::sort(chunk_channels.begin(), chunk_channels.end());
    index_buf.clear();
    index_offsets.clear();
    for (std::uint16_t id : chunk_channels) {
      auto& entries = channels[id - 1].chunk_index;
      if (!std::is_sorted(entries.begin(), entries.end())) std::sort(entries.begin(), entries.end());
      index_offsets.emplace_back(id, chunk_start + chunk_record_len + index_buf.size());
      const std::size_t at = index_buf.size();
      const std::size_t array_bytes = entries.size() * 16;
      index_buf.resize(at + kMcapRecordPrefixBytes + 6 + array_bytes);
      std::byte* p = index_buf.data() + at;
      p[0] = static_cast<std::byte>(McapOpcode::kMessageIndex);
      store_u64(p + 1, 6 + array_bytes);
      store_u16(p + 9, id);
      store_u32(p + 11, static_cast<std::uint32_t>(array_bytes));
      p += 15;
      for (const auto& [log_time, offset] : entries) {
        store_u64(p, log_time);
        store_u64(p + 8, offset);
        p += 16;
      }
    }

    std::array<iovec, 3> iov{make_iov(head.data(), head_len), make_iov(stored.data(), stored.size()),
                             make_iov(index_buf.data(), index_buf.size())};
    if (!write_all(iov, true)) {
      ++write_errors;
      reset_chunk();
      return false;
    }

    ByteSink s(chunk_index_records);
    const std::size_t len_at = s.begin_record(McapOpcode::kChunkIndex);
    s.u64(to_timestamp(chunk_start_time));
    s.u64(to_timestamp(chunk_end_time));
    s.u64(chunk_start);
    s.u64(chunk_record_len);
    s.u32(static_cast<std::uint32_t>(index_offsets.size() * 10));
    for (const auto& [id, offset] : index_offsets) {
      s.u16(id);
      s.u64(offset);
    }
    s.u64(index_buf.size());
    s.string(name);
    s.u64(stored.size());
    s.u64(chunk_len);
    s.end_record(len_at);

    for (std::uint16_t id : chunk_channels) {
      ChannelState& c = channels[id - 1];
      c.messages_on_disk += c.chunk_index.size();
      messages_on_disk += c.chunk_index.size();
    }
    if (!have_time_range) {
      file_start_time = chunk_start_time;
      file_end_time = chunk_end_time;
      have_time_range = true;
    } else {
      file_start_time = std::min(file_start_time, chunk_start_time);
      file_end_time = std::max(file_end_time, chunk_end_time);
    }
    ++chunk_count;
    reset_chunk();
    return true;
  }

  void write_record_or_throw(const std::vector<std::byte>& record, const char* what) {
    if (!write_buffer(record, true)) {
      ++write_errors;
      throw std::runtime_error("McapWriter: failed to write " + std::string(what) + " to '" + path + "': " + std::strerror(errno));
    }
  }

  void append_summary(std::vector<std::byte>& out, std::uint64_t summary_start) {
    ByteSink s(out);
    struct Group {
      McapOpcode opcode;
      std::uint64_t start;
      std::uint64_t length;
    };
    std::vector<Group> groups;
    auto group = [&](McapOpcode op, std::size_t begin) {
      if (s.size() > begin) groups.push_back({op, summary_start + begin, s.size() - begin});
    };

    std::size_t begin = s.size();
    for (const McapSchema& schema : schemas) {
      const std::size_t at = s.begin_record(McapOpcode::kSchema);
      s.u16(schema.id);
      s.string(schema.name);
      s.string(schema.encoding);
      s.u32(static_cast<std::uint32_t>(schema.data.size()));
      s.bytes(schema.data);
      s.end_record(at);
    }
    group(McapOpcode::kSchema, begin);

    begin = s.size();
    for (const ChannelState& c : channels) append_channel(s, c.info);
    group(McapOpcode::kChannel, begin);

    begin = s.size();
    {
      const std::size_t at = s.begin_record(McapOpcode::kStatistics);
      s.u64(messages_on_disk);
      s.u16(static_cast<std::uint16_t>(schemas.size()));
      s.u32(static_cast<std::uint32_t>(channels.size()));
      s.u32(0);  // attachments
      s.u32(metadata_count);
      s.u32(chunk_count);
      s.u64(have_time_range ? to_timestamp(file_start_time) : 0);
      s.u64(have_time_range ? to_timestamp(file_end_time) : 0);
      s.u32(static_cast<std::uint32_t>(channels.size() * 10));
      for (const ChannelState& c : channels) {
        s.u16(c.info.id);
        s.u64(c.messages_on_disk);
      }
      s.end_record(at);
    }
    group(McapOpcode::kStatistics, begin);

    begin = s.size();
    s.bytes(chunk_index_records);
    group(McapOpcode::kChunkIndex, begin);

    begin = s.size();
    s.bytes(metadata_index_records);
    group(McapOpcode::kMetadataIndex, begin);

    const std::uint64_t summary_offset_start = summary_start + s.size();
    for (const Group& g : groups) {
      const std::size_t at = s.begin_record(McapOpcode::kSummaryOffset);
      s.u8(static_cast<std::uint8_t>(g.opcode));
      s.u64(g.start);
      s.u64(g.length);
      s.end_record(at);
    }

    const std::size_t footer_at = s.begin_record(McapOpcode::kFooter);
    s.u64(summary_start);
    s.u64(summary_offset_start);
    s.end_record(footer_at);
    // The length patched above covers only the two offsets; the CRC field follows.
    store_u64(out.data() + footer_at, kMcapFooterContentBytes);
    const std::uint32_t summary_crc = crc32_ieee(std::span<const std::byte>(out.data(), out.size()));
    s.u32(summary_crc);
  }

  static void append_channel(ByteSink& s, const McapChannel& c) {
    const std::size_t at = s.begin_record(McapOpcode::kChannel);
    s.u16(c.id);
    s.u16(c.schema_id);
    s.string(c.topic);
    s.string(c.message_encoding);
    s.string_map(c.metadata);
    s.end_record(at);
  }
};

McapWriter::McapWriter(const std::filesystem::path& path, McapWriterOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  m.path = path.string();
  if (m.options.compression == McapCompression::kZstd) {
    m.zstd.reset(ZSTD_createCCtx());
    if (!m.zstd || ZSTD_isError(ZSTD_CCtx_setParameter(m.zstd.get(), ZSTD_c_compressionLevel, m.options.zstd_level))) {
      throw std::runtime_error("McapWriter: cannot create zstd compressor (level " + std::to_string(m.options.zstd_level) +
                               ") for '" + m.path + "'");
    }
  }
  m.fd = ::open(m.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (m.fd < 0) throw std::runtime_error("McapWriter: cannot open '" + m.path + "' for writing: " + std::strerror(errno));

  std::vector<std::byte> start(kMcapMagic.begin(), kMcapMagic.end());
  ByteSink s(start);
  const std::size_t at = s.begin_record(McapOpcode::kHeader);
  s.string(m.options.profile);
  s.string(m.options.library);
  s.end_record(at);
  if (!m.write_buffer(start, true)) {
    const int err = errno;
    ::close(m.fd);
    m.fd = -1;
    throw std::runtime_error("McapWriter: cannot write header to '" + m.path + "': " + std::strerror(err));
  }
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (...) {  // NOLINT(bugprone-empty-catch): a destructor must not throw
  }
}

std::uint16_t McapWriter::add_schema(std::string_view name, std::string_view encoding, std::span<const std::byte> data) {
  Impl& m = *impl_;
  if (m.closed) throw std::runtime_error("McapWriter: add_schema after close on '" + m.path + "'");
  if (m.schemas.size() >= 0xFFFFu) throw std::runtime_error("McapWriter: too many schemas in '" + m.path + "'");
  McapSchema schema;
  schema.id = static_cast<std::uint16_t>(m.schemas.size() + 1);
  schema.name = name;
  schema.encoding = encoding;
  schema.data.assign(data.begin(), data.end());

  std::vector<std::byte> record;
  ByteSink s(record);
  const std::size_t at = s.begin_record(McapOpcode::kSchema);
  s.u16(schema.id);
  s.string(schema.name);
  s.string(schema.encoding);
  s.u32(static_cast<std::uint32_t>(schema.data.size()));
  s.bytes(schema.data);
  s.end_record(at);
  m.write_record_or_throw(record, "schema record");
  m.schemas.push_back(std::move(schema));
  return m.schemas.back().id;
}

std::uint16_t McapWriter::add_channel(std::string_view topic, std::string_view message_encoding, std::uint16_t schema_id,
                                      const std::map<std::string, std::string>& metadata) {
  Impl& m = *impl_;
  if (m.closed) throw std::runtime_error("McapWriter: add_channel after close on '" + m.path + "'");
  if (schema_id > m.schemas.size()) {
    throw std::runtime_error("McapWriter: channel '" + std::string(topic) + "' names unknown schema id " +
                             std::to_string(schema_id) + " in '" + m.path + "'");
  }
  if (m.channels.size() >= 0xFFFFu) throw std::runtime_error("McapWriter: too many channels in '" + m.path + "'");
  Impl::ChannelState c;
  c.info.id = static_cast<std::uint16_t>(m.channels.size() + 1);
  c.info.schema_id = schema_id;
  c.info.topic = topic;
  c.info.message_encoding = message_encoding;
  c.info.metadata = metadata;

  std::vector<std::byte> record;
  ByteSink s(record);
  Impl::append_channel(s, c.info);
  m.write_record_or_throw(record, "channel record");
  m.channels.push_back(std::move(c));
  m.chunk_channels.reserve(m.channels.size());
  m.index_offsets.reserve(m.channels.size());
  return m.channels.back().info.id;
}

bool McapWriter::write(std::uint16_t channel_id, Time log_time, Time publish_time, std::span<const std::byte> data) {
  Impl& m = *impl_;
  if (m.closed || channel_id == 0 || channel_id > m.channels.size()) {
    ++m.write_errors;
    return false;
  }
  Impl::ChannelState& c = m.channels[channel_id - 1];
  const std::size_t record_len = kMcapRecordPrefixBytes + kMcapMessageHeaderBytes + data.size();
  m.ensure_chunk_capacity(record_len);
  if (m.chunk_len == 0) {
    m.chunk_start_time = log_time;
    m.chunk_end_time = log_time;
    m.chunk_opened_at = monotonic_now();
  } else {
    m.chunk_start_time = std::min(m.chunk_start_time, log_time);
    m.chunk_end_time = std::max(m.chunk_end_time, log_time);
  }
  std::byte* p = m.chunk_buf.data() + m.chunk_len;
  p[0] = static_cast<std::byte>(McapOpcode::kMessage);
  store_u64(p + 1, kMcapMessageHeaderBytes + data.size());
  store_u16(p + 9, channel_id);
  store_u32(p + 11, c.next_sequence++);
  store_u64(p + 15, to_timestamp(log_time));
  store_u64(p + 23, to_timestamp(publish_time));
  if (!data.empty()) std::memcpy(p + 31, data.data(), data.size());
  if (c.chunk_index.empty()) m.chunk_channels.push_back(channel_id);
  c.chunk_index.emplace_back(to_timestamp(log_time), m.chunk_len);
  m.chunk_len += record_len;
  ++m.messages_accepted;

  if (m.chunk_len >= m.options.chunk_size_bytes || monotonic_now() - m.chunk_opened_at >= m.options.chunk_max_duration) {
    return m.flush_chunk();
  }
  return true;
}

void McapWriter::add_metadata(std::string_view name, const std::map<std::string, std::string>& entries) {
  Impl& m = *impl_;
  if (m.closed) throw std::runtime_error("McapWriter: add_metadata after close on '" + m.path + "'");
  std::vector<std::byte> record;
  ByteSink s(record);
  const std::size_t at = s.begin_record(McapOpcode::kMetadata);
  s.string(name);
  s.string_map(entries);
  s.end_record(at);
  const std::uint64_t offset = m.file_offset;
  m.write_record_or_throw(record, "metadata record");

  ByteSink index(m.metadata_index_records);
  const std::size_t index_at = index.begin_record(McapOpcode::kMetadataIndex);
  index.u64(offset);
  index.u64(record.size());
  index.string(name);
  index.end_record(index_at);
  ++m.metadata_count;
}

bool McapWriter::flush_chunk() {
  if (impl_->closed) return impl_->chunk_len == 0;
  return impl_->flush_chunk();
}

bool McapWriter::flush_if_older_than(Duration max_age) {
  Impl& m = *impl_;
  if (m.closed || m.chunk_len == 0) return true;
  if (monotonic_now() - m.chunk_opened_at < max_age) return true;
  return m.flush_chunk();
}

bool McapWriter::poll() { return flush_if_older_than(impl_->options.chunk_max_duration); }

void McapWriter::close() {
  Impl& m = *impl_;
  if (m.closed) return;
  m.flush_chunk();
  m.closed = true;

  std::vector<std::byte> tail;
  ByteSink s(tail);
  const std::size_t at = s.begin_record(McapOpcode::kDataEnd);
  s.u32(0);
  s.end_record(at);
  store_u32(tail.data() + kMcapRecordPrefixBytes, m.data_crc);
  const std::uint64_t summary_start = m.file_offset + tail.size();
  std::vector<std::byte> summary;
  m.append_summary(summary, summary_start);
  tail.insert(tail.end(), summary.begin(), summary.end());
  tail.insert(tail.end(), kMcapMagic.begin(), kMcapMagic.end());
  if (!m.write_buffer(tail, false)) ++m.write_errors;
  if (m.fd >= 0) {
    if (::close(m.fd) != 0) ++m.write_errors;
    m.fd = -1;
  }
}

bool McapWriter::is_closed() const { return impl_->closed; }

McapWriter::Stats McapWriter::stats() const {
  const Impl& m = *impl_;
  return Stats{m.messages_accepted, m.chunk_count, m.file_offset, m.write_errors};
}

}  // namespace cairn
