// libFuzzer target: the Xbus frame parser (fed in input-chosen chunk sizes, then finished) and the
// MTData2 decoder (on every delivered MTData2 payload and on the raw input itself) must never crash,
// read out of bounds or break their invariants on arbitrary bytes.

#include <cstddef>
#include <cstdint>
#include <span>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_imu_sample.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"

namespace {

using namespace cairn::drivers;  // NOLINT(google-build-using-namespace)

void check_message(std::span<const std::byte> payload) {
  XsensMtData2 m;
  const XsensMtData2Report report = decode_xsens_mtdata2(payload, m);
  if (report.truncated && report.truncated_at >= payload.size() && !payload.empty()) __builtin_trap();
  if (m.packet_count > payload.size() / 3) __builtin_trap();  // every packet has a 3-byte header
  if (m.gnss_sat_info && m.gnss_sat_info->satellite_count > XsensGnssSatInfo::kMaxSatellites) __builtin_trap();
  XsensSampleTimeUnwrapper clock;
  (void)to_imu_sample(m, cairn::Time{}, &clock);
  (void)xsens_orientation_enu(m);
}

class CheckingSink final : public XbusFrameSink {
 public:
  void on_frame(const XbusFrame& f) override {
    unsigned sum = 0;
    for (std::size_t i = 1; i < f.bytes.size(); ++i) sum += static_cast<unsigned>(f.bytes[i]);
    if ((sum & 0xFF) != 0 || f.payload.size() > kXbusMaxExtendedPayload) __builtin_trap();
    if (f.bytes.size() != xbus_frame_size(f.payload.size())) __builtin_trap();
    if (f.mid == xbus_mid::kMtData2) check_message(f.payload);
    frame_bytes += f.bytes.size();
  }
  std::uint64_t frame_bytes = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto bytes = std::as_bytes(std::span<const std::uint8_t>(data, size));
  check_message(bytes);
  if (size == 0) return 0;
  const std::size_t chunk = 1 + static_cast<std::size_t>(data[0]) % 64;
  XbusFrameParser parser({.accept_any_bus_id = (data[0] & 0x80) != 0});
  CheckingSink sink;
  const auto stream = bytes.subspan(1);
  for (std::size_t i = 0; i < stream.size(); i += chunk) {
    parser.feed(stream.subspan(i, std::min(chunk, stream.size() - i)), sink);
  }
  parser.finish(sink);
  const XbusParserCounters& c = parser.counters();
  // Every byte is either in a delivered frame or counted as skipped, and nothing stays buffered.
  if (c.bytes_fed != stream.size() || sink.frame_bytes + c.bytes_skipped != stream.size()) __builtin_trap();
  if (parser.buffered_bytes() != 0) __builtin_trap();
  return 0;
}
