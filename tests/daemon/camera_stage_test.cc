// Camera frames to sensor_msgs/CompressedImage content: MJPG records pass through byte for byte as
// "jpeg", YUYV records become PNGs whose inflated pixels are the BT.601 RGB conversion, bad records are
// counted per reason, and the stage converts only frames the sink asks for.

#include "cairn/daemon/camera_stage.h"

#include <zlib.h>

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "../support/tiny_jpeg.h"
#include "cairn/drivers/camera/pixel_format.h"
#include "cairn/drivers/camera/yuyv_frame.h"

namespace cairn::daemon {
namespace {

std::vector<std::byte> camera_record(std::uint32_t fourcc, std::uint32_t w, std::uint32_t h, std::uint32_t stride,
                                     const std::vector<std::uint8_t>& payload, std::uint32_t sequence,
                                     std::optional<std::int64_t> device_time_ns) {
  drivers::CameraFrameRecordHeader header;
  header.fourcc = fourcc;
  header.width = w;
  header.height = h;
  header.bytes_per_line = stride;
  header.sequence = sequence;
  if (device_time_ns) {
    header.flags = drivers::CameraFrameRecordFlags::kDeviceTimeMonotonic;
    header.device_time_ns = *device_time_ns;
  }
  std::vector<std::byte> out(drivers::kCameraFrameRecordHeaderBytes + payload.size());
  const auto n = drivers::encode_camera_frame_record(header, std::as_bytes(std::span(payload)), out);
  EXPECT_TRUE(n.ok());
  return out;
}

drivers::CameraFrameRecordView view_of(const std::vector<std::byte>& record) {
  auto v = drivers::decode_camera_frame_record(record);
  EXPECT_TRUE(v.ok()) << v.error().message;
  return *v;
}

std::uint32_t be32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return (std::uint32_t{b[at]} << 24) | (std::uint32_t{b[at + 1]} << 16) | (std::uint32_t{b[at + 2]} << 8) | b[at + 3];
}

TEST(CameraImage, MjpegFramesPassThroughUnchangedAsJpeg) {
  std::vector<std::uint8_t> jpeg = testing::tiny_jpeg(16, 8, "frame 7");
  jpeg.insert(jpeg.end(), {0, 0, 0});  // UVC bytesused padding after the EOI is kept as recorded
  const auto record = camera_record(drivers::kFourccMjpeg, 16, 8, 0, jpeg, 7, 123456789);
  CameraImageScratch scratch;
  CompressedImageFrame out;
  out.data.assign(1000, 0xAB);  // a reused slot holding an older, larger frame
  ASSERT_EQ(fill_compressed_image(view_of(record), Time::from_ns(5), scratch, out), CameraImageDefect::kNone);
  EXPECT_EQ(out.format, "jpeg");
  EXPECT_EQ(out.data, jpeg);
  EXPECT_EQ(out.stamp, Time::from_ns(123456789));  // device time when the record has it
  EXPECT_EQ(out.width, 16U);
  EXPECT_EQ(out.height, 8U);
  EXPECT_EQ(out.camera_sequence, 7U);

  const auto no_device_time = camera_record(drivers::kFourccMjpeg, 16, 8, 0, jpeg, 8, std::nullopt);
  ASSERT_EQ(fill_compressed_image(view_of(no_device_time), Time::from_ns(42), scratch, out), CameraImageDefect::kNone);
  EXPECT_EQ(out.stamp, Time::from_ns(42));
}

TEST(CameraImage, TruncatedJpegAndUnknownFormatsAreRefused) {
  std::vector<std::uint8_t> jpeg = testing::tiny_jpeg(8, 8, "x");
  jpeg.resize(jpeg.size() - 2);  // no EOI
  CameraImageScratch scratch;
  CompressedImageFrame out;
  EXPECT_EQ(fill_compressed_image(view_of(camera_record(drivers::kFourccMjpeg, 8, 8, 0, jpeg, 1, 1)), Time(), scratch,
                                  out),
            CameraImageDefect::kMalformedJpeg);
  EXPECT_EQ(fill_compressed_image(view_of(camera_record(drivers::make_fourcc('G', 'R', 'E', 'Y'), 8, 8, 8,
                                                        std::vector<std::uint8_t>(64), 1, 1)),
                                  Time(), scratch, out),
            CameraImageDefect::kUnsupportedFormat);
  // YUYV rows shorter than the layout says.
  EXPECT_EQ(fill_compressed_image(view_of(camera_record(drivers::kFourccYuyv, 8, 4, 16, std::vector<std::uint8_t>(40),
                                                        1, 1)),
                                  Time(), scratch, out),
            CameraImageDefect::kBadYuyv);
}

TEST(CameraImage, YuyvFramesBecomePngsOfTheirRgbConversion) {
  const std::uint32_t w = 6, h = 4, stride = 16;  // 12 bytes of pixels + 4 of padding per row
  std::vector<std::uint8_t> yuyv(stride * h);
  for (std::size_t i = 0; i < yuyv.size(); ++i) yuyv[i] = static_cast<std::uint8_t>(16 + (i * 29) % 220);
  const auto record = camera_record(drivers::kFourccYuyv, w, h, stride, yuyv, 3, 99);
  CameraImageScratch scratch;
  CompressedImageFrame out;
  ASSERT_EQ(fill_compressed_image(view_of(record), Time(), scratch, out), CameraImageDefect::kNone);
  EXPECT_EQ(out.format, "png");

  std::vector<std::uint8_t> rgb(w * h * 3);
  ASSERT_EQ(drivers::yuyv_to_rgb({w, h, stride}, std::as_bytes(std::span(yuyv)), rgb), drivers::YuyvDefect::kNone);
  // IHDR at 8, IDAT right after it (33); inflate IDAT and compare every row after its filter byte.
  ASSERT_GT(out.data.size(), 45U);
  EXPECT_EQ(be32(out.data, 16), w);
  EXPECT_EQ(be32(out.data, 20), h);
  EXPECT_EQ(out.data[25], 2);  // truecolour
  const std::uint32_t idat_length = be32(out.data, 33);
  ASSERT_EQ(std::memcmp(out.data.data() + 37, "IDAT", 4), 0);
  std::vector<std::uint8_t> raw((w * 3 + 1) * h);
  uLongf n = static_cast<uLongf>(raw.size());
  ASSERT_EQ(uncompress(raw.data(), &n, out.data.data() + 41, idat_length), Z_OK);
  ASSERT_EQ(n, raw.size());
  for (std::uint32_t y = 0; y < h; ++y) {
    std::uint8_t* row = raw.data() + y * (w * 3 + 1);
    ASSERT_EQ(row[0], 1) << "filter type Sub";
    for (std::size_t i = 3; i < w * 3; ++i) row[1 + i] = static_cast<std::uint8_t>(row[1 + i] + row[1 + i - 3]);
    EXPECT_EQ(std::memcmp(row + 1, rgb.data() + y * w * 3, w * 3), 0) << "row " << y;
  }
}

// A sink that wants every other frame.
class AlternateSink final : public CameraImageSink {
 public:
  CompressedImageFrame* camera_frame_slot(std::size_t camera, Time) override {
    EXPECT_EQ(camera, 2U);
    return (asked++ % 2 == 0) ? &slot : nullptr;
  }
  void publish_camera_frame(std::size_t camera) override {
    EXPECT_EQ(camera, 2U);
    published.push_back(slot);
  }
  int asked = 0;
  CompressedImageFrame slot;
  std::vector<CompressedImageFrame> published;
};

TEST(CameraStage, ConvertsOnlyWantedFramesAndCountsBadRecords) {
  PacketPool pool("camera", 8, 4096);
  BoundedQueue input("camera->decode", 8, QueueOverflowPolicy::kNeverDrop);
  AlternateSink sink;
  CameraStage stage(input, pool, sink, 2);
  StageMetrics metrics("decode.camera");
  std::atomic<bool> stop{false};
  const auto feed = [&](const std::vector<std::byte>& bytes) {
    const std::uint32_t handle = *pool.acquire();
    PacketSlot& slot = pool.slot(handle);
    std::memcpy(slot.data, bytes.data(), bytes.size());
    slot.size = static_cast<std::uint32_t>(bytes.size());
    slot.receive_time = Time::from_ns(1000);
    slot.enqueue_time = monotonic_now();
    pool.publish(handle, 1);
    ASSERT_TRUE(input.push_blocking(handle, stop));
    while (stage.poll_once(metrics)) {
    }
  };
  std::vector<std::vector<std::uint8_t>> jpegs;
  for (int i = 0; i < 4; ++i) {
    jpegs.push_back(testing::tiny_jpeg(8, 8, "frame " + std::to_string(i)));
    feed(camera_record(drivers::kFourccMjpeg, 8, 8, 0, jpegs.back(), static_cast<std::uint32_t>(i), std::nullopt));
  }
  std::vector<std::byte> garbage(60, std::byte{0x55});
  feed(garbage);
  const CameraStageStats s = stage.stats();
  EXPECT_EQ(s.records, 5U);
  EXPECT_EQ(s.published, 2U);
  EXPECT_EQ(s.skipped, 2U);
  EXPECT_EQ(s.errors, 1U);
  EXPECT_EQ(s.errors_by_reason.at("malformed_record"), 1U);
  EXPECT_EQ(metrics.errors.load(), 1U);
  ASSERT_EQ(sink.published.size(), 2U);
  EXPECT_EQ(sink.published[0].data, jpegs[0]);
  EXPECT_EQ(sink.published[1].data, jpegs[2]);
  EXPECT_EQ(sink.published[1].camera_sequence, 2U);
  EXPECT_EQ(pool.in_flight(), 0U);
}

}  // namespace
}  // namespace cairn::daemon
