// RRT core: kd-tree nearest against a linear scan, steer, one extension step
// and the window bookkeeping (keep / discard / re-attach) on a synthetic map.
#include "detector/rrt.hpp"

#include "synthetic_world.hpp"

#include <gtest/gtest.h>

#include <random>

namespace explore {
namespace {

int linearNearest(const std::vector<Eigen::Vector3d>& pts, const Eigen::Vector3d& q) {
  int best = -1;
  double bd = 1e300;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double d = (pts[i] - q).squaredNorm();
    if (d < bd) bd = d, best = int(i);
  }
  return best;
}

TEST(KdTree3, NearestEqualsLinearScanWhileGrowing) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-15, 15), uz(-1, 1);
  for (std::size_t chunk : {1u, 7u, 32u, 1000u}) {
    KdTree3 kd(chunk);
    std::vector<Eigen::Vector3d> pts;
    EXPECT_EQ(kd.nearest({0, 0, 0}), -1);
    for (int i = 0; i < 600; ++i) {
      const Eigen::Vector3d p(u(rng), u(rng), uz(rng));
      EXPECT_EQ(kd.add(p), i);
      pts.push_back(p);
      for (int k = 0; k < 5; ++k) {
        const Eigen::Vector3d q(u(rng), u(rng), uz(rng));
        double d2 = 0;
        const int got = kd.nearest(q, &d2);
        const int want = linearNearest(pts, q);
        ASSERT_EQ(got, want) << "chunk " << chunk << " after " << i + 1 << " points";
        ASSERT_DOUBLE_EQ(d2, (pts[std::size_t(want)] - q).squaredNorm());
      }
    }
    kd.clear();
    EXPECT_EQ(kd.size(), 0u);
    EXPECT_EQ(kd.nearest({0, 0, 0}), -1);
  }
}

TEST(NearestGrid3, NearestEqualsLinearScanWhileGrowing) {
  std::mt19937_64 rng(12);
  for (double cell : {0.5, 2.0, 7.0}) {
    NearestGrid3 grid(cell, 4.0);  // small margin: points and queries leave the grid often
    for (int round = 0; round < 3; ++round) {  // clear() and refill elsewhere, as windows do
      const double c = 40.0 * round;
      std::uniform_real_distribution<double> u(c - 15, c + 15), uq(c - 40, c + 40), uz(-1, 1);
      std::vector<Eigen::Vector3d> pts;
      grid.clear();
      EXPECT_EQ(grid.nearest({0, 0, 0}), -1);
      for (int i = 0; i < 400; ++i) {
        Eigen::Vector3d p(u(rng), u(rng), uz(rng));
        if (i % 50 == 49) p = pts[std::size_t(i / 2)];  // duplicates: ties go to the smaller index
        if (i % 97 == 0) p.x() += 30.0;                  // far points grow the grid
        EXPECT_EQ(grid.add(p), i);
        pts.push_back(p);
        for (int k = 0; k < 5; ++k) {
          Eigen::Vector3d q(uq(rng), uq(rng), 3 * uz(rng));
          if (k == 0) q = p + Eigen::Vector3d(0.01, -0.02, 0.0);  // next to a point
          double d2 = 0;
          const int got = grid.nearest(q, &d2);
          const int want = linearNearest(pts, q);
          ASSERT_EQ(got, want) << "cell " << cell << " after " << i + 1 << " points";
          ASSERT_EQ(d2, (pts[std::size_t(want)] - q).squaredNorm());
        }
      }
      EXPECT_EQ(grid.size(), 400u);
      // Every duplicate resolves to its first copy.
      for (int i = 49; i < 400; i += 50) EXPECT_EQ(grid.nearest(pts[std::size_t(i)]), linearNearest(pts, pts[std::size_t(i)]));
    }
  }
}

TEST(Steer, MinAndMaxExtension) {
  RrtParams p;
  p.steer_min = 0.6;
  p.steer_max = 0.8;
  const Eigen::Vector3d from(1, 1, 5);
  EXPECT_FALSE(steer(from, {1.3, 1.3}, p).has_value());  // 0.42 m < min
  const auto a = steer(from, {1.0, 1.7}, p);                // 0.7 m: as is
  ASSERT_TRUE(a);
  EXPECT_NEAR((*a - Eigen::Vector2d(1.0, 1.7)).norm(), 0, 1e-12);
  const auto b = steer(from, {4.0, 5.0}, p);  // 5 m: clipped to 0.8 m along the direction
  ASSERT_TRUE(b);
  EXPECT_NEAR((*b - Eigen::Vector2d(1, 1)).norm(), 0.8, 1e-12);
  EXPECT_NEAR((*b - Eigen::Vector2d(1, 1)).normalized().dot(Eigen::Vector2d(3, 4).normalized()), 1.0, 1e-12);
}

