#include "cairn/mapping/point_cloud_ply.h"

#include <unistd.h>

#include <bit>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cairn/mapping/voxel_point_cloud_accumulator.h"

namespace cairn::mapping {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class PointCloudPly : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("cairn_ply_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path file(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes;
  char c = 0;
  while (in.get(c)) bytes.push_back(c);
  return bytes;
}

void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

bool bit_equal(const std::vector<VoxelPoint>& a, const std::vector<VoxelPoint>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (int axis = 0; axis < 3; ++axis) {
      if (std::bit_cast<std::uint32_t>(a[i].position_in_map[axis]) != std::bit_cast<std::uint32_t>(b[i].position_in_map[axis])) {
        return false;
      }
    }
    if (std::bit_cast<std::uint32_t>(a[i].intensity) != std::bit_cast<std::uint32_t>(b[i].intensity)) return false;
    if (a[i].count != b[i].count) return false;
  }
  return true;
}

// Random values plus the awkward ones: signed zero, subnormals, extremes, and the largest count.
std::vector<VoxelPoint> awkward_points() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> coordinate(-3000.0F, 3000.0F);
  std::uniform_int_distribution<std::uint32_t> count(1, std::numeric_limits<std::uint32_t>::max());
  std::vector<VoxelPoint> points;
  for (int i = 0; i < 5000; ++i) {
    points.push_back({{coordinate(rng), coordinate(rng), coordinate(rng)}, coordinate(rng) / 10.0F, count(rng)});
  }
  points.push_back({{-0.0F, 0.0F, std::numeric_limits<float>::denorm_min()}, std::numeric_limits<float>::min(), 0});
  points.push_back({{std::numeric_limits<float>::max(), std::numeric_limits<float>::lowest(), 1e-30F}, 0.1F,
                    std::numeric_limits<std::uint32_t>::max()});
  return points;
}

VoxelPointCloudAccumulator accumulate_scene() {
  VoxelAccumulatorOptions options;
  options.voxel_size_m = 0.1;
  options.min_range_m = 0.2;
  options.max_range_m = 30.0;
  VoxelPointCloudAccumulator acc(options);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> coordinate(-10.0F, 10.0F);
  std::uniform_real_distribution<float> brightness(0.0F, 100.0F);
  for (int c = 0; c < 4; ++c) {
    PointCloud cloud;
    for (int i = 0; i < 30'000; ++i) cloud.push_back({coordinate(rng), coordinate(rng), coordinate(rng) / 5}, i, brightness(rng), 0);
    (void)acc.insert(cloud, Rigid3d::from_translation_rpy({0.5 * c, 0.2 * c, 0.0}, 0.0, 0.05 * c, 0.3 * c));
  }
  return acc;
}

TEST_F(PointCloudPly, BinaryRoundTripIsBitExact) {
  const auto points = awkward_points();
  write_ply_binary(file("a.ply"), points);
  EXPECT_TRUE(bit_equal(read_ply(file("a.ply")), points));
}

TEST_F(PointCloudPly, AsciiRoundTripIsBitExact) {
  const auto points = awkward_points();
  write_ply_ascii(file("a.ply"), points);
  EXPECT_TRUE(bit_equal(read_ply(file("a.ply")), points));
}

TEST_F(PointCloudPly, EmptyCloudRoundTrips) {
  write_ply_binary(file("b.ply"), std::vector<VoxelPoint>{});
  write_ply_ascii(file("a.ply"), std::vector<VoxelPoint>{});
  EXPECT_TRUE(read_ply(file("b.ply")).empty());
  EXPECT_TRUE(read_ply(file("a.ply")).empty());
}

TEST_F(PointCloudPly, BinaryFileHasTheDocumentedHeaderAndLittleEndianVertices) {
  const std::vector<VoxelPoint> points = {{{1.0F, -2.0F, 0.5F}, 3.0F, 0x01020304U}};
  write_ply_binary(file("a.ply"), points);
  const std::string expected_header =
      "ply\nformat binary_little_endian 1.0\ncomment cairn voxel point cloud\nelement vertex 1\n"
      "property float x\nproperty float y\nproperty float z\nproperty float intensity\nproperty uint count\n"
      "end_header\n";
  const std::string bytes = bytes_of(file("a.ply"));
  ASSERT_EQ(bytes.size(), expected_header.size() + 20);
  EXPECT_EQ(bytes.substr(0, expected_header.size()), expected_header);
  // 1.0f = 0x3F800000, -2.0f = 0xC0000000, 0.5f = 0x3F000000, 3.0f = 0x40400000, least significant byte first.
  const std::string body("\x00\x00\x80\x3F\x00\x00\x00\xC0\x00\x00\x00\x3F\x00\x00\x40\x40\x04\x03\x02\x01", 20);
  EXPECT_EQ(bytes.substr(expected_header.size()), body);
}

TEST_F(PointCloudPly, AsciiFileHasOneLinePerVertex) {
  write_ply_ascii(file("a.ply"), std::vector<VoxelPoint>{{{1.5F, -2.0F, 0.1F}, 3.0F, 7U}});
  const std::string bytes = bytes_of(file("a.ply"));
  EXPECT_NE(bytes.find("format ascii 1.0\n"), std::string::npos);
  EXPECT_TRUE(bytes.ends_with("end_header\n1.5 -2 0.1 3 7\n"));
}

TEST_F(PointCloudPly, TwoIdenticalAccumulationsWriteByteIdenticalFiles) {
  const VoxelPointCloudAccumulator first = accumulate_scene();
  const VoxelPointCloudAccumulator second = accumulate_scene();
  ASSERT_GT(first.size(), 1000U);
  write_ply_binary(file("1.ply"), first);
  write_ply_binary(file("2.ply"), second);
  write_ply_ascii(file("1.txt.ply"), first);
  write_ply_ascii(file("2.txt.ply"), second);
  EXPECT_EQ(bytes_of(file("1.ply")), bytes_of(file("2.ply")));
  EXPECT_EQ(bytes_of(file("1.txt.ply")), bytes_of(file("2.txt.ply")));
}

TEST_F(PointCloudPly, AccumulatorRoundTripsThroughBothFormats) {
  const VoxelPointCloudAccumulator acc = accumulate_scene();
  write_ply_binary(file("b.ply"), acc);
  write_ply_ascii(file("a.ply"), acc);
  EXPECT_TRUE(bit_equal(read_ply(file("b.ply")), acc.points()));
  EXPECT_TRUE(bit_equal(read_ply(file("a.ply")), acc.points()));
  const auto points = acc.points();
  write_ply_binary(file("span.ply"), points);
  EXPECT_EQ(bytes_of(file("span.ply")), bytes_of(file("b.ply")));
}

TEST_F(PointCloudPly, WriteThrowsNamingThePathWhenTheDirectoryIsMissing) {
  const fs::path path = file("missing_dir") / "map.ply";
  for (const bool binary : {true, false}) {
    try {
      binary ? write_ply_binary(path, awkward_points()) : write_ply_ascii(path, awkward_points());
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    }
  }
}

TEST_F(PointCloudPly, WriteThrowsWhenTheDeviceIsFull) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "/dev/full not available";
  EXPECT_THROW(write_ply_binary("/dev/full", awkward_points()), std::runtime_error);
}

