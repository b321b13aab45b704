// libFuzzer target: wire-frame decoding, the track-encoder decoder (CANopen preset and a custom
// big-endian layout) and the drive side's track-command decoder (RPDO preset; a decoded speed must
// encode back to the same frame id) on arbitrary bytes, split into 16- or 72-byte frames.
#include <cstddef>
#include <cstdint>
#include <span>

#include <cstdlib>

#include "cairn/drivers/can/track_command_encoder.h"
#include "cairn/drivers/can/track_encoder_decoder.h"

namespace {

cairn::drivers::TrackEncoderConfig custom_config() {
  cairn::drivers::TrackEncoderConfig c;
  c.left.velocity.can_id = 0x181;
  c.left.velocity.offset_bytes = 6;
  c.left.velocity.length_bytes = 2;
  c.left.velocity.byte_order = cairn::drivers::ByteOrder::kBigEndian;
  c.left.velocity.scale = 0.001;
  c.right.velocity = c.left.velocity;
  c.right.velocity.can_id = 0x181;
  c.right.velocity.offset_bytes = 0;
  c.right.velocity.length_bytes = 8;
  c.right.position = c.right.velocity;
  c.right.position->counter_wrap = true;
  c.right.position->length_bytes = 3;
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const cairn::drivers::TrackEncoderConfig canopen = [] {
    cairn::drivers::CanopenTpdoPreset p;
    return cairn::drivers::make_canopen_tpdo_config(p);
  }();
  static const cairn::drivers::TrackEncoderConfig custom = custom_config();
  static const cairn::drivers::TrackCommandEncoding rpdo =
      cairn::drivers::make_canopen_rpdo_command(cairn::drivers::CanopenTpdoPreset{}, 1);
  cairn::drivers::TrackEncoderDecoder a(canopen);
  cairn::drivers::TrackEncoderDecoder b(custom);
  const auto* bytes = reinterpret_cast<const std::byte*>(data);
  std::size_t offset = 0;
  std::int64_t t = 0;
  while (offset < size) {
    const std::size_t frame_size = (static_cast<std::uint8_t>(bytes[offset]) & 1U) != 0 ? 72 : 16;
    ++offset;
    const std::size_t n = size - offset < frame_size ? size - offset : frame_size;
    const std::span<const std::byte> wire(bytes + offset, n);
    t += 1000;
    (void)a.decode(wire, cairn::Time::from_ns(t));
    (void)b.decode(wire, cairn::Time::from_ns(t));
    if (const auto frame = cairn::drivers::decode_wire_frame(wire)) {
      const auto command = cairn::drivers::decode_track_command_frame(rpdo, *frame);
      if (command && command->left_m_s) {
        const auto again = cairn::drivers::encode_track_command(rpdo, {*command->left_m_s, 0.0});
        if (!again || again->frames[0].id != frame->id) std::abort();
      }
    }
    a.update(cairn::Time::from_ns(t));
    offset += n;
  }
  return 0;
}