struct Fixture {
  OccupancyMap map{MapParams{}};
  testing::FlatWorld world;
  LocalView view;
  Fixture() {
    // A wall along x = 3 (y in [-4, 4]).
    world.wall = [](double x, double y) { return x > 3.0 && x < 3.3 && std::abs(y) < 4.0; };
    testing::buildFlatWorld(map, world);
    Rect area;
    area.min = {-10, -10};
    area.max = {10, 10};
    view.build(map, area, 0.0);
  }
};

TEST(Extend, OutcomesOnAFlatWorld) {
  Fixture f;
  RrtParams p;
  RrtTree tree;
  Rect window;
  window.min = {-6, -6};
  window.max = {6, 6};
  EXPECT_EQ(extend(tree, f.view, {1, 0}, 0.75, window, 0.75, p).outcome, ExtendOutcome::EmptyTree);
  const auto root = f.view.nodeAt(0.05, 0.05);
  ASSERT_TRUE(root);
  EXPECT_NEAR(root->z(), 0.75, 1e-6);  // floor top at 0 + sensor height
  tree.add(*root, -1);
  auto r = extend(tree, f.view, {0.2, 0.1}, 0.75, window, 0.75, p);
  EXPECT_EQ(r.outcome, ExtendOutcome::TooShort);
  r = extend(tree, f.view, {5, 0.05}, 0.75, window, 0.75, p);
  ASSERT_EQ(r.outcome, ExtendOutcome::Added);
  EXPECT_EQ(r.node, 1);
  EXPECT_EQ(tree.parent(1), 0);
  EXPECT_NEAR((tree.node(1) - *root).head<2>().norm(), p.steer_max, 1e-9);
  // Grow towards the wall: the tree never crosses it.
  for (int i = 0; i < 200; ++i) extend(tree, f.view, {5, 0.05}, 0.75, window, 0.75, p);
  for (std::size_t i = 0; i < tree.size(); ++i) EXPECT_LT(tree.node(int(i)).x(), 3.0);
  EXPECT_EQ(extend(tree, f.view, {5, 0.05}, 0.75, window, 0.75, p).outcome, ExtendOutcome::Blocked);
  // Outside the window.
  Rect small;
  small.min = {-0.5, -0.5};
  small.max = {0.5, 0.5};
  RrtTree t2;
  t2.add(*root, -1);
  EXPECT_EQ(extend(t2, f.view, {-5, -5}, 0.75, small, 0.75, p).outcome, ExtendOutcome::OutsideWindow);
  // Into unknown ground (beyond the known radius of 8 m).
  RrtTree t3;
  t3.add(Eigen::Vector3d(-7.6, 0.05, 0.75), -1);
  Rect big;
  big.min = {-10, -10};
  big.max = {10, 10};
  EXPECT_EQ(extend(t3, f.view, {-9.9, 0.05}, 0.75, big, 0.75, p).outcome, ExtendOutcome::NoSurface);
}

TEST(RrtWindow, KeepsNodesInsideAndReattachesThem) {
  Fixture f;
  RrtParams rp;
  GainParams gp;
  RrtWindow core(rp, gp);
  const Scan scan;
  Pose robot = testing::poseAt(0.05, 0.05);
  Rect w1;
  w1.min = {-7, -7};
  w1.max = {7, 7};
  DetectorInput in{f.map, f.view, scan, robot};
  EXPECT_EQ(core.begin(in, w1), 1);  // just the root
  std::mt19937_64 rng(1);
  for (int i = 0; i < 3000 && core.tree().size() < 150; ++i)
    core.grow({uniform(rng, -7, 7), uniform(rng, -7, 7)});
  ASSERT_GT(core.tree().size(), 100u);
  const auto r1 = core.finish(WindowStats{});
  // Next window shifted by +4 m in x, robot moved along.
  Rect w2;
  w2.min = {-3, -7};
  w2.max = {11, 7};
  robot = testing::poseAt(2.05, 0.05);
  DetectorInput in2{f.map, f.view, scan, robot};
  const long n_o = core.begin(in2, w2);
  long inside = 0;
  for (const auto& p : r1.nodes) inside += w2.contains(p.head<2>());
  EXPECT_EQ(n_o, long(core.tree().size()));
  EXPECT_LE(n_o, inside + 1);
  EXPECT_GE(n_o, inside / 2);  // most survive (some only re-attach through a discarded parent)
  const auto& t = core.tree();
  EXPECT_EQ(t.parent(0), -1);
  for (std::size_t i = 1; i < t.size(); ++i) {
    const int par = t.parent(int(i));
    ASSERT_GE(par, 0);
    ASSERT_LT(par, int(i));
    EXPECT_TRUE(w2.contains(t.node(int(i)).head<2>()));
    EXPECT_TRUE(f.view.edgeTraversable(t.node(par), t.node(int(i))));
  }
}

}  // namespace
}  // namespace explore
