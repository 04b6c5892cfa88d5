// The contract every FrontierDetector passes (OMPL style: one test, all
// implementations): a well-formed WindowResult on a small mapped world,
// consistent counters, determinism for a seed, and a bounded window on a map
// without free space.
#include "detector/ada_detector.hpp"
#include "detector/dsvp_detector.hpp"

#include "synthetic_world.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

namespace explore {
namespace {

struct Factory {
  std::string name;
  std::function<std::unique_ptr<FrontierDetector>(std::uint64_t seed)> make;
  long attempt_bound;  // the detector's documented attempt limit on an empty window
};

std::vector<Factory> factories() {
  RrtParams rrt;
  rrt.loop_count_factor = 500;
  GainParams gain;
  AdaParams ada;
  DsvpParams dsvp;
  AdaVariant window_only;
  window_only.uniform_sampling = true;
  AdaVariant sampling_only;
  sampling_only.fixed_window = true;
  // Every detector stops once attempts > loop_count_factor x (new + 1): 501 on an
  // empty window; DSVP without a local frontier voxel grows "once more" at 3x.
  const long bound = rrt.loop_count_factor + 1;
  return {
      {"ada", [=](std::uint64_t s) { return makeAdaDetector(ada, rrt, gain, s); }, bound},
      {"dsvp", [=](std::uint64_t s) { return makeDsvpDetector(dsvp, rrt, gain, s); }, 3 * rrt.loop_count_factor + 1},
      {"ada-window", [=](std::uint64_t s) { return makeAdaDetector(ada, rrt, gain, s, window_only); }, bound},
      {"ada-sampling", [=](std::uint64_t s) { return makeAdaDetector(ada, rrt, gain, s, sampling_only); }, bound},
  };
}

void PrintTo(const Factory& f, std::ostream* os) { *os << f.name; }

class DetectorContract : public ::testing::TestWithParam<Factory> {};

struct World {
  OccupancyMap map{MapParams{}};
  testing::FlatWorld desc;
  LocalView view;
  World() {
    desc.half = 14.0;
    desc.known_radius = 9.0;
    // A room wall with a door, and a pillar.
    desc.wall = [](double x, double y) {
      const bool wall = x > 4.0 && x < 4.3 && !(y > -0.8 && y < 0.8);
      const bool pillar = std::hypot(x + 3.0, y - 3.0) < 0.7;
      return wall || pillar;
    };
    testing::buildFlatWorld(map, desc);
  }
  void buildView(const Pose& robot) {
    Rect area;
    area.min = robot.position.head<2>().array() - 20.0;
    area.max = robot.position.head<2>().array() + 20.0;
    view.build(map, area, robot.position.z());
  }
};

void checkWellFormed(const WindowResult& r, const LocalView& view, const GainParams& gain, double res) {
  const std::size_t n = r.nodes.size();
  ASSERT_GE(n, 1u);
  ASSERT_EQ(r.parents.size(), n);
  ASSERT_EQ(r.gains.size(), n);
  EXPECT_EQ(r.parents[0], -1);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_TRUE(r.window.contains(r.nodes[i].head<2>())) << "node " << i << " outside the window";
    if (i == 0) continue;
    const int p = r.parents[i];
    ASSERT_GE(p, 0) << "one tree, rooted at the robot";
    ASSERT_LT(p, int(i));
    EXPECT_TRUE(view.edgeTraversable(r.nodes[std::size_t(p)], r.nodes[i])) << "edge " << p << "-" << i;
    EXPECT_GE(r.gains[i], 0.0);
  }
  // Counters.
  const WindowStats& s = r.stats;
  EXPECT_LE(s.successes, s.attempts);
  EXPECT_EQ(long(n), s.nodes_kept + s.successes);
  EXPECT_GE(s.nodes_kept, 1);
  EXPECT_DOUBLE_EQ(s.area_m2, r.window.area());
  EXPECT_GE(s.duration_ms, 0.0);
  EXPECT_GE(s.cpu_ms, 0.0);
  EXPECT_TRUE(s.stop == "nodes" || s.stop == "gain" || s.stop == "attempts" || s.stop == "empty") << s.stop;
  EXPECT_EQ(s.frontiers, long(r.frontiers.size()));
  // Frontiers: gain above the minimum, best first, matching the node table.
  const double min_gain = gain.min_effective_gain * res * res * res;
  for (std::size_t k = 0; k < r.frontiers.size(); ++k) {
    const Frontier& f = r.frontiers[k];
    ASSERT_GE(f.node, 1);
    ASSERT_LT(f.node, int(n));
    EXPECT_GE(f.gain, min_gain);
    EXPECT_GT(f.gain, 0.0);
    EXPECT_DOUBLE_EQ(f.gain, r.gains[std::size_t(f.node)]);
    EXPECT_EQ(f.position, r.nodes[std::size_t(f.node)]);
    if (k > 0) {
      EXPECT_LE(f.gain, r.frontiers[k - 1].gain);
    }
  }
  long positive = 0;
  for (std::size_t i = 1; i < n; ++i) positive += r.gains[i] > 0.0;
  EXPECT_EQ(positive, long(r.frontiers.size()));
}

TEST_P(DetectorContract, WellFormedWindowsOnASmallWorld) {
  World w;
  auto det = GetParam().make(7);
  EXPECT_EQ(det->name(), GetParam().name);
  const GainParams gain;
  Pose robot = testing::poseAt(0.05, 0.05);
  for (int k = 0; k < 3; ++k) {
    robot.position.x() = 0.05 + 1.0 * k;
    w.buildView(robot);
    const Scan scan = testing::ringScan(robot.position + Eigen::Vector3d(0, 0, 0.75), w.desc, 12.0);
    const WindowResult r = det->detect({w.map, w.view, scan, robot});
    SCOPED_TRACE(GetParam().name + " window " + std::to_string(k));
    checkWellFormed(r, w.view, gain, w.map.resolution());
    if (k == 0) {
      EXPECT_GT(r.stats.successes, 20);
    }
    EXPECT_GT(r.nodes.size(), 20u);
    EXPECT_FALSE(r.frontiers.empty()) << "the known disk ends at 9 m: frontiers exist";
    if (k > 0) {
      EXPECT_GT(r.stats.nodes_kept, 1) << "nodes carry over between windows";
    }
  }
}

TEST_P(DetectorContract, DeterministicForASeed) {
  auto run = [](std::uint64_t seed) {
    World w;
    auto det = GetParam().make(seed);
    std::vector<WindowResult> out;
    Pose robot = testing::poseAt(0.05, 0.05);
    for (int k = 0; k < 2; ++k) {
      robot.position.y() = 0.05 + 0.7 * k;
      w.buildView(robot);
      const Scan scan = testing::ringScan(robot.position + Eigen::Vector3d(0, 0, 0.75), w.desc, 12.0);
      out.push_back(det->detect({w.map, w.view, scan, robot}));
    }
    return out;
  };
  const auto a = run(99), b = run(99), c = run(100);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].nodes, b[k].nodes);
    EXPECT_EQ(a[k].parents, b[k].parents);
    EXPECT_EQ(a[k].gains, b[k].gains);
    EXPECT_EQ(a[k].stats.attempts, b[k].stats.attempts);
    EXPECT_EQ(a[k].stats.successes, b[k].stats.successes);
  }
  EXPECT_NE(a[0].nodes, c[0].nodes) << "the seed matters";
}

