#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cairn/mapping/tsdf3d/multi_resolution_tsdf_3d.h"
#include "cairn/mapping/tsdf3d/organized_scan_normals.h"
#include "cairn/mapping/tsdf3d/tsdf_grid_3d.h"
#include "cairn/mapping/tsdf3d/tsdf_range_inserter_3d.h"
#include "cairn/mapping/tsdf3d/voxel_ray_walk.h"

namespace cairn::mapping {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(TsdfGrid3d, IndexesNegativeCoordinatesAndRoundTripsBlockCoordinates) {
  TsdfGrid3d grid({0.1, 0.3});
  EXPECT_EQ(grid.voxel_index({-0.01, 0.0, 0.19}), Eigen::Vector3i(-1, 0, 1));
  grid.voxel({-9, 17, -1000}).weight = 1.0F;
  grid.voxel({5, -3, 400000}).weight = 1.0F;
  std::vector<Eigen::Vector3i> blocks;
  grid.for_each_block([&](const Eigen::Vector3i& b, const TsdfGrid3d::Block&) { blocks.push_back(b); });
  ASSERT_EQ(blocks.size(), 2u);
  const bool first = blocks[0] == Eigen::Vector3i(-2, 2, -125) || blocks[1] == Eigen::Vector3i(-2, 2, -125);
  const bool second = blocks[0] == Eigen::Vector3i(0, -1, 50000) || blocks[1] == Eigen::Vector3i(0, -1, 50000);
  EXPECT_TRUE(first && second);
  EXPECT_NE(grid.find({-9, 17, -1000}), nullptr);
  EXPECT_EQ(grid.find({-9, 17, -999})->weight, 0.0F);  // same block, unknown voxel
  EXPECT_EQ(grid.find({100, 100, 100}), nullptr);
  EXPECT_EQ(grid.known_voxel_count(), 2u);
}

TEST(TsdfGrid3d, TrilinearInterpolationIsExactForALinearFieldIncludingAcrossBlocks) {
  TsdfGrid3d grid({0.1, 1.0});
  const Eigen::Vector3d a(0.3, -0.2, 0.5);
  for (int z = -12; z < 12; ++z) {
    for (int y = -12; y < 12; ++y) {
      for (int x = -12; x < 12; ++x) {
        TsdfVoxel& v = grid.voxel({x, y, z});
        v.sdf_m = static_cast<float>(a.dot(grid.voxel_center({x, y, z})) + 0.1);
        v.weight = 1.0F;
      }
    }
  }
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.013, -0.27, 0.31), Eigen::Vector3d(-0.05, 0.05, -0.05),
                                  Eigen::Vector3d(0.79, -0.8, 0.0)}) {
    const auto s = grid.interpolate(p);
    ASSERT_TRUE(s.has_value());
    EXPECT_NEAR(s->sdf_m, a.dot(p) + 0.1, 1e-6);
    EXPECT_NEAR((s->gradient - a).norm(), 0.0, 1e-5);
  }
  grid.voxel({0, 0, 0}).weight = 0.0F;
  EXPECT_FALSE(grid.interpolate({0.07, 0.07, 0.07}).has_value());  // a corner is unknown
  EXPECT_FALSE(grid.interpolate({5.0, 5.0, 5.0}).has_value());     // unallocated
}

TEST(VoxelRayWalk, VisitsAFaceConnectedChainFromStartToEndVoxel) {
  const Eigen::Vector3d origin(0.05, -0.33, 1.2);
  const Eigen::Vector3d dir = Eigen::Vector3d(1.0, 0.7, -0.4).normalized();
  std::vector<Eigen::Vector3i> visited;
  walk_voxels(origin, dir, 0.0, 3.0, 0.1, [&](const Eigen::Vector3i& v) { visited.push_back(v); });
  ASSERT_GE(visited.size(), 2u);
  auto index = [](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / 0.1)), static_cast<int>(std::floor(p.y() / 0.1)),
                           static_cast<int>(std::floor(p.z() / 0.1)));
  };
  EXPECT_EQ(visited.front(), index(origin));
  EXPECT_EQ(visited.back(), index(origin + 3.0 * dir));
  for (std::size_t i = 1; i < visited.size(); ++i) {
    EXPECT_EQ((visited[i] - visited[i - 1]).cwiseAbs().sum(), 1) << "step " << i;
  }
}

