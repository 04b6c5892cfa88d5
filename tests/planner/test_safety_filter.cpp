// Safety layer: driving at a wall stops short of it, free space passes untouched,
// turning in place next to a pole goes the other way round or waits, backing away is allowed, and a robot
// boxed in escapes after escape_s; the rollout checked against a finely stepped one.
#include "planner/safety_filter.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>

namespace explore {
namespace {

Rect bounds() {
  Rect r;
  r.min = {-20, -20};
  r.max = {20, 20};
  return r;
}

// The cases below are laid out on 0.2 m cells.
ObstacleGridParams grid02() {
  ObstacleGridParams p;
  p.cell = 0.2;
  return p;
}
// ... and these on 0.1 m cells (the default).
ObstacleGridParams grid01() {
  ObstacleGridParams p;
  p.cell = 0.1;
  return p;
}

Pose at(double x, double y, double yaw) {
  Pose p;
  p.position = {x, y, 0};
  p.yaw = yaw;
  return p;
}

// A vertical strip of points 0..1 m tall at x, from y0 to y1.
void wallX(ObstacleGrid& g, double x, double y0, double y1) {
  for (double y = y0; y <= y1; y += 0.05)
    for (double z = 0; z <= 1.0; z += 0.1) g.addPoint({float(x), float(y), float(z)});
}
void pole(ObstacleGrid& g, double x, double y) {
  for (double z = 0; z <= 1.0; z += 0.1) g.addPoint({float(x), float(y), float(z)});
}

// The 0.6 m body heading along +y but `off` rad towards +x, its nearest corner `gap` m
// right of a wall face at x = -0.4.
Pose besideWallAtX(double off, double gap) {
  const double extent = 0.3 * std::cos(off) + 0.3 * std::sin(off);  // half-width across x
  return at(-0.4 + extent + gap, 0.0, M_PI / 2 - off);
}

// Unicycle with the vehicle's ramped forward speed (as sim/vehicle.cpp).
struct Unicycle {
  Pose pose;
  double v = 0;
  void step(const VelocityCommand& c, double dt, double a = 2.5) {
    v = std::clamp(c.forward, v - a * dt, v + a * dt);
    pose.yaw += c.yaw_rate * dt;
    pose.position += v * dt * Eigen::Vector3d(std::cos(pose.yaw), std::sin(pose.yaw), 0);
  }
};

TEST(SafetyFilter, FreeSpacePassesUnchanged) {
  const LocalView view;
  ObstacleGrid grid(grid02(), bounds());
  SafetyFilter f;
  const VelocityCommand c{2.0, 0.3};
  const VelocityCommand out = f.filter(view, &grid, at(0, 0, 0), c, 0.005);
  EXPECT_EQ(out.forward, 2.0);
  EXPECT_EQ(out.yaw_rate, 0.3);
  EXPECT_EQ(f.stats().vetoed, 0);
}

TEST(SafetyFilter, FullSpeedAtAWallStopsShortOfIt) {
  const LocalView view;
  ObstacleGrid grid(grid02(), bounds());
  wallX(grid, 5.05, -3, 3);  // its cells span x 5.0..5.2
  SafetyFilter f;
  Unicycle u;
  double closest = 1e9;
  for (int i = 0; i < 2000; ++i) {  // 10 s of "drive straight at 2 m/s"
    u.step(f.filter(view, &grid, u.pose, {2.0, 0.0}, 0.005), 0.005);
    closest = std::min(closest, 5.0 - (u.pose.position.x() + 0.3));  // wall cell edge - body front
  }
  EXPECT_GT(closest, 0.0);                          // never touched
  EXPECT_LT(closest, SafetyParams{}.clearance + 0.15);  // and got reasonably close (not stopped early)
  EXPECT_NEAR(u.v, 0.0, 1e-9);
  EXPECT_GT(f.stats().vetoed, 0);
}

TEST(SafetyFilter, TurningInPlaceNextToAPoleIsRefusedBackingAwayIsNot) {
  const LocalView view;
  ObstacleGrid grid(grid02(), bounds());
  // A pole cell whose near edge is 0.12 m from the body's left side (y = 0.3): a
  // turn in place swings a corner (0.42 m from the centre) into it.
  pole(grid, 0.1, 0.52);  // cell y 0.4..0.6, edge at y = 0.4
  SafetyFilter f;
  const VelocityCommand turn = f.filter(view, &grid, at(0, 0, 0), {0.0, M_PI / 2}, 0.005);
  // Counter-clockwise the front-left corner swings into it; clockwise it swings away.
  EXPECT_EQ(turn.yaw_rate, -M_PI / 2);
  EXPECT_EQ(turn.forward, 0.0);
  // With a second pole behind on the left, neither way is free: it waits.
  pole(grid, -0.3, 0.52);
  SafetyFilter f2;
  const VelocityCommand wait = f2.filter(view, &grid, at(0, 0, 0), {0.0, M_PI / 2}, 0.005);
  EXPECT_EQ(wait.yaw_rate, 0.0);
  SafetyFilter g;
  const VelocityCommand back = g.filter(view, &grid, at(0, 0, 0), {-0.3, 0.0}, 0.005);
  EXPECT_EQ(back.forward, -0.3);
  // Far enough from it the same turn goes.
  SafetyFilter h;
  EXPECT_EQ(h.filter(view, &grid, at(0, -1.0, 0), {0.0, M_PI / 2}, 0.005).yaw_rate, M_PI / 2);
}

// Already overlapping a wall cell (noise can put a wall's hits into the cell on the free
// side): a turn in place that swings a corner deeper into it is refused and the other way
// round goes; moving away goes. With gaps clamped at 0 both turns looked harmless (the
// corridor run that collided made this turn).
TEST(SafetyFilter, OverlappingAWallNoTurnSwingsACornerDeeper) {
  const LocalView view;
  ObstacleGrid grid(grid01(), bounds());
  wallX(grid, -0.45, -2, 2);  // cells x -0.5..-0.4
  // Heading along the wall but 25 deg off it: the rear-left corner reaches x = -0.42.
  const Pose robot = at(-0.02, 0.0, M_PI / 2 + 25 * M_PI / 180);
  SafetyFilter f;
  EXPECT_LT(f.clearanceAt(view, &grid, robot, 2.0), -0.01);
  // Counter-clockwise the corner goes deeper (to 47 deg off); clockwise it comes out.
  SafetyFilter ccw;
  EXPECT_EQ(ccw.filter(view, &grid, robot, {0.0, M_PI / 2}, 0.005).yaw_rate, -M_PI / 2);
  SafetyFilter cw;
  EXPECT_EQ(cw.filter(view, &grid, robot, {0.0, -M_PI / 2}, 0.005).yaw_rate, -M_PI / 2);
  // Backing up leaves the wall (its heading points 25 deg towards it).
  SafetyFilter back;
  EXPECT_EQ(back.filter(view, &grid, robot, {-0.3, 0.0}, 0.005).forward, -0.3);

}

// Reversing at 5 deg towards a wall from 0.06 m (inside the clearance): each roll-out
// comes closer by less than the tolerance, but the approaches must not add up below
// escape_min (a corridor run's recovery reverses crept into the wall that way).
TEST(SafetyFilter, SlowApproachesDoNotAddUpBelowEscapeMin) {
  const LocalView view;
  ObstacleGrid grid(grid01(), bounds());
  wallX(grid, -0.45, -5, 5);  // cells x -0.5..-0.4
  SafetyFilter f;
  Unicycle u;
  u.pose = besideWallAtX(5 * M_PI / 180, 0.06);  // reversing heads towards -x
  ASSERT_NEAR(f.clearanceAt(view, &grid, u.pose, 2.0), 0.06, 0.003);  // cells are squares, not a line
  double closest = 1e9;
  for (int i = 0; i < 2000; ++i) {  // 10 s of "back off at 0.3 m/s"
    u.step(f.filter(view, &grid, u.pose, {-0.3, 0.0}, 0.005), 0.005);
    closest = std::min(closest, f.clearanceAt(view, &grid, u.pose, 2.0));
  }
  EXPECT_GE(closest, SafetyParams{}.escape_min - 1e-3);
  EXPECT_LT(closest, SafetyParams{}.escape_min + 0.01);  // it did back off up to the floor
}

// Beside a wall, 0.06 m from it and heading 6 deg away from it: every arc and either turn
// in place swings a corner into it; driving straight on goes, makes room, and the turn
// then goes (a corridor run stood here for 25 minutes).
TEST(SafetyFilter, BesideAWallWhereNoTurnGoesItDrivesStraightOnFirst) {
  const LocalView view;
  ObstacleGrid grid(grid01(), bounds());
  wallX(grid, -0.45, -10, 10);  // cells x -0.5..-0.4
  SafetyFilter f;
  Unicycle u;
  u.pose = besideWallAtX(6 * M_PI / 180, 0.06);
  const VelocityCommand want{0.67, -M_PI / 2};  // turn right, away from the wall
  const VelocityCommand first = f.filter(view, &grid, u.pose, want, 0.005);
  EXPECT_EQ(first.forward, want.forward);
  EXPECT_EQ(first.yaw_rate, 0.0);
  double closest = 1e9;
  bool turned = false;
  for (int i = 0; i < 1000 && !turned; ++i) {  // up to 5 s
    const VelocityCommand c = f.filter(view, &grid, u.pose, want, 0.005);
    turned = c.yaw_rate != 0.0;
    u.step(c, 0.005);
    closest = std::min(closest, f.clearanceAt(view, &grid, u.pose, 2.0));
  }
  EXPECT_TRUE(turned);
  EXPECT_GE(closest, 0.05);
}

TEST(SafetyFilter, CloserThanTheClearanceItCreepsOnAfterEscapeTime) {
  const LocalView view;
  ObstacleGrid grid(grid02(), bounds());
  wallX(grid, 0.51, -1, 1);  // cells x 0.4..0.6: 0.1 m ahead of the body's front
  SafetyFilter f;
  Unicycle u;
  const double dt = 0.005;
  int moved_at = -1;
  double closest = 1e9;
  for (int i = 0; i < 2000; ++i) {  // 10 s of "drive on at 0.5 m/s"
    const VelocityCommand c = f.filter(view, &grid, u.pose, {0.5, 0.0}, dt);
    if (moved_at < 0 && c.forward != 0.0) moved_at = i;
    u.step(c, dt);
    closest = std::min(closest, 0.4 - (u.pose.position.x() + 0.3));
  }
  // Refused at first (0.1 m is the clearance), then the slowest creep that keeps escape_min.
  EXPECT_NEAR(moved_at * dt, SafetyParams{}.escape_s, 0.02);
  EXPECT_GE(f.stats().escapes, 1);
  EXPECT_GE(closest, SafetyParams{}.escape_min - 0.005);
  EXPECT_LT(closest, 0.09);
}

// Overlapping a pole beside it by 5 mm (the view changed under it), at a slant to the
// grid: driving straight on either way keeps the same gap, so it goes; turning on the
// spot swings the side deeper into it: refused. (The roll-out read the same gap 1 ulp
// closer, the straight drive was refused, and a corridor run stood until it ended
// stuck.)
TEST(SafetyFilter, OverlappingAPoleBesideItItMayDriveAlongIt) {
  const LocalView view;
  ObstacleGrid grid(grid01(), bounds());
  pole(grid, 0.05, 0.05);  // the cell [0, 0.1] x [0, 0.1]
  int refused_exactly = 0;
  for (int k = 0; k < 40; ++k) {
    const double yaw = 0.3 + 0.15 * k;
    const Eigen::Vector2d left(-std::sin(yaw), std::cos(yaw));
    const Eigen::Vector2d c = Eigen::Vector2d(0.05, 0.05) - (0.3 + 0.05 - 0.005) * left;
    const Pose p = at(c.x(), c.y(), yaw);
    for (const double v : {0.5, -0.3}) {
      SafetyFilter f;
      ASSERT_NEAR(f.clearanceAt(view, &grid, p, 2.0), -0.005, 1e-9);
      const VelocityCommand out = f.filter(view, &grid, p, {v, 0.0}, 0.005);
      refused_exactly += out.forward != v;
      EXPECT_EQ(out.forward, v) << "yaw " << yaw << " v " << v;
      EXPECT_EQ(out.yaw_rate, 0.0);
    }
    SafetyFilter f;
    EXPECT_EQ(f.filter(view, &grid, p, {0.0, 1.0}, 0.005).yaw_rate, 0.0) << "yaw " << yaw;
  }
  EXPECT_EQ(refused_exactly, 0);
}

// Pressed 0.025 m against a wall behind it and asked to turn in place: either turn
// swings a rear corner into the wall, below escape_min, so it holds; after escape_s the
// creep forward goes (creep_speed), again after each escape_s held, until the turn goes.
// With creep_speed 0 it holds for good (a corridor run stood so from 730 s until it
// ended stuck).
TEST(SafetyFilter, WhereNoOfferedMotionKeepsEscapeMinItCreepsAway) {
  const LocalView view;
  ObstacleGrid grid(grid01(), bounds());
  wallX(grid, -0.45, -2, 2);  // cells x -0.5..-0.4
  for (const double creep : {0.1, 0.0}) {
    SafetyParams sp;
    sp.creep_speed = creep;
    SafetyFilter f(sp);
    Unicycle u;
    u.pose = at(-0.4 + 0.3 + 0.025, 0.0, 0.0);
    ASSERT_NEAR(f.clearanceAt(view, &grid, u.pose, 2.0), 0.025, 1e-9);
    const double dt = 0.005;
    int moved_at = -1, turned_at = -1;
    double closest = 1e9;
    for (int i = 0; i < 4000; ++i) {  // 20 s of "turn left on the spot"
      const VelocityCommand c = f.filter(view, &grid, u.pose, {0.0, 1.0}, dt);
      if (moved_at < 0 && (c.forward != 0.0 || c.yaw_rate != 0.0)) {
        moved_at = i;
        EXPECT_EQ(c.forward, creep);
        EXPECT_EQ(c.yaw_rate, 0.0);
      }
      if (turned_at < 0 && c.yaw_rate != 0.0) turned_at = i;
      u.step(c, dt);
      closest = std::min(closest, f.clearanceAt(view, &grid, u.pose, 2.0));
    }
    EXPECT_GE(closest, 0.025 - 1e-9) << creep;  // never closer than it was
    if (creep > 0.0) {
      EXPECT_NEAR(moved_at * dt, sp.escape_s, 0.02);
      EXPECT_GE(f.stats().creeps, 1);
      EXPECT_GT(turned_at, moved_at);  // the turn went once it had crept off the wall
    } else {
      EXPECT_EQ(moved_at, -1);
      EXPECT_EQ(f.stats().creeps, 0);
    }
  }
}

TEST(SafetyFilter, BoxedInItStaysStopped) {
  const LocalView view;
  ObstacleGrid grid(grid01(), bounds());
  // A 0.54 m body, cells 0.03 m from it on all four sides (and the corners): no
  // motion keeps escape_min, so nothing goes, not even after escape_s.
  for (double t = -0.35; t <= 0.36; t += 0.1) {
    pole(grid, 0.35, t);
    pole(grid, -0.35, t);
    pole(grid, t, 0.35);
    pole(grid, t, -0.35);
  }
  SafetyFilter f(SafetyParams{}, SafetyBody{0.54, 0.54, 2.5, 2.0});
  ASSERT_NEAR(f.clearanceAt(view, &grid, at(0, 0, 0), 2.0), 0.03, 1e-9);
  for (int i = 0; i < 1000; ++i) {
    const VelocityCommand c = f.filter(view, &grid, at(0, 0, 0), {0.5, 0.5}, 0.005);
    ASSERT_EQ(c.forward, 0.0) << i;
    ASSERT_EQ(c.yaw_rate, 0.0) << i;
  }
  EXPECT_EQ(f.stats().escapes, 0);
}

TEST(SafetyFilter, DisabledPassesEverything) {
  const LocalView view;
  ObstacleGrid grid(grid02(), bounds());
  wallX(grid, 0.5, -1, 1);
  SafetyParams p;
  p.enabled = false;
  SafetyFilter f(p);
  EXPECT_EQ(f.filter(view, &grid, at(0, 0, 0), {2.0, 0.0}, 0.005).forward, 2.0);
}

TEST(SafetyFilter, ClearanceIsTheGapToTheCellSquare) {
  const LocalView view;
  ObstacleGrid grid(grid02(), bounds());
  pole(grid, 1.05, 0.05);  // cell x 1.0..1.2, y 0..0.2; its centre 0.75 m ahead of the body's front
  SafetyFilter f;
  // Gap from the body front (x = 0.3) to the cell centre (1.1) less half a cell (0.1).
  EXPECT_NEAR(f.clearanceAt(view, &grid, at(0, 0.1, 0), 3.0), 0.7, 1e-9);
  // Rotated by 90 deg the body's side (0.3) faces the same way: same gap.
  EXPECT_NEAR(f.clearanceAt(view, &grid, at(0, 0.1, M_PI / 2), 3.0), 0.7, 1e-9);
}

// A view of a 0.3 m map: a floor slab, free air above, and a wall column occupying
// x 1.2..1.5, y -0.3..0.3 (view cells centred at x = 1.35).
LocalView wallColumnView() {
  MapParams mp;
  mp.resolution = 0.3;
  OccupancyMap m(mp);
  octomap::OcTree& t = m.tree();
  for (double x = -2.85; x < 3; x += 0.3)
    for (double y = -2.85; y < 3; y += 0.3)
      for (double z = -0.15; z < 2.7; z += 0.3) {
        const bool wall = x > 1.2 && x < 1.5 && y > -0.3 && y < 0.3;
        const bool occupied = z < 0 || wall;
        t.setNodeValue(t.coordToKey(x, y, z), occupied ? t.getClampingThresMaxLog() : t.getClampingThresMinLog(), true);
      }
  t.updateInnerOccupancy();
  LocalView view;
  Rect area;
  area.min = {-2.5, -2.5};
  area.max = {2.5, 2.5};
  view.build(m, area, 0.0);
  return view;
}

TEST(SafetyFilter, AViewObstacleColumnCountsWithTheChosenShareOfItsCell) {
  // The wall column's view cells are centred at x = 1.35; the body's front is at x = 0.3.
  const LocalView view = wallColumnView();
  ASSERT_TRUE(view.cell(1.35, 0.15)->obstacle);
  for (const double extent : {1.0, 0.5, 0.0}) {
    SafetyParams sp;
    sp.view_cell_extent = extent;
    SafetyFilter f(sp);
    // From the body's front to the cell's centre (1.05 m), less that share of its half cell.
    EXPECT_NEAR(f.clearanceAt(view, nullptr, at(0, 0, 0), 3.0), 1.05 - extent * 0.15, 1e-6) << extent;
  }
}

TEST(SafetyFilter, WithPointWallsTheGapIsToTheFace) {
  const LocalView view;
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  ObstacleGrid points(gp, bounds()), cells(grid01(), bounds());
  for (ObstacleGrid* g : {&points, &cells})  // a face at x = 0.43 (cells x 0.4..0.5), points 1 cm apart
    for (double y = -1; y <= 1; y += 0.01)
      for (double z = 0; z <= 1.0; z += 0.1) g->addPoint({0.43f, float(y), float(z)});
  SafetyFilter f;
  // The body's side (x = 0.3, heading +y) to the face: 0.13 m; "cell" reads the whole cell: 0.1.
  EXPECT_NEAR(f.clearanceAt(view, &points, at(0, 0, M_PI / 2), 3.0), 0.13, 0.002);
  EXPECT_NEAR(f.clearanceAt(view, &cells, at(0, 0, M_PI / 2), 3.0), 0.10, 1e-6);
  // Overlapping the face by 5 cm reads -0.05.
  EXPECT_NEAR(f.clearanceAt(view, &points, at(0.18, 0, M_PI / 2), 3.0), -0.05, 0.002);
  // Turned 30 deg, the nearest corner: x = 0.3 cos 30 + 0.3 sin 30 = 0.410, 0.02 m from it.
  EXPECT_NEAR(f.clearanceAt(view, &points, at(0, 0, M_PI / 2 - M_PI / 6), 3.0), 0.43 - 0.3 * (std::cos(M_PI / 6) + 0.5), 0.002);
}

TEST(SafetyFilter, WithPointWallsAViewColumnHoldingGridObstaclesIsLeftToThem) {
  // The wall column of the view at x 1.2..1.5 (centre 1.35); the grid's points of
  // its face at x = 1.23 in one case, none in the other.
  const LocalView view = wallColumnView();
  ASSERT_TRUE(view.cell(1.35, 0.15)->obstacle);
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  ObstacleGrid empty(gp, bounds()), face(gp, bounds());
  wallX(face, 1.23, -0.25, 0.25);
  SafetyFilter f;
  EXPECT_NEAR(f.clearanceAt(view, &empty, at(0, 0, 0), 3.0), 1.05, 1e-6);  // the column's centre
  EXPECT_NEAR(f.clearanceAt(view, &face, at(0, 0, 0), 3.0), 0.93, 0.002);  // the face
}


TEST(SafetyFilter, SideClearanceCountsAGapBesideTheBodyAsTheClearance) {
  const LocalView view;
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  SafetyParams sp;
  sp.side_clearance = 0.03;
  SafetyFilter side(sp), plain;
  for (const double face : {0.33, 0.315, 0.36}) {  // a wall face 3, 1.5 and 6 cm right of the body's side
    ObstacleGrid g(gp, bounds());
    for (double y = -1; y <= 1; y += 0.01)
      for (double z = 0; z <= 1.0; z += 0.1) g.addPoint({float(face), float(y), float(z)});
    const double gap = face - 0.3;
    EXPECT_NEAR(plain.clearanceAt(view, &g, at(0, 0, M_PI / 2), 3.0), gap, 0.002) << face;
    // 0 .. side_clearance reads 0 .. clearance; beyond it at least the clearance (beside the
    // body 0.07 m more, off its corners what it is).
    const double read = side.clearanceAt(view, &g, at(0, 0, M_PI / 2), 3.0);
    if (gap <= 0.03 + 1e-9) {
      EXPECT_NEAR(read, gap + 0.07 * gap / 0.03, 0.004) << face;
    } else {
      EXPECT_GE(read, 0.1) << face;
      EXPECT_LE(read, gap + 0.07 + 0.002) << face;
    }
    // Ahead of the body the gap is what it is.
    EXPECT_NEAR(side.clearanceAt(view, &g, at(0, 0, 0), 3.0), gap, 0.002) << face;
  }
}

// On a 20 deg cross slope the body's top (0.4 m up) leans 0.4 sin 20 = 0.137 m downhill
// of its footprint: with `lean` a wall 0.12 m beside the footprint's downhill side is
// 0.017 m inside the top's outline, one 0.12 m uphill keeps its gap (hillside, Ada
// seed 3 with the narrow-doors file: the top touched a trunk the footprint cleared).
TEST(SafetyFilter, LeanChecksTheTiltedBodysTopOnASlope) {
  const LocalView view;
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  SafetyParams sp;
  sp.lean = true;
  SafetyFilter lean(sp), upright;
  Pose robot = at(0, 0, M_PI / 2);  // heading +y
  robot.roll = -20.0 * M_PI / 180.0;  // the body's up axis leans towards -x
  ASSERT_NEAR(robot.rotation().col(2).x(), -std::sin(20.0 * M_PI / 180.0), 1e-12);
  const double lean_m = 0.4 * std::sin(20.0 * M_PI / 180.0);
  for (const double face : {-0.42, 0.42}) {
    ObstacleGrid g(gp, bounds());
    wallX(g, face, -2, 2);
    EXPECT_NEAR(upright.clearanceAt(view, &g, robot, 3.0), 0.12, 0.002) << face;
    const double expect = face < 0 ? 0.12 - lean_m : 0.12;
    EXPECT_NEAR(lean.clearanceAt(view, &g, robot, 3.0), expect, 0.002) << face;
  }
  // Level, the lean is nothing.
  ObstacleGrid g(gp, bounds());
  wallX(g, -0.42, -2, 2);
  EXPECT_EQ(lean.clearanceAt(view, &g, at(0, 0, M_PI / 2), 3.0), upright.clearanceAt(view, &g, at(0, 0, M_PI / 2), 3.0));
}

// Driving past a trunk downhill of the path on that slope: the upright check lets the
// full-speed command through, with `lean` the layer slows or stops before the top hits it.
TEST(SafetyFilter, LeanRefusesDrivingPastATrunkTheTopWouldTouch) {
  const LocalView view;
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  ObstacleGrid g(gp, bounds());
  pole(g, -0.43, 0.45);  // 0.13 m out from the footprint's downhill side, 0.15 m ahead of its front
  SafetyParams sp;
  sp.lean = true;
  SafetyFilter lean(sp), upright;
  Pose robot = at(0, 0, M_PI / 2);
  robot.roll = -20.0 * M_PI / 180.0;
  const VelocityCommand c{1.0, 0.0};
  const VelocityCommand up = upright.filter(view, &g, robot, c, 0.005);
  EXPECT_EQ(up.forward, 1.0);
  EXPECT_LT(lean.filter(view, &g, robot, c, 0.005).forward, 1.0);
  EXPECT_GT(lean.stats().vetoed, 0);
}

// gentle_turns: 0.034 m beside a wall, heading 0.03 rad into it, at rest, asked to turn
// away at 0.88 rad/s and 2 m/s (decks, DSVP seed 1 with buildings.yaml): held at the full
// rate over hold_s the turn is a pivot whose tail swings into the wall, straight on comes
// closer, so the layer stops; with the option a quarter of the turn goes, which aligns
// the robot with the wall, and driven on it goes along the wall without touching it.
TEST(SafetyFilter, GentleTurnsLetARobotBesideAWallTurnAwayFromIt) {
  const LocalView view;
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  ObstacleGrid g(gp, bounds());
  wallX(g, -0.4, -3, 6);
  const double yaw = M_PI / 2 + 0.03;  // heading +y, 0.03 rad towards the wall at x = -0.4
  const double cx = -0.4 + 0.034 + 0.3 * (std::abs(std::cos(yaw)) + std::abs(std::sin(yaw)));
  SafetyParams sp;
  sp.side_clearance = 0.03;
  SafetyFilter plain(sp);
  sp.gentle_turns = true;
  SafetyFilter gentle(sp);
  const VelocityCommand want{2.0, -0.88};  // right, away from the wall
  const VelocityCommand stop = plain.filter(view, &g, at(cx, 0, yaw), want, 0.005);
  EXPECT_EQ(stop.forward, 0.0);
  EXPECT_EQ(stop.yaw_rate, 0.0);
  const VelocityCommand out = gentle.filter(view, &g, at(cx, 0, yaw), want, 0.005);
  EXPECT_EQ(out.forward, 2.0);
  EXPECT_EQ(out.yaw_rate, -0.25 * 0.88);
  // Driven with the option for 2 s: away from the wall, never touching it.
  SafetyFilter f(sp);
  Unicycle u;
  u.pose = at(cx, 0, yaw);
  double closest = 1e9;
  for (int i = 0; i < 400; ++i) {
    u.step(f.filter(view, &g, u.pose, want, 0.005), 0.005);
    closest = std::min(closest, f.clearanceAt(view, &g, u.pose, 2.0));
  }
  EXPECT_GT(closest, 0.0);
  EXPECT_GT(u.pose.position.y(), 2.0);
  EXPECT_NEAR(u.pose.yaw, M_PI / 2, 0.01);
}

TEST(SafetyFilter, WithPointWallsAPostOffACornerReadsItsDistance) {
  // A thin post 0.2 m out on the diagonal from the body's front-left corner: 0.2 m off,
  // where the separating axes alone read 0.141 (0.2 / sqrt 2 along each).
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  ObstacleGrid g(gp, bounds());
  const double d = 0.2 / std::sqrt(2.0);
  for (double z = 0; z <= 1.0; z += 0.1) g.addPoint({float(0.3 + d), float(0.3 + d), float(z)});
  const LocalView view;
  SafetyFilter f;
  EXPECT_NEAR(f.clearanceAt(view, &g, at(0, 0, 0), 3.0), 0.2, 0.003);
}

TEST(SafetyFilter, SideClearanceDrivesThroughAnEightyCentimetreDoorOffItsMiddle) {
  // Jambs' faces at x = -0.4 and 0.4 (walls along x, y 1.0..1.2); the body 3 cm right of
  // the door's middle (7 cm to the right jamb), heading +y, asks for 1 m/s.
  ObstacleGridParams gp = grid01();
  gp.walls = "points";
  ObstacleGrid g(gp, bounds());
  for (double y = 1.0; y <= 1.2; y += 0.01)
    for (double z = 0; z <= 1.0; z += 0.1)
      for (int k = 0; k <= 100; ++k) {
        g.addPoint({float(-0.4 - 0.01 * k), float(y), float(z)});
        g.addPoint({float(0.4 + 0.01 * k), float(y), float(z)});
      }
  const LocalView view;
  SafetyParams sp;
  sp.side_clearance = 0.03;
  SafetyFilter side(sp), plain;
  const Pose p = at(0.03, 0.6, M_PI / 2);  // the front 0.1 m before the door
  EXPECT_LT(plain.filter(view, &g, p, {1.0, 0.0}, 0.005).forward, 1.0);  // 0.07 m < 0.1 m: slowed or stopped
  EXPECT_EQ(side.filter(view, &g, p, {1.0, 0.0}, 0.005).forward, 1.0);
  // Head-on at the wall beside the door the clearance is still 0.1 m.
  SafetyFilter side2(sp);
  EXPECT_LT(side2.filter(view, &g, at(0.7, 0.6, M_PI / 2), {1.0, 0.0}, 0.005).forward, 1.0);
}

// stop_turning: at 2 m/s a pole appears 0.6 m ahead of the body's front, 0.1 m left of its
// middle; no offered motion keeps the clearance, so the layer stops. By default it brakes
// straight; with the option it brakes turning right, the turn whose rollout keeps the
// largest gap.
TEST(SafetyFilter, StopTurningBrakesWithTheTurnThatKeepsTheLargestGap) {
  for (const bool on : {false, true}) {
    const LocalView view;
    ObstacleGrid grid(grid01(), bounds());
    pole(grid, 5.0, 5.0);  // far away: the layer has something to check
    SafetyParams sp;
    sp.stop_turning = on;
    SafetyFilter f(sp);
    for (int i = 0; i < 400; ++i) f.filter(view, &grid, at(0, 0, 0), {2.0, 0.0}, 0.005);  // up to speed
    pole(grid, 0.9, 0.1);
    const VelocityCommand out = f.filter(view, &grid, at(0, 0, 0), {2.0, 1.57}, 0.005);
    EXPECT_EQ(out.forward, 0.0) << on;
    EXPECT_EQ(out.yaw_rate, on ? -1.57 : 0.0) << on;
  }
}

}  // namespace
}  // namespace explore
