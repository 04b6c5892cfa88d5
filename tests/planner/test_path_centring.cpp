// Path centring on an analytic wall (a face along y = 0.9): a turn too close to it moves
// to where the turning circle fits, no farther than it must, and not at all when that lies
// beyond the lattice's reach;
// a waypoint far enough stays; a robot that cannot turn where it stands is sent ahead.
// Door runs: an 0.8 m door in a wall, crossed by a diagonal edge the body cannot take, is
// crossed instead along its axis through its middle.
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

// A wall along y = 0 (0.26 m thick, as the office's walls with their door frames) with an
// 0.8 m door from x = -0.4 to 0.4.
constexpr double kHalfWall = 0.13, kHalfDoor = 0.4;
double doorClearance(const Eigen::Vector2d& p) {
  const double dy = std::max(0.0, std::abs(p.y()) - kHalfWall);
  const double dx = std::max(0.0, kHalfDoor - std::abs(p.x()));  // to the nearer wall piece
  return std::hypot(dx, dy);
}
bool inWall(const Eigen::Vector2d& p) { return std::abs(p.y()) < kHalfWall && std::abs(p.x()) > kHalfDoor; }

// The 0.6 x 0.6 m body swept along a-b (heading along it): its outline sampled every
// 1 cm at every 1 cm of the edge, and the door's four jamb corners, must stay out of
// the wall; a zero-length edge is the 0.42 m turning circle.
bool bodyClear(const Eigen::Vector2d& c, const Eigen::Vector2d& u) {
  const Eigen::Vector2d v(-u.y(), u.x());
  for (int i = -30; i <= 30; ++i)
    for (const double s : {-0.3, 0.3})
      if (inWall(c + s * u + 0.01 * i * v) || inWall(c + 0.01 * i * u + s * v)) return false;
  for (const double x : {-kHalfDoor, kHalfDoor})
    for (const double y : {-kHalfWall, kHalfWall}) {
      const Eigen::Vector2d d = Eigen::Vector2d(x, y) - c;
      if (std::abs(d.dot(u)) < 0.3 && std::abs(d.dot(v)) < 0.3) return false;
    }
  return true;
}
const EdgeCheck kDoorCheck = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector2d a2 = a.head<2>(), b2 = b.head<2>();
  const double len = (b2 - a2).norm();
  if (len < 1e-9) return doorClearance(a2) >= 0.43;
  const Eigen::Vector2d u = (b2 - a2) / len;
  const int n = static_cast<int>(std::ceil(len / 0.01));
  for (int i = 0; i <= n; ++i)
    if (!bodyClear(a2 + (b2 - a2) * (double(i) / n), u)) return false;
  return true;
};

TEST(PathCentring, ADiagonalEdgeThroughADoorBecomesARunAlongItsAxis) {
  PathCentring c(PathCentringParams{0.4, 0.65, 6.0, 60.0});
  c.setClearance(doorClearance);
  // The path's nodes: 1 m before the wall, one in the door off its middle, 1 m past it.
  const std::vector<Eigen::Vector3d> pts{{0.6, -1.0, 0.75}, {-0.1, 0.0, 0.75}, {-0.5, 1.0, 0.75}};
  ASSERT_FALSE(kDoorCheck(pts[0], pts[1]));  // 35 deg off the axis: the body does not fit
  ASSERT_FALSE(kDoorCheck(pts[1], pts[2]));
  long checks = 0;
  const auto run = c.doorRun(pts, 0, kDoorCheck, checks);
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(run->from, 0u);
  EXPECT_EQ(run->to, 2u);  // the node in the door is passed by
  ASSERT_EQ(run->via.size(), 2u);
  // Along the axis (x = 0, the door's middle), 0.6 m either side of the wall's middle.
  for (const Eigen::Vector3d& v : run->via) EXPECT_NEAR(v.x(), 0.0, 0.02);
  EXPECT_NEAR(run->via[0].y(), -0.6, 0.02);
  EXPECT_NEAR(run->via[1].y(), 0.6, 0.02);
  EXPECT_TRUE(kDoorCheck(pts[0], run->via[0]));
  EXPECT_TRUE(kDoorCheck(run->via[0], run->via[1]));
  EXPECT_TRUE(kDoorCheck(run->via[1], pts[2]));
  EXPECT_GT(checks, 0);
  // The other way round: the same door, the run reversed.
  const std::vector<Eigen::Vector3d> back{pts[2], pts[1], pts[0]};
  const auto rev = c.doorRun(back, 1, kDoorCheck, checks);
  ASSERT_TRUE(rev.has_value());
  EXPECT_EQ(rev->from, 0u);
  EXPECT_EQ(rev->to, 2u);
  EXPECT_NEAR(rev->via[0].y(), 0.6, 0.02);
  EXPECT_NEAR(rev->via[1].y(), -0.6, 0.02);
}

TEST(PathCentring, NoDoorRunWhereTheEdgePassesNoDoor) {
  PathCentring c(PathCentringParams{0.4, 0.65, 6.0, 60.0});
  c.setClearance(doorClearance);
  long checks = 0;
  // Far from the wall: no narrow place.
  EXPECT_FALSE(c.doorRun({{3, -2, 0.75}, {3, -1, 0.75}}, 0, kDoorCheck, checks).has_value());
  // Through the wall 2 m beside the door: its middle is beyond the reach of `shift`.
  EXPECT_FALSE(c.doorRun({{2.5, -1, 0.75}, {2.5, 1, 0.75}}, 0, kDoorCheck, checks).has_value());
  // Ends too near the door to run out of it on either side.
  EXPECT_FALSE(c.doorRun({{0.3, -0.3, 0.75}, {-0.3, 0.3, 0.75}}, 0, kDoorCheck, checks).has_value());
}

}  // namespace
}  // namespace explore