// Beams from the origin to the plane x = wall_x, within +-half_angle in azimuth and elevation.
struct PlaneScan {
  std::vector<Eigen::Vector3d> ends;
  std::vector<Eigen::Vector3d> normals;
};

PlaneScan scan_plane(double wall_x, double min_angle, double max_angle, double step) {
  PlaneScan scan;
  for (double az = min_angle; az <= max_angle + 1e-9; az += step) {
    for (double el = -0.3; el <= 0.3 + 1e-9; el += step) {
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      scan.ends.push_back(dir * (wall_x / dir.x()));
      scan.normals.push_back(Eigen::Vector3d::UnitX());  // sign is fixed by the inserter
    }
  }
  return scan;
}

// Max |stored - true Euclidean distance| over voxels in the truncation band whose centre lies in the
// wedge of beams between min_az and max_az.
double max_band_error(const TsdfGrid3d& grid, double wall_x, double min_az, double max_az) {
  double worst = 0.0;
  const double tau = grid.truncation_distance_m();
  grid.for_each_block([&](const Eigen::Vector3i& b, const TsdfGrid3d::Block& block) {
    for (int i = 0; i < TsdfGrid3d::kBlockVoxels; ++i) {
      if (!(block.voxels[i].weight > 0.0F)) continue;
      const Eigen::Vector3i idx = b * TsdfGrid3d::kBlockEdgeVoxels +
                                  Eigen::Vector3i(i % 8, (i / 8) % 8, i / 64);
      const Eigen::Vector3d c = grid.voxel_center(idx);
      const double truth = wall_x - c.x();
      const double az = std::atan2(c.y(), c.x());
      if (std::abs(truth) > 0.6 * tau || az < min_az || az > max_az || std::abs(c.z()) > 0.5 * c.x() * 0.3) continue;
      worst = std::max(worst, std::abs(block.voxels[i].sdf_m - truth));
    }
  });
  return worst;
}

TEST(TsdfRangeInserter3d, ProjectiveUpdateMatchesAPlaneSeenHeadOn) {
  TsdfGrid3d grid({0.05, 0.15});
  const PlaneScan scan = scan_plane(3.0, -0.15, 0.15, 0.004);
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  TsdfRangeInserter3d inserter({});
  const TsdfInsertionStats stats = inserter.insert(scan.ends, {&origin, 1}, {}, grid);
  EXPECT_EQ(stats.beams, scan.ends.size());
  EXPECT_GT(stats.voxel_updates, stats.beams);
  // Head-on (within ~5 deg) the projective distance equals the Euclidean one up to cos(5 deg).
  EXPECT_LT(max_band_error(grid, 3.0, -0.08, 0.08), 0.3 * grid.resolution_m());
  // Interpolated at the surface the field vanishes.
  const auto s = grid.interpolate({3.0, 0.0, 0.0});
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->sdf_m, 0.0, 0.2 * grid.resolution_m());
  EXPECT_GT(-s->gradient.normalized().x(), 0.95);  // distance grows towards the sensor
}

