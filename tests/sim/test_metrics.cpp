// Metrics: explored volume (CMU: hit points voxelised at 0.5 m), travel distance, CSV.
#include "sim/metrics.hpp"

#include <gtest/gtest.h>

#include <random>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace explore {
namespace {

TEST(ExploredVolume, WallTenByThreeFullySeen) {
  // A wall in the plane x = 2.2, y in [0, 10], z in [0, 3], densely sampled: 20 x 6 voxels of 0.5 m.
  Scan s;
  for (double y = 0.01; y < 10.0; y += 0.05)
    for (double z = 0.01; z < 3.0; z += 0.05) {
      ScanRay r;
      r.hit = true;
      r.p_world = Eigen::Vector3f(2.2f, float(y), float(z));
      s.rays.push_back(r);
    }
  ScanRay miss;  // misses never count
  miss.hit = false;
  miss.p_world = Eigen::Vector3f(100, 100, 100);
  s.rays.push_back(miss);
  ExploredVolume ev;
  ev.addScan(s);
  EXPECT_EQ(ev.voxels(), 120u);
  EXPECT_DOUBLE_EQ(ev.volume(), 120 * 0.125);
  ev.addScan(s);  // seeing it again adds nothing
  EXPECT_EQ(ev.voxels(), 120u);
}

TEST(SurfaceCoverage, AFaceOnTheLatticeIsObservedFromEitherSideAndNeverOverOne) {
  // Ground truth: a wall face at x = 2.0 exactly, counted in voxel x = 4 ([2.0, 2.5)), y, z 0..3.
  std::vector<VoxelIndex> gt;
  for (long y = 0; y < 4; ++y)
    for (long z = 0; z < 4; ++z) gt.emplace_back(4, y, z);
  SurfaceCoverage cov(gt, 0.5, 0.01);
  EXPECT_EQ(cov.groundTruthVoxels(), 16u);
  ExploredVolume ev;
  // Hits 5 mm in front of and behind the face: voxels x = 3 and 4 are both explored.
  for (double y = 0.05; y < 2.0; y += 0.1)
    for (double z = 0.05; z < 2.0; z += 0.1)
      for (float x : {1.995f, 2.005f}) {
        const Eigen::Vector3f p(x, float(y), float(z));
        ev.addPoint(p);
        cov.addPoint(p);
      }
  EXPECT_EQ(ev.voxels(), 32u);  // twice the ground truth: explored / ground truth would be 2
  EXPECT_EQ(cov.observedVoxels(), 16u);
  EXPECT_DOUBLE_EQ(cov.coverage(), 1.0);
  // Far from the face (beyond the tolerance) a hit in voxel 3 observes nothing.
  SurfaceCoverage far(gt, 0.5, 0.01);
  far.addPoint(Eigen::Vector3f(1.9f, 0.2f, 0.2f));
  EXPECT_EQ(far.observedVoxels(), 0u);
  far.addPoint(Eigen::Vector3f(2.2f, 0.2f, 0.2f));
  far.addPoint(Eigen::Vector3f(2.3f, 0.3f, 0.3f));  // the same voxel again
  EXPECT_EQ(far.observedVoxels(), 1u);
  EXPECT_DOUBLE_EQ(far.coverage(), 1.0 / 16);
  EXPECT_DOUBLE_EQ(SurfaceCoverage({}, 0.5, 0.01).coverage(), 0.0);
}

TEST(LevelBands, AVoxelBelongsToTheHighestLevelWhoseFloorIsLessThanBelowAboveIt) {
  const LevelBands b({0.45, 3.95, 7.45}, 0.5);
  EXPECT_EQ(b.size(), 3u);
  EXPECT_EQ(b.of(-3.0), 0u);  // below the lowest floor: level 0
  EXPECT_EQ(b.of(0.25), 0u);
  EXPECT_EQ(b.of(3.25), 0u);  // deck 0's space under the slab
  EXPECT_EQ(b.of(3.45), 1u);  // exactly `below` under deck 1's floor: deck 1
  EXPECT_EQ(b.of(3.75), 1u);  // the voxel holding deck 1's floor hits
  EXPECT_EQ(b.of(7.25), 2u);
  EXPECT_EQ(b.of(50.0), 2u);
}

TEST(SurfaceCoverage, CountsPerLevelAddUpToTheTotals) {
  // Ground truth: a column of voxels z = -1 .. 9 (centres -0.25 .. 4.75); levels at 0 and 3
  // with below 0.5: centres < 2.5 are level 0 (6 voxels), the rest level 1 (5).
  std::vector<VoxelIndex> gt;
  for (long z = -1; z <= 9; ++z) gt.emplace_back(0, 0, z);
  gt.emplace_back(0, 0, 4);  // listed twice: counted once
  SurfaceCoverage cov(gt, 0.5, 0.001, LevelBands({0.0, 3.0}, 0.5));
  EXPECT_EQ(cov.groundTruthVoxels(0), 6u);
  EXPECT_EQ(cov.groundTruthVoxels(1), 5u);
  EXPECT_EQ(cov.groundTruthVoxels(0) + cov.groundTruthVoxels(1), cov.groundTruthVoxels());
  cov.addPoint(Eigen::Vector3f(0.2f, 0.2f, 0.2f));  // z voxel 0: level 0
  cov.addPoint(Eigen::Vector3f(0.2f, 0.2f, 2.6f));  // z voxel 5 (centre 2.75): level 1
  cov.addPoint(Eigen::Vector3f(0.2f, 0.2f, 2.7f));  // the same voxel again
  cov.addPoint(Eigen::Vector3f(0.2f, 0.2f, 4.9f));  // z voxel 9: level 1
  EXPECT_EQ(cov.observedVoxels(0), 1u);
  EXPECT_EQ(cov.observedVoxels(1), 2u);
  EXPECT_EQ(cov.observedVoxels(), 3u);
  // Without levels nothing is split.
  EXPECT_THROW(SurfaceCoverage(gt, 0.5, 0.001).groundTruthVoxels(0), std::out_of_range);
}

TEST(ExploredVolume, NegativeCoordinatesFloorNotTruncate) {
  ExploredVolume ev;
  ev.addPoint({-0.1f, 0.1f, 0.1f});  // voxel -1
  ev.addPoint({0.1f, 0.1f, 0.1f});   // voxel 0
  ev.addPoint({-0.4f, 0.2f, 0.3f});  // voxel -1 again
  ev.addPoint({-1000.2f, 2000.3f, -3.0f});
  EXPECT_EQ(ev.voxels(), 3u);
}

TEST(TravelDistance, CountsStepsOfAtLeastTwentyCentimetres) {
  TravelDistance td;
  td.update({0, 0, 0});
  for (int i = 1; i <= 8; ++i) td.update({0.25 * i, 0, 0});  // 2 m in 0.25 m steps
  EXPECT_NEAR(td.distance(), 2.0, 1e-12);
  for (int i = 0; i < 50; ++i) td.update({2.0 + (i % 2) * 0.1, 0, 0});  // jitter < 0.2 m
  EXPECT_NEAR(td.distance(), 2.0, 1e-12);
  td.update({2.0, 0, 3.0});  // 3D: a vertical step counts
  EXPECT_NEAR(td.distance(), 5.0, 1e-12);
  // Slow creep: 0.15 m steps count every second time, measured from the last counted point.
  TravelDistance slow;
  for (int i = 0; i <= 4; ++i) slow.update({0.15 * i, 0, 0});
  EXPECT_NEAR(slow.distance(), 0.6, 1e-12);
}

TEST(CsvWriter, RowsAreOnDiskImmediately) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("explore_test_csv_" + std::to_string(::getpid()) + ".csv")).string();
  {
    CsvWriter w(path, "a,b");
    w.row("1,2");
    std::ifstream in(path);  // read while the writer is still open
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), "a,b\n1,2\n");
    w.row("3,4");
  }
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "a,b\n1,2\n3,4\n");
  std::remove(path.c_str());
  EXPECT_THROW(CsvWriter("/nonexistent-dir/x.csv", "a"), std::runtime_error);
}

}  // namespace
}  // namespace explore

namespace explore {
namespace {
// The dense bitset is a cache of the same set: equal counts to the plain hash set,
// for points inside the box, on its faces and outside it.
TEST(ExploredVolume, DenseBoxCountsLikeTheHashSet) {
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-10.2, -5, -1), Eigen::Vector3d(10, 7.3, 4));
  ExploredVolume plain(0.5), dense(0.5, box);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> x(-14, 14), y(-9, 11), z(-3, 6);
  for (int i = 0; i < 200000; ++i) {
    const Eigen::Vector3f p(x(rng), y(rng), z(rng));
    plain.addPoint(p);
    dense.addPoint(p);
  }
  for (const Eigen::Vector3d& c : {box.min(), box.max()}) {  // the corners themselves
    plain.addPoint(c.cast<float>());
    dense.addPoint(c.cast<float>());
  }
  EXPECT_GT(plain.voxels(), 10000u);
  EXPECT_EQ(dense.voxels(), plain.voxels());
  EXPECT_DOUBLE_EQ(dense.volume(), plain.volume());
}
}  // namespace
}  // namespace explore
