#include "cairn/drivers/pcap/pcap_reader.h"

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace cairn::drivers {
namespace {

constexpr std::uint32_t kPcapMagicUs = 0xA1B2C3D4;
constexpr std::uint32_t kPcapMagicNs = 0xA1B23C4D;
constexpr std::uint32_t kPcapngSectionHeader = 0x0A0D0D0A;
constexpr std::uint32_t kPcapngByteOrderMagic = 0x1A2B3C4D;
constexpr std::uint32_t kPcapngInterfaceDescription = 1;
constexpr std::uint32_t kPcapngObsoletePacket = 2;
constexpr std::uint32_t kPcapngSimplePacket = 3;
constexpr std::uint32_t kPcapngEnhancedPacket = 6;
constexpr std::size_t kMaxRecordBytes = 16U << 20;

constexpr std::uint32_t kLinkNull = 0;
constexpr std::uint32_t kLinkEthernet = 1;
constexpr std::uint32_t kLinkRawOpenBsd = 12;
constexpr std::uint32_t kLinkRaw = 101;
constexpr std::uint32_t kLinkLoop = 108;
constexpr std::uint32_t kLinkLinuxSll = 113;
constexpr std::uint32_t kLinkIpv4 = 228;
constexpr std::uint32_t kLinkLinuxSll2 = 276;

constexpr std::uint16_t kEtherIpv4 = 0x0800;
constexpr std::uint8_t kIpProtoUdp = 17;

std::uint8_t u8(std::span<const std::byte> b, std::size_t o) { return static_cast<std::uint8_t>(b[o]); }
std::uint16_t be16(std::span<const std::byte> b, std::size_t o) {
  return static_cast<std::uint16_t>((u8(b, o) << 8) | u8(b, o + 1));
}
std::uint32_t le32(std::span<const std::byte> b, std::size_t o) {
  return static_cast<std::uint32_t>(u8(b, o)) | (static_cast<std::uint32_t>(u8(b, o + 1)) << 8) |
         (static_cast<std::uint32_t>(u8(b, o + 2)) << 16) | (static_cast<std::uint32_t>(u8(b, o + 3)) << 24);
}
std::uint32_t bswap32(std::uint32_t v) {
  return ((v & 0xFF) << 24) | ((v & 0xFF00) << 8) | ((v >> 8) & 0xFF00) | (v >> 24);
}
std::uint16_t bswap16(std::uint16_t v) { return static_cast<std::uint16_t>((v << 8) | (v >> 8)); }

std::int64_t ticks_to_ns(std::uint64_t ticks, std::uint64_t units_per_second) {
  const std::uint64_t sec = ticks / units_per_second;
  const std::uint64_t rem = ticks % units_per_second;
  // rem < units_per_second <= 2^62; long double keeps 64 mantissa bits, enough for ns.
  const auto frac_ns = static_cast<std::uint64_t>(static_cast<long double>(rem) * 1e9L /
                                                  static_cast<long double>(units_per_second));
  return static_cast<std::int64_t>(sec * 1'000'000'000ULL + frac_ns);
}

}  // namespace

PcapReader::~PcapReader() = default;

Result<std::unique_ptr<PcapReader>> PcapReader::open(const std::string& path) {
  std::unique_ptr<PcapReader> r(new PcapReader());
  r->file_.reset(std::fopen(path.c_str(), "rb"));
  if (!r->file_) return Error{"pcap: cannot open '" + path + "': " + std::strerror(errno)};
  if (Result<void> h = r->read_header(); !h) return Error{"pcap: '" + path + "': " + h.error().message};
  return r;
}

Result<std::unique_ptr<PcapReader>> PcapReader::from_memory(std::span<const std::byte> bytes) {
  std::unique_ptr<PcapReader> r(new PcapReader());
  r->from_memory_ = true;
  r->memory_.assign(bytes.begin(), bytes.end());
  if (Result<void> h = r->read_header(); !h) return Error{"pcap: " + h.error().message};
  return r;
}

std::size_t PcapReader::read_bytes(std::size_t n, std::vector<std::byte>& into) {
  into.resize(n);
  std::size_t got = 0;
  if (from_memory_) {
    got = static_cast<std::size_t>(std::min<std::uint64_t>(n, memory_.size() - std::min<std::uint64_t>(position_, memory_.size())));
    if (got > 0) std::memcpy(into.data(), memory_.data() + position_, got);
  } else {
    got = n == 0 ? 0 : std::fread(into.data(), 1, n, file_.get());
  }
  position_ += got;
  into.resize(got);
  return got;
}

Result<void> PcapReader::read_header() {
  if (read_bytes(4, header_) != 4) return Error{"file shorter than a pcap header"};
  const std::uint32_t magic = le32(header_, 0);
  if (magic == kPcapngSectionHeader) {
    pcapng_ = true;
    // Rewind to the block start: read_pcapng_block parses the section header itself.
    if (from_memory_) {
      position_ = 0;
    } else {
      std::rewind(file_.get());
      position_ = 0;
    }
    return {};
  }
  if (magic == kPcapMagicUs || magic == kPcapMagicNs) {
    swapped_ = false;
  } else if (bswap32(magic) == kPcapMagicUs || bswap32(magic) == kPcapMagicNs) {
    swapped_ = true;
  } else {
    return Error{"not a pcap or pcapng file (magic 0x" + [&] {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%08X", magic);
      return std::string(buf);
    }() + " at byte offset 0)"};
  }
  nanosecond_ = (swapped_ ? bswap32(magic) : magic) == kPcapMagicNs;
  if (read_bytes(20, header_) != 20) return Error{"file shorter than a pcap header"};
  std::uint32_t link = le32(header_, 16);
  if (swapped_) link = bswap32(link);
  interfaces_.push_back(Interface{link & 0x0FFFFFFF, nanosecond_ ? 1'000'000'000 : 1'000'000, false, 0});
  return {};
}

Result<bool> PcapReader::read_record(Time& capture_time, std::uint32_t& link_type) {
  const std::uint64_t at = position_;
  const std::size_t got = read_bytes(16, header_);
  if (got == 0) return false;
  if (got != 16) {
    ++stats_.skipped_truncated;
    return false;
  }
  auto field = [&](std::size_t o) { return swapped_ ? bswap32(le32(header_, o)) : le32(header_, o); };
  const std::uint32_t sec = field(0);
  const std::uint32_t frac = field(4);
  const std::uint32_t incl = field(8);
  if (incl > kMaxRecordBytes) {
    return Error{"damaged record header at byte offset " + std::to_string(at) + " (captured length " +
                 std::to_string(incl) + ")"};
  }
  if (read_bytes(incl, frame_) != incl) {
    ++stats_.skipped_truncated;
    return false;
  }
  capture_time = Time::from_ns(static_cast<std::int64_t>(sec) * 1'000'000'000LL +
                               static_cast<std::int64_t>(frac) * (nanosecond_ ? 1 : 1000));
  link_type = interfaces_.front().link_type;
  return true;
}

Result<bool> PcapReader::read_pcapng_block(Time& capture_time, std::uint32_t& link_type, bool& has_packet) {
  has_packet = false;
  const std::uint64_t at = position_;
  const std::size_t got = read_bytes(8, header_);
  if (got == 0) return false;
  if (got != 8) {
    ++stats_.skipped_truncated;
    return false;
  }
  const std::uint32_t raw_type = le32(header_, 0);
  std::uint32_t raw_length = le32(header_, 4);
  if (raw_type == kPcapngSectionHeader) {
    std::vector<std::byte> bom;
    if (read_bytes(4, bom) != 4) {
      ++stats_.skipped_truncated;
      return false;
    }
    const std::uint32_t m = le32(bom, 0);
    if (m == kPcapngByteOrderMagic) {
      swapped_ = false;
    } else if (bswap32(m) == kPcapngByteOrderMagic) {
      swapped_ = true;
      raw_length = bswap32(raw_length);
    } else {
      return Error{"bad pcapng byte-order magic at byte offset " + std::to_string(at + 8)};
    }
    if (raw_length < 28 || raw_length % 4 != 0 || raw_length > kMaxRecordBytes) {
      return Error{"bad pcapng section header length at byte offset " + std::to_string(at + 4)};
    }
    interfaces_.clear();
    if (read_bytes(raw_length - 12, frame_) != raw_length - 12) {
      ++stats_.skipped_truncated;
      return false;
    }
    return true;
  }
  const std::uint32_t type = swapped_ ? bswap32(raw_type) : raw_type;
  const std::uint32_t length = swapped_ ? bswap32(raw_length) : raw_length;
  if (length < 12 || length % 4 != 0 || length > kMaxRecordBytes) {
    return Error{"bad pcapng block length " + std::to_string(length) + " at byte offset " + std::to_string(at + 4)};
  }
  if (read_bytes(length - 8, header_) != length - 8) {
    ++stats_.skipped_truncated;
    return false;
  }
  const std::span<const std::byte> body(header_.data(), length - 12);  // without the trailing length
  auto f32 = [&](std::size_t o) { return swapped_ ? bswap32(le32(body, o)) : le32(body, o); };
  auto f16 = [&](std::size_t o) {
    const auto v = static_cast<std::uint16_t>(u8(body, o) | (u8(body, o + 1) << 8));
    return swapped_ ? bswap16(v) : v;
  };
  auto interface_at = [&](std::uint32_t id) -> const Interface* {
    return id < interfaces_.size() ? &interfaces_[id] : nullptr;
  };
  auto to_time = [&](const Interface& itf, std::uint32_t hi, std::uint32_t lo) {
    const std::uint64_t ticks = (static_cast<std::uint64_t>(hi) << 32) | lo;
    return Time::from_ns(ticks_to_ns(ticks, static_cast<std::uint64_t>(itf.ts_units_per_second)));
  };
  auto take_frame = [&](std::size_t offset, std::uint32_t captured) -> bool {
    if (offset + captured > body.size()) return false;
    frame_.assign(body.begin() + static_cast<std::ptrdiff_t>(offset),
                  body.begin() + static_cast<std::ptrdiff_t>(offset + captured));
    return true;
  };
  switch (type) {
    case kPcapngInterfaceDescription: {
      if (body.size() < 8) return Error{"short pcapng interface block at byte offset " + std::to_string(at)};
      Interface itf;
      itf.link_type = f16(0);
      std::size_t o = 8;
      while (o + 4 <= body.size()) {
        const std::uint16_t code = f16(o);
        const std::uint16_t len = f16(o + 2);
        if (code == 0 || o + 4 + len > body.size()) break;
        if (code == 9 && len >= 1) {  // if_tsresol
          const std::uint8_t v = u8(body, o + 4);
          const bool pow2 = (v & 0x80) != 0;
          const int e = v & 0x7F;
          if ((pow2 && e <= 62) || (!pow2 && e <= 18)) {
            std::int64_t units = 1;
            for (int i = 0; i < e; ++i) units *= pow2 ? 2 : 10;
            itf.ts_units_per_second = units;
            itf.ts_power_of_two = pow2;
            itf.ts_exponent = static_cast<std::uint8_t>(e);
          }
        }
        o += 4 + ((len + 3U) & ~3U);
      }
      interfaces_.push_back(itf);
      return true;
    }
    case kPcapngEnhancedPacket: {
      if (body.size() < 20) break;
      const Interface* itf = interface_at(f32(0));
      if (itf == nullptr) break;
      if (!take_frame(20, f32(12))) {
        ++stats_.skipped_truncated;
        return true;
      }
      capture_time = to_time(*itf, f32(4), f32(8));
      link_type = itf->link_type;
      has_packet = true;
      return true;
    }
    case kPcapngObsoletePacket: {
      if (body.size() < 20) break;
      const Interface* itf = interface_at(f16(0));
      if (itf == nullptr) break;
      if (!take_frame(20, f32(12))) {
        ++stats_.skipped_truncated;
        return true;
      }
      capture_time = to_time(*itf, f32(4), f32(8));
      link_type = itf->link_type;
      has_packet = true;
      return true;
    }
    case kPcapngSimplePacket: {
      if (body.size() < 4 || interfaces_.empty()) break;
      const auto captured = static_cast<std::uint32_t>(std::min<std::size_t>(f32(0), body.size() - 4));
      take_frame(4, captured);
      capture_time = Time{};
      link_type = interfaces_.front().link_type;
      has_packet = true;
      return true;
    }
    default:
      break;
  }
  ++stats_.skipped_other_blocks;
  return true;
}

Result<std::optional<UdpDatagram>> PcapReader::next() {
  while (!done_) {
    Time capture_time;
    std::uint32_t link_type = 0;
    bool has_packet = true;
    Result<bool> more = pcapng_ ? read_pcapng_block(capture_time, link_type, has_packet)
                                : read_record(capture_time, link_type);
    if (!more) {
      done_ = true;
      return more.error();
    }
    if (!*more) {
      done_ = true;
      break;
    }
    if (!has_packet) continue;
    ++stats_.frames;
    UdpDatagram out;
    if (handle_frame(capture_time, link_type, frame_, out) == FrameOutcome::kDatagram) {
      ++stats_.datagrams;
      return std::optional<UdpDatagram>(out);
    }
  }
  return std::optional<UdpDatagram>();
}

Result<void> PcapReader::for_each(const std::function<void(const UdpDatagram&)>& on_datagram) {
  for (;;) {
    Result<std::optional<UdpDatagram>> d = next();
    if (!d) return d.error();
    if (!d->has_value()) return {};
    on_datagram(**d);
  }
}

PcapReader::FrameOutcome PcapReader::handle_frame(Time capture_time, std::uint32_t link_type,
                                                  std::span<const std::byte> frame, UdpDatagram& out) {
  std::size_t ip_at = 0;
  switch (link_type) {
    case kLinkEthernet: {
      if (frame.size() < 14) {
        ++stats_.skipped_truncated;
        return FrameOutcome::kSkipped;
      }
      std::uint16_t ether_type = be16(frame, 12);
      ip_at = 14;
      while (ether_type == 0x8100 || ether_type == 0x88A8 || ether_type == 0x9100) {
        if (frame.size() < ip_at + 4) {
          ++stats_.skipped_truncated;
          return FrameOutcome::kSkipped;
        }
        ether_type = be16(frame, ip_at + 2);
        ip_at += 4;
      }
      if (ether_type != kEtherIpv4) {
        ++stats_.skipped_non_ip;
        return FrameOutcome::kSkipped;
      }
      break;
    }
    case kLinkLinuxSll:
      if (frame.size() < 16) {
        ++stats_.skipped_truncated;
        return FrameOutcome::kSkipped;
      }
      if (be16(frame, 14) != kEtherIpv4) {
        ++stats_.skipped_non_ip;
        return FrameOutcome::kSkipped;
      }
      ip_at = 16;
      break;
    case kLinkLinuxSll2:
      if (frame.size() < 20) {
        ++stats_.skipped_truncated;
        return FrameOutcome::kSkipped;
      }
      if (be16(frame, 0) != kEtherIpv4) {
        ++stats_.skipped_non_ip;
        return FrameOutcome::kSkipped;
      }
      ip_at = 20;
      break;
    case kLinkNull:
    case kLinkLoop: {
      if (frame.size() < 4) {
        ++stats_.skipped_truncated;
        return FrameOutcome::kSkipped;
      }
      const std::uint32_t family = le32(frame, 0);
      if (family != 2 && bswap32(family) != 2) {
        ++stats_.skipped_non_ip;
        return FrameOutcome::kSkipped;
      }
      ip_at = 4;
      break;
    }
    case kLinkRaw:
    case kLinkRawOpenBsd:
    case kLinkIpv4:
      ip_at = 0;
      break;
    default:
      ++stats_.skipped_non_ip;
      return FrameOutcome::kSkipped;
  }
  return handle_ipv4(capture_time, frame.subspan(ip_at), out);
}

PcapReader::FrameOutcome PcapReader::handle_ipv4(Time capture_time, std::span<const std::byte> ip,
                                                 UdpDatagram& out) {
  if (ip.empty()) {
    ++stats_.skipped_truncated;
    return FrameOutcome::kSkipped;
  }
  if ((u8(ip, 0) >> 4) != 4) {
    ++stats_.skipped_non_ip;
    return FrameOutcome::kSkipped;
  }
  if (ip.size() < 20) {
    ++stats_.skipped_truncated;
    return FrameOutcome::kSkipped;
  }
  const std::size_t header_len = static_cast<std::size_t>(u8(ip, 0) & 0x0F) * 4;
  std::size_t total_len = be16(ip, 2);
  if (header_len < 20 || total_len < header_len || header_len > ip.size()) {
    ++stats_.skipped_bad_header;
    return FrameOutcome::kSkipped;
  }
  const bool fragment = (be16(ip, 6) & 0x3FFF) != 0;
  if (total_len > ip.size()) {
    // Early Velodyne firmware sends 512-byte position packets with the data packet's IP total
    // length (1234): for unfragmented datagrams fall back to the bytes present and let the UDP
    // length decide.
    if (fragment) {
      ++stats_.skipped_truncated;
      return FrameOutcome::kSkipped;
    }
    ++stats_.ip_length_clamped;
    total_len = ip.size();
  }
  if (u8(ip, 9) != kIpProtoUdp) {
    ++stats_.skipped_non_udp;
    return FrameOutcome::kSkipped;
  }
  std::array<std::uint8_t, 4> src{};
  std::array<std::uint8_t, 4> dst{};
  for (std::size_t i = 0; i < 4; ++i) {
    src[i] = u8(ip, 12 + i);
    dst[i] = u8(ip, 16 + i);
  }
  const std::uint16_t flags_offset = be16(ip, 6);
  const bool more_fragments = (flags_offset & 0x2000) != 0;
  const std::size_t fragment_offset = static_cast<std::size_t>(flags_offset & 0x1FFF) * 8;
  const std::span<const std::byte> payload = ip.subspan(header_len, total_len - header_len);
  if (!more_fragments && fragment_offset == 0) return handle_udp(capture_time, src, dst, payload, out);

  ++stats_.fragments;
  const std::uint64_t expired_before = reassembler_.expired();
  const Ipv4FragmentKey key{src, dst, be16(ip, 4), kIpProtoUdp};
  const Ipv4Reassembler::Status status =
      reassembler_.add(key, capture_time, fragment_offset, more_fragments, payload);
  stats_.skipped_bad_fragment += reassembler_.expired() - expired_before;
  if (status == Ipv4Reassembler::Status::kBadFragment) {
    ++stats_.skipped_bad_fragment;
    return FrameOutcome::kSkipped;
  }
  if (status == Ipv4Reassembler::Status::kIncomplete) return FrameOutcome::kSkipped;
  ++stats_.reassembled;
  return handle_udp(capture_time, src, dst, reassembler_.completed(), out);
}

PcapReader::FrameOutcome PcapReader::handle_udp(Time capture_time, const std::array<std::uint8_t, 4>& src,
                                                const std::array<std::uint8_t, 4>& dst,
                                                std::span<const std::byte> udp, UdpDatagram& out) {
  if (udp.size() < 8) {
    ++stats_.skipped_truncated;
    return FrameOutcome::kSkipped;
  }
  const std::size_t udp_len = be16(udp, 4);
  if (udp_len < 8) {
    ++stats_.skipped_bad_header;
    return FrameOutcome::kSkipped;
  }
  if (udp_len > udp.size()) {
    ++stats_.skipped_truncated;
    return FrameOutcome::kSkipped;
  }
  out.capture_time = capture_time;
  out.src_ip = src;
  out.dst_ip = dst;
  out.src_port = be16(udp, 0);
  out.dst_port = be16(udp, 2);
  out.payload = udp.subspan(8, udp_len - 8);
  return FrameOutcome::kDatagram;
}

}  // namespace cairn::drivers
