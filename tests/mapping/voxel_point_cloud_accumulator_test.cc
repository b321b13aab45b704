#include "cairn/mapping/voxel_point_cloud_accumulator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

namespace cairn::mapping {
namespace {

constexpr double kVoxel = 0.05;
using KeyTuple = std::tuple<std::int32_t, std::int32_t, std::int32_t>;
KeyTuple as_tuple(const VoxelKey& k) { return {k.x, k.y, k.z}; }

VoxelAccumulatorOptions unfiltered_options() {
  VoxelAccumulatorOptions options;
  options.voxel_size_m = kVoxel;
  options.min_range_m = 0.0;
  options.max_range_m = std::numeric_limits<double>::infinity();
  return options;
}

PointCloud cloud_of(const std::vector<Eigen::Vector3f>& points, float intensity = 1.0F) {
  PointCloud cloud;
  cloud.reserve(points.size());
  for (const auto& p : points) cloud.push_back(p, 0, intensity, 0);
  return cloud;
}

std::int32_t floor_div(std::int32_t a, std::int32_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

// Plane z = z0 sampled every voxel/8, at sample centres (i + 1/2) * voxel/8, so no sample is nearer than
// voxel/16 to a voxel face. Sample index i lies in voxel floor_div(i, 8).
struct GridPlane {
  std::int32_t i0 = -83, i1 = 170;  // x sample indices (inclusive), negative side included on purpose
  std::int32_t j0 = -21, j1 = 45;   // y sample indices
  double z0 = 0.0137;               // inside voxel layer 0

  static double coordinate(std::int32_t i) { return (i + 0.5) * kVoxel / 8.0; }
  std::vector<Eigen::Vector3f> points() const {
    std::vector<Eigen::Vector3f> out;
    for (std::int32_t i = i0; i <= i1; ++i) {
      for (std::int32_t j = j0; j <= j1; ++j) {
        out.emplace_back(static_cast<float>(coordinate(i)), static_cast<float>(coordinate(j)), static_cast<float>(z0));
      }
    }
    return out;
  }
  // Samples of index range [lo, hi] that fall into voxel column k.
  static std::uint32_t samples_in(std::int32_t k, std::int32_t lo, std::int32_t hi) {
    const std::int32_t first = std::max(lo, 8 * k);
    const std::int32_t last = std::min(hi, 8 * k + 7);
    return last >= first ? static_cast<std::uint32_t>(last - first + 1) : 0U;
  }
};

TEST(VoxelPointCloudAccumulator, GridAlignedPlaneFillsExactlyTheVoxelsItCrosses) {
  const GridPlane plane;
  VoxelPointCloudAccumulator acc(unfiltered_options());
  const auto points = plane.points();
  const VoxelInsertCounts counts = acc.insert(cloud_of(points), Rigid3d::identity());
  EXPECT_EQ(counts.inserted, points.size());

  const std::int32_t kx0 = floor_div(plane.i0, 8), kx1 = floor_div(plane.i1, 8);  // -11 .. 21
  const std::int32_t ky0 = floor_div(plane.j0, 8), ky1 = floor_div(plane.j1, 8);  // -3 .. 5
  ASSERT_EQ(kx1 - kx0 + 1, 33);
  ASSERT_EQ(ky1 - ky0 + 1, 9);
  EXPECT_EQ(acc.size(), 33U * 9U);
  for (std::int32_t kx = kx0; kx <= kx1; ++kx) {
    for (std::int32_t ky = ky0; ky <= ky1; ++ky) {
      const auto voxel = acc.find({kx, ky, 0});
      ASSERT_TRUE(voxel.has_value()) << kx << " " << ky;
      // Interior voxels hold 8 x 8 samples; edge voxels only the samples inside the extent.
      EXPECT_EQ(voxel->count, GridPlane::samples_in(kx, plane.i0, plane.i1) * GridPlane::samples_in(ky, plane.j0, plane.j1));
    }
  }
  EXPECT_FALSE(acc.find({kx1 + 1, 0, 0}).has_value());
  EXPECT_FALSE(acc.find({0, 0, 1}).has_value());
  EXPECT_FALSE(acc.find({0, 0, -1}).has_value());
}

TEST(VoxelPointCloudAccumulator, PlaneCentroidsLieOnThePlaneAtTheMeanOfTheirSamples) {
  const GridPlane plane;
  VoxelPointCloudAccumulator acc(unfiltered_options());
  (void)acc.insert(cloud_of(plane.points()), Rigid3d::identity());
  for (std::size_t v = 0; v < acc.size(); ++v) {
    const VoxelPoint p = acc.point(v);
    EXPECT_NEAR(p.position_in_map.z(), plane.z0, 1e-6);
    const VoxelKey key = acc.voxel_key_of(p.position_in_map.cast<double>());
    // Mean of the sample coordinates present in this voxel column, per axis.
    const auto mean = [](std::int32_t k, std::int32_t lo, std::int32_t hi) {
      const std::int32_t first = std::max(lo, 8 * k), last = std::min(hi, 8 * k + 7);
      return 0.5 * (GridPlane::coordinate(first) + GridPlane::coordinate(last));
    };
    EXPECT_NEAR(p.position_in_map.x(), mean(key.x, plane.i0, plane.i1), 1e-6);
    EXPECT_NEAR(p.position_in_map.y(), mean(key.y, plane.j0, plane.j1), 1e-6);
    EXPECT_FLOAT_EQ(p.intensity, 1.0F);
  }
}

TEST(VoxelPointCloudAccumulator, TranslationByWholeVoxelsShiftsEveryKey) {
  const GridPlane plane;
  VoxelPointCloudAccumulator base(unfiltered_options());
  VoxelPointCloudAccumulator moved(unfiltered_options());
  (void)base.insert(cloud_of(plane.points()), Rigid3d::identity());
  (void)moved.insert(cloud_of(plane.points()), Rigid3d({10 * kVoxel, -25 * kVoxel, 40 * kVoxel}, Eigen::Quaterniond::Identity()));
  ASSERT_EQ(moved.size(), base.size());
  for (std::size_t v = 0; v < base.size(); ++v) {
    const VoxelPoint p = base.point(v);
    const VoxelKey k = base.voxel_key_of(p.position_in_map.cast<double>());
    const auto q = moved.find({k.x + 10, k.y - 25, k.z + 40});
    ASSERT_TRUE(q.has_value());
    EXPECT_EQ(q->count, p.count);
    EXPECT_NEAR(q->position_in_map.x(), p.position_in_map.x() + 10 * kVoxel, 1e-5);
    EXPECT_NEAR(q->position_in_map.z(), p.position_in_map.z() + 40 * kVoxel, 1e-5);
  }
}

TEST(VoxelPointCloudAccumulator, QuarterTurnAboutZMapsVoxelXYToMinusYMinusOneX) {
  // (x, y, z) -> (-y, x, z): floor(-y / v) = -floor(y / v) - 1 as no sample lies on a face.
  const GridPlane plane;
  VoxelPointCloudAccumulator base(unfiltered_options());
  VoxelPointCloudAccumulator turned(unfiltered_options());
  (void)base.insert(cloud_of(plane.points()), Rigid3d::identity());
  (void)turned.insert(cloud_of(plane.points()), Rigid3d::rotation_about_z(std::numbers::pi / 2));
  ASSERT_EQ(turned.size(), base.size());
  for (std::size_t v = 0; v < base.size(); ++v) {
    const VoxelPoint p = base.point(v);
    const VoxelKey k = base.voxel_key_of(p.position_in_map.cast<double>());
    const auto q = turned.find({-k.y - 1, k.x, k.z});
    ASSERT_TRUE(q.has_value()) << k.x << " " << k.y;
    EXPECT_EQ(q->count, p.count);
    EXPECT_NEAR(q->position_in_map.x(), -p.position_in_map.y(), 1e-5);
    EXPECT_NEAR(q->position_in_map.y(), p.position_in_map.x(), 1e-5);
  }
}

// Voxel set and counts computed the slow obvious way: transform each point, floor, count in a std::map.
std::map<KeyTuple, std::uint32_t> brute_force_voxels(const std::vector<Eigen::Vector3f>& points, const Rigid3d& T,
                                                     const VoxelPointCloudAccumulator& acc) {
  std::map<KeyTuple, std::uint32_t> voxels;
  for (const auto& p : points) ++voxels[as_tuple(acc.voxel_key_of(T * Eigen::Vector3d(p.cast<double>())))];
  return voxels;
}

TEST(VoxelPointCloudAccumulator, ArbitraryPoseKeepsCentroidsOnTheTransformedPlane) {
  const GridPlane plane;
  const Rigid3d T = Rigid3d::from_translation_rpy({3.1, -2.7, 0.9}, 0.3, -0.4, 1.2);
  VoxelPointCloudAccumulator acc(unfiltered_options());
  const auto points = plane.points();
  (void)acc.insert(cloud_of(points), T);
  const auto expected = brute_force_voxels(points, T, acc);
  ASSERT_EQ(acc.size(), expected.size());
  const Eigen::Vector3d normal = T.rotation() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d on_plane = T * Eigen::Vector3d(0.0, 0.0, plane.z0);
  for (const auto& [key, count] : expected) {
    const auto v = acc.find({std::get<0>(key), std::get<1>(key), std::get<2>(key)});
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->count, count);
    EXPECT_NEAR(normal.dot(v->position_in_map.cast<double>() - on_plane), 0.0, 1e-5);
  }
}

TEST(VoxelPointCloudAccumulator, SphereOccupiesTheBruteForceVoxelsAndCentroidsStayWithinChordSag) {
  constexpr double kRadius = 1.5;
  constexpr int kSamples = 450'000;  // ~8 mm spacing on the 28 m^2 surface: 6 samples per voxel edge
  std::vector<Eigen::Vector3f> points;
  points.reserve(kSamples);
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < kSamples; ++i) {  // Fibonacci sphere, centred on the sensor
    const double z = 1.0 - 2.0 * (i + 0.5) / kSamples;
    const double r = std::sqrt(1.0 - z * z);
    points.emplace_back((kRadius * Eigen::Vector3d(r * std::cos(golden * i), r * std::sin(golden * i), z)).cast<float>());
  }
  const Rigid3d T = Rigid3d::from_translation_rpy({-4.2, 7.7, 1.3}, -0.2, 0.5, 2.5);
  VoxelPointCloudAccumulator acc(unfiltered_options());
  EXPECT_EQ(acc.insert(cloud_of(points), T).inserted, static_cast<std::uint64_t>(kSamples));

