#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/camera/camera_frame_record.h"
#include "cairn/drivers/camera/pixel_format.h"

namespace cairn::drivers {
namespace {

CameraFrameRecordHeader sample_header() {
  CameraFrameRecordHeader h;
  h.fourcc = kFourccMjpeg;
  h.width = 1280;
  h.height = 720;
  h.bytes_per_line = 0;
  h.sequence = 4242;
  h.flags = CameraFrameRecordFlags::kDeviceTimeMonotonic | CameraFrameRecordFlags::kStartOfExposure;
  h.device_time_ns = 0x0123456789ABCDEF;
  h.v4l2_buffer_flags = 0x12001;
  return h;
}

std::vector<std::byte> payload_of(std::size_t n) {
  std::vector<std::byte> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = static_cast<std::byte>(i * 7 + 3);
  return p;
}

std::vector<std::byte> encoded(const CameraFrameRecordHeader& h, const std::vector<std::byte>& payload) {
  std::vector<std::byte> out(kCameraFrameRecordHeaderBytes + payload.size());
  Result<std::size_t> n = encode_camera_frame_record(h, payload, out);
  EXPECT_TRUE(n.ok());
  return out;
}

TEST(PixelFormat, ParsesConfigNamesAndPrintsFourcc) {
  EXPECT_EQ(parse_capture_pixel_format("YUYV"), kFourccYuyv);
  EXPECT_EQ(parse_capture_pixel_format("MJPG"), kFourccMjpeg);
  EXPECT_EQ(parse_capture_pixel_format("mjpeg"), kFourccMjpeg);
  EXPECT_FALSE(parse_capture_pixel_format("NV12").has_value());
  EXPECT_EQ(kFourccYuyv, 0x56595559U);
  EXPECT_EQ(kFourccMjpeg, 0x47504A4DU);
  EXPECT_EQ(fourcc_to_string(kFourccMjpeg), "MJPG");
  EXPECT_EQ(fourcc_to_string(0x00595559), "YUY?");
}

TEST(CameraFrameRecord, RoundTripsHeaderAndPayloadBitExactly) {
  const std::vector<std::byte> payload = payload_of(1000);
  const std::vector<std::byte> bytes = encoded(sample_header(), payload);
  // Golden header bytes: magic, version, header size, fourcc.
  EXPECT_EQ(bytes[0], std::byte{'C'});
  EXPECT_EQ(bytes[3], std::byte{'F'});
  EXPECT_EQ(bytes[4], std::byte{1});
  EXPECT_EQ(bytes[6], std::byte{48});
  EXPECT_EQ(bytes[8], std::byte{'M'});
  EXPECT_EQ(bytes[32], std::byte{0xEF});  // device time, little-endian
  EXPECT_EQ(bytes[39], std::byte{0x01});
  const Result<CameraFrameRecordView> view = decode_camera_frame_record(bytes);
  ASSERT_TRUE(view.ok()) << view.error().message;
  const CameraFrameRecordHeader& h = view->header;
  EXPECT_EQ(h.fourcc, kFourccMjpeg);
  EXPECT_EQ(h.width, 1280U);
  EXPECT_EQ(h.height, 720U);
  EXPECT_EQ(h.sequence, 4242U);
  EXPECT_EQ(h.device_time_ns, 0x0123456789ABCDEF);
  EXPECT_EQ(h.payload_bytes, 1000U);
  EXPECT_EQ(h.v4l2_buffer_flags, 0x12001U);
  ASSERT_EQ(view->payload.size(), payload.size());
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), view->payload.begin()));

  const CameraFrame frame = to_camera_frame(*view, Time::from_ns(77));
  EXPECT_EQ(frame.receive_time, Time::from_ns(77));
  ASSERT_TRUE(frame.device_time.has_value());
  EXPECT_EQ(frame.device_time->ns(), 0x0123456789ABCDEF);
  EXPECT_EQ(frame.data, payload);
}

TEST(CameraFrameRecord, DeviceTimeIsDroppedWhenNotMonotonic) {
  CameraFrameRecordHeader h = sample_header();
  h.flags = 0;
  const std::vector<std::byte> bytes = encoded(h, payload_of(4));
  const Result<CameraFrameRecordView> view = decode_camera_frame_record(bytes);
  ASSERT_TRUE(view.ok());
  EXPECT_FALSE(to_camera_frame(*view, Time::from_ns(1)).device_time.has_value());
}

TEST(CameraFrameRecord, EncodeRefusesAShortBuffer) {
  std::vector<std::byte> out(kCameraFrameRecordHeaderBytes + 9);
  EXPECT_FALSE(encode_camera_frame_record(sample_header(), payload_of(10), out).ok());
  std::vector<std::byte> tiny(47);
  EXPECT_FALSE(encode_camera_frame_record_header(sample_header(), tiny).ok());
}

TEST(CameraFrameRecord, RejectsTruncatedWrongMagicVersionSizesAndFlags) {
  const std::vector<std::byte> good = encoded(sample_header(), payload_of(64));
  const auto error_of = [](std::vector<std::byte> b) {
    Result<CameraFrameRecordView> r = decode_camera_frame_record(b);
    return r.ok() ? std::string("accepted") : r.error().message;
  };
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_FALSE(decode_camera_frame_record(std::span<const std::byte>(good.data(), n)).ok()) << n;
  }
  EXPECT_NE(error_of({good.begin(), good.begin() + 10}).find("truncated header"), std::string::npos);
  std::vector<std::byte> b = good;
  b[0] = std::byte{'X'};
  EXPECT_NE(error_of(b).find("wrong magic"), std::string::npos);
  b = good;
  b[4] = std::byte{2};
  EXPECT_NE(error_of(b).find("unsupported version 2 at byte 4"), std::string::npos);
  b = good;
  b[6] = std::byte{0xFF};  // header_bytes 255 > record
  EXPECT_NE(error_of(b).find("bad header_bytes"), std::string::npos);
  b = good;
  b[40] = std::byte{0xFF};  // payload_bytes huge
  b[43] = std::byte{0xFF};
  EXPECT_NE(error_of(b).find("payload_bytes"), std::string::npos);
  b = good;
  b.push_back(std::byte{0});  // one byte more than payload_bytes says
  EXPECT_NE(error_of(b).find("bytes follow the header"), std::string::npos);
  b = good;
  b[12] = b[13] = b[14] = b[15] = std::byte{0};
  EXPECT_NE(error_of(b).find("bad width 0"), std::string::npos);
  b = good;
  b[19] = std::byte{0x01};  // height 2^24 + 720
  EXPECT_NE(error_of(b).find("bad height"), std::string::npos);
  b = good;
  b[31] = std::byte{0x80};
  EXPECT_NE(error_of(b).find("unknown flags"), std::string::npos);
}

TEST(CameraFrameRecord, LongerHeaderOfANewerWriterIsSkipped) {
  const std::vector<std::byte> payload = payload_of(16);
  std::vector<std::byte> b = encoded(sample_header(), payload);
  b.insert(b.begin() + 48, 8, std::byte{0xAA});  // 8 bytes of future header fields
  b[6] = std::byte{56};
  const Result<CameraFrameRecordView> view = decode_camera_frame_record(b);
  ASSERT_TRUE(view.ok()) << view.error().message;
  ASSERT_EQ(view->payload.size(), 16U);
  EXPECT_TRUE(std::equal(payload.begin(), payload.end(), view->payload.begin()));
}

}  // namespace
}  // namespace cairn::drivers
