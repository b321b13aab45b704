#include "cairn/core/mcap_reader.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <memory>
#include <queue>
#include <stdexcept>
#include <string_view>
#include <utility>

#include <lz4frame.h>
#include <zstd.h>

#include "cairn/core/crc32.h"

namespace cairn {
namespace {

// ---- bounds-checked little-endian parsing ------------------------------------------------------

// Reads fields from a byte span; any read past the end sets a sticky failure and yields zeros, so a
// parser checks ok() once at the end.
class Cursor {
 public:
  explicit Cursor(std::span<const std::byte> bytes) : bytes_(bytes) {}

  std::uint8_t u8() { return static_cast<std::uint8_t>(take_le(1)); }
  std::uint16_t u16() { return static_cast<std::uint16_t>(take_le(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(take_le(4)); }
  std::uint64_t u64() { return take_le(8); }
  Time time() { return Time::from_ns(static_cast<std::int64_t>(u64())); }

  std::span<const std::byte> bytes(std::uint64_t n) {
    if (!ok_ || n > remaining()) {
      ok_ = false;
      return {};
    }
    const auto out = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return out;
  }
  std::span<const std::byte> rest() { return bytes(remaining()); }
  std::string_view string_view() {
    const auto b = bytes(u32());
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  std::string string() { return std::string(string_view()); }

  std::map<std::string, std::string> string_map() {
    std::map<std::string, std::string> out;
    Cursor entries(bytes(u32()));
    while (ok_ && entries.ok() && entries.remaining() > 0) {
      std::string key = entries.string();
      std::string value = entries.string();
      if (entries.ok()) out.insert_or_assign(std::move(key), std::move(value));
    }
    if (!entries.ok()) ok_ = false;
    return out;
  }

  bool ok() const { return ok_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  std::uint64_t take_le(std::size_t n) {
    if (!ok_ || n > remaining()) {
      ok_ = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(bytes_[pos_ + i]) << (8 * i);
    pos_ += n;
    return v;
  }

  std::span<const std::byte> bytes_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

struct Record {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;  // of the opcode within the buffer being walked
  std::uint64_t length = 0;  // whole record, prefix included
  std::span<const std::byte> content;
};

// The record starting at `pos`, or nullopt when the buffer ends inside it.
std::optional<Record> record_at(std::span<const std::byte> buf, std::uint64_t pos) {
  if (pos > buf.size() || buf.size() - pos < kMcapRecordPrefixBytes) return std::nullopt;
  Cursor c(buf.subspan(static_cast<std::size_t>(pos)));
  Record r;
  r.opcode = c.u8();
  const std::uint64_t content_len = c.u64();
  if (content_len > c.remaining()) return std::nullopt;
  r.offset = pos;
  r.content = c.bytes(content_len);
  r.length = kMcapRecordPrefixBytes + content_len;
  return r;
}

bool is_opcode(const Record& r, McapOpcode op) { return r.opcode == static_cast<std::uint8_t>(op); }

bool parse_schema(std::span<const std::byte> content, McapSchema& out) {
  Cursor c(content);
  out.id = c.u16();
  out.name = c.string();
  out.encoding = c.string();
  const auto data = c.bytes(c.u32());
  out.data.assign(data.begin(), data.end());
  return c.ok();
}

bool parse_channel(std::span<const std::byte> content, McapChannel& out) {
  Cursor c(content);
  out.id = c.u16();
  out.schema_id = c.u16();
  out.topic = c.string();
  out.message_encoding = c.string();
  out.metadata = c.string_map();
  return c.ok();
}

bool parse_message(std::span<const std::byte> content, McapMessageView& out) {
  Cursor c(content);
  out.channel_id = c.u16();
  out.sequence = c.u32();
  out.log_time = c.time();
  out.publish_time = c.time();
  out.data = c.rest();
  return c.ok();
}

bool parse_metadata(std::span<const std::byte> content, McapMetadata& out) {
  Cursor c(content);
  out.name = c.string();
  out.entries = c.string_map();
  return c.ok();
}

struct ChunkView {
  Time start_time;
  Time end_time;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t uncompressed_crc = 0;
  std::string_view compression;
  std::span<const std::byte> records;
};

bool parse_chunk(std::span<const std::byte> content, ChunkView& out) {
  Cursor c(content);
  out.start_time = c.time();
  out.end_time = c.time();
  out.uncompressed_size = c.u64();
  out.uncompressed_crc = c.u32();
  out.compression = c.string_view();
  out.records = c.bytes(c.u64());
  return c.ok();
}

bool parse_chunk_index(std::span<const std::byte> content, McapChunkIndex& out) {
  Cursor c(content);
  out.message_start_time = c.time();
  out.message_end_time = c.time();
  out.chunk_start_offset = c.u64();
  out.chunk_length = c.u64();
  Cursor offsets(c.bytes(c.u32()));
  while (c.ok() && offsets.ok() && offsets.remaining() > 0) {
    const std::uint16_t channel = offsets.u16();
    const std::uint64_t offset = offsets.u64();
    if (offsets.ok()) out.message_index_offsets[channel] = offset;
  }
  out.message_index_length = c.u64();
  out.compression = c.string();
  out.compressed_size = c.u64();
  out.uncompressed_size = c.u64();
  return c.ok() && offsets.ok();
}

bool parse_statistics(std::span<const std::byte> content, McapStatistics& out) {
  Cursor c(content);
  out.message_count = c.u64();
  out.schema_count = c.u16();
  out.channel_count = c.u32();
  out.attachment_count = c.u32();
  out.metadata_count = c.u32();
  out.chunk_count = c.u32();
  out.message_start_time = c.time();
  out.message_end_time = c.time();
  Cursor counts(c.bytes(c.u32()));
  while (c.ok() && counts.ok() && counts.remaining() > 0) {
    const std::uint16_t channel = counts.u16();
    const std::uint64_t count = counts.u64();
    if (counts.ok()) out.channel_message_counts[channel] = count;
  }
  return c.ok() && counts.ok();
}

// ---- chunk decompression -----------------------------------------------------------------------

struct ZstdDctxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};
struct Lz4DctxDeleter {
  void operator()(LZ4F_dctx* d) const { LZ4F_freeDecompressionContext(d); }
};

// Decompression state reused across the chunks of one read call.
class ChunkDecoder {
 public:
  explicit ChunkDecoder(const McapReaderOptions& options) : options_(options) {}

  // Decodes `chunk` into `storage` when compressed, returning its uncompressed records in `records`.
  // Checks the CRC when asked. Sets `crc_mismatch` for a CRC failure. Returns an empty string on
  // success, else the reason.
  std::string decode(const ChunkView& chunk, std::vector<std::byte>& storage, std::span<const std::byte>& records,
                     bool& crc_mismatch) {
    crc_mismatch = false;
    const std::uint64_t usize = chunk.uncompressed_size;
    const std::uint64_t csize = chunk.records.size();
    if (usize > options_.max_chunk_uncompressed_bytes) {
      return "chunk uncompressed size " + std::to_string(usize) + " exceeds the limit";
    }
    if (chunk.compression.empty()) {
      if (usize != csize) return "uncompressed chunk size mismatch";
      records = chunk.records;
    } else if (usize == 0 && csize == 0) {
      records = {};
    } else if (chunk.compression == "zstd") {
      // A zstd block of at least 4 bytes expands to at most 128 KiB (RLE); reject claims beyond that.
      if (usize > (csize / 4 + 1) * (std::uint64_t{128} << 10)) return "implausible zstd chunk size";
      const unsigned long long declared = ZSTD_getFrameContentSize(chunk.records.data(), chunk.records.size());
      if (declared == ZSTD_CONTENTSIZE_ERROR) return "invalid zstd frame";
      if (declared != ZSTD_CONTENTSIZE_UNKNOWN && declared != usize) return "zstd frame size mismatch";
      if (!zstd_) zstd_.reset(ZSTD_createDCtx());
      if (!zstd_) return "cannot create zstd decompressor";
      storage.resize(static_cast<std::size_t>(usize));
      const std::size_t n = ZSTD_decompressDCtx(zstd_.get(), storage.data(), storage.size(), chunk.records.data(),
                                                chunk.records.size());
      if (ZSTD_isError(n) || n != usize) return "zstd decompression failed";
      records = {storage.data(), storage.size()};
    } else if (chunk.compression == "lz4") {
      // An LZ4 sequence expands at most ~255x.
      if (usize > csize * 256 + 1024) return "implausible lz4 chunk size";
      if (!lz4_) {
        LZ4F_dctx* d = nullptr;
        if (LZ4F_isError(LZ4F_createDecompressionContext(&d, LZ4F_VERSION))) return "cannot create lz4 decompressor";
        lz4_.reset(d);
      }
      LZ4F_resetDecompressionContext(lz4_.get());
      storage.resize(static_cast<std::size_t>(usize));
      std::size_t out_pos = 0;
      std::size_t in_pos = 0;
      bool finished = false;
      while (!finished) {
        std::size_t out_n = storage.size() - out_pos;
        std::size_t in_n = chunk.records.size() - in_pos;
        const std::size_t hint = LZ4F_decompress(lz4_.get(), storage.data() + out_pos, &out_n,
                                                 chunk.records.data() + in_pos, &in_n, nullptr);
        if (LZ4F_isError(hint)) return "lz4 decompression failed";
        out_pos += out_n;
        in_pos += in_n;
        if (hint == 0) finished = true;
        else if (out_n == 0 && in_n == 0) return "lz4 frame does not match the chunk sizes";
      }
      if (out_pos != usize) return "lz4 chunk size mismatch";
      records = {storage.data(), storage.size()};
    } else {
      return "unsupported chunk compression '" + std::string(chunk.compression) + "'";
    }
    if (options_.verify_crcs && chunk.uncompressed_crc != 0 && crc32_ieee(records) != chunk.uncompressed_crc) {
      crc_mismatch = true;
      return "chunk CRC mismatch";
    }
    return {};
  }

 private:
  const McapReaderOptions& options_;
  std::unique_ptr<ZSTD_DCtx, ZstdDctxDeleter> zstd_;
  std::unique_ptr<LZ4F_dctx, Lz4DctxDeleter> lz4_;
};

template <typename T>
void add_unique_by_id(std::vector<T>& list, T item) {
  for (const T& existing : list) {
    if (existing.id == item.id) return;
  }
  list.push_back(std::move(item));
}

}  // namespace

// ---- construction ------------------------------------------------------------------------------

McapReader::McapReader(const std::filesystem::path& path, McapReaderOptions options) : options_(options) {
  const std::string name = path.string();
  const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error("McapReader: cannot open '" + name + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::runtime_error("McapReader: cannot stat '" + name + "': " + std::strerror(err));
  }
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > 0) {
    void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (p == MAP_FAILED) {
      const int err = errno;
      ::close(fd);
      throw std::runtime_error("McapReader: cannot map '" + name + "': " + std::strerror(err));
    }
    map_ = static_cast<const std::byte*>(p);
    map_size_ = size;
    bytes_ = {map_, map_size_};
  }
  ::close(fd);
  try {
    open(name);
  } catch (...) {
    if (map_ != nullptr) ::munmap(const_cast<std::byte*>(map_), map_size_);
    map_ = nullptr;
    throw;
  }
}

McapReader::McapReader(std::span<const std::byte> bytes, McapReaderOptions options)
    : options_(options), owned_(bytes.begin(), bytes.end()) {
  bytes_ = {owned_.data(), owned_.size()};
  open("<memory>");
}

McapReader::~McapReader() {
  if (map_ != nullptr) ::munmap(const_cast<std::byte*>(map_), map_size_);
}

void McapReader::open(const std::string& name) {
  if (bytes_.size() < kMcapMagic.size() || !std::equal(kMcapMagic.begin(), kMcapMagic.end(), bytes_.begin())) {
    throw std::runtime_error("McapReader: '" + name + "' is not an MCAP file (bad magic)");
  }
  const auto header = record_at(bytes_, kMcapMagic.size());
  if (!header || !is_opcode(*header, McapOpcode::kHeader)) {
    throw std::runtime_error("McapReader: '" + name + "' has no valid MCAP header record");
  }
  Cursor c(header->content);
  profile_ = c.string();
  library_ = c.string();
  if (!c.ok()) throw std::runtime_error("McapReader: '" + name + "' has a malformed MCAP header record");
  data_start_ = header->offset + header->length;

  std::string error;
  if (load_summary(error)) {
    has_summary_ = true;
  } else {
    summary_error_ = error;
    schemas_.clear();
    channels_.clear();
    metadata_.clear();
    statistics_.reset();
    chunk_indexes_.clear();
    scan_data_section();
  }
  std::sort(channels_.begin(), channels_.end(), [](const McapChannel& a, const McapChannel& b) { return a.id < b.id; });
  std::sort(schemas_.begin(), schemas_.end(), [](const McapSchema& a, const McapSchema& b) { return a.id < b.id; });
}

const McapChannel* McapReader::channel(std::uint16_t id) const {
  const auto it = std::lower_bound(channels_.begin(), channels_.end(), id,
                                   [](const McapChannel& c, std::uint16_t v) { return c.id < v; });
  return it != channels_.end() && it->id == id ? &*it : nullptr;
}

// Footer + trailing magic -> summary records. False with `error` empty when the file has no summary
// (or no footer at all, as after a crash); false with `error` set when it has a broken one.
bool McapReader::load_summary(std::string& error) {
  const std::uint64_t size = bytes_.size();
  const std::uint64_t footer_len = kMcapRecordPrefixBytes + kMcapFooterContentBytes;
  if (size < data_start_ + footer_len + kMcapMagic.size()) return false;
  if (!std::equal(kMcapMagic.begin(), kMcapMagic.end(), bytes_.end() - static_cast<std::ptrdiff_t>(kMcapMagic.size()))) {
    return false;
  }
  const std::uint64_t footer_pos = size - kMcapMagic.size() - footer_len;
  const auto footer = record_at(bytes_, footer_pos);
  if (!footer || !is_opcode(*footer, McapOpcode::kFooter) || footer->length != footer_len) {
    error = "no footer record before the trailing magic";
    return false;
  }
  Cursor fc(footer->content);
  const std::uint64_t summary_start = fc.u64();
  const std::uint64_t summary_offset_start = fc.u64();
  const std::uint32_t summary_crc = fc.u32();
  if (summary_start == 0) return false;
  if (summary_start < data_start_ || summary_start > footer_pos ||
      (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_pos))) {
    error = "footer offsets out of range";
    return false;
  }
  if (summary_crc != 0 && options_.verify_crcs) {
    const auto covered = bytes_.subspan(static_cast<std::size_t>(summary_start),
                                        static_cast<std::size_t>(footer_pos + kMcapRecordPrefixBytes + 16 - summary_start));
    if (crc32_ieee(covered) != summary_crc) {
      error = "summary CRC mismatch";
      return false;
    }
  }
  const std::uint64_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_pos;
  const auto summary = bytes_.subspan(0, static_cast<std::size_t>(summary_end));
  std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_locations;
  for (std::uint64_t pos = summary_start; pos < summary_end;) {
    const auto r = record_at(summary, pos);
    if (!r) {
      error = "summary record at offset " + std::to_string(pos) + " is incomplete";
      return false;
    }
    bool ok = true;
    switch (static_cast<McapOpcode>(r->opcode)) {
      case McapOpcode::kSchema: {
        McapSchema s;
        ok = parse_schema(r->content, s);
        if (ok && s.id != 0) add_unique_by_id(schemas_, std::move(s));
        break;
      }
      case McapOpcode::kChannel: {
        McapChannel ch;
        ok = parse_channel(r->content, ch);
        if (ok) add_unique_by_id(channels_, std::move(ch));
        break;
      }
      case McapOpcode::kStatistics: {
        McapStatistics st;
        ok = parse_statistics(r->content, st);
        if (ok) statistics_ = std::move(st);
        break;
      }
      case McapOpcode::kChunkIndex: {
        McapChunkIndex ci;
        ok = parse_chunk_index(r->content, ci);
        if (ok) chunk_indexes_.push_back(std::move(ci));
        break;
      }
      case McapOpcode::kMetadataIndex: {
        Cursor c(r->content);
        const std::uint64_t offset = c.u64();
        const std::uint64_t length = c.u64();
        ok = c.ok();
        if (ok) metadata_locations.emplace_back(offset, length);
        break;
      }
      default:
        break;  // attachment indexes, unknown records: skipped
    }
    if (!ok) {
      error = "malformed summary record at offset " + std::to_string(pos);
      return false;
    }
    pos += r->length;
  }
  for (const auto& [offset, length] : metadata_locations) {
    const auto r = record_at(bytes_, offset);
    McapMetadata md;
    if (!r || !is_opcode(*r, McapOpcode::kMetadata) || r->length != length || !parse_metadata(r->content, md)) {
      error = "metadata index points at no metadata record (offset " + std::to_string(offset) + ")";
      return false;
    }
    metadata_.push_back(std::move(md));
  }
  return true;
}

// Without a usable summary: one pass over the data section for schemas, channels and metadata.
void McapReader::scan_data_section() {
  ChunkDecoder decoder(options_);
  std::vector<std::byte> storage;
  auto take_definition = [this](const Record& r) {
    if (is_opcode(r, McapOpcode::kSchema)) {
      McapSchema s;
      if (parse_schema(r.content, s) && s.id != 0) add_unique_by_id(schemas_, std::move(s));
    } else if (is_opcode(r, McapOpcode::kChannel)) {
      McapChannel ch;
      if (parse_channel(r.content, ch)) add_unique_by_id(channels_, std::move(ch));
    }
  };
  for (std::uint64_t pos = data_start_; pos < bytes_.size();) {
    const auto r = record_at(bytes_, pos);
    if (!r || r->opcode == 0 || is_opcode(*r, McapOpcode::kDataEnd) || is_opcode(*r, McapOpcode::kFooter)) return;
    if (is_opcode(*r, McapOpcode::kMetadata)) {
      McapMetadata md;
      if (parse_metadata(r->content, md)) metadata_.push_back(std::move(md));
    } else if (is_opcode(*r, McapOpcode::kChunk)) {
      ChunkView chunk;
      std::span<const std::byte> records;
      bool crc_mismatch = false;
      if (!parse_chunk(r->content, chunk) || !decoder.decode(chunk, storage, records, crc_mismatch).empty()) return;
      for (std::uint64_t p = 0; p < records.size();) {
        const auto inner = record_at(records, p);
        if (!inner) break;
        take_definition(*inner);
        p += inner->length;
      }
    } else {
      take_definition(*r);
    }
    pos += r->length;
  }
}

// ---- linear read -------------------------------------------------------------------------------

McapReadResult McapReader::read_messages(const std::function<bool(const McapMessageView&)>& visit) const {
  McapReadResult result;
  ChunkDecoder decoder(options_);
  std::vector<std::byte> storage;
  std::uint64_t pos = data_start_;
  result.valid_end_offset = pos;
  McapMessageView view;

  while (true) {
    if (pos >= bytes_.size()) {
      result.truncated = true;
      result.error = "file ends before the DataEnd record";
      return result;
    }
    const auto r = record_at(bytes_, pos);
    if (!r) {
      result.truncated = true;
      result.error = "incomplete record at offset " + std::to_string(pos);
      return result;
    }
    const std::string at = " at offset " + std::to_string(pos);
    switch (static_cast<McapOpcode>(r->opcode)) {
      case McapOpcode::kMessage:
        if (!parse_message(r->content, view)) {
          result.error = "malformed message record" + at;
          return result;
        }
        ++result.messages;
        if (!visit(view)) {
          result.stopped_by_visitor = true;
          return result;
        }
        break;
      case McapOpcode::kChunk: {
        ChunkView chunk;
        std::span<const std::byte> records;
        if (!parse_chunk(r->content, chunk)) {
          result.error = "malformed chunk record" + at;
          return result;
        }
        const std::string why = decoder.decode(chunk, storage, records, result.crc_mismatch);
        if (!why.empty()) {
          result.error = why + at;
          return result;
        }
        for (std::uint64_t p = 0; p < records.size();) {
          const auto inner = record_at(records, p);
          if (!inner) {
            result.error = "incomplete record inside the chunk" + at;
            return result;
          }
          if (is_opcode(*inner, McapOpcode::kMessage)) {
            if (!parse_message(inner->content, view)) {
              result.error = "malformed message inside the chunk" + at;
              return result;
            }
            ++result.messages;
            if (!visit(view)) {
              result.stopped_by_visitor = true;
              return result;
            }
          }
          p += inner->length;
        }
        ++result.chunks;
        break;
      }
      case McapOpcode::kDataEnd: {
        Cursor c(r->content);
        const std::uint32_t data_crc = c.u32();
        if (c.ok() && data_crc != 0 && options_.verify_crcs &&
            crc32_ieee(bytes_.subspan(0, static_cast<std::size_t>(pos))) != data_crc) {
          result.crc_mismatch = true;
          result.error = "data section CRC mismatch";
          return result;
        }
        result.complete = true;
        result.valid_end_offset = pos + r->length;
        return result;
      }
      case McapOpcode::kFooter:
        // A file without DataEnd (allowed by older writers): the data section ends at the footer.
        result.complete = true;
        return result;
      default:
        if (r->opcode == 0) {
          result.error = "invalid record opcode 0" + at;
          return result;
        }
        break;  // schemas, channels, message indexes, metadata, attachments, unknown: not messages
    }
    pos += r->length;
    result.valid_end_offset = pos;
  }
}

// ---- indexed read ------------------------------------------------------------------------------

McapReadResult McapReader::read_messages_indexed(const std::function<bool(const McapMessageView&)>& visit) const {
  McapReadResult result;
  if (!has_summary_) {
    result.error = "file has no summary (no chunk indexes)";
    return result;
  }
  struct LoadedChunk {
    std::vector<std::byte> storage;
    std::span<const std::byte> records;
    std::uint64_t pending = 0;
  };
  struct Entry {
    Time log_time;
    std::uint64_t chunk_offset;
    std::uint64_t record_offset;
    std::size_t slot;
    std::uint16_t channel;
  };
  auto later = [](const Entry& a, const Entry& b) {
    if (a.log_time != b.log_time) return a.log_time > b.log_time;
    if (a.chunk_offset != b.chunk_offset) return a.chunk_offset > b.chunk_offset;
    return a.record_offset > b.record_offset;
  };
  std::priority_queue<Entry, std::vector<Entry>, decltype(later)> heap(later);

  std::vector<std::size_t> order(chunk_indexes_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [this](std::size_t a, std::size_t b) {
    const McapChunkIndex& x = chunk_indexes_[a];
    const McapChunkIndex& y = chunk_indexes_[b];
    if (x.message_start_time != y.message_start_time) return x.message_start_time < y.message_start_time;
    return x.chunk_start_offset < y.chunk_start_offset;
  });

  ChunkDecoder decoder(options_);
  std::vector<LoadedChunk> slots;
  std::vector<std::size_t> free_slots;

  // Decodes one chunk and pushes its message index entries; empty string on success.
  auto load = [&](const McapChunkIndex& ci) -> std::string {
    const std::string at = " (chunk at offset " + std::to_string(ci.chunk_start_offset) + ")";
    const auto r = record_at(bytes_, ci.chunk_start_offset);
    ChunkView chunk;
    if (!r || !is_opcode(*r, McapOpcode::kChunk) || r->length != ci.chunk_length || !parse_chunk(r->content, chunk)) {
      return "chunk index points at no chunk record" + at;
    }
    std::size_t slot;
    if (!free_slots.empty()) {
      slot = free_slots.back();
      free_slots.pop_back();
    } else {
      slot = slots.size();
      slots.emplace_back();
    }
    LoadedChunk& loaded = slots[slot];
    const std::string why = decoder.decode(chunk, loaded.storage, loaded.records, result.crc_mismatch);
    if (!why.empty()) return why + at;
    ++result.chunks;
    loaded.pending = 0;
    if (ci.message_index_offsets.empty()) {
      // A writer that left out message indexes: index the chunk by walking it.
      for (std::uint64_t p = 0; p < loaded.records.size();) {
        const auto inner = record_at(loaded.records, p);
        if (!inner) return "incomplete record inside the chunk" + at;
        McapMessageView m;
        if (is_opcode(*inner, McapOpcode::kMessage) && parse_message(inner->content, m)) {
          heap.push(Entry{m.log_time, ci.chunk_start_offset, p, slot, m.channel_id});
          ++loaded.pending;
        }
        p += inner->length;
      }
    }
    for (const auto& [channel, offset] : ci.message_index_offsets) {
      const auto mi = record_at(bytes_, offset);
      if (!mi || !is_opcode(*mi, McapOpcode::kMessageIndex)) return "chunk index points at no message index" + at;
      Cursor c(mi->content);
      const std::uint16_t index_channel = c.u16();
      Cursor entries(c.bytes(c.u32()));
      if (!c.ok() || index_channel != channel || entries.remaining() % 16 != 0) return "malformed message index" + at;
      while (entries.remaining() > 0) {
        const Time log_time = entries.time();
        const std::uint64_t record_offset = entries.u64();
        if (record_offset >= loaded.records.size()) return "message index offset outside the chunk" + at;
        heap.push(Entry{log_time, ci.chunk_start_offset, record_offset, slot, channel});
        ++loaded.pending;
      }
    }
    if (loaded.pending == 0) {
      loaded.storage = {};
      free_slots.push_back(slot);
    }
    return {};
  };

  std::size_t next = 0;
  McapMessageView view;
  while (true) {
    while (next < order.size() &&
           (heap.empty() || chunk_indexes_[order[next]].message_start_time <= heap.top().log_time)) {
      const std::string why = load(chunk_indexes_[order[next]]);
      if (!why.empty()) {
        result.error = why;
        return result;
      }
      ++next;
    }
    if (heap.empty()) break;
    const Entry e = heap.top();
    heap.pop();
    LoadedChunk& loaded = slots[e.slot];
    const auto r = record_at(loaded.records, e.record_offset);
    if (!r || !is_opcode(*r, McapOpcode::kMessage) || !parse_message(r->content, view) || view.channel_id != e.channel ||
        view.log_time != e.log_time) {
      result.error = "message index entry does not match a message (chunk at offset " + std::to_string(e.chunk_offset) +
                     ", record offset " + std::to_string(e.record_offset) + ")";
      return result;
    }
    ++result.messages;
    if (!visit(view)) {
      result.stopped_by_visitor = true;
      return result;
    }
    if (--loaded.pending == 0) {
      loaded.storage = {};
      free_slots.push_back(e.slot);
    }
  }
  result.complete = true;
  result.valid_end_offset = bytes_.size();
  return result;
}

}  // namespace cairn