  const auto expected = brute_force_voxels(points, T, acc);
  ASSERT_EQ(acc.size(), expected.size());
  // All points of one voxel are within a chord d = v*sqrt(3) of each other, so their centroid is at
  // least R - d^2 / (2R) from the centre, and never outside the sphere.
  const double d = kVoxel * std::sqrt(3.0);
  const double sag = d * d / (2.0 * kRadius);
  const Eigen::Vector3d centre = T.translation();
  std::uint64_t total = 0;
  for (const auto& [key, count] : expected) {
    const auto v = acc.find({std::get<0>(key), std::get<1>(key), std::get<2>(key)});
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->count, count);
    total += v->count;
    const double distance = (v->position_in_map.cast<double>() - centre).norm();
    EXPECT_LE(distance, kRadius + 2e-6);
    EXPECT_GE(distance, kRadius - sag - 2e-6);
  }
  EXPECT_EQ(total, static_cast<std::uint64_t>(kSamples));

  // Every voxel the surface passes through, enumerated analytically: a cube is crossed iff the min and
  // max distance from the centre to it bracket R. Occupied voxels must be crossed ones. Conversely a
  // cube crossed even after shrinking it by a margin m on every side holds a sphere point whose
  // geodesic m-disc lies inside the cube; with m twice the sample spacing that disc holds a sample, so
  // such a voxel must be occupied (only cubes the sphere merely clips may be missed).
  const double spacing = std::sqrt(4.0 * std::numbers::pi * kRadius * kRadius / kSamples);
  const double margin = 2.0 * spacing;
  const auto crosses = [&](const Eigen::Vector3d& lo_corner, const Eigen::Vector3d& hi_corner) {
    const Eigen::Vector3d nearest = centre.cwiseMax(lo_corner).cwiseMin(hi_corner);
    const Eigen::Vector3d farthest = (centre - lo_corner).cwiseAbs().cwiseMax((centre - hi_corner).cwiseAbs());
    return (nearest - centre).norm() <= kRadius && farthest.norm() >= kRadius;
  };
  std::size_t crossed = 0;
  std::size_t crossed_deeply = 0;
  const auto lo = acc.voxel_key_of(centre - Eigen::Vector3d::Constant(kRadius));
  const auto hi = acc.voxel_key_of(centre + Eigen::Vector3d::Constant(kRadius));
  for (std::int32_t x = lo.x; x <= hi.x; ++x) {
    for (std::int32_t y = lo.y; y <= hi.y; ++y) {
      for (std::int32_t z = lo.z; z <= hi.z; ++z) {
        const Eigen::Vector3d cube_lo = Eigen::Vector3d(x, y, z) * kVoxel;
        const Eigen::Vector3d cube_hi = cube_lo + Eigen::Vector3d::Constant(kVoxel);
        const bool occupied = acc.find({x, y, z}).has_value();
        if (!crosses(cube_lo - Eigen::Vector3d::Constant(1e-6), cube_hi + Eigen::Vector3d::Constant(1e-6))) {
          EXPECT_FALSE(occupied) << "voxel off the sphere: " << x << " " << y << " " << z;
          continue;
        }
        ++crossed;
        const Eigen::Vector3d inner(margin, margin, margin);
        if (crosses(cube_lo + inner, cube_hi - inner)) {
          ++crossed_deeply;
          EXPECT_TRUE(occupied) << "voxel the sphere crosses is empty: " << x << " " << y << " " << z;
        }
      }
    }
  }
  EXPECT_GT(crossed_deeply, crossed / 4);  // the occupancy check above is not vacuous (~39 % here)
  ::testing::Test::RecordProperty("crossed_voxels", static_cast<int>(crossed));
  ::testing::Test::RecordProperty("occupied_voxels", static_cast<int>(acc.size()));
}

