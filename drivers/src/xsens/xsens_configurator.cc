#include "cairn/drivers/xsens/xsens_configurator.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>

#include "cairn/drivers/xsens/xsens_error_code.h"

namespace cairn::drivers {
namespace {

// Captures the first reply with the awaited MID or an Error; counts everything else.
class ReplySink final : public XbusFrameSink {
 public:
  explicit ReplySink(std::uint8_t awaited_mid) : awaited_mid_(awaited_mid) {}
  void on_frame(const XbusFrame& frame) override {
    if (done()) return;
    if (frame.mid == awaited_mid_ || frame.mid == xbus_mid::kError) {
      mid_ = frame.mid;
      payload_.assign(frame.payload.begin(), frame.payload.end());
    } else {
      ++discarded_;
    }
  }
  bool done() const { return mid_.has_value(); }
  std::uint8_t mid() const { return *mid_; }
  const std::vector<std::byte>& payload() const { return payload_; }
  std::uint64_t discarded() const { return discarded_; }

 private:
  std::uint8_t awaited_mid_;
  std::optional<std::uint8_t> mid_;
  std::vector<std::byte> payload_;
  std::uint64_t discarded_ = 0;
};

std::string hex_u16(std::uint16_t v) {
  char s[8];
  std::snprintf(s, sizeof(s), "0x%04X", static_cast<unsigned>(v));
  return s;
}

std::string describe(std::span<const XsensOutputEntry> entries) {
  std::string out;
  for (const XsensOutputEntry& e : entries) {
    if (!out.empty()) out += ", ";
    out += hex_u16(e.xdi) + "@" + (e.rate_hz == kXsensRateEveryMessage ? std::string("max") : std::to_string(e.rate_hz));
  }
  return "[" + out + "]";
}

}  // namespace

XsensConfigurator::XsensConfigurator(XsensByteStream& stream, XsensConfiguratorOptions options)
    : stream_(stream), options_(options) {}

Result<XsensConfigurator::Reply> XsensConfigurator::transact(std::uint8_t mid, std::span<const std::byte> payload,
                                                              const char* name) {
  const std::string what = std::string("xsens ") + name;
  const std::vector<std::byte> frame = make_xbus_frame(mid, payload);
  if (frame.empty()) return Error{what + ": payload of " + std::to_string(payload.size()) + " bytes is too long"};
  const int attempts = options_.attempts < 1 ? 1 : options_.attempts;
  std::array<std::byte, 512> buffer{};
  for (int send = 1; send <= attempts; ++send) {
    Result<std::size_t> written = stream_.write(frame, options_.write_timeout);
    if (!written.ok()) return Error{what + ": write failed: " + written.error().message};
    if (*written != frame.size()) return Error{what + ": write timed out after " + std::to_string(*written) + " bytes"};
    ReplySink sink(static_cast<std::uint8_t>(mid + 1));
    const Time deadline = monotonic_now() + options_.ack_timeout;
    while (!sink.done()) {
      const Duration left = deadline - monotonic_now();
      if (left <= Duration{}) break;
      const ReceiveResult r = stream_.read(buffer, left);
      if (r.status == ReceiveStatus::kDisconnected) return Error{what + ": device disconnected"};
      if (r.status == ReceiveStatus::kError) {
        return Error{what + ": read failed (errno " + std::to_string(r.error_number) + ")"};
      }
      if (r.bytes > 0) parser_.feed(std::span<const std::byte>(buffer.data(), r.bytes), sink);
    }
    frames_discarded_ += sink.discarded();
    if (!sink.done()) continue;  // no acknowledgement: send again
    if (sink.mid() == xbus_mid::kError) {
      if (sink.payload().empty()) return Error{what + ": device replied Error without a code"};
      return Error{what + ": device replied " + describe_xsens_error(static_cast<std::uint8_t>(sink.payload()[0]))};
    }
    return Reply{sink.payload(), send};
  }
  return Error{what + ": no acknowledgement after " + std::to_string(attempts) + " sends, " +
               std::to_string(options_.ack_timeout.ns() / 1000000) + " ms each"};
}

Result<int> XsensConfigurator::go_to_config() {
  Result<Reply> r = transact(xbus_mid::kGoToConfig, {}, "GoToConfig");
  if (!r.ok()) return r.error();
  return r->sends;
}

Result<int> XsensConfigurator::go_to_measurement() {
  Result<Reply> r = transact(xbus_mid::kGoToMeasurement, {}, "GoToMeasurement");
  if (!r.ok()) return r.error();
  return r->sends;
}

Result<std::vector<XsensOutputEntry>> XsensConfigurator::set_output_configuration(
    std::span<const XsensOutputEntry> outputs) {
  if (outputs.size() > kXsensMaxOutputEntries) {
    return Error{"xsens SetOutputConfiguration: " + std::to_string(outputs.size()) + " entries (at most 32)"};
  }
  const std::vector<std::byte> payload = encode_xsens_output_configuration(outputs);
  Result<Reply> r = transact(xbus_mid::kSetOutputConfiguration, payload, "SetOutputConfiguration");
  if (!r.ok()) return r.error();
  auto applied = parse_xsens_output_configuration(r->payload);
  if (!applied) {
    return Error{"xsens SetOutputConfiguration: acknowledgement of " + std::to_string(r->payload.size()) +
                 " bytes is not a list of 4-byte entries"};
  }
  if (options_.require_applied_equals_requested && !outputs.empty() &&
      !std::equal(outputs.begin(), outputs.end(), applied->begin(), applied->end())) {
    return Error{"xsens SetOutputConfiguration: device applied " + describe(*applied) + " instead of " +
                 describe(outputs)};
  }
  last_sends_ = r->sends;
  return std::move(*applied);
}

Result<XsensConfigurationReport> XsensConfigurator::configure(std::span<const XsensOutputEntry> outputs) {
  XsensConfigurationReport report;
  const std::uint64_t discarded_before = frames_discarded_;
  Result<int> config = go_to_config();
  if (!config.ok()) return config.error();
  report.go_to_config_sends = *config;
  auto applied = set_output_configuration(outputs);
  if (!applied.ok()) return applied.error();
  report.applied = std::move(*applied);
  report.set_output_configuration_sends = last_sends_;
  Result<int> measurement = go_to_measurement();
  if (!measurement.ok()) return measurement.error();
  report.go_to_measurement_sends = *measurement;
  report.frames_discarded = frames_discarded_ - discarded_before;
  return report;
}

}  // namespace cairn::drivers
