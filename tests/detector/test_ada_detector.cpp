// Ada-Detector specifics: the adaptive window, Alg. 3's stop rule (tau new nodes
// or the loop-count rule; the first version's reading by its options), eta_n per
// Alg. 2 over a sequence of windows, the oriented-window option and the ablations.
#include "detector/ada_detector.hpp"
#include "detector/window_geometry.hpp"

#include "synthetic_world.hpp"

#include <gtest/gtest.h>

namespace explore {
namespace {

struct World {
  OccupancyMap map{MapParams{}};
  testing::FlatWorld desc;
  LocalView view;
  World() {
    desc.half = 14.0;
    desc.known_radius = 9.0;
    // A corridor 3 m wide along x: the adaptive window is long and thin.
    desc.wall = [](double, double y) { return std::abs(y) > 1.5 && std::abs(y) < 1.8; };
    testing::buildFlatWorld(map, desc);
  }
  WindowResult detect(FrontierDetector& d, const Pose& robot, Scan* scan_out = nullptr) {
    Rect area;
    area.min = robot.position.head<2>().array() - 20.0;
    area.max = robot.position.head<2>().array() + 20.0;
    view.build(map, area, robot.position.z());
    const Scan scan = testing::ringScan(robot.position + Eigen::Vector3d(0, 0, 0.75), desc, 8.5);
    if (scan_out) *scan_out = scan;
    return d.detect({map, view, scan, robot});
  }
};

TEST(AdaDetector, WindowIsTheScansBoundingRectangle) {
  World w;
  AdaParams ada;
  auto det = makeAdaDetector(ada, RrtParams{}, GainParams{}, 1);
  Scan scan;
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05), &scan);
  const auto box = scanBoundingRect(scan, RrtParams{}.mapping_range);
  ASSERT_TRUE(box);
  EXPECT_EQ(r.window.min, box->min);
  EXPECT_EQ(r.window.max, box->max);
  // The corridor walls bound the window in y (the ring scan hits them at |y| = 1.5).
  EXPECT_LT(r.window.height(), 3.2);
  EXPECT_GT(r.window.width(), 16.0);
  EXPECT_DOUBLE_EQ(r.stats.eta_n, 1.0);  // first window: all of it is new
}

// The first version's reading (kept nodes count toward tau, a fixed cap): its options.
AdaParams firstReading() {
  AdaParams ada;
  ada.stop_rule = "window_nodes";
  ada.attempt_limit = "cap";
  return ada;
}

TEST(AdaDetector, StopsAtTauNewNodesKeptNodesNotCounted) {
  World w;
  AdaParams ada;
  ada.tau = 40;
  auto det = makeAdaDetector(ada, RrtParams{}, GainParams{}, 2);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_EQ(r.stats.successes, 40);
  EXPECT_EQ(long(r.nodes.size()), 41);
  EXPECT_EQ(r.stats.stop, "nodes");
  // Standing still: the same window keeps its nodes, and still draws tau new ones
  // (N_total starts at 0 in every window, Alg. 3 line 1).
  const WindowResult r2 = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_GT(r2.stats.nodes_kept, 30);
  EXPECT_EQ(r2.stats.successes, 40);
  EXPECT_EQ(long(r2.nodes.size()), r2.stats.nodes_kept + 40);
  EXPECT_EQ(r2.stats.stop, "nodes");
}

TEST(AdaDetector, LoopCountRuleEndsAWindow) {
  World w;
  AdaParams ada;
  ada.tau = 100000;  // never reached
  RrtParams rrt;
  rrt.loop_count_factor = 30;
  auto det = makeAdaDetector(ada, rrt, GainParams{}, 4);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_EQ(r.stats.stop, "attempts");
  EXPECT_GT(r.stats.successes, 5);
  // DSVP's rule: the window ends at the first attempt count above factor x (new + 1).
  EXPECT_EQ(r.stats.attempts, rrt.loop_count_factor * (r.stats.successes + 1) + 1);
}

