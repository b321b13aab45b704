#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/camera/yuyv_frame.h"

namespace cairn::drivers {
namespace {

// Slow, obvious BT.601 limited-range conversion in double precision (protocols.md §6.3).
std::uint8_t reference_channel(double v) {
  const double r = std::round(v);
  return static_cast<std::uint8_t>(r < 0 ? 0 : (r > 255 ? 255 : r));
}

TEST(YuyvFrame, ValidatesSizeStrideAndPairs) {
  EXPECT_EQ(check_yuyv_frame({640, 480, 1280}, 640 * 480 * 2), YuyvDefect::kNone);
  EXPECT_EQ(check_yuyv_frame({640, 480, 1344}, 1344 * 480 + 100), YuyvDefect::kNone);  // padded rows + extra
  EXPECT_EQ(check_yuyv_frame({640, 480, 1280}, 640 * 480 * 2 - 1), YuyvDefect::kTruncated);
  EXPECT_EQ(check_yuyv_frame({640, 480, 1000}, 1 << 20), YuyvDefect::kStrideTooSmall);
  EXPECT_EQ(check_yuyv_frame({641, 480, 1282}, 1 << 20), YuyvDefect::kOddWidth);
  EXPECT_EQ(check_yuyv_frame({0, 480, 1280}, 1 << 20), YuyvDefect::kZeroSize);
  EXPECT_EQ(check_yuyv_frame({640, 0, 1280}, 1 << 20), YuyvDefect::kZeroSize);
  EXPECT_EQ(check_yuyv_frame({65534, 0xFFFFFFFFU, 0xFFFFFFFFU}, 1 << 20), YuyvDefect::kTruncated);
}

TEST(YuyvFrame, GrayTakesLumaAndSkipsRowPadding) {
  const YuyvLayout layout{4, 2, 10};  // 8 bytes of pixels + 2 padding bytes per row
  std::vector<std::byte> f(20, std::byte{0xEE});
  const std::uint8_t y[2][4] = {{10, 20, 30, 40}, {50, 60, 70, 80}};
  for (std::size_t r = 0; r < 2; ++r) {
    for (std::size_t x = 0; x < 4; ++x) f[r * 10 + 2 * x] = static_cast<std::byte>(y[r][x]);
  }
  std::vector<std::uint8_t> gray(8);
  ASSERT_EQ(yuyv_to_gray(layout, f, gray), YuyvDefect::kNone);
  EXPECT_EQ(gray, (std::vector<std::uint8_t>{10, 20, 30, 40, 50, 60, 70, 80}));
  std::vector<std::uint8_t> small(7);
  EXPECT_EQ(yuyv_to_gray(layout, f, small), YuyvDefect::kTruncated);
  EXPECT_EQ(yuyv_to_gray(layout, std::span<const std::byte>(f).first(19), gray), YuyvDefect::kTruncated);
}

TEST(YuyvFrame, RgbMatchesTheBt601FormulaWithinOneLevel) {
  // Every (Y, U, V) on a coarse grid, one pixel pair each.
  std::vector<std::byte> f;
  std::vector<std::uint8_t> yuv;
  for (int yv = 0; yv < 256; yv += 15) {
    for (int u = 0; u < 256; u += 17) {
      for (int v = 0; v < 256; v += 17) {
        for (int k : {yv, u, 255 - yv, v}) f.push_back(static_cast<std::byte>(k));
        yuv.insert(yuv.end(), {static_cast<std::uint8_t>(yv), static_cast<std::uint8_t>(u),
                               static_cast<std::uint8_t>(255 - yv), static_cast<std::uint8_t>(v)});
      }
    }
  }
  const std::uint32_t width = static_cast<std::uint32_t>(f.size() / 2);
  std::vector<std::uint8_t> rgb(3 * width);
  ASSERT_EQ(yuyv_to_rgb({width, 1, 2 * width}, f, rgb), YuyvDefect::kNone);
  int worst = 0;
  for (std::size_t pair = 0; pair < yuv.size() / 4; ++pair) {
    const double d = yuv[4 * pair + 1] - 128.0;
    const double e = yuv[4 * pair + 3] - 128.0;
    for (std::size_t k = 0; k < 2; ++k) {
      const double c = yuv[4 * pair + 2 * k] - 16.0;
      const std::uint8_t expect[3] = {reference_channel(1.164 * c + 1.596 * e),
                                      reference_channel(1.164 * c - 0.392 * d - 0.813 * e),
                                      reference_channel(1.164 * c + 2.017 * d)};
      for (std::size_t ch = 0; ch < 3; ++ch) {
        worst = std::max(worst, std::abs(rgb[3 * (2 * pair + k) + ch] - expect[ch]));
      }
    }
  }
  EXPECT_LE(worst, 1);
  // Known anchors: limited-range black and white.
  std::vector<std::byte> bw = {std::byte{16}, std::byte{128}, std::byte{235}, std::byte{128}};
  std::vector<std::uint8_t> out(6);
  ASSERT_EQ(yuyv_to_rgb({2, 1, 4}, bw, out), YuyvDefect::kNone);
  EXPECT_EQ(out, (std::vector<std::uint8_t>{0, 0, 0, 255, 255, 255}));
}

}  // namespace
}  // namespace cairn::drivers
