#pragma once
// Reads UDP datagrams from a capture file (classic libpcap with µs or ns timestamps in either byte
// order, or pcapng) without libpcap. Link layers: Ethernet (with any number of 802.1Q / 802.1ad
// tags), Linux cooked SLL and SLL2, raw IP, BSD loopback (NULL). Network: IPv4 + UDP with fragment
// reassembly (Ouster 12608-byte packets arrive as several fragments). Everything else is skipped
// and counted by reason. Garbage never crashes the reader: a damaged file structure ends the
// iteration with an Error naming the byte offset, a cut-off last record counts as truncated.
// Not thread-safe; the payload span of a datagram is valid until the next call to next().

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cairn/core/result.h"
#include "cairn/core/time.h"
#include "cairn/drivers/pcap/ipv4_reassembler.h"

namespace cairn::drivers {

struct UdpDatagram {
  Time capture_time;  // record timestamp (the capture's wall clock, ns since its epoch)
  std::array<std::uint8_t, 4> src_ip{};
  std::array<std::uint8_t, 4> dst_ip{};
  std::uint16_t src_port = 0;
  std::uint16_t dst_port = 0;
  std::span<const std::byte> payload;  // UDP payload; valid until the next read
};

struct PcapStats {
  std::uint64_t frames = 0;            // records read
  std::uint64_t datagrams = 0;         // UDP datagrams delivered
  std::uint64_t fragments = 0;         // IPv4 fragments seen
  std::uint64_t reassembled = 0;       // datagrams rebuilt from fragments
  std::uint64_t skipped_non_ip = 0;    // not IPv4 (ARP, IPv6, unknown link type, ...)
  std::uint64_t skipped_non_udp = 0;   // IPv4 but not UDP (TCP, ICMP, ...)
  std::uint64_t skipped_truncated = 0; // frame shorter than its headers claim, or cut-off record
  std::uint64_t skipped_bad_fragment = 0;  // inconsistent fragments; also expired incomplete ones
  std::uint64_t skipped_bad_header = 0;    // malformed IPv4/UDP header fields
  std::uint64_t skipped_other_blocks = 0;  // pcapng blocks that carry no packet
  std::uint64_t ip_length_clamped = 0;     // IPv4 total length beyond the frame (old Velodyne position packets)
};

class PcapReader {
 public:
  // Opens a file; Error when it cannot be opened or its header is not pcap/pcapng.
  static Result<std::unique_ptr<PcapReader>> open(const std::string& path);
  // Reads from an in-memory capture (copied).
  static Result<std::unique_ptr<PcapReader>> from_memory(std::span<const std::byte> bytes);

  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  // Next UDP datagram; std::nullopt at the end; Error once on a damaged file structure (afterwards
  // nullopt).
  Result<std::optional<UdpDatagram>> next();
  // Calls `on_datagram` for every remaining datagram.
  Result<void> for_each(const std::function<void(const UdpDatagram&)>& on_datagram);

  const PcapStats& stats() const { return stats_; }
  bool is_pcapng() const { return pcapng_; }
  std::uint32_t link_type() const { return interfaces_.empty() ? 0 : interfaces_.front().link_type; }

 private:
  struct Interface {
    std::uint32_t link_type = 0;
    std::int64_t ts_units_per_second = 1'000'000;
    bool ts_power_of_two = false;
    std::uint8_t ts_exponent = 6;
  };
  enum class FrameOutcome : std::uint8_t { kDatagram, kSkipped };

  PcapReader() = default;
  Result<void> read_header();
  std::size_t read_bytes(std::size_t n, std::vector<std::byte>& into);
  std::uint64_t position() const { return position_; }
  // Reads the next record into frame_; false at the end of the file.
  Result<bool> read_record(Time& capture_time, std::uint32_t& link_type);
  Result<bool> read_pcapng_block(Time& capture_time, std::uint32_t& link_type, bool& has_packet);
  FrameOutcome handle_frame(Time capture_time, std::uint32_t link_type, std::span<const std::byte> frame,
                            UdpDatagram& out);
  FrameOutcome handle_ipv4(Time capture_time, std::span<const std::byte> ip, UdpDatagram& out);
  FrameOutcome handle_udp(Time capture_time, const std::array<std::uint8_t, 4>& src,
                          const std::array<std::uint8_t, 4>& dst, std::span<const std::byte> udp, UdpDatagram& out);

  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file_{nullptr, &std::fclose};
  std::vector<std::byte> memory_;
  bool from_memory_ = false;
  std::uint64_t position_ = 0;
  bool done_ = false;
  bool pcapng_ = false;
  bool swapped_ = false;  // file byte order differs from little-endian reading
  bool nanosecond_ = false;
  std::vector<Interface> interfaces_;
  std::vector<std::byte> frame_;
  std::vector<std::byte> header_;
  Ipv4Reassembler reassembler_;
  PcapStats stats_;
};

}  // namespace cairn::drivers