TEST(AdaDetector, FirstReadingFillsTheWindowToTau) {
  World w;
  AdaParams ada = firstReading();
  ada.tau = 60;
  auto det = makeAdaDetector(ada, RrtParams{}, GainParams{}, 2);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_EQ(long(r.nodes.size()), 60);
  EXPECT_EQ(r.stats.nodes_kept, 1);
  EXPECT_EQ(r.stats.successes, 59);
  EXPECT_LT(r.stats.attempts, ada.attempt_cap);
  // Standing still: the same window, already full -> N_eo = N_en = 0, no sampling.
  const WindowResult r2 = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_EQ(r2.stats.successes, 0);
  EXPECT_EQ(r2.stats.attempts, 0);
  EXPECT_EQ(r2.stats.nodes_kept, 61);  // 59 + the old root + the new root
  EXPECT_DOUBLE_EQ(r2.stats.eta_n, 1.0);
}

TEST(AdaDetector, EtaFollowsAlgorithm2AsTheRobotMoves) {
  World w;
  AdaParams ada = firstReading();
  ada.tau = 80;
  auto det = makeAdaDetector(ada, RrtParams{}, GainParams{}, 3);
  WindowResult prev = w.detect(*det, testing::poseAt(0.05, 0.05));
  for (int k = 1; k <= 3; ++k) {
    const WindowResult r = w.detect(*det, testing::poseAt(0.05 + 1.5 * k, 0.05));
    const AdaBudget b = adaBudget(prev.window, r.window, r.stats.nodes_kept, ada.tau);
    EXPECT_DOUBLE_EQ(r.stats.eta_n, b.eta_n) << "window " << k;
    EXPECT_GT(b.s_n, 0.0);
    EXPECT_GT(b.s_o, 0.0);
    // The new nodes: mostly in the non-overlap region when eta_n is large.
    long in_new = 0;
    for (std::size_t i = std::size_t(r.stats.nodes_kept); i < r.nodes.size(); ++i)
      in_new += !prev.window.contains(r.nodes[i].head<2>());
    if (r.stats.successes > 10 && b.eta_n > 0.9) {
      EXPECT_GT(in_new, r.stats.successes / 2);
    }
    EXPECT_LE(long(r.nodes.size()), std::max<long>(long(ada.tau), r.stats.nodes_kept));
    prev = r;
  }
}

TEST(AdaDetector, FirstReadingAttemptCapBoundsAWindow) {
  World w;
  AdaParams ada = firstReading();
  ada.tau = 100000;  // never reached
  ada.attempt_cap = 777;
  auto det = makeAdaDetector(ada, RrtParams{}, GainParams{}, 4);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  EXPECT_EQ(r.stats.attempts, 777);
  EXPECT_GT(r.stats.successes, 10);
  EXPECT_EQ(r.stats.stop, "attempts");
}