TEST(VoxelPointCloudAccumulator, RangeFilterIsInclusiveAndMeasuredFromTheSensorOrigin) {
  VoxelAccumulatorOptions options = unfiltered_options();
  options.min_range_m = 0.5;
  options.max_range_m = 100.0;
  const std::vector<Eigen::Vector3f> points = {{0.1F, 0, 0}, {0.5F, 0, 0},  {0, 0.7F, 0},   {0, 0, -99.0F},
                                               {100.0F, 0, 0}, {100.5F, 0, 0}, {0, 150.0F, 0}};
  for (const Rigid3d& T : {Rigid3d::identity(), Rigid3d::from_translation_rpy({1000.0, -500.0, 20.0}, 0.1, 0.2, 0.3)}) {
    VoxelPointCloudAccumulator acc(options);
    const VoxelInsertCounts counts = acc.insert(cloud_of(points), T);
    EXPECT_EQ(counts.inserted, 4U);
    EXPECT_EQ(counts.rejected_range, 3U);
    EXPECT_EQ(acc.size(), 4U);
    EXPECT_TRUE(acc.find(acc.voxel_key_of(T * Eigen::Vector3d(0.5, 0, 0))).has_value());
    EXPECT_TRUE(acc.find(acc.voxel_key_of(T * Eigen::Vector3d(100.0, 0, 0))).has_value());
    EXPECT_FALSE(acc.find(acc.voxel_key_of(T * Eigen::Vector3d(0.1, 0, 0))).has_value());
    EXPECT_FALSE(acc.find(acc.voxel_key_of(T * Eigen::Vector3d(100.5, 0, 0))).has_value());
  }
}

