// Throughput of the camera and GPIO decoders: the MJPEG frame inspector (walks every entropy-coded
// byte), YUYV validation and conversion, and the camera/GPIO record decoders. Reference rates: a
// 640x480 camera at 30 fps; a GPIO index pulse is ≤ 20 edges/s, so the GPIO numbers only show the
// decoder is never the bottleneck.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "cairn/drivers/camera/camera_frame_record.h"
#include "cairn/drivers/camera/jpeg_frame_inspector.h"
#include "cairn/drivers/camera/pixel_format.h"
#include "cairn/drivers/camera/yuyv_frame.h"
#include "cairn/drivers/gpio/gpio_edge_record.h"
#include "cairn/daemon/png_encoder.h"

namespace cairn::drivers {
namespace {

constexpr double kCameraFps = 30.0;
constexpr std::uint32_t kWidth = 640;
constexpr std::uint32_t kHeight = 480;

// A UVC-style MJPEG frame (no DHT, like most webcams): SOI, SOF0 640x480x3, SOS, `entropy_bytes` of
// pseudo-random scan data with every FF stuffed as FF 00, and EOI. ~60 kB is typical for 640x480.
std::vector<std::byte> synthetic_mjpeg(std::size_t entropy_bytes) {
  std::vector<std::byte> j;
  const auto put = [&](std::initializer_list<int> v) {
    for (int b : v) j.push_back(static_cast<std::byte>(b));
  };
  put({0xFF, 0xD8});
  put({0xFF, 0xC0, 0x00, 0x11, 0x08, kHeight >> 8, kHeight & 0xFF, kWidth >> 8, kWidth & 0xFF, 0x03,
       0x01, 0x21, 0x00, 0x02, 0x11, 0x01, 0x03, 0x11, 0x01});
  put({0xFF, 0xDA, 0x00, 0x0C, 0x03, 0x01, 0x00, 0x02, 0x11, 0x03, 0x11, 0x00, 0x3F, 0x00});
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < entropy_bytes; ++i) {
    const int b = static_cast<int>(rng() & 0xFFU);
    put({b});
    if (b == 0xFF) put({0x00});
  }
  put({0xFF, 0xD9});
  return j;
}

void set_frame_rates(benchmark::State& state, std::size_t frame_bytes) {
  const auto frames = static_cast<double>(state.iterations());
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(frame_bytes));
  state.counters["frames_per_s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["x_30fps"] = benchmark::Counter(frames / kCameraFps, benchmark::Counter::kIsRate);
}

void BM_InspectMjpegFrame(benchmark::State& state) {
  const std::vector<std::byte> frame = synthetic_mjpeg(static_cast<std::size_t>(state.range(0)));
  if (!inspect_jpeg_frame(frame).ok()) {
    state.SkipWithError("synthetic MJPEG frame rejected");
    return;
  }
  for (auto _ : state) {
    JpegInspection r = inspect_jpeg_frame(frame);
    benchmark::DoNotOptimize(r);
  }
  set_frame_rates(state, frame.size());
}
BENCHMARK(BM_InspectMjpegFrame)->Arg(60000)->Arg(200000);

std::vector<std::byte> yuyv_frame() {
  std::vector<std::byte> f(static_cast<std::size_t>(kWidth) * 2 * kHeight);
  std::mt19937 rng(3);
  for (std::byte& b : f) b = static_cast<std::byte>(rng() & 0xFFU);
  return f;
}

void BM_YuyvToGray(benchmark::State& state) {
  const std::vector<std::byte> f = yuyv_frame();
  std::vector<std::uint8_t> gray(static_cast<std::size_t>(kWidth) * kHeight);
  for (auto _ : state) {
    benchmark::DoNotOptimize(yuyv_to_gray({kWidth, kHeight, 2 * kWidth}, f, gray));
    benchmark::ClobberMemory();
  }
  set_frame_rates(state, f.size());
}
BENCHMARK(BM_YuyvToGray);

void BM_YuyvToRgb(benchmark::State& state) {
  const std::vector<std::byte> f = yuyv_frame();
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(kWidth) * kHeight * 3);
  for (auto _ : state) {
    benchmark::DoNotOptimize(yuyv_to_rgb({kWidth, kHeight, 2 * kWidth}, f, rgb));
    benchmark::ClobberMemory();
  }
  set_frame_rates(state, f.size());
}
BENCHMARK(BM_YuyvToRgb);

// What the DDS outlet does to a YUYV frame after conversion: PNG with zlib level 1. Image content decides
// the cost, so a camera-like one: horizontal and vertical gradients plus a little sensor noise.
void BM_EncodePngRgb(benchmark::State& state) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(kWidth) * kHeight * 3);
  std::mt19937 rng(5);
  for (std::uint32_t y = 0; y < kHeight; ++y) {
    for (std::uint32_t x = 0; x < kWidth; ++x) {
      const std::size_t at = (static_cast<std::size_t>(y) * kWidth + x) * 3;
      const int noise = static_cast<int>(rng() % 7U) - 3;
      rgb[at + 0] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(x * 255 / kWidth) + noise, 0, 255));
      rgb[at + 1] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(y * 255 / kHeight) + noise, 0, 255));
      rgb[at + 2] = static_cast<std::uint8_t>(std::clamp(128 + noise, 0, 255));
    }
  }
  const daemon::PngImage image{kWidth, kHeight, daemon::PngColor::kRgb8, rgb};
  std::vector<std::uint8_t> scratch, png;
  for (auto _ : state) {
    if (!daemon::encode_png(image, 1, scratch, png).ok()) {
      state.SkipWithError("encode_png failed");
      return;
    }
    benchmark::DoNotOptimize(png.data());
  }
  set_frame_rates(state, rgb.size());
  state.counters["png_bytes"] = static_cast<double>(png.size());
}
BENCHMARK(BM_EncodePngRgb);

void BM_DecodeCameraFrameRecord(benchmark::State& state) {
  const std::vector<std::byte> payload = synthetic_mjpeg(60000);
  CameraFrameRecordHeader h;
  h.fourcc = kFourccMjpeg;
  h.width = kWidth;
  h.height = kHeight;
  h.flags = CameraFrameRecordFlags::kDeviceTimeMonotonic;
  std::vector<std::byte> record(kCameraFrameRecordHeaderBytes + payload.size());
  if (!encode_camera_frame_record(h, payload, record).ok()) {
    state.SkipWithError("encode failed");
    return;
  }
  for (auto _ : state) {
    Result<CameraFrameRecordView> v = decode_camera_frame_record(record);
    benchmark::DoNotOptimize(v);
  }
  set_frame_rates(state, record.size());
}
BENCHMARK(BM_DecodeCameraFrameRecord);

void BM_DecodeGpioEdgeRecord(benchmark::State& state) {
  GpioEdgeRecord r;
  r.edge.line = 17;
  r.edge.event_time = Time::from_ns(5'000'000'000);
  r.edge.receive_time = Time::from_ns(5'000'050'000);
  std::vector<std::byte> bytes(kGpioEdgeRecordBytes);
  if (!encode_gpio_edge_record(r, bytes).ok()) {
    state.SkipWithError("encode failed");
    return;
  }
  for (auto _ : state) {
    Result<GpioEdgeRecord> d = decode_gpio_edge_record(bytes);
    benchmark::DoNotOptimize(d);
  }
  state.counters["edges_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodeGpioEdgeRecord);

}  // namespace
}  // namespace cairn::drivers

BENCHMARK_MAIN();