TEST(AdaDetector, AblationsShareTheCoreAndDifferInWindowOrSampling) {
  World w;
  AdaParams ada;
  ada.tau = 50;
  AdaVariant window_only;
  window_only.uniform_sampling = true;
  AdaVariant sampling_only;
  sampling_only.fixed_window = true;
  sampling_only.fixed_half_extent = 6.0;
  auto full = makeAdaDetector(ada, RrtParams{}, GainParams{}, 8);
  auto win = makeAdaDetector(ada, RrtParams{}, GainParams{}, 8, window_only);
  auto smp = makeAdaDetector(ada, RrtParams{}, GainParams{}, 8, sampling_only);
  EXPECT_EQ(full->name(), "ada");
  EXPECT_EQ(win->name(), "ada-window");
  EXPECT_EQ(smp->name(), "ada-sampling");
  w.detect(*full, testing::poseAt(0.05, 0.05));
  w.detect(*win, testing::poseAt(0.05, 0.05));
  const WindowResult s1 = w.detect(*smp, testing::poseAt(0.05, 0.05));
  // ada-sampling: DSVP's fixed box around the robot.
  EXPECT_DOUBLE_EQ(s1.window.min.x(), -5.95);
  EXPECT_DOUBLE_EQ(s1.window.max.y(), 6.05);
  // After a move, the adaptive window is the same for ada and ada-window; eta_n is
  // Alg. 2's for ada and not used (NaN) for ada-window.
  const WindowResult f2 = w.detect(*full, testing::poseAt(2.05, 0.05));
  const WindowResult w2 = w.detect(*win, testing::poseAt(2.05, 0.05));
  const WindowResult s2 = w.detect(*smp, testing::poseAt(2.05, 0.05));
  EXPECT_EQ(f2.window.min, w2.window.min);
  EXPECT_EQ(f2.window.max, w2.window.max);
  EXPECT_FALSE(std::isnan(f2.stats.eta_n));
  EXPECT_TRUE(std::isnan(w2.stats.eta_n));
  EXPECT_GE(s2.stats.eta_n, 0.0);
  EXPECT_LE(s2.stats.eta_n, 1.0);
  for (const WindowResult* r : {&f2, &w2, &s2}) {
    EXPECT_GT(r->stats.successes, 0);
    EXPECT_TRUE(r->stats.successes == 50 || r->stats.stop == "attempts");
  }
  // The non-uniform split puts ada's new nodes mostly into the region new to the
  // window (eta_n near 1 after a 2 m move along the corridor), uniform sampling does not.
  auto newShare = [](const WindowResult& r, const Rect& prev) {
    long in_new = 0;
    for (std::size_t i = std::size_t(r.stats.nodes_kept); i < r.nodes.size(); ++i)
      in_new += !prev.contains(r.nodes[i].head<2>());
    return double(in_new) / double(std::max<long>(1, r.stats.successes));
  };
  World w3;
  auto full3 = makeAdaDetector(ada, RrtParams{}, GainParams{}, 9);
  auto win3 = makeAdaDetector(ada, RrtParams{}, GainParams{}, 9, window_only);
  const Rect first = w3.detect(*full3, testing::poseAt(0.05, 0.05)).window;
  w3.detect(*win3, testing::poseAt(0.05, 0.05));
  const WindowResult a = w3.detect(*full3, testing::poseAt(4.05, 0.05));
  const WindowResult b = w3.detect(*win3, testing::poseAt(4.05, 0.05));
  EXPECT_GT(a.stats.eta_n, 0.5);
  EXPECT_GT(newShare(a, first), newShare(b, first));
}

TEST(AdaDetector, OrientedWindowOption) {
  World w;
  // Rotate the corridor by 30 degrees: the oriented window is much smaller
  // than the axis-aligned one.
  const double a = M_PI / 6;
  w.desc.wall = [a](double x, double y) {
    const double v = -std::sin(a) * x + std::cos(a) * y;
    return std::abs(v) > 1.5 && std::abs(v) < 1.8;
  };
  w.map.tree().clear();
  testing::buildFlatWorld(w.map, w.desc);
  AdaParams ada = firstReading();
  ada.oriented_window = true;
  auto det = makeAdaDetector(ada, RrtParams{}, GainParams{}, 5);
  AdaParams axis = ada;
  axis.oriented_window = false;
  auto det2 = makeAdaDetector(axis, RrtParams{}, GainParams{}, 5);
  const WindowResult r = w.detect(*det, testing::poseAt(0.05, 0.05));
  const WindowResult r2 = w.detect(*det2, testing::poseAt(0.05, 0.05));
  EXPECT_GT(r.stats.successes, 10);
  EXPECT_EQ(r.parents[0], -1);
  // Reported area: the oriented rectangle's (smaller than the axis-aligned box).
  EXPECT_LT(r.stats.area_m2, 0.6 * r2.stats.area_m2);
  const WindowResult r3 = w.detect(*det, testing::poseAt(1.05, 0.6));
  EXPECT_GE(r3.stats.eta_n, 0.0);
  EXPECT_LE(r3.stats.eta_n, 1.0);
}

}  // namespace
}  // namespace explore