TEST(VoxelPointCloudAccumulator, CountsNonFinitePointsAndIntensitiesAsRejected) {
  VoxelPointCloudAccumulator acc(unfiltered_options());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  PointCloud cloud;
  cloud.push_back({nan, 0, 0}, 0, 1.0F, 0);
  cloud.push_back({0, inf, 0}, 0, 1.0F, 0);
  cloud.push_back({0, 0, -inf}, 0, 1.0F, 0);
  cloud.push_back({1, 1, 1}, 0, nan, 0);
  cloud.push_back({1, 1, 1}, 0, 7.0F, 0);
  const VoxelInsertCounts counts = acc.insert(cloud, Rigid3d::identity());
  EXPECT_EQ(counts.rejected_non_finite, 4U);
  EXPECT_EQ(counts.inserted, 1U);
  ASSERT_EQ(acc.size(), 1U);
  EXPECT_EQ(acc.point(0).intensity, 7.0F);
}

TEST(VoxelPointCloudAccumulator, RejectsPointsWhoseVoxelCoordinateLeavesInt32) {
  VoxelPointCloudAccumulator acc(unfiltered_options());
  const PointCloud origin = cloud_of({{0, 0, 0}});
  const auto at_voxel_x = [](double k) { return Rigid3d({k * kVoxel, 0.0, 0.0}, Eigen::Quaterniond::Identity()); };
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  constexpr double kMin = std::numeric_limits<std::int32_t>::min();
  EXPECT_EQ(acc.insert(origin, at_voxel_x(kMax + 0.5)).inserted, 1U);
  EXPECT_EQ(acc.insert(origin, at_voxel_x(kMax + 1.5)).rejected_outside_grid, 1U);
  EXPECT_EQ(acc.insert(origin, at_voxel_x(kMin + 0.5)).inserted, 1U);
  EXPECT_EQ(acc.insert(origin, at_voxel_x(kMin - 0.5)).rejected_outside_grid, 1U);
  EXPECT_EQ(acc.insert(cloud_of({{1e12F, 0, 0}}), Rigid3d::identity()).rejected_outside_grid, 1U);
  EXPECT_TRUE(acc.find({std::numeric_limits<std::int32_t>::max(), 0, 0}).has_value());
  EXPECT_TRUE(acc.find({std::numeric_limits<std::int32_t>::min(), 0, 0}).has_value());
  EXPECT_EQ(acc.size(), 2U);
}