TEST(TsdfRangeInserter3d, EuclideanUpdateStaysAccurateAtObliqueIncidenceWhereProjectiveOverestimates) {
  const PlaneScan scan = scan_plane(3.0, 0.85, 1.15, 0.004);  // ~50-65 deg incidence
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  TsdfGrid3d projective({0.05, 0.15});
  TsdfGrid3d euclidean({0.05, 0.15});
  TsdfRangeInserter3d projective_inserter({});
  TsdfRangeInserter3dOptions euclidean_options;
  euclidean_options.update_rule = TsdfUpdateRule::kApproximateEuclidean;
  TsdfRangeInserter3d euclidean_inserter(euclidean_options);
  projective_inserter.insert(scan.ends, {&origin, 1}, {}, projective);
  const TsdfInsertionStats stats = euclidean_inserter.insert(scan.ends, {&origin, 1}, scan.normals, euclidean);
  EXPECT_EQ(stats.euclidean_beams, scan.ends.size());
  const double projective_error = max_band_error(projective, 3.0, 0.9, 1.1);
  const double euclidean_error = max_band_error(euclidean, 3.0, 0.9, 1.1);
  EXPECT_LT(euclidean_error, 0.35 * euclidean.resolution_m());
  EXPECT_GT(projective_error, 2.0 * euclidean_error);
}

TEST(TsdfRangeInserter3d, SphereSeenFromItsCentreGivesRadialDistances) {
  TsdfGrid3d grid({0.1, 0.3});
  std::vector<Eigen::Vector3d> ends;
  for (double el = -0.5; el <= 0.5; el += 0.01) {
    for (double az = -kPi; az < kPi; az += 0.01) {
      ends.emplace_back(4.0 * std::cos(el) * std::cos(az), 4.0 * std::cos(el) * std::sin(az), 4.0 * std::sin(el));
    }
  }
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  TsdfRangeInserter3d({}).insert(ends, {&origin, 1}, {}, grid);
  double worst = 0.0;
  std::size_t checked = 0;
  grid.for_each_block([&](const Eigen::Vector3i& b, const TsdfGrid3d::Block& block) {
    for (int i = 0; i < TsdfGrid3d::kBlockVoxels; ++i) {
      if (!(block.voxels[i].weight > 0.0F)) continue;
      const Eigen::Vector3d c = grid.voxel_center(b * 8 + Eigen::Vector3i(i % 8, (i / 8) % 8, i / 64));
      const double truth = 4.0 - c.norm();
      if (std::abs(truth) > 0.2 || std::abs(c.z()) > 0.4 * c.head<2>().norm()) continue;
      worst = std::max(worst, std::abs(block.voxels[i].sdf_m - truth));
      ++checked;
    }
  });
  EXPECT_GT(checked, 1000u);
  EXPECT_LT(worst, 0.25 * grid.resolution_m());
}

TEST(TsdfRangeInserter3d, RejectsMismatchedSpansAndBadOptions) {
  TsdfGrid3d grid({0.1, 0.3});
  const std::vector<Eigen::Vector3d> ends(3, Eigen::Vector3d(1, 0, 0));
  const std::vector<Eigen::Vector3d> two(2, Eigen::Vector3d::Zero());
  TsdfRangeInserter3d inserter({});
  EXPECT_THROW(inserter.insert(ends, two, {}, grid), std::invalid_argument);
  EXPECT_THROW(inserter.insert(ends, {two.data(), 1}, two, grid), std::invalid_argument);
  TsdfRangeInserter3dOptions bad;
  bad.max_weight = 0.0;
  EXPECT_THROW(TsdfRangeInserter3d{bad}, std::invalid_argument);
  // Non-finite end points are skipped, not inserted.
  const std::vector<Eigen::Vector3d> nan_end{Eigen::Vector3d::Constant(std::nan(""))};
  EXPECT_EQ(inserter.insert(nan_end, {two.data(), 1}, {}, grid).beams, 0u);
  EXPECT_EQ(grid.block_count(), 0u);
}

