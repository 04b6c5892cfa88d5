// Path centring on an analytic wall (a face along y = 0.9): a turn too close to it moves
// to where the turning circle fits, no farther than it must, and not at all when that lies
// beyond the lattice's reach;
// a waypoint far enough stays; a robot that cannot turn where it stands is sent ahead.
#include "planner/path_centring.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace explore {
namespace {

double wallClearance(const Eigen::Vector2d& p) { return std::max(0.0, 0.9 - p.y()); }

// The body (0.3 m half width) stays below the wall at both ends; a turn needs 0.52 m.
const EdgeCheck kCheck = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if ((a - b).norm() < 1e-9) return wallClearance(a.head<2>()) >= 0.52;
  return a.y() <= 0.6 + 1e-9 && b.y() <= 0.6 + 1e-9;
};

Rect everywhere() {
  Rect r;
  r.min = {-100, -100};
  r.max = {100, 100};
  return r;
}

PathCentring centring(double shift) {
  PathCentring c(PathCentringParams{shift, 0.65, 6.0, 60.0});
  c.setClearance(wallClearance);
  return c;
}

TEST(PathCentring, ATurnBesideTheWallMovesToWhereTheCircleFits) {
  PathCentring c = centring(0.4);
  ASSERT_TRUE(c.active());
  long checks = 0;
  const Eigen::Vector3d prev(0, 0.5, 0.75), p(3, 0.5, 0.75), next(3, -3, 0.75);
  ASSERT_TRUE(c.turnsInPlace(prev, p, next));
  const Eigen::Vector3d q = c.centred(prev, p, next, true, kCheck, checks);
  // Clearance 0.4 -> at least 0.65 (enough), the nearest such lattice point: 0.25 m down.
  EXPECT_NEAR(q.x(), 3.0, 1e-9);
  EXPECT_NEAR(q.y(), 0.25, 1e-9);
  EXPECT_GT(checks, 0);
  // Far enough already: it stays.
  const Eigen::Vector3d far(3, 0.0, 0.75);
  EXPECT_EQ(c.centred(prev, far, next, true, kCheck, checks), far);
  // With 0.1 m of reach no lattice point fits the circle (0.5 m off at best): it stays;
  // a waypoint the robot drives through (no turn) takes that best point.
  PathCentring near = centring(0.1);
  EXPECT_EQ(near.centred(prev, p, next, true, kCheck, checks), p);
  EXPECT_NEAR(near.centred(prev, p, next, false, kCheck, checks).y(), 0.4, 1e-9);
}

TEST(PathCentring, OffWithoutShiftOrClearance) {
  EXPECT_FALSE(centring(0.0).active());
  PathCentring c(PathCentringParams{0.4, 0.65, 6.0, 60.0});
  EXPECT_FALSE(c.active());
}

TEST(PathCentring, ARobotThatCannotTurnWhereItStandsIsSentAheadFirst) {
  // Heading west 0.4 m from the wall, its path going east: a turn place ahead, 0.65 m off.
  PathCentring c = centring(0.4);
  std::vector<Eigen::Vector3d> path{{2, 0.5, 0.75}, {8, 0.0, 0.75}};
  long checks = 0;
  c.centrePath(path, kCheck, everywhere(), M_PI, checks);
  ASSERT_EQ(path.size(), 3u);
  EXPECT_LT(path[1].x(), 2.0);
  EXPECT_GE(wallClearance(path[1].head<2>()), 0.65 - 1e-9);
  // Heading east already: nothing to add.
  std::vector<Eigen::Vector3d> straight{{2, 0.5, 0.75}, {8, 0.0, 0.75}};
  c.centrePath(straight, kCheck, everywhere(), 0.0, checks);
  EXPECT_EQ(straight.size(), 2u);
}

// The view's turning circle passes 0.46 m from the wall (its 0.42 m circle fits), but the
// safety layer keeps 0.1 m more: with turn_clearance 0.53 the robot is sent ahead first,
// without it (0, the default) it turns where it stands.
TEST(PathCentring, TurnClearanceOverridesALenientTurnCheck) {
  const EdgeCheck lenient = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if ((a - b).norm() < 1e-9) return wallClearance(a.head<2>()) >= 0.42;
    return a.y() <= 0.6 + 1e-9 && b.y() <= 0.6 + 1e-9;
  };
  long checks = 0;
  for (double tc : {0.0, 0.53}) {
    PathCentring c(PathCentringParams{0.4, 0.65, 6.0, 60.0, tc});
    c.setClearance(wallClearance);
    std::vector<Eigen::Vector3d> path{{2, 0.44, 0.75}, {8, 0.0, 0.75}};  // heading west, 0.46 m off
    c.centrePath(path, lenient, everywhere(), M_PI, checks);
    if (tc == 0.0) {
      EXPECT_EQ(path.size(), 2u);
    } else {
      ASSERT_EQ(path.size(), 3u);
      EXPECT_LT(path[1].x(), 2.0);
      EXPECT_GE(wallClearance(path[1].head<2>()), 0.65 - 1e-9);
    }
  }
}

}  // namespace
}  // namespace explore