TEST_F(PointCloudPly, ReadThrowsNamingThePathWhenTheFileIsMissing) {
  const fs::path path = file("nothing.ply");
  try {
    (void)read_ply(path);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

TEST_F(PointCloudPly, ReadRejectsTruncatedAndOverlongBinaryBodies) {
  write_ply_binary(file("a.ply"), awkward_points());
  const std::string bytes = bytes_of(file("a.ply"));
  write_bytes(file("short.ply"), bytes.substr(0, bytes.size() - 1));
  write_bytes(file("long.ply"), bytes + '\0');
  EXPECT_THROW((void)read_ply(file("short.ply")), std::runtime_error);
  EXPECT_THROW((void)read_ply(file("long.ply")), std::runtime_error);
}

TEST_F(PointCloudPly, ReadRejectsOtherLayouts) {
  const std::string good =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "property float intensity\nproperty uint count\nend_header\n1 2 3 4 5\n";
  write_bytes(file("good.ply"), good);
  ASSERT_EQ(read_ply(file("good.ply")).size(), 1U);

  const auto rejects = [&](const std::string& from, const std::string& to) {
    std::string text = good;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
    write_bytes(file("bad.ply"), text);
    EXPECT_THROW((void)read_ply(file("bad.ply")), std::runtime_error) << "accepted: " << to;
  };
  rejects("ply\n", "plx\n");
  rejects("format ascii", "format binary_big_endian");
  rejects("property float y", "property double y");
  rejects("property uint count", "property uchar count");
  rejects("property float intensity\n", "");
  rejects("property uint count\n", "property uint count\nproperty float extra\n");
  rejects("end_header\n", "element face 0\nend_header\n");
  rejects("element vertex 1", "element vertex 2");
  rejects("1 2 3 4 5\n", "1 2 three 4 5\n");
  rejects("1 2 3 4 5\n", "1 2 3 4 5 6\n");
  rejects("end_header\n", "");
}

TEST_F(PointCloudPly, ReadAcceptsSizedTypeNamesCommentsAndCrlf) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment made elsewhere\r\nobj_info x\r\nelement vertex 2\r\nproperty float32 x\r\n"
      "property float32 y\r\nproperty float32 z\r\nproperty float32 intensity\r\nproperty uint32 count\r\n"
      "end_header\r\n1 2 3 4 5\r\n-1 -2 -3 -4 6\r\n";
  write_bytes(file("a.ply"), text);
  const auto points = read_ply(file("a.ply"));
  ASSERT_EQ(points.size(), 2U);
  EXPECT_EQ(points[1], (VoxelPoint{{-1.0F, -2.0F, -3.0F}, -4.0F, 6U}));
}

}  // namespace
}  // namespace cairn::mapping