TEST(OrganizedScanNormals, RecoversThePlaneNormalAndStopsAtDepthDiscontinuities) {
  constexpr int kRows = 8;
  constexpr int kColumns = 20;
  const Eigen::Vector3d plane_normal = Eigen::Vector3d(1.0, 0.5, 0.2).normalized();
  const Eigen::Vector3d u = plane_normal.unitOrthogonal();
  const Eigen::Vector3d v = plane_normal.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      Eigen::Vector3d p = 2.0 * plane_normal + 0.05 * c * u + 0.07 * r * v;
      if (c >= 15) p += 3.0 * plane_normal;  // a step far behind: a different surface
      points.push_back(p);
    }
  }
  points[3 * kColumns + 4] = Eigen::Vector3d::Constant(std::nan(""));  // a missing return
  std::vector<Eigen::Vector3d> normals(points.size());
  estimate_organized_normals(points, kRows, kColumns, {}, normals);
  std::size_t good = 0;
  for (int r = 0; r < kRows; ++r) {
    for (int c = 0; c < kColumns; ++c) {
      const Eigen::Vector3d& n = normals[static_cast<std::size_t>(r * kColumns + c)];
      if (r == 3 && c == 4) {
        EXPECT_FALSE(n.allFinite());
        continue;
      }
      ASSERT_TRUE(n.allFinite()) << r << "," << c;
      EXPECT_GT(std::abs(n.dot(plane_normal)), 0.9999) << r << "," << c;
      ++good;
    }
  }
  EXPECT_EQ(good, static_cast<std::size_t>(kRows * kColumns - 1));
  std::vector<Eigen::Vector3d> wrong_size(3);
  EXPECT_THROW(estimate_organized_normals(points, kRows, kColumns, {}, wrong_size), std::invalid_argument);
}

TEST(RingScanNormals, RecoversTheWallNormalsFromRingsAndTimesOfAListedSweep) {
  // A 16-ring scanner turning at 10 Hz in front of a wall at x = 4 m with a recess 2 m deeper to the
  // left, as a decoded sweep lists its points: firings in time order, the rings of a firing 2.3 us
  // apart, returns dropped here and there, and the list not in time order (two packets swapped). Every
  // point gets its wall's normal; none across the 2 m step.
  std::vector<Eigen::Vector3f> points;
  std::vector<std::uint16_t> rings;
  std::vector<std::int64_t> times;
  for (int firing = 0; firing < 300; ++firing) {
    const double azimuth = -0.5 + firing * 0.0035;  // rad, about 60 deg in front
    for (int ring = 0; ring < 16; ++ring) {
      if ((firing * 16 + ring) % 23 == 0) continue;  // no return
      const double elevation = (-15.0 + 2.0 * ring) * M_PI / 180.0;
      const Eigen::Vector3d d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                              std::sin(elevation));
      const double wall_x = azimuth < 0.1 ? 4.0 : 6.0;
      points.push_back((wall_x / d.x() * d).cast<float>());
      rings.push_back(static_cast<std::uint16_t>(ring));
      times.push_back(firing * 55'296 + ring * 2'304);
    }
  }
  std::rotate(points.begin(), points.begin() + 800, points.begin() + 1600);
  std::rotate(rings.begin(), rings.begin() + 800, rings.begin() + 1600);
  std::rotate(times.begin(), times.begin() + 800, times.begin() + 1600);
  RingScanNormalEstimator estimator;
  std::vector<Eigen::Vector3d> normals;
  estimator.estimate(points, rings, times, normals);
  ASSERT_EQ(normals.size(), points.size());
  std::size_t good = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(normals[i].allFinite()) << i;
    EXPECT_GT(std::abs(normals[i].x()), 0.9999) << i;
    good += std::abs(normals[i].x()) > 0.9999 ? 1 : 0;
  }
  EXPECT_EQ(good, points.size());
  // A point alone on its ring has no horizontal neighbour: no normal.
  const std::vector<Eigen::Vector3f> lone{{4.0F, 0.0F, 0.0F}, {4.0F, 0.0F, 0.1F}};
  const std::vector<std::uint16_t> lone_rings{0, 1};
  const std::vector<std::int64_t> lone_times{0, 10};
  estimator.estimate(lone, lone_rings, lone_times, normals);
  EXPECT_FALSE(normals[0].allFinite());
  std::vector<std::uint16_t> short_rings(3);
  EXPECT_THROW(estimator.estimate(points, short_rings, times, normals), std::invalid_argument);
}

