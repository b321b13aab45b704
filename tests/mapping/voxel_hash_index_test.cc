#include "cairn/mapping/voxel_hash_index.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

namespace cairn::mapping {
namespace {

using KeyTuple = std::tuple<std::int32_t, std::int32_t, std::int32_t>;
KeyTuple as_tuple(const VoxelKey& k) { return {k.x, k.y, k.z}; }

// Every key lands in the same bucket with the same 64-bit hash: only key comparison tells them apart.
struct ConstantHash {
  std::uint64_t operator()(const VoxelKey&) const { return 0x1234U; }
};

TEST(VoxelHashIndex, MatchesStdMapOverRandomInsertsAcrossGrowth) {
  std::mt19937 rng(42);
  std::uniform_int_distribution<std::int32_t> small(-40, 40);
  std::uniform_int_distribution<std::int32_t> any(std::numeric_limits<std::int32_t>::min(),
                                                  std::numeric_limits<std::int32_t>::max());
  VoxelHashIndex<> index;
  std::map<KeyTuple, std::uint32_t> reference;
  for (int i = 0; i < 200'000; ++i) {
    const bool wide = i % 5 == 0;
    const VoxelKey key = wide ? VoxelKey{any(rng), any(rng), any(rng)} : VoxelKey{small(rng), small(rng), small(rng)};
    const auto next = static_cast<std::uint32_t>(reference.size());
    const auto [value, inserted] = index.find_or_insert(key, next);
    const auto [it, ref_inserted] = reference.emplace(as_tuple(key), next);
    ASSERT_EQ(inserted, ref_inserted) << "insert " << i;
    ASSERT_EQ(value, it->second) << "insert " << i;
  }
  EXPECT_EQ(index.size(), reference.size());
  for (const auto& [key, value] : reference) {
    ASSERT_EQ(index.find({std::get<0>(key), std::get<1>(key), std::get<2>(key)}), value);
  }
  // Keys outside the small cube were drawn from the full int32 range; a fresh cube just outside it is absent.
  for (std::int32_t x = 41; x < 60; ++x) {
    for (std::int32_t y = 41; y < 60; ++y) {
      if (reference.count({x, y, 50}) == 0) {
        EXPECT_EQ(index.find({x, y, 50}), VoxelHashIndex<>::kNotFound);
      }
    }
  }
}

TEST(VoxelHashIndex, KeysWithIdenticalHashesStayDistinct) {
  VoxelHashIndex<ConstantHash> index;
  std::vector<VoxelKey> keys;
  for (std::int32_t i = 0; i < 300; ++i) keys.push_back({i % 7 - 3, i / 7 - 20, -i});
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const auto [value, inserted] = index.find_or_insert(keys[i], static_cast<std::uint32_t>(i));
    EXPECT_TRUE(inserted);
    EXPECT_EQ(value, i);
  }
  EXPECT_EQ(index.size(), keys.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(index.find(keys[i]), i);
    const auto [value, inserted] = index.find_or_insert(keys[i], 9999);
    EXPECT_FALSE(inserted);
    EXPECT_EQ(value, i);
  }
  EXPECT_EQ(index.find({1000, 1000, 1000}), VoxelHashIndex<ConstantHash>::kNotFound);
}

TEST(VoxelHashIndex, KeysSharingABucketStayDistinct) {
  VoxelHashIndex<> index;
  index.reserve(1000);
  const std::size_t buckets = index.bucket_count();
  const std::size_t target = index.bucket({0, 0, 0});
  std::vector<VoxelKey> colliding;
  for (std::int32_t x = -60; x <= 60 && colliding.size() < 12; ++x) {
    for (std::int32_t y = -60; y <= 60 && colliding.size() < 12; ++y) {
      for (std::int32_t z = -60; z <= 60 && colliding.size() < 12; ++z) {
        if (index.bucket({x, y, z}) == target) colliding.push_back({x, y, z});
      }
    }
  }
  ASSERT_EQ(colliding.size(), 12U);
  for (std::size_t i = 0; i < colliding.size(); ++i) {
    EXPECT_TRUE(index.find_or_insert(colliding[i], static_cast<std::uint32_t>(i)).second);
  }
  EXPECT_EQ(index.bucket_count(), buckets);
  for (std::size_t i = 0; i < colliding.size(); ++i) EXPECT_EQ(index.find(colliding[i]), i);
}

TEST(VoxelHashIndex, ReserveAvoidsRehashWhileFillingToTheReservedSize) {
  VoxelHashIndex<> index;
  index.reserve(100'000);
  const std::size_t buckets = index.bucket_count();
  EXPECT_GE(buckets * 7, std::size_t{100'000} * 10);
  for (std::uint32_t i = 0; i < 100'000; ++i) {
    (void)index.find_or_insert({static_cast<std::int32_t>(i % 100), static_cast<std::int32_t>(i / 100), 0}, i);
  }
  EXPECT_EQ(index.size(), 100'000U);
  EXPECT_EQ(index.bucket_count(), buckets);
}

TEST(VoxelHashIndex, HashSpreadsADenseBlockOfNeighbouringVoxelsLikeARandomFunction) {
  // A scan fills compact blocks of voxels; their buckets in a power-of-two table must look uniform.
  constexpr std::size_t kBuckets = std::size_t{1} << 18;
  std::set<std::size_t> used;
  std::size_t n = 0;
  for (std::int32_t x = 0; x < 100; ++x) {
    for (std::int32_t y = 0; y < 100; ++y) {
      for (std::int32_t z = 0; z < 10; ++z, ++n) used.insert(voxel_key_hash({x, y, z}) & (kBuckets - 1));
    }
  }
  const double m = static_cast<double>(kBuckets);
  const double expected = m * (1.0 - std::exp(-static_cast<double>(n) / m));  // balls into bins
  EXPECT_GT(static_cast<double>(used.size()), 0.98 * expected);
  EXPECT_NE(voxel_key_hash({1, 2, 3}), voxel_key_hash({2, 1, 3}));
  EXPECT_NE(voxel_key_hash({1, 2, 3}), voxel_key_hash({1, 3, 2}));
  EXPECT_NE(voxel_key_hash({-1, 0, 0}), voxel_key_hash({1, 0, 0}));
}

TEST(VoxelHashIndex, ClearForgetsKeysAndKeepsCapacity) {
  VoxelHashIndex<> index;
  for (std::uint32_t i = 0; i < 1000; ++i) (void)index.find_or_insert({static_cast<std::int32_t>(i), 0, 0}, i);
  const std::size_t buckets = index.bucket_count();
  index.clear();
  EXPECT_EQ(index.size(), 0U);
  EXPECT_EQ(index.bucket_count(), buckets);
  EXPECT_EQ(index.find({5, 0, 0}), VoxelHashIndex<>::kNotFound);
  EXPECT_TRUE(index.find_or_insert({5, 0, 0}, 0).second);
}

}  // namespace
}  // namespace cairn::mapping
