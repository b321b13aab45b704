#pragma once
// The MCAP container format (major version 0, https://mcap.dev/spec) as cairn writes and reads it:
// magic bytes, record opcodes and the plain records shared by McapWriter and McapReader.
//
// Every record on disk is <opcode u8><content length u64><content>, all integers little-endian;
// strings are <u32 length><bytes>, maps and arrays <u32 byte length><entries>. MCAP timestamps are u64
// nanoseconds; cairn's Time is int64 ns on the same epoch and is stored by two's-complement cast.

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "cairn/core/time.h"

namespace cairn {

// 0x89 "MCAP" '0' "\r\n": starts and ends every file.
inline constexpr std::array<std::byte, 8> kMcapMagic = {
    std::byte{0x89}, std::byte{'M'}, std::byte{'C'}, std::byte{'A'},
    std::byte{'P'},  std::byte{'0'}, std::byte{'\r'}, std::byte{'\n'}};

enum class McapOpcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// opcode (1) + content length (8).
inline constexpr std::size_t kMcapRecordPrefixBytes = 9;
// Message content before the payload: channel u16, sequence u32, log_time u64, publish_time u64.
inline constexpr std::size_t kMcapMessageHeaderBytes = 22;
// Footer content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::size_t kMcapFooterContentBytes = 20;

struct McapSchema {
  std::uint16_t id = 0;  // 0 is reserved by MCAP for "no schema"
  std::string name;
  std::string encoding;
  std::vector<std::byte> data;
};

struct McapChannel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: the channel has no schema
  std::string topic;
  std::string message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMetadata {
  std::string name;
  std::map<std::string, std::string> entries;
};

struct McapStatistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  Time message_start_time;  // smallest log_time in the file (0 when there are no messages)
  Time message_end_time;    // largest log_time in the file (0 when there are no messages)
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

// Summary-section entry describing one chunk and where its message index records are.
struct McapChunkIndex {
  Time message_start_time;
  Time message_end_time;
  std::uint64_t chunk_start_offset = 0;  // file offset of the chunk record's opcode
  std::uint64_t chunk_length = 0;        // whole chunk record, prefix included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;  // channel -> file offset of its index
  std::uint64_t message_index_length = 0;  // bytes of message index records after the chunk
  std::string compression;                 // "", "zstd" or "lz4"
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

}  // namespace cairn
