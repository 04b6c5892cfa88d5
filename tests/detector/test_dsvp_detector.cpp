// DSVP baseline specifics: the fixed +-15 m window, its stop rules (cutoff,
// enough nodes with a gain, loop count), attempts = loop iterations, the bias
// towards frontier voxels and the pruned local graph it keeps.
#include "detector/dsvp_detector.hpp"

#include "detector/dsvp_frontier.hpp"

#include "synthetic_world.hpp"

#include <gtest/gtest.h>

namespace explore {
namespace {

struct World {
  OccupancyMap map{MapParams{}};
  testing::FlatWorld desc;
  LocalView view;
  World(double known_radius = 9.0) {
    desc.half = 16.0;
    desc.known_radius = known_radius;
    desc.wall = [](double x, double y) { return std::hypot(x - 2.0, y + 3.0) < 0.6; };
    testing::buildFlatWorld(map, desc);
  }
  WindowResult detect(FrontierDetector& d, const Pose& robot) {
    Rect area;
    area.min = robot.position.head<2>().array() - 20.0;
    area.max = robot.position.head<2>().array() + 20.0;
    view.build(map, area, robot.position.z());
    const Scan scan = testing::ringScan(robot.position + Eigen::Vector3d(0, 0, 0.75), desc, 8.5);
    return d.detect({map, view, scan, robot});
  }
};

TEST(DsvpDetector, FixedWindowAroundTheRobot) {
  World w;
  auto det = makeDsvpDetector(DsvpParams{}, RrtParams{}, GainParams{}, 1);
  const WindowResult r = w.detect(*det, testing::poseAt(1.0, -2.0));
  EXPECT_DOUBLE_EQ(r.window.min.x(), -14.0);
  EXPECT_DOUBLE_EQ(r.window.max.x(), 16.0);
  EXPECT_DOUBLE_EQ(r.window.min.y(), -17.0);
  EXPECT_DOUBLE_EQ(r.window.max.y(), 13.0);
  EXPECT_DOUBLE_EQ(r.stats.area_m2, 900.0);
  EXPECT_TRUE(std::isnan(r.stats.eta_n));
}

TEST(DsvpDetector, StopsOnceEnoughNodesWithGain) {
  World w;
  DsvpParams p;
  p.min_nodes_with_gain = 50;
  p.cutoff_new_nodes = 200;
  auto det = makeDsvpDetector(p, RrtParams{}, GainParams{}, 2);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  ASSERT_FALSE(r.frontiers.empty());
  EXPECT_EQ(r.stats.successes, 50);
}

TEST(DsvpDetector, CutoffWithoutGain) {
  // Everything known and no unknown within reach of any node: no gain, so only
  // the cutoff (or the loop count) ends the window.
  World w(15.9);
  DsvpParams p;
  p.min_nodes_with_gain = 10;
  p.cutoff_new_nodes = 40;
  GainParams g;
  g.radius = 1.0;
  g.min_effective_gain = 1;
  auto det = makeDsvpDetector(p, RrtParams{}, g, 3);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_TRUE(r.frontiers.empty());
  EXPECT_EQ(r.stats.successes, 40);
}

TEST(DsvpDetector, LoopCountLimit) {
  // Solid map: no node can be added; the loop ends after factor * (0 + 1) iterations.
  OccupancyMap map{MapParams{}};
  testing::buildSolidBlock(map, 16.0, -1.0, 3.0);
  LocalView view;
  Rect area;
  area.min = {-20, -20};
  area.max = {20, 20};
  view.build(map, area, 0.0);
  RrtParams rrt;
  rrt.loop_count_factor = 1234;
  auto det = makeDsvpDetector(DsvpParams{}, rrt, GainParams{}, 4);
  const Scan scan;
  const Pose robot = testing::poseAt(0, 0);
  const WindowResult r = det->detect({map, view, scan, robot});
  EXPECT_EQ(r.stats.successes, 0);
  // DSVP breaks once loopCount > factor x (nodes + 1); without a local frontier voxel
  // its plannerInit triples the factor (the "once more" iteration).
  EXPECT_EQ(r.stats.attempts, 3 * 1234 + 1);
  EXPECT_EQ(r.stats.stop, "attempts");
}

TEST(DsvpDetector, AttemptsCountLoopIterationsOnly) {
  // Biased draws retry up to bias_tries offsets inside one iteration; only the
  // iteration's candidate is an attempt (DSVP's sampledPoint_).
  World w;
  DsvpParams p;
  p.bias_fraction = 1.0;
  p.cutoff_new_nodes = 100000;
  p.min_nodes_with_gain = 100000;
  RrtParams rrt;
  rrt.loop_count_factor = 20;
  auto det = makeDsvpDetector(p, rrt, GainParams{}, 6);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_EQ(r.stats.stop, "attempts");
  EXPECT_GT(r.stats.successes, 3);
  EXPECT_EQ(r.stats.attempts, rrt.loop_count_factor * (r.stats.successes + 1) + 1);
}

TEST(DsvpFrontier, UnknownVoxelsAtTheEdgeOfKnownFreeSpace) {
  World w;  // known disk of 9 m radius, a pillar at (2, -3)
  Rect area;
  area.min = {-20, -20};
  area.max = {20, 20};
  w.view.build(w.map, area, 0.0);
  GainEvaluator cache;
  const Eigen::Vector3d robot(0.05, 0.05, 0.75);
  DsvpFrontierParams fp;
  const auto f = dsvpLocalFrontiers(w.map, cache, w.view, robot, fp);
  ASSERT_GT(f.size(), 20u);
  for (const Eigen::Vector3d& p : f) {
    // Centroids of 1 m filter cells of frontier points on the disk's rim, at sensor height.
    EXPECT_NEAR(p.head<2>().norm(), 9.0, 1.0) << p.transpose();
    EXPECT_NEAR(p.z(), 0.75, 0.16) << p.transpose();
    EXPECT_TRUE(w.map.lineOfSight(robot, p));
  }
  // The pillar's shadow: no frontier seen through it.
  for (const Eigen::Vector3d& p : f) {
    const Eigen::Vector2d d = p.head<2>().normalized(), pillar = Eigen::Vector2d(2.0, -3.0).normalized();
    EXPECT_LT(d.dot(pillar), std::cos(0.05)) << "behind the pillar: " << p.transpose();
  }
}

TEST(DsvpFrontier, ThreeClosestInAngleAndTheVoxelFilter) {
  const std::vector<Eigen::Vector3d> f = {{5, 0.1, 0}, {0, 5, 0}, {-5, 0, 0}, {4, 3, 0}, {4, -1, 0}};
  const auto best = closestInAngle(f, Eigen::Vector3d::Zero(), Eigen::Vector2d(1, 0));
  ASSERT_EQ(best.size(), 3u);
  EXPECT_EQ(best[0], f[0]);
  EXPECT_EQ(best[1], f[4]);
  EXPECT_EQ(best[2], f[3]);
  EXPECT_EQ(closestInAngle({f[2]}, Eigen::Vector3d::Zero(), Eigen::Vector2d(1, 0)).size(), 1u);
  const auto g = voxelGridFilter({{0.1, 0.1, 0.1}, {0.3, 0.5, 0.1}, {1.5, 0.2, 0.1}}, 1.0);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_TRUE(g[0].isApprox(Eigen::Vector3d(0.2, 0.3, 0.1)));
  EXPECT_TRUE(g[1].isApprox(Eigen::Vector3d(1.5, 0.2, 0.1)));
}

TEST(DsvpDetector, BiasedSamplesLieNearTheirTargetInFreeSpace) {
  World w;
  Rect area;
  area.min = {-20, -20};
  area.max = {20, 20};
  w.view.build(w.map, area, 0.0);
  const Pose robot = testing::poseAt(0.05, 0.05);
  const Scan scan;
  const DetectorInput in{w.map, w.view, scan, robot};
  GainEvaluator cache;
  GainParams gain;
  Rect box;
  box.min = {-15, -15};
  box.max = {15, 15};
  const BiasContext ctx{in, cache, gain, box, 0.75, 5.0};
  const std::vector<Eigen::Vector3d> targets = {{8.8, 0.3, 0.75}, {-0.2, 8.9, 0.75}};
  DsvpParams p;
  std::mt19937_64 rng(11);
  int found = 0;
  for (int i = 0; i < 300; ++i) {
    const auto s = dsvpBiasedSample(ctx, targets, p, rng);
    if (!s) continue;
    ++found;
    const auto node = w.view.nodeAt(s->x(), s->y());
    ASSERT_TRUE(node);
    double best = 1e300;
    for (const auto& t : targets) best = std::min(best, (*node - t).norm());
    EXPECT_LE(best, p.bias_radius + 1e-9);
    EXPECT_EQ(w.map.state(*node), CellState::Free);
  }
  EXPECT_GT(found, 250);
  // A target with no free space around it gives nothing.
  const std::vector<Eigen::Vector3d> far = {{40, 40, 0.75}};
  EXPECT_FALSE(dsvpBiasedSample(ctx, far, p, rng));
}

TEST(DsvpDetector, KeptGraphIsThinnedAndNearTheRobot) {
  World w(13.0);
  DsvpParams p;
  p.min_vertex_dist = 1.5;
  p.min_nodes_with_gain = 150;
  auto det = makeDsvpDetector(p, RrtParams{}, GainParams{}, 7);
  w.detect(*det, testing::poseAt(0.05, 0.05));
  const WindowResult r = w.detect(*det, testing::poseAt(0.35, 0.05));
  ASSERT_GT(r.stats.nodes_kept, 5);
  for (long i = 1; i < r.stats.nodes_kept; ++i) {
    EXPECT_LE((r.nodes[std::size_t(i)] - r.nodes[0]).norm(), p.max_node_dist + 1e-9);
    for (long j = 0; j < i; ++j)
      EXPECT_GE((r.nodes[std::size_t(i)] - r.nodes[std::size_t(j)]).norm(), p.min_vertex_dist) << i << " " << j;
  }
  // The box rule keeps more (every node in the window).
  DsvpParams q = p;
  q.keep = "window";
  auto det2 = makeDsvpDetector(q, RrtParams{}, GainParams{}, 7);
  w.detect(*det2, testing::poseAt(0.05, 0.05));
  const WindowResult r2 = w.detect(*det2, testing::poseAt(0.35, 0.05));
  EXPECT_GT(r2.stats.nodes_kept, r.stats.nodes_kept);
}

TEST(DsvpDetector, NothingKeptWhenTheNearestOldNodeIsFarOrBlocked) {
  // Far: more than max_dist_to_root (10 m) from every old node. The box rule keeps
  // them (long edges over open known floor), the pruned graph does not.
  for (const char* keep : {"graph", "window"}) {
    World w(15.0);
    DsvpParams p;
    p.keep = keep;
    p.cutoff_new_nodes = 4;  // the first tree stays within 4 x 0.8 m of (-2, -5)
    auto det = makeDsvpDetector(p, RrtParams{}, GainParams{}, 8);
    const WindowResult r0 = w.detect(*det, testing::poseAt(-2.0, -5.0));
    ASSERT_EQ(r0.nodes.size(), 5u);
    for (const auto& n : r0.nodes) ASSERT_LT((n - r0.nodes[0]).head<2>().norm(), 3.3);
    const WindowResult r1 = w.detect(*det, testing::poseAt(-2.0, 9.5));
    if (std::string(keep) == "graph") {
      EXPECT_EQ(r1.stats.nodes_kept, 1);
    } else {
      EXPECT_GT(r1.stats.nodes_kept, 1);
    }
  }
  // Blocked: a wall at x in [4, 4.3] without a door between the robot and the old nodes.
  World w(13.0);
  w.desc.wall = [](double x, double) { return x > 4.0 && x < 4.3; };
  w.map.tree().clear();
  testing::buildFlatWorld(w.map, w.desc);
  DsvpParams p;
  p.half_extent = 4.0;
  auto det = makeDsvpDetector(p, RrtParams{}, GainParams{}, 9);
  const WindowResult r0 = w.detect(*det, testing::poseAt(1.5, 5.0));
  ASSERT_GT(r0.nodes.size(), 5u);
  const WindowResult r1 = w.detect(*det, testing::poseAt(5.5, 5.0));
  EXPECT_EQ(r1.stats.nodes_kept, 1);
}

}  // namespace
}  // namespace explore
