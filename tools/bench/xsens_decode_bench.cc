// Xsens decode throughput: Xbus frame parsing + MTData2 decoding + ImuSample conversion, messages per
// second on one core, and the ratio to the 400 Hz output rate of an MTi-100/600 (the `x_400hz` counter).
// Inputs: a typical 400 Hz configuration (PacketCounter, SampleTimeFine, StatusWord max; Quaternion,
// Acceleration, RateOfTurn float32), and the real einride MTi-G capture (set 1, with GNSS records).

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <benchmark/benchmark.h>

#include "cairn/drivers/xsens/xsens_frame_parser.h"
#include "cairn/drivers/xsens/xsens_imu_sample.h"
#include "cairn/drivers/xsens/xsens_mtdata2_decoder.h"
#include "cairn/drivers/xsens/xsens_xbus_frame.h"

namespace {

using namespace cairn::drivers;  // NOLINT(google-build-using-namespace)

void put_u16(std::vector<std::byte>& v, std::uint16_t x) {
  v.push_back(static_cast<std::byte>(x >> 8));
  v.push_back(static_cast<std::byte>(x & 0xFF));
}
void put_u32(std::vector<std::byte>& v, std::uint32_t x) {
  put_u16(v, static_cast<std::uint16_t>(x >> 16));
  put_u16(v, static_cast<std::uint16_t>(x & 0xFFFF));
}
void put_floats(std::vector<std::byte>& v, std::uint16_t xdi, std::initializer_list<float> values) {
  put_u16(v, xdi);
  v.push_back(static_cast<std::byte>(4 * values.size()));
  for (const float f : values) {
    std::uint32_t u = 0;
    std::memcpy(&u, &f, 4);
    put_u32(v, u);
  }
}

// `count` consecutive typical 400 Hz messages as one byte stream.
std::vector<std::byte> typical_stream(std::size_t count) {
  std::vector<std::byte> stream;
  for (std::size_t i = 0; i < count; ++i) {
    std::vector<std::byte> p;
    put_u16(p, 0x1020);
    p.push_back(std::byte{2});
    put_u16(p, static_cast<std::uint16_t>(i));
    put_u16(p, 0x1060);
    p.push_back(std::byte{4});
    put_u32(p, static_cast<std::uint32_t>(51703123 + 25 * i));
    put_floats(p, 0x2010, {0.99F, 0.01F, -0.02F, 0.1F});
    put_floats(p, 0x4020, {0.03F, -0.2F, 9.81F});
    put_floats(p, 0x8020, {0.001F, -0.002F, 0.0015F});
    put_u16(p, 0xE020);
    p.push_back(std::byte{4});
    put_u32(p, 0x00000007);
    const auto frame = make_xbus_frame(xbus_mid::kMtData2, p);
    stream.insert(stream.end(), frame.begin(), frame.end());
  }
  return stream;
}

class DecodingSink final : public XbusFrameSink {
 public:
  void on_frame(const XbusFrame& f) override {
    if (f.mid != xbus_mid::kMtData2) return;
    counters.add(decode_xsens_mtdata2(f.payload, message));
    if (auto s = to_imu_sample(message, cairn::Time{}, &clock)) {
      benchmark::DoNotOptimize(s->angular_velocity_rad_s);
      ++samples;
    }
  }
  XsensMtData2 message;
  XsensMtData2Counters counters;
  XsensSampleTimeUnwrapper clock;
  std::uint64_t samples = 0;
};

void run(benchmark::State& state, const std::vector<std::byte>& stream, std::size_t chunk_bytes) {
  XbusFrameParser parser;
  DecodingSink sink;
  for (auto _ : state) {
    for (std::size_t i = 0; i < stream.size(); i += chunk_bytes) {
      parser.feed(std::span<const std::byte>(stream).subspan(i, std::min(chunk_bytes, stream.size() - i)), sink);
    }
  }
  const auto messages = static_cast<double>(sink.counters.messages);
  state.SetItemsProcessed(static_cast<std::int64_t>(sink.counters.messages));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
  state.counters["x_400hz"] = benchmark::Counter(messages / 400.0, benchmark::Counter::kIsRate);
  if (parser.counters().total_rejected() != 0) state.SkipWithError("frames rejected");
}

void BM_XsensTypical400HzMessages(benchmark::State& state) {
  static const std::vector<std::byte> stream = typical_stream(400);  // one second of output
  run(state, stream, static_cast<std::size_t>(state.range(0)));
}
BENCHMARK(BM_XsensTypical400HzMessages)->Arg(32)->Arg(4096);

void BM_XsensEinrideCapture(benchmark::State& state) {
  const auto path = std::filesystem::path(CAIRN_SHARED_DATA_DIR) / "xsens-mtdata2-einride" / "1" / "output.bin";
  std::ifstream in(path, std::ios::binary);
  const std::vector<char> chars((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (chars.empty()) {
    state.SkipWithError("missing einride capture");
    return;
  }
  std::vector<std::byte> stream(chars.size());
  std::memcpy(stream.data(), chars.data(), chars.size());
  run(state, stream, 256);
}
BENCHMARK(BM_XsensEinrideCapture);

}  // namespace

BENCHMARK_MAIN();