TEST(VoxelPointCloudAccumulator, StopsCreatingVoxelsAtMaxPointsButKeepsRefiningExistingOnes) {
  VoxelAccumulatorOptions options = unfiltered_options();
  options.max_points = 10;
  VoxelPointCloudAccumulator acc(options);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 20; ++i) points.emplace_back(static_cast<float>((i + 0.5) * kVoxel), 0.01F, 0.01F);
  VoxelInsertCounts first = acc.insert(cloud_of(points), Rigid3d::identity());
  EXPECT_EQ(first.inserted, 10U);
  EXPECT_EQ(first.rejected_capacity, 10U);
  std::vector<Eigen::Vector3f> again(points.begin(), points.begin() + 10);
  again.push_back(points.back());
  VoxelInsertCounts second = acc.insert(cloud_of(again), Rigid3d::identity());
  EXPECT_EQ(second.inserted, 10U);
  EXPECT_EQ(second.rejected_capacity, 1U);
  EXPECT_EQ(acc.size(), 10U);
  for (std::size_t v = 0; v < acc.size(); ++v) EXPECT_EQ(acc.point(v).count, 2U);
  const VoxelAccumulatorStats stats = acc.stats();
  EXPECT_EQ(stats.points.inserted, 20U);
  EXPECT_EQ(stats.points.rejected_capacity, 11U);
  EXPECT_EQ(stats.points.total(), 31U);
  EXPECT_EQ(stats.voxels, 10U);
}