TEST_P(DetectorContract, NoFreeSpaceEndsWithinTheAttemptCap) {
  OccupancyMap map{MapParams{}};
  testing::buildSolidBlock(map, 16.0, -1.0, 3.0);
  LocalView view;
  Rect area;
  area.min = {-20, -20};
  area.max = {20, 20};
  const Pose robot = testing::poseAt(0.05, 0.05);
  view.build(map, area, 0.0);
  testing::FlatWorld desc;
  const Scan scan = testing::ringScan(robot.position, desc, 10.0);
  auto det = GetParam().make(3);
  for (int k = 0; k < 2; ++k) {
    const WindowResult r = det->detect({map, view, scan, robot});
    EXPECT_EQ(r.stats.successes, 0);
    EXPECT_LE(r.stats.attempts, GetParam().attempt_bound);
    EXPECT_GT(r.stats.attempts, 0);
    EXPECT_EQ(r.nodes.size(), 1u);
    EXPECT_TRUE(r.frontiers.empty());
    EXPECT_EQ(r.stats.stop, "attempts");
  }
}

INSTANTIATE_TEST_SUITE_P(Detectors, DetectorContract, ::testing::ValuesIn(factories()),
                         [](const ::testing::TestParamInfo<Factory>& i) {
                           std::string n = i.param.name;  // gtest names: no '-'
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

}  // namespace
}  // namespace explore
