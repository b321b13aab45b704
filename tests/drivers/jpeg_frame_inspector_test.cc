#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/drivers/camera/jpeg_frame_inspector.h"

namespace cairn::drivers {
namespace {

using Bytes = std::vector<std::byte>;

void append(Bytes& out, std::initializer_list<int> values) {
  for (int v : values) out.push_back(static_cast<std::byte>(v));
}

// A complete baseline JPEG built by hand: 16x8 pixels, one 8-bit component (grey), one DQT, a DC and
// an AC Huffman table with a single 1-bit code each (DC category 0, AC end-of-block), and a scan of
// two blocks coded as "0 0 | 0 0" padded with 1-bits → one byte 0x0F. Every block decodes to mid-grey.
Bytes minimal_baseline_jpeg() {
  Bytes j;
  append(j, {0xFF, 0xD8});                                                  // SOI
  append(j, {0xFF, 0xE0, 0x00, 0x10, 'J', 'F', 'I', 'F', 0x00, 0x01, 0x01,  // APP0 JFIF 1.1
             0x00, 0x00, 0x01, 0x00, 0x01, 0x00, 0x00});
  append(j, {0xFF, 0xDB, 0x00, 0x43, 0x00});                                // DQT, table 0, 8-bit
  for (int i = 0; i < 64; ++i) append(j, {1});
  append(j, {0xFF, 0xC0, 0x00, 0x0B, 0x08, 0x00, 0x08, 0x00, 0x10, 0x01,    // SOF0 P=8 Y=8 X=16 Nf=1
             0x01, 0x11, 0x00});                                            //   C1 H1V1 Tq0
  append(j, {0xFF, 0xC4, 0x00, 0x14, 0x00, 0x01});                          // DHT DC0: one code of length 1
  for (int i = 0; i < 15; ++i) append(j, {0x00});
  append(j, {0x00});                                                        //   symbol: category 0
  append(j, {0xFF, 0xC4, 0x00, 0x14, 0x10, 0x01});                          // DHT AC0: one code of length 1
  for (int i = 0; i < 15; ++i) append(j, {0x00});
  append(j, {0x00});                                                        //   symbol: EOB
  append(j, {0xFF, 0xDA, 0x00, 0x08, 0x01, 0x01, 0x00, 0x00, 0x3F, 0x00});  // SOS Ns=1 Cs1 Td0Ta0 Ss0 Se63 AhAl0
  append(j, {0x0F});                                                        // entropy-coded data
  append(j, {0xFF, 0xD9});                                                  // EOI
  return j;
}

std::size_t find_marker(const Bytes& j, int marker) {
  for (std::size_t i = 0; i + 1 < j.size(); ++i) {
    if (j[i] == std::byte{0xFF} && j[i + 1] == static_cast<std::byte>(marker)) return i;
  }
  return j.size();
}

TEST(JpegFrameInspector, AcceptsAHandBuiltBaselineJpegAndReadsItsFrameHeader) {
  const Bytes j = minimal_baseline_jpeg();
  const JpegInspection r = inspect_jpeg_frame(j);
  ASSERT_TRUE(r.ok()) << to_string(r.defect) << " at " << r.offset;
  EXPECT_EQ(r.info.width, 16);
  EXPECT_EQ(r.info.height, 8);
  EXPECT_EQ(r.info.components, 1);
  EXPECT_EQ(r.info.precision_bits, 8);
  EXPECT_EQ(r.info.frame_marker, 0xC0);
  EXPECT_FALSE(r.info.progressive);
  EXPECT_TRUE(r.info.has_huffman_tables);
  EXPECT_TRUE(r.info.has_quantization_tables);
  EXPECT_EQ(r.info.scans, 1);
  EXPECT_EQ(r.info.eoi_offset, j.size() - 2);
  EXPECT_EQ(r.info.trailing_bytes, 0U);
}

TEST(JpegFrameInspector, WalksStuffedBytesRestartMarkersAndTrailingPadding) {
  Bytes j = minimal_baseline_jpeg();
  j.resize(j.size() - 2);  // drop EOI
  append(j, {0x12, 0xFF, 0x00, 0x34, 0xFF, 0xD0, 0x56, 0xFF, 0xFF, 0xD9, 0x00, 0x00, 0x00});
  const JpegInspection r = inspect_jpeg_frame(j);
  ASSERT_TRUE(r.ok()) << to_string(r.defect) << " at " << r.offset;
  EXPECT_EQ(r.info.trailing_bytes, 3U);
  EXPECT_EQ(r.info.eoi_offset, j.size() - 5);
}

TEST(JpegFrameInspector, UvcFrameWithoutHuffmanTablesIsAcceptedAndFlagged) {
  Bytes j = minimal_baseline_jpeg();
  const std::size_t dht = find_marker(j, 0xC4);
  j.erase(j.begin() + static_cast<std::ptrdiff_t>(dht), j.begin() + static_cast<std::ptrdiff_t>(dht + 2 * 22));
  const JpegInspection r = inspect_jpeg_frame(j);
  ASSERT_TRUE(r.ok()) << to_string(r.defect) << " at " << r.offset;
  EXPECT_FALSE(r.info.has_huffman_tables);
}

TEST(JpegFrameInspector, ProgressiveFrameHeaderIsRecognised) {
  Bytes j = minimal_baseline_jpeg();
  j[find_marker(j, 0xC0) + 1] = std::byte{0xC2};
  const JpegInspection r = inspect_jpeg_frame(j);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.info.progressive);
  EXPECT_EQ(r.info.frame_marker, 0xC2);
}

TEST(JpegFrameInspector, EveryTruncationIsRejectedAtOrBeforeTheCut) {
  const Bytes j = minimal_baseline_jpeg();
  for (std::size_t n = 0; n < j.size(); ++n) {
    const JpegInspection r = inspect_jpeg_frame(std::span<const std::byte>(j.data(), n));
    EXPECT_FALSE(r.ok()) << "accepted a JPEG cut to " << n << " bytes";
    EXPECT_LE(r.offset, n);
  }
}

TEST(JpegFrameInspector, RejectsGarbageWithReasonAndOffset) {
  const Bytes j = minimal_baseline_jpeg();
  {
    Bytes g = j;
    g[1] = std::byte{0xD9};
    const JpegInspection r = inspect_jpeg_frame(g);
    EXPECT_EQ(r.defect, JpegDefect::kMissingSoi);
    EXPECT_EQ(r.offset, 0U);
  }
  {
    Bytes g = j;
    g[2] = std::byte{0x00};  // the APP0 marker's FF
    const JpegInspection r = inspect_jpeg_frame(g);
    EXPECT_EQ(r.defect, JpegDefect::kExpectedMarker);
    EXPECT_EQ(r.offset, 2U);
  }
  {
    Bytes g = j;  // APP0 length 0xFFFF runs past the end
    g[4] = std::byte{0xFF};
    g[5] = std::byte{0xFF};
    const JpegInspection r = inspect_jpeg_frame(g);
    EXPECT_EQ(r.defect, JpegDefect::kTruncatedSegment);
    EXPECT_EQ(r.offset, 4U);
  }
  {
    Bytes g = j;  // APP0 length 1
    g[4] = std::byte{0x00};
    g[5] = std::byte{0x01};
    EXPECT_EQ(inspect_jpeg_frame(g).defect, JpegDefect::kBadSegmentLength);
  }
  {
    Bytes g = j;  // width 0
    const std::size_t sof = find_marker(g, 0xC0);
    g[sof + 7] = std::byte{0x00};
    g[sof + 8] = std::byte{0x00};
    const JpegInspection r = inspect_jpeg_frame(g);
    EXPECT_EQ(r.defect, JpegDefect::kBadFrameHeader);
    EXPECT_EQ(r.offset, sof + 4);
  }
  {
    Bytes g = j;  // component count 2 but room for 1
    g[find_marker(g, 0xC0) + 9] = std::byte{0x02};
    EXPECT_EQ(inspect_jpeg_frame(g).defect, JpegDefect::kBadSegmentLength);
  }
  {
    Bytes g = j;  // SOF0 turned into a COM segment: the scan comes before any frame header
    g[find_marker(g, 0xC0) + 1] = std::byte{0xFE};
    EXPECT_EQ(inspect_jpeg_frame(g).defect, JpegDefect::kScanBeforeFrame);
  }
  {
    Bytes g = j;  // scan with 0 components
    g[find_marker(g, 0xDA) + 4] = std::byte{0x00};
    EXPECT_EQ(inspect_jpeg_frame(g).defect, JpegDefect::kBadScanHeader);
  }
  {
    Bytes g = {std::byte{0xFF}, std::byte{0xD8}, std::byte{0xFF}, std::byte{0xD9}};  // no scan
    const JpegInspection r = inspect_jpeg_frame(g);
    EXPECT_EQ(r.defect, JpegDefect::kUnexpectedMarker);
    EXPECT_EQ(r.offset, 2U);
  }
  {
    Bytes g(4096, std::byte{0x5A});
    EXPECT_EQ(inspect_jpeg_frame(g).defect, JpegDefect::kMissingSoi);
  }
  EXPECT_EQ(inspect_jpeg_frame({}).defect, JpegDefect::kTooShort);
}

}  // namespace
}  // namespace cairn::drivers
