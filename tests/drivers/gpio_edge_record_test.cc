#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/gpio/gpio_edge_record.h"

namespace cairn::drivers {
namespace {

GpioEdgeRecord sample() {
  GpioEdgeRecord r;
  r.edge.line = 17;
  r.edge.direction = GpioEdge::Direction::kFalling;
  r.edge.event_time = Time::from_ns(123456789012345);
  r.edge.receive_time = Time::from_ns(123456789099999);
  r.flags = GpioEdgeRecordFlags::kEventTimeFromRealtime;
  return r;
}

std::vector<std::byte> encoded(const GpioEdgeRecord& r) {
  std::vector<std::byte> out(kGpioEdgeRecordBytes);
  EXPECT_TRUE(encode_gpio_edge_record(r, out).ok());
  return out;
}

std::string error_of(const std::vector<std::byte>& b) {
  Result<GpioEdgeRecord> r = decode_gpio_edge_record(b);
  return r.ok() ? std::string("accepted") : r.error().message;
}

TEST(GpioEdgeRecord, RoundTripsEveryFieldWithGoldenLayout) {
  const std::vector<std::byte> b = encoded(sample());
  const std::vector<std::byte> golden_prefix = {std::byte{'G'}, std::byte{'P'}, std::byte{'I'}, std::byte{'E'},
                                                std::byte{1},   std::byte{0},   std::byte{1},   std::byte{1},
                                                std::byte{17},  std::byte{0},   std::byte{0},   std::byte{0}};
  EXPECT_TRUE(std::equal(golden_prefix.begin(), golden_prefix.end(), b.begin()));
  const Result<GpioEdgeRecord> r = decode_gpio_edge_record(b);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->edge.line, 17U);
  EXPECT_EQ(r->edge.direction, GpioEdge::Direction::kFalling);
  EXPECT_EQ(r->edge.event_time, Time::from_ns(123456789012345));
  EXPECT_EQ(r->edge.receive_time, Time::from_ns(123456789099999));
  EXPECT_EQ(r->flags, GpioEdgeRecordFlags::kEventTimeFromRealtime);

  GpioEdgeRecord rising = sample();
  rising.edge.direction = GpioEdge::Direction::kRising;
  rising.flags = 0;
  const Result<GpioEdgeRecord> r2 = decode_gpio_edge_record(encoded(rising));
  ASSERT_TRUE(r2.ok());
  EXPECT_EQ(r2->edge.direction, GpioEdge::Direction::kRising);
}

TEST(GpioEdgeRecord, RejectsWrongSizesMagicVersionDirectionFlagsAndTimes) {
  const std::vector<std::byte> good = encoded(sample());
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_NE(error_of({good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n)}).find("instead of 32"),
              std::string::npos);
  }
  std::vector<std::byte> b = good;
  b.push_back(std::byte{0});
  EXPECT_NE(error_of(b).find("size 33"), std::string::npos);
  b = good;
  b[0] = std::byte{'X'};
  EXPECT_NE(error_of(b).find("wrong magic"), std::string::npos);
  b = good;
  b[5] = std::byte{1};
  EXPECT_NE(error_of(b).find("unsupported version 257"), std::string::npos);
  b = good;
  b[6] = std::byte{2};
  EXPECT_NE(error_of(b).find("bad direction 2 at byte 6"), std::string::npos);
  b = good;
  b[7] = std::byte{0x80};
  EXPECT_NE(error_of(b).find("unknown flags"), std::string::npos);
  b = good;
  b[13] = std::byte{1};
  EXPECT_NE(error_of(b).find("reserved"), std::string::npos);
  b = good;
  b[23] = std::byte{0x80};
  EXPECT_NE(error_of(b).find("negative event time"), std::string::npos);
  b = good;
  b[31] = std::byte{0xFF};
  EXPECT_NE(error_of(b).find("negative receive time"), std::string::npos);
  std::vector<std::byte> small(31);
  EXPECT_FALSE(encode_gpio_edge_record(sample(), small).ok());
}

}  // namespace
}  // namespace cairn::drivers