TEST(MultiResolutionTsdf3d, KeepsTheSameRelativeTruncationAndFallsBackToTheCoarseLevel) {
  MultiResolutionTsdf3dOptions options;
  options.finest_resolution_m = 0.05;
  options.levels = 2;
  options.level_scale = 4.0;
  options.relative_truncation = 3.0;
  MultiResolutionTsdf3d map(options);
  ASSERT_EQ(map.level_count(), 2);
  EXPECT_DOUBLE_EQ(map.level(0).truncation_distance_m() / map.level(0).resolution_m(), 3.0);
  EXPECT_DOUBLE_EQ(map.level(1).truncation_distance_m() / map.level(1).resolution_m(), 3.0);
  const PlaneScan scan = scan_plane(3.0, -0.2, 0.2, 0.01);  // sparse beams: the fine grid has gaps
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  map.insert(TsdfRangeInserter3d({}), scan.ends, {&origin, 1}, {});
  // Inside the fine band, the fine level answers; 0.4 m in front only the coarse band reaches.
  const auto near = map.interpolate({2.98, 0.0, 0.0});
  ASSERT_TRUE(near.has_value());
  EXPECT_EQ(near->level, 0);
  const auto far = map.interpolate({2.6, 0.0, 0.0});
  ASSERT_TRUE(far.has_value());
  EXPECT_EQ(far->level, 1);
  EXPECT_NEAR(far->sample.sdf_m, 0.4, 0.1);
  EXPECT_FALSE(map.interpolate({10.0, 10.0, 10.0}).has_value());
  EXPECT_THROW(MultiResolutionTsdf3d({0.1, 0, 2.0, 3.0}), std::invalid_argument);
}

// Two walls, one near and one beyond the finest level's range limit: only the coarse level holds the far
// one, both levels hold the near one, with per-beam origins as a motion-compensated sweep has them.
TEST(MultiResolutionTsdf3d, FinestLevelTakesOnlyBeamsWithinItsRange) {
  MultiResolutionTsdf3dOptions options;
  options.finest_resolution_m = 0.1;
  options.levels = 2;
  options.level_scale = 3.0;
  options.finest_max_range_m = 5.0;
  MultiResolutionTsdf3d map(options);
  const PlaneScan near_wall = scan_plane(3.0, -0.2, 0.2, 0.004);
  const PlaneScan far_wall = scan_plane(8.0, -0.1, 0.1, 0.002);
  std::vector<Eigen::Vector3d> ends = near_wall.ends;
  ends.insert(ends.end(), far_wall.ends.begin(), far_wall.ends.end());
  const std::vector<Eigen::Vector3d> origins(ends.size(), Eigen::Vector3d::Zero());
  const TsdfInsertionStats stats = map.insert(TsdfRangeInserter3d({}), ends, origins, {});
  EXPECT_EQ(stats.beams, ends.size());
  ASSERT_TRUE(map.level(0).interpolate({3.0, 0.0, 0.0}).has_value());
  ASSERT_TRUE(map.level(1).interpolate({3.0, 0.0, 0.0}).has_value());
  EXPECT_FALSE(map.level(0).interpolate({8.0, 0.0, 0.0}).has_value());
  const auto far = map.level(1).interpolate({8.0, 0.0, 0.0});
  ASSERT_TRUE(far.has_value());
  EXPECT_NEAR(far->sdf_m, 0.0, 0.1);
  // Without the limit the fine level holds the far wall too; the limited map is smaller.
  options.finest_max_range_m = 0.0;
  MultiResolutionTsdf3d unlimited(options);
  unlimited.insert(TsdfRangeInserter3d({}), ends, origins, {});
  EXPECT_TRUE(unlimited.level(0).interpolate({8.0, 0.0, 0.0}).has_value());
  EXPECT_LT(map.memory_bytes(), unlimited.memory_bytes());
  // A copy of the coarse part has no limit left to apply; a negative limit is refused.
  EXPECT_NO_THROW(map.copy_of_levels(1));
  options.finest_max_range_m = -1.0;
  EXPECT_THROW(MultiResolutionTsdf3d{options}, std::invalid_argument);
}

}  // namespace
}  // namespace cairn::mapping
