// OccupancyMap: the fast insertion path against octomap's insertPointCloud, max-range
// handling, queries, known volume and the .bt round trip.
#include "detector/map.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>
#include <tuple>
#include <utility>
#include <vector>

#include "synthetic_scan.hpp"

namespace explore {
namespace {

using testing::Box;
using testing::boxRoom;
using testing::syntheticScan;

// Every node (inner nodes too) of the tree: (packed key, depth, log-odds, is leaf).
using Leaf = std::tuple<std::uint64_t, unsigned, float, bool>;
std::vector<Leaf> nodes(const octomap::OcTree& t) {
  std::vector<Leaf> out;
  for (auto it = t.begin_tree(), end = t.end_tree(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getKey();
    out.emplace_back((std::uint64_t(k[0]) << 32) | (std::uint64_t(k[1]) << 16) | k[2], it.getDepth(),
                     it->getLogOdds(), it.isLeaf());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Every leaf of the pruned tree: (packed key, depth, log-odds). A maximally pruned tree
// is canonical, so equal lists mean equal occupancy everywhere.
std::vector<Leaf> leaves(octomap::OcTree& t) {
  t.prune();
  std::vector<Leaf> out;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    const octomap::OcTreeKey k = it.getKey();
    out.emplace_back((std::uint64_t(k[0]) << 32) | (std::uint64_t(k[1]) << 16) | k[2], it.getDepth(),
                     it->getLogOdds(), true);
  }
  std::sort(out.begin(), out.end());
  return out;
}

MapParams params(double res) {
  MapParams p;
  p.resolution = res;
  return p;
}

// Random rays added to a scan: misses (at 130 m), far hits (> 15 m), near hits, and
// rays whose end lies exactly on voxel borders or along an axis.
void addRandomRays(Scan& s, std::mt19937& rng, double res, int n) {
  std::uniform_real_distribution<double> u(-1, 1), ur(0.05, 40);
  std::uniform_int_distribution<int> kind(0, 3), ik(-60, 60);
  const Eigen::Vector3d o = s.origin();
  for (int i = 0; i < n; ++i) {
    ScanRay r;
    Eigen::Vector3d d(u(rng), u(rng), u(rng));
    if (d.norm() < 1e-3) continue;
    d.normalize();
    double range = ur(rng);
    Eigen::Vector3d p = o + d * range;
    switch (kind(rng)) {
      case 0:  // miss
        r.hit = false;
        range = 130;
        p = o + d * range;
        break;
      case 1:  // end exactly on a voxel corner
        p = Eigen::Vector3d(ik(rng) * res, ik(rng) * res, ik(rng) * res * 0.25);
        r.hit = true;
        break;
      case 2:  // along an axis
        p = o + Eigen::Vector3d(range, 0, 0) * (u(rng) > 0 ? 1 : -1);
        r.hit = true;
        break;
      default:
        r.hit = true;
    }
    r.p_world = p.cast<float>();
    r.range = float((p - o).norm());
    s.rays.push_back(r);
  }
}

// The fast path at 1, 2 and 3 threads (the ray traversal split across them) against
// the library's insertPointCloud, node for node.
TEST(OccupancyMap, FastInsertEqualsInsertPointCloudOnRandomScans) {
  for (int threads : {1, 2, 3}) {
  SCOPED_TRACE("threads " + std::to_string(threads));
  std::mt19937 rng(42);
  const double resolutions[] = {0.3, 0.35, 0.25, 0.2};
  for (int world = 0; world < 6; ++world) {
    const double res = resolutions[world % 4];
    std::uniform_real_distribution<double> usize(6, 45);
    const double sx = usize(rng), sy = usize(rng);
    const std::vector<Box> boxes = boxRoom(sx, sy, 2.0 + world % 3, 3 + world, rng);
    OccupancyMap ref(params(res)), fast(params(res));
    fast.setThreads(threads);
    std::uniform_real_distribution<double> ux(-sx / 2 + 0.5, sx / 2 - 0.5), uy(-sy / 2 + 0.5, sy / 2 - 0.5),
        ua(-0.2, 0.2), uyaw(-3.2, 3.2);
    for (int k = 0; k < 4; ++k) {
      Pose pose;
      pose.position = {ux(rng), uy(rng), 0.75};
      if (k == 1) pose.position = {2 * res, -3 * res, 3 * res};  // exactly on voxel borders
      pose.roll = ua(rng);
      pose.pitch = ua(rng);
      pose.yaw = uyaw(rng);
      Scan s = syntheticScan(boxes, pose, 120);
      addRandomRays(s, rng, res, 300);
      ref.insertScanReference(s);
      fast.insertScanFast(s);
      // The same tree as built, node for node (inner occupancy and pruning included) ...
      const auto na = nodes(ref.tree()), nb = nodes(fast.tree());
      ASSERT_EQ(na.size(), nb.size()) << "world " << world << " scan " << k;
      for (std::size_t i = 0; i < na.size(); ++i)
        ASSERT_EQ(na[i], nb[i]) << "world " << world << " scan " << k << " node " << i;
      // The incrementally kept known volume against a sum over all leaves.
      double v = 0;
      for (auto it = fast.tree().begin_leafs(), end = fast.tree().end_leafs(); it != end; ++it)
        v += std::pow(it.getSize(), 3);
      ASSERT_NEAR(fast.knownVolume(), v, 1e-9 * v) << "world " << world << " scan " << k;
      ASSERT_NEAR(ref.knownVolume(), v, 1e-9 * v);
      // ... and after pruning.
      const auto a = leaves(ref.tree()), b = leaves(fast.tree());
      ASSERT_GT(a.size(), 100u);
      ASSERT_EQ(a.size(), b.size()) << "world " << world << " scan " << k;
      for (std::size_t i = 0; i < a.size(); ++i)
        ASSERT_EQ(a[i], b[i]) << "world " << world << " scan " << k << " leaf " << i;
      // Pruning changed the node count: this recomputes, so the next scan is incremental.
      EXPECT_GT(fast.knownVolume(), 0.0);
    }
  }
  }
}

// Many scans from a few poses: most voxels they clear reach clamp_min and the walls'
// reach clamp_max, so the fast insertion drops their updates (map.skip_clamped). Still
// the library's tree node for node after every scan (compared through the const tree:
// the non-const one forgets what is clamped), with the skip off too, at 1 and 2
// threads; and after direct edits that move clamped voxels off their bound (an
// insertion that still dropped their updates would differ).
TEST(OccupancyMap, FastInsertEqualsInsertPointCloudOnRepeatedScans) {
  for (int threads : {1, 2}) {
    SCOPED_TRACE("threads " + std::to_string(threads));
    std::mt19937 rng(7);
    const double res = 0.3;
    const std::vector<Box> boxes = boxRoom(14, 10, 2.5, 6, rng);
    MapParams all = params(res);
    all.skip_clamped = false;
    OccupancyMap ref(params(res)), fast(params(res)), full(all);
    fast.setThreads(threads);
    std::uniform_real_distribution<double> uyaw(-3.2, 3.2);
    const Eigen::Vector3d at[3] = {{-3.1, -2.2, 0.75}, {2.4, 1.3, 0.75}, {0.2, 3.1, 0.8}};
    for (int round = 0; round < 9; ++round) {
      for (int k = 0; k < 3; ++k) {
        Pose pose;
        pose.position = at[k];
        pose.yaw = uyaw(rng);
        Scan s = syntheticScan(boxes, pose, 120);
        addRandomRays(s, rng, res, 100);
        ref.insertScanReference(s);
        fast.insertScanFast(s);
        full.insertScanFast(s);
        const auto na = nodes(std::as_const(ref).tree());
        ASSERT_EQ(na, nodes(std::as_const(fast).tree())) << "round " << round << " pose " << k;
        ASSERT_EQ(na, nodes(std::as_const(full).tree())) << "round " << round << " pose " << k;
      }
      if (round == 5) {  // direct edits: 200 voxels at clamp_min set to log-odds 0
        const octomap::OcTree& t = std::as_const(ref).tree();
        std::vector<octomap::OcTreeKey> keys;
        for (auto it = t.begin_leafs(16), end = t.end_leafs(); it != end && keys.size() < 200; ++it)
          if (it->getLogOdds() <= t.getClampingThresMinLog()) keys.push_back(it.getKey());
        ASSERT_EQ(keys.size(), 200u);
        for (OccupancyMap* m : {&ref, &fast, &full})
          for (const auto& key : keys) m->tree().setNodeValue(key, 0.0f);
      }
    }
    const octomap::OcTree& t = std::as_const(ref).tree();
    std::size_t at_min = 0, at_max = 0;
    for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
      at_min += it->getLogOdds() <= t.getClampingThresMinLog();
      at_max += it->getLogOdds() >= t.getClampingThresMaxLog();
    }
    EXPECT_GT(at_min, 1000u);  // the skip had updates to drop
    EXPECT_GT(at_max, 50u);
  }
}

TEST(OccupancyMap, ScanThatMissesEverythingMarksNothingOccupied) {
  for (bool fast : {false, true}) {
    MapParams p = params(0.3);
    p.fast_insert = fast;
    OccupancyMap m(p);
    Pose pose;
    pose.position = {1.0, 2.0, 0.75};
    const Scan s = syntheticScan({}, pose);  // nothing to hit: every ray is a miss at 130 m
    for (const ScanRay& r : s.rays) ASSERT_FALSE(r.hit);
    m.insertScan(s);
    m.insertScan(s);
    std::size_t n = 0;
    const double reach = p.max_range + 0.3 * std::sqrt(3.0);
    for (auto it = m.tree().begin_leafs(), end = m.tree().end_leafs(); it != end; ++it, ++n) {
      EXPECT_FALSE(m.tree().isNodeOccupied(*it));
      const Eigen::Vector3d c(it.getX(), it.getY(), it.getZ());
      EXPECT_LE((c - pose.position).norm(), reach + it.getSize());
    }
    EXPECT_GT(n, 1000u);
    // Along the horizontal channel (+1 deg elevation, azimuth 0): free at 14 m, unknown at 16 m.
    const Eigen::Vector3d d(std::cos(M_PI / 180), 0, std::sin(M_PI / 180));
    EXPECT_EQ(m.state(pose.position + d * 14.0), CellState::Free);
    EXPECT_EQ(m.state(pose.position + d * 16.0), CellState::Unknown);
  }
}

TEST(OccupancyMap, HitsBeyondMaxRangeOnlyClear) {
  for (bool fast : {false, true}) {
    MapParams p = params(0.3);
    p.fast_insert = fast;
    OccupancyMap m(p);
    Pose pose;
    pose.position = {0, 0, 0.75};
    // A wall 20 m away: all hits are beyond 15 m.
    const std::vector<Box> wall = {{{20, -50, -50}, {21, 50, 50}}};
    const Scan s = syntheticScan(wall, pose);
    int hits = 0;
    for (const ScanRay& r : s.rays) hits += r.hit;
    ASSERT_GT(hits, 100);
    for (int i = 0; i < 3; ++i) m.insertScan(s);
    for (auto it = m.tree().begin_leafs(), end = m.tree().end_leafs(); it != end; ++it)
      ASSERT_FALSE(m.tree().isNodeOccupied(*it));
    const Eigen::Vector3d d(std::cos(M_PI / 180), 0, std::sin(M_PI / 180));  // the +1 deg channel
    EXPECT_EQ(m.state(pose.position + d * 14.0), CellState::Free);
    EXPECT_EQ(m.state(pose.position + d * 20.1), CellState::Unknown);
  }
}

// MapParams::record_hits (for gain.hits_occlude): the voxel of every hit within
// max_range is recorded, whatever the map votes it since; farther hits are not.
TEST(OccupancyMap, RecordsTheVoxelsThatHeldHitsWithinMaxRange) {
  for (bool fast : {false, true}) {
    MapParams p = params(0.3);
    p.fast_insert = fast;
    EXPECT_EQ(OccupancyMap(p).hits(), nullptr);
    OccupancyMap off(p);
    p.record_hits = true;
    OccupancyMap m(p);
    Pose pose;
    pose.position = {0, 0, 0.75};
    const std::vector<Box> walls = {{{5, -50, -50}, {6, 50, 50}}, {{-21, -50, -50}, {-20, 50, 50}}};
    const Scan s = syntheticScan(walls, pose);
    m.insertScan(s);
    off.insertScan(s);
    EXPECT_EQ(off.hits(), nullptr);
    ASSERT_NE(m.hits(), nullptr);
    int near = 0;
    for (const ScanRay& r : s.rays) {
      if (!r.hit) continue;
      const bool in_range = r.range <= 15.0f;
      EXPECT_EQ(m.hits()->search(double(r.p_world.x()), double(r.p_world.y()), double(r.p_world.z())) != nullptr,
                in_range);
      near += in_range;
      // The map is the same as without the record.
      EXPECT_EQ(m.state(r.p_world.cast<double>()), off.state(r.p_world.cast<double>()));
    }
    EXPECT_GT(near, 1000);
    EXPECT_EQ(m.hits()->search(2.5, 0.0, 0.75), nullptr);  // rays passed, nothing was hit
  }
}

TEST(OccupancyMap, TwoHitsMakeAVoxelOccupiedOneDoesNot) {
  OccupancyMap m(params(0.3));
  Pose pose;
  pose.position = {0, 0, 0.75};
  const std::vector<Box> wall = {{{5, -50, -50}, {6, 50, 50}}};
  const Scan s = syntheticScan(wall, pose);
  m.insertScan(s);
  // hit 0.65 is below the 0.7 threshold: one scan leaves the wall "free but seen".
  EXPECT_EQ(m.state({5.05, 0, 0.75}), CellState::Free);
  m.insertScan(s);
  EXPECT_EQ(m.state({5.05, 0, 0.75}), CellState::Occupied);
  EXPECT_EQ(m.state({2.5, 0, 0.75}), CellState::Free);
  EXPECT_EQ(m.state({7.0, 0, 0.75}), CellState::Unknown);
  EXPECT_TRUE(m.lineOfSight({0, 0, 0.75}, {4.5, 1, 0.75}));
  EXPECT_FALSE(m.lineOfSight({0, 0, 0.75}, {7, 1, 0.75}));
  EXPECT_FALSE(m.lineOfSight({0, 0, 0.75}, {5.05, 0, 0.75}));  // the end voxel counts
  EXPECT_TRUE(m.lineOfSight({8, 0, 0.75}, {12, 3, 0.75}));     // unknown does not block
}

TEST(OccupancyMap, KnownVolumeSumsPrunedLeafSizes) {
  OccupancyMap m(params(0.25));
  octomap::OcTree& t = m.tree();
  // A 16^3-voxel cube aligned to a depth-12 node (4 m side) plus 5 loose voxels.
  for (int x = 0; x < 16; ++x)
    for (int y = 0; y < 16; ++y)
      for (int z = 0; z < 16; ++z)
        t.updateNode(octomap::OcTreeKey(32768 + x, 32768 + y, 32768 + z), false, true);
  for (int i = 0; i < 5; ++i) t.updateNode(octomap::OcTreeKey(32000 + 3 * i, 32000, 32000), true, true);
  t.updateInnerOccupancy();
  t.prune();
  std::size_t leafs = 0;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) ++leafs;
  EXPECT_EQ(leafs, 6u);  // the cube is one pruned leaf
  const double v = 0.25 * 0.25 * 0.25;
  EXPECT_NEAR(m.knownVolume(), (4096 + 5) * v, 1e-9);
}

TEST(OccupancyMap, WrittenBinaryReadsBackEqual) {
  std::mt19937 rng(7);
  OccupancyMap m(params(0.3));
  const auto boxes = boxRoom(20, 14, 3, 4, rng);
  for (int i = 0; i < 3; ++i) {
    Pose pose;
    pose.position = {-4.0 + 3 * i, 0.5, 0.75};
    m.insertScan(syntheticScan(boxes, pose, 200));
  }
  const std::string path =
      (std::filesystem::temp_directory_path() / ("explore_test_map_" + std::to_string(::getpid()) + ".bt"))
          .string();
  m.writeBinary(path);
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(path));
  std::remove(path.c_str());
  EXPECT_DOUBLE_EQ(back.getResolution(), 0.3);
  // .bt keeps only the thresholded occupancy: compare that at every leaf of both trees.
  std::size_t n = 0, occ = 0;
  for (auto it = m.tree().begin_leafs(), end = m.tree().end_leafs(); it != end; ++it, ++n) {
    const octomap::OcTreeNode* b = back.search(it.getKey(), it.getDepth());
    ASSERT_NE(b, nullptr);
    ASSERT_EQ(back.isNodeOccupied(b), m.tree().isNodeOccupied(*it));
    occ += m.tree().isNodeOccupied(*it);
  }
  for (auto it = back.begin_leafs(), end = back.end_leafs(); it != end; ++it) {
    const octomap::OcTreeNode* a = m.tree().search(it.getKey(), it.getDepth());
    ASSERT_NE(a, nullptr);
    ASSERT_EQ(m.tree().isNodeOccupied(a), back.isNodeOccupied(*it));
  }
  EXPECT_GT(occ, 100u);
  EXPECT_GT(n, occ);
  double vb = 0;
  for (auto it = back.begin_leafs(), end = back.end_leafs(); it != end; ++it) vb += std::pow(it.getSize(), 3);
  EXPECT_NEAR(vb, m.knownVolume(), 1e-6 * vb);
}

TEST(OccupancyMap, WriteToBadPathThrows) {
  OccupancyMap m(params(0.3));
  EXPECT_THROW(m.writeBinary("/nonexistent-dir/x/map.bt"), std::runtime_error);
}

// The map's log of changed columns: a scan lists the columns whose voxels changed state,
// once each; a scan that changes nothing adds nothing; direct edits and the reference
// insertion end what the log can tell.
TEST(OccupancyMapChanges, TheLogListsChangedColumnsOnce) {
  std::mt19937 rng(3);
  const std::vector<testing::Box> boxes = testing::boxRoom(10, 8, 2.5, 0, rng);
  OccupancyMap m(params(0.3));
  Pose pose;
  pose.position = {0, 0, 0.75};
  const std::uint64_t r0 = m.revision();
  m.insertScan(testing::syntheticScan(boxes, pose, 180, 15.0));
  std::vector<std::uint32_t> c;
  ASSERT_TRUE(m.changedColumnsSince(r0, c));
  ASSERT_GT(c.size(), 100u);
  std::vector<std::uint32_t> sorted = c;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::unique(sorted.begin(), sorted.end()), sorted.end());
  // Every column with a known voxel is listed (all were unknown before).
  const octomap::OcTree& t = m.tree();
  for (auto it = t.begin_leafs(), e = t.end_leafs(); it != e; ++it) {
    const std::uint32_t col = std::uint32_t(it.getKey()[0]) << 16 | it.getKey()[1];
    ASSERT_TRUE(std::binary_search(sorted.begin(), sorted.end(), col));
  }
  // The same scan until the voxels clamp: then nothing changes state.
  for (int i = 0; i < 12; ++i) m.insertScan(testing::syntheticScan(boxes, pose, 180, 15.0));
  const std::uint64_t r1 = m.revision();
  m.insertScan(testing::syntheticScan(boxes, pose, 180, 15.0));
  EXPECT_EQ(m.revision(), r1);
  c.clear();
  EXPECT_TRUE(m.changedColumnsSince(r1, c));
  EXPECT_TRUE(c.empty());
  EXPECT_FALSE(m.changedColumnsSince(r1 + 1, c));  // not yet
  m.tree();  // a direct edit may follow
  EXPECT_FALSE(m.changedColumnsSince(r1, c));
  const std::uint64_t r2 = m.revision();
  EXPECT_TRUE(m.changedColumnsSince(r2, c));
  m.insertScanReference(testing::syntheticScan(boxes, pose, 180, 15.0));
  EXPECT_FALSE(m.changedColumnsSince(r2, c));
}

}  // namespace
}  // namespace explore