TEST(VoxelPointCloudAccumulator, CentroidsIntensitiesAndOrderMatchASlowReference) {
  struct Sum {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    double intensity = 0.0;
    std::uint32_t count = 0;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> coordinate(-0.2F, 0.2F);
  std::uniform_real_distribution<float> brightness(0.0F, 255.0F);
  std::uniform_real_distribution<double> angle(-3.0, 3.0);
  VoxelPointCloudAccumulator acc(unfiltered_options());
  std::map<KeyTuple, Sum> reference;
  std::vector<VoxelKey> first_hit;
  VoxelInsertCounts total;
  for (int c = 0; c < 5; ++c) {
    const Rigid3d T = Rigid3d::from_translation_rpy({0.1 * c, -0.03 * c, 0.02}, angle(rng) / 10, angle(rng) / 10, angle(rng));
    PointCloud cloud;
    for (int i = 0; i < 20'000; ++i) {
      const Eigen::Vector3f p(coordinate(rng), coordinate(rng), coordinate(rng));
      const float intensity = brightness(rng);
      cloud.push_back(p, i, intensity, 0);
      const VoxelKey key = acc.voxel_key_of(T * Eigen::Vector3d(p.cast<double>()));
      Sum& sum = reference[as_tuple(key)];
      if (sum.count == 0) first_hit.push_back(key);
      sum.position += T * Eigen::Vector3d(p.cast<double>());
      sum.intensity += intensity;
      ++sum.count;
    }
    total += acc.insert(cloud, T);
  }
  EXPECT_EQ(total.inserted, 100'000U);
  ASSERT_EQ(acc.size(), first_hit.size());
  for (std::size_t v = 0; v < first_hit.size(); ++v) {
    const Sum& sum = reference.at(as_tuple(first_hit[v]));
    const VoxelPoint p = acc.point(v);  // order: v-th voxel is the v-th first hit
    ASSERT_EQ(p.count, sum.count) << v;
    const Eigen::Vector3d mean = sum.position / sum.count;
    EXPECT_NEAR(p.position_in_map.x(), mean.x(), 1e-6);
    EXPECT_NEAR(p.position_in_map.y(), mean.y(), 1e-6);
    EXPECT_NEAR(p.position_in_map.z(), mean.z(), 1e-6);
    EXPECT_NEAR(p.intensity, sum.intensity / sum.count, 1e-3);
  }
}

TEST(VoxelPointCloudAccumulator, CentroidFarFromOriginKeepsMovingAfterManyPoints) {
  // Half the points at one corner of a voxel 1000 m out, then half at the other: the mean is the middle.
  // A float running mean would freeze near the first corner (its steps fall below half an ulp).
  VoxelPointCloudAccumulator acc(unfiltered_options());
  const Rigid3d T({1000.0, 2000.0, -500.0}, Eigen::Quaterniond::Identity());
  (void)acc.insert(cloud_of(std::vector<Eigen::Vector3f>(50'000, Eigen::Vector3f::Constant(0.005F))), T);
  (void)acc.insert(cloud_of(std::vector<Eigen::Vector3f>(50'000, Eigen::Vector3f::Constant(0.045F))), T);
  ASSERT_EQ(acc.size(), 1U);
  const VoxelPoint p = acc.point(0);
  EXPECT_EQ(p.count, 100'000U);
  EXPECT_NEAR(p.position_in_map.x(), 1000.025, 1e-4);
  EXPECT_NEAR(p.position_in_map.y(), 2000.025, 2e-4);
  EXPECT_NEAR(p.position_in_map.z(), -499.975, 1e-4);
}

TEST(VoxelPointCloudAccumulator, VoxelsInTheSameHashBucketStayDistinct) {
  VoxelPointCloudAccumulator acc(unfiltered_options());
  acc.reserve(1000);
  const std::size_t buckets = acc.hash_bucket_count();
  const auto bucket = [buckets](const VoxelKey& k) { return voxel_key_hash(k) & (buckets - 1); };
  const std::uint64_t target = bucket({0, 0, 0});
  std::vector<VoxelKey> colliding;
  for (std::int32_t x = -40; x <= 40 && colliding.size() < 8; ++x) {
    for (std::int32_t y = -40; y <= 40 && colliding.size() < 8; ++y) {
      for (std::int32_t z = -40; z <= 40 && colliding.size() < 8; ++z) {
        if (bucket({x, y, z}) == target) colliding.push_back({x, y, z});
      }
    }
  }
  ASSERT_EQ(colliding.size(), 8U);
  // Alternate between colliding voxels so each insert probes past the others.
  std::vector<Eigen::Vector3f> points;
  for (int round = 0; round < 3; ++round) {
    for (const VoxelKey& k : colliding) points.push_back((Eigen::Vector3d(k.x, k.y, k.z).array() + 0.5).cast<float>() * kVoxel);
  }
  (void)acc.insert(cloud_of(points), Rigid3d::identity());
  EXPECT_EQ(acc.hash_bucket_count(), buckets);
  ASSERT_EQ(acc.size(), colliding.size());
  for (std::size_t i = 0; i < colliding.size(); ++i) {
    const VoxelKey& k = colliding[i];
    const auto v = acc.find(k);
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(v->count, 3U);
    EXPECT_NEAR(v->position_in_map.x(), (k.x + 0.5) * kVoxel, 1e-6);
    EXPECT_NEAR(v->position_in_map.y(), (k.y + 0.5) * kVoxel, 1e-6);
    EXPECT_NEAR(v->position_in_map.z(), (k.z + 0.5) * kVoxel, 1e-6);
    EXPECT_EQ(acc.point(i), *v);  // first-hit order
  }
}

TEST(VoxelPointCloudAccumulator, OutputOrderDoesNotDependOnReservedCapacity) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> coordinate(-5.0F, 5.0F);
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 50'000; ++i) points.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
  VoxelPointCloudAccumulator small(unfiltered_options());
  VoxelPointCloudAccumulator large(unfiltered_options());
  large.reserve(1 << 20);
  const Rigid3d T = Rigid3d::from_translation_rpy({1, 2, 3}, 0.1, 0.2, 0.3);
  (void)small.insert(cloud_of(points), T);
  (void)large.insert(cloud_of(points), T);
  EXPECT_NE(small.hash_bucket_count(), large.hash_bucket_count());
  EXPECT_EQ(small.points(), large.points());
}

TEST(VoxelPointCloudAccumulator, OneBigCloudGivesTheSameResultAsOnePointPerCloud) {
  // insert() works in batches internally; batching must not change voxels, order, counts or the point
  // at which capacity runs out (here in the middle of a batch).
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> coordinate(-0.6F, 0.6F);
  std::uniform_real_distribution<float> brightness(0.0F, 10.0F);
  VoxelAccumulatorOptions options = unfiltered_options();
  options.min_range_m = 0.1;
  options.max_range_m = 0.9;
  options.max_points = 1500;
  PointCloud all;
  for (int i = 0; i < 20'000; ++i) all.push_back({coordinate(rng), coordinate(rng), coordinate(rng)}, 0, brightness(rng), 0);
  all.push_back({std::numeric_limits<float>::quiet_NaN(), 0, 0}, 0, 1.0F, 0);
  const Rigid3d T = Rigid3d::from_translation_rpy({0.3, 0.2, 0.1}, 0.4, 0.5, 0.6);
  VoxelPointCloudAccumulator batched(options);
  VoxelPointCloudAccumulator single(options);
  (void)batched.insert(all, T);
  for (std::size_t i = 0; i < all.size(); ++i) {
    (void)single.insert(cloud_of({all.positions()[i]}, all.intensities()[i]), T);
  }
  EXPECT_EQ(batched.size(), 1500U);
  EXPECT_EQ(batched.points(), single.points());
  const VoxelInsertCounts a = batched.stats().points, b = single.stats().points;
  EXPECT_GT(a.rejected_capacity, 0U);
  EXPECT_GT(a.rejected_range, 0U);
  EXPECT_EQ(a.rejected_non_finite, 1U);
  EXPECT_EQ(a.inserted, b.inserted);
  EXPECT_EQ(a.rejected_range, b.rejected_range);
  EXPECT_EQ(a.rejected_capacity, b.rejected_capacity);
  EXPECT_EQ(a.total(), all.size());
}

TEST(VoxelPointCloudAccumulator, ClearForgetsVoxelsAndCounts) {
  VoxelPointCloudAccumulator acc(unfiltered_options());
  (void)acc.insert(cloud_of({{1, 2, 3}, {4, 5, 6}}), Rigid3d::identity());
  acc.clear();
  EXPECT_EQ(acc.size(), 0U);
  EXPECT_EQ(acc.stats().points.total(), 0U);
  EXPECT_FALSE(acc.find(acc.voxel_key_of({1, 2, 3})).has_value());
  (void)acc.insert(cloud_of({{4, 5, 6}}), Rigid3d::identity());
  ASSERT_EQ(acc.size(), 1U);
  EXPECT_EQ(acc.point(0).count, 1U);
}

TEST(VoxelPointCloudAccumulator, StatsReportVoxelsAndMemory) {
  VoxelPointCloudAccumulator acc(unfiltered_options());
  acc.reserve(100'000);
  const VoxelAccumulatorStats stats = acc.stats();
  EXPECT_EQ(stats.voxels, 0U);
  // At least 20 B of voxel record and 16 B / 0.7 of hash slots per reserved voxel.
  EXPECT_GE(stats.memory_bytes, std::size_t{100'000} * (20 + 16 * 10 / 7));
  EXPECT_LE(stats.memory_bytes, std::size_t{100'000} * 128);
}

TEST(VoxelPointCloudAccumulator, RejectsOutOfRangeOptions) {
  const auto with = [](auto change) {
    VoxelAccumulatorOptions options;
    change(options);
    return options;
  };
  EXPECT_THROW(VoxelPointCloudAccumulator(with([](auto& o) { o.voxel_size_m = 0.0; })), std::invalid_argument);
  EXPECT_THROW(VoxelPointCloudAccumulator(with([](auto& o) { o.voxel_size_m = std::nan(""); })), std::invalid_argument);
  EXPECT_THROW(VoxelPointCloudAccumulator(with([](auto& o) { o.max_points = 0; })), std::invalid_argument);
  EXPECT_THROW(VoxelPointCloudAccumulator(with([](auto& o) { o.min_range_m = -1.0; })), std::invalid_argument);
  EXPECT_THROW(VoxelPointCloudAccumulator(with([](auto& o) { o.max_range_m = o.min_range_m / 2; })), std::invalid_argument);
  EXPECT_NO_THROW(VoxelPointCloudAccumulator(VoxelAccumulatorOptions{}));
}

}  // namespace
}  // namespace cairn::mapping
