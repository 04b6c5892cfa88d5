// LocalView on hand-built maps (voxels set directly): which floor, doorways, walls, ramps.
#include "detector/local_view.hpp"

#include "synthetic_scan.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <Eigen/Dense>
#include <functional>
#include <random>

namespace explore {
namespace {

MapParams params(double res) {
  MapParams p;
  p.resolution = res;
  return p;
}

// Sets every voxel whose centre lies in [lo, hi) to occupied or free (clamped log-odds).
void fill(OccupancyMap& m, Eigen::Vector3d lo, Eigen::Vector3d hi, bool occupied) {
  octomap::OcTree& t = m.tree();
  const double r = t.getResolution();
  const float v = occupied ? t.getClampingThresMaxLog() : t.getClampingThresMinLog();
  for (double x = (std::floor(lo.x() / r) + 0.5) * r; x < hi.x(); x += r)
    for (double y = (std::floor(lo.y() / r) + 0.5) * r; y < hi.y(); y += r)
      for (double z = (std::floor(lo.z() / r) + 0.5) * r; z < hi.z(); z += r)
        if (x >= lo.x() && y >= lo.y() && z >= lo.z()) t.setNodeValue(t.coordToKey(x, y, z), v, true);
  t.updateInnerOccupancy();
}

// Column-wise height field: occupied from zmin up to h(x,y), free above up to h + 3 m.
void heightField(OccupancyMap& m, double x0, double x1, double y0, double y1,
                 const std::function<double(double, double)>& h) {
  octomap::OcTree& t = m.tree();
  const double r = t.getResolution();
  for (double x = (std::floor(x0 / r) + 0.5) * r; x < x1; x += r)
    for (double y = (std::floor(y0 / r) + 0.5) * r; y < y1; y += r) {
      const double hz = h(x, y);
      for (double z = (std::floor((hz - 1.0) / r) + 0.5) * r; z < hz + 3.0; z += r)
        t.setNodeValue(t.coordToKey(x, y, z), z < hz ? t.getClampingThresMaxLog() : t.getClampingThresMinLog(), true);
    }
  t.updateInnerOccupancy();
}

Rect rect(double x0, double y0, double x1, double y1) {
  Rect r;
  r.min = {x0, y0};
  r.max = {x1, y1};
  return r;
}

// Three storeys: floor tops at -2.4, 0 and 2.4 (0.3 m slabs), free space between.
void threeStoreys(OccupancyMap& m) {
  for (double top : {-2.4, 0.0, 2.4}) {
    fill(m, {-6, -6, top - 0.3}, {6, 6, top}, true);
    fill(m, {-6, -6, top}, {6, 6, top + 2.1}, false);
  }
}

TEST(LocalView, FindsTheFloorUnderTheRobotNotTheCeilingOrTheFloorAbove) {
  OccupancyMap m(params(0.3));
  threeStoreys(m);
  TerrainParams tp;
  tp.search_up = tp.search_down = 3.0;  // wide enough to see all three floors
  LocalView v(tp);
  for (double ref : {0.0, 0.4, -0.5}) {
    v.build(m, rect(-4, -4, 4, 4), ref);
    ASSERT_TRUE(v.surfaceHeight(1.0, 1.0).has_value()) << ref;
    EXPECT_NEAR(*v.surfaceHeight(1.0, 1.0), 0.0, 1e-6) << ref;
    const SurfaceCell* c = v.cell(-2.0, 3.0);
    ASSERT_NE(c, nullptr);
    EXPECT_TRUE(c->traversable);
    EXPECT_NEAR(c->clearance, 2.1, 1e-6);  // up to the slab of the floor above
    EXPECT_NEAR(c->slope_deg, 0.0, 1e-6);
  }
  v.build(m, rect(-4, -4, 4, 4), 2.5);  // upstairs
  EXPECT_NEAR(*v.surfaceHeight(1.0, 1.0), 2.4, 1e-6);
  v.build(m, rect(-4, -4, 4, 4), -2.2);  // downstairs
  EXPECT_NEAR(*v.surfaceHeight(1.0, 1.0), -2.4, 1e-6);
  const auto node = v.nodeAt(1.0, 1.0);
  ASSERT_TRUE(node.has_value());
  EXPECT_NEAR(node->z(), -2.4 + 0.75, 1e-6);
  // Default search range: only the robot's own floor is a candidate.
  LocalView d;
  d.build(m, rect(-4, -4, 4, 4), 0.0);
  EXPECT_NEAR(*d.surfaceHeight(-3.0, 2.0), 0.0, 1e-6);
  EXPECT_FALSE(d.surfaceHeight(10.0, 0.0).has_value());  // outside the area
}

TEST(LocalView, TheSlopeConeFindsHigherGroundFartherAwayButNoWallTop) {
  // Flat ground at 0 under the robot (x < 3); a plateau whose top is 2.7 m up from x = 8
  // (its face unseen: no ground between x = 3 and 8), and a wall 3 m high at y = 3..3.6
  // across it, open above. Flat band (1.5 m): the plateau is unknown. With the cone
  // (search_up_far 4): at 8 m it may rise 8 tan 25 = 3.7 m, so the plateau is ground at
  // 2.7; the wall's top is within reach too but the wall stays an obstacle; and a second
  // plateau 2.7 m up only 2.5-4 m away (4 tan 25 = 1.9 m) is not taken.
  OccupancyMap m(params(0.3));
  fill(m, {-4, -2, -0.3}, {3, 8, 0}, true);
  fill(m, {-4, -2, 0}, {3, 8, 3}, false);
  fill(m, {8, -4, 2.4}, {12, 8, 2.7}, true);
  fill(m, {8, -4, 2.7}, {12, 8, 5}, false);
  fill(m, {8, 3, 0}, {12, 3.6, 3.0}, true);  // the wall (its top at 3.0, free above)
  fill(m, {8, 3, 3.0}, {12, 3.6, 5}, false);
  fill(m, {-1, -4, 2.4}, {1, -2.5, 2.7}, true);  // the near plateau, 2.5-4 m from the robot
  fill(m, {-1, -4, 2.7}, {1, -2.5, 5}, false);
  const Eigen::Vector2d robot(0, 0);
  TerrainParams flat;
  LocalView f(flat);
  f.build(m, rect(-4, -4, 12, 8), 0.0, robot);
  EXPECT_FALSE(f.surfaceHeight(10.0, 0.0).has_value());
  TerrainParams tp;
  tp.search_up_far = 4.0;
  LocalView v(tp);
  v.build(m, rect(-4, -4, 12, 8), 0.0, robot);
  ASSERT_TRUE(v.surfaceHeight(10.0, 0.0).has_value());
  EXPECT_NEAR(*v.surfaceHeight(10.0, 0.0), 2.7, 1e-6);
  EXPECT_TRUE(v.cell(10.0, 0.0)->traversable);
  EXPECT_NEAR(*v.surfaceHeight(1.0, 0.0), 0.0, 1e-6);  // the robot's ground as before
  const SurfaceCell* wall = v.cell(10.0, 3.3);
  ASSERT_NE(wall, nullptr);
  EXPECT_TRUE(wall->obstacle);
  EXPECT_FALSE(wall->known);
  EXPECT_FALSE(v.surfaceHeight(0.0, -3.5).has_value());  // the near plateau: out of the cone
  // Without the robot's position there is no cone: the flat band.
  v.build(m, rect(-4, -4, 12, 8), 0.0);
  EXPECT_FALSE(v.surfaceHeight(10.0, 0.0).has_value());
}

TEST(LocalView, LowOverhangIsNotTraversable) {
  OccupancyMap m(params(0.25));
  fill(m, {-5, -5, -0.25}, {5, 5, 0}, true);
  fill(m, {-5, -5, 0}, {5, 5, 2.5}, false);
  fill(m, {1, 1, 0.5}, {2, 2, 0.75}, true);  // a 1 x 1 m table top at 0.5..0.75 m
  LocalView v;
  v.build(m, rect(-4, -4, 4, 4), 0.0);
  // Under the table the floor lacks clearance; the table top is a surface, but 0.75 m up.
  const SurfaceCell* under = v.cell(1.5, 1.5);
  ASSERT_NE(under, nullptr);
  EXPECT_FALSE(under->traversable);
  for (double x = 0.7; x < 2.4; x += 0.1) EXPECT_FALSE(v.nodeValid({x, 1.5, 0})) << x;
  EXPECT_TRUE(v.nodeValid({-2.0, -2.0, 0}));
  EXPECT_FALSE(v.edgeTraversable({-2, 1.5, 0}, {3.5, 1.5, 0}));
  EXPECT_TRUE(v.edgeTraversable({-2, -1.5, 0}, {3.5, -1.5, 0}));
}

class DoorwayTest : public ::testing::TestWithParam<double> {};

TEST_P(DoorwayTest, EdgeThroughADoorwayIsValidThroughAWallNot) {
  const double res = GetParam();
  OccupancyMap m(params(res));
  fill(m, {-2, -5, -0.5}, {8, 5, 0}, true);    // floor
  fill(m, {-2, -5, 0}, {8, 5, 2.4}, false);    // room air
  fill(m, {3, -5, 0}, {3.3, -0.5, 2.4}, true);  // wall, with a doorway y in [-0.5, 0.5]
  fill(m, {3, 0.5, 0}, {3.3, 5, 2.4}, true);
  LocalView v;
  v.build(m, rect(-1, -4, 7, 4), 0.0);
  EXPECT_TRUE(v.nodeValid({1, 0, 0}));
  EXPECT_TRUE(v.nodeValid({3.15, 0, 0}));   // in the doorway
  EXPECT_FALSE(v.nodeValid({3.15, 2, 0}));  // in the wall
  EXPECT_TRUE(v.edgeTraversable({1, 0, 0.75}, {5, 0, 0.75}));
  EXPECT_TRUE(v.edgeTraversable({1, 0.5, 0.75}, {5, -0.5, 0.75}));  // diagonal through the door
  EXPECT_FALSE(v.edgeTraversable({1, 2, 0.75}, {5, 2, 0.75}));
  EXPECT_FALSE(v.edgeTraversable({1, 0.4, 0.75}, {5, 0.4, 0.75}));  // footprint scrapes the jamb
  EXPECT_TRUE(v.edgeTraversable({1, 2, 0.75}, {1, -2, 0.75}));     // along the wall, clear of it
}

INSTANTIATE_TEST_SUITE_P(Resolutions, DoorwayTest, ::testing::Values(0.1, 0.25));

// A wall across x in [3, 3.2] with a gap in y. The jamb voxels are centred on the
// jamb faces (where a surface lies on average within its voxel): a gap of g between
// faces at y0 and y0 + g, on a 0.1 m grid.
void wallWithGap(OccupancyMap& m, double y0, double g) {
  fill(m, {-2, -5, -0.5}, {8, 5, 0}, true);  // floor
  fill(m, {-2, -5, 0}, {8, 5, 2.4}, false);  // air
  fill(m, {3, -5, 0}, {3.2, y0 + 0.05, 2.4}, true);
  fill(m, {3, y0 + g - 0.05, 0}, {3.2, 5, 2.4}, true);
}

TEST(LocalView, TheBodyPassesAnEightyCentimetreGapNotASeventyCentimetreOne) {
  // The 0.6 m body plus 0.075 m a side is 0.75 m wide.
  for (const double g : {0.8, 0.7}) {
    OccupancyMap m(params(0.1));
    wallWithGap(m, -0.35, g);
    TerrainParams tp;
    tp.footprint_radius = 0.5;  // the 0.6 m body's turning circle (0.42 m) plus margin
    LocalView v(tp);
    v.build(m, rect(-1, -4, 7, 4), 0.0);
    const double yc = -0.35 + g / 2;  // the gap's centre line
    EXPECT_EQ(v.edgeTraversable({1.5, yc, 0.75}, {4.7, yc, 0.75}), g > 0.75) << g;
    // 3 cm off the centre line: still within 0.8 m (0.025 m to spare), not within 0.7.
    EXPECT_EQ(v.edgeTraversable({1.5, yc + 0.02, 0.75}, {4.7, yc + 0.02, 0.75}), g > 0.75) << g;
    // Nobody turns in place in the gap (the turning circle does not fit in either).
    EXPECT_FALSE(v.nodeValid({3.1, yc, 0})) << g;
    EXPECT_FALSE(v.edgeTraversable({3.1, yc, 0.75}, {3.1, yc, 0.75})) << g;
    // Heading through the gap at 45 deg the body is 0.75 * sqrt(2) m wide across it: no.
    EXPECT_FALSE(v.edgeTraversable({2.1, yc - 1.0, 0.75}, {4.1, yc + 1.0, 0.75})) << g;
  }
}

TEST(LocalView, ATallColumnIsAnObstacleNotAStepWhenAsked) {
  // Floor at z 0 (0.1 m voxels) with a column of top h at x [2, 2.2), y [0.5, 0.7): its
  // top reads as a surface. The body (0.75 m wide with margins) along y = 0.1 covers the
  // cell row beside the column (centres y 0.45), along y = 0.2 the column itself.
  for (const double h : {1.4, 0.7}) {  // taller than vehicle_height (1 m), a table's height
    for (const bool tall_is_step : {true, false}) {
      OccupancyMap m(params(0.1));
      fill(m, {-1, -2, -0.5}, {6, 3, 0}, true);
      fill(m, {-1, -2, 0}, {6, 3, 2.4}, false);
      fill(m, {2, 0.5, 0}, {2.2, 0.7, h}, true);
      TerrainParams tp;
      tp.tall_neighbour_is_step = tall_is_step;
      LocalView v(tp);
      v.build(m, rect(-0.5, -1.5, 5.5, 2.5), 0.0);
      const SurfaceCell* beside = v.cell(2.05, 0.45);
      const SurfaceCell* top = v.cell(2.05, 0.55);
      ASSERT_TRUE(beside && top);
      ASSERT_TRUE(top->known);
      EXPECT_NEAR(top->z, h, 1e-6);
      EXPECT_FALSE(top->traversable) << h;  // its own neighbours are floor far below
      const bool passes = !tall_is_step && h > tp.vehicle_height;
      EXPECT_EQ(beside->traversable, passes) << h << " " << tall_is_step;
      EXPECT_EQ(v.edgeTraversable({0.5, 0.1, 0.75}, {4.0, 0.1, 0.75}), passes) << h << " " << tall_is_step;
      EXPECT_FALSE(v.edgeTraversable({0.5, 0.2, 0.75}, {4.0, 0.2, 0.75})) << h << " " << tall_is_step;
    }
  }
}

TEST(LocalView, CorridorCornerWithTheBodyTurning) {
  // An L-shaped corridor of width w at 0.1 m voxels: east along y in [0, w], then
  // north along x in [4, 4 + w]; walls elsewhere up to 2.4 m.
  for (const double w : {1.1, 0.8}) {
    OccupancyMap m(params(0.1));
    fill(m, {-1, -2, -0.5}, {7, 7, 0}, true);
    fill(m, {-1, -2, 0}, {7, 7, 2.4}, true);  // solid
    fill(m, {-1, 0, 0}, {4 + w, w, 2.4}, false);
    fill(m, {4, 0, 0}, {4 + w, 7, 2.4}, false);
    TerrainParams tp;
    tp.footprint_radius = 0.5;
    LocalView v(tp);
    v.build(m, rect(-0.5, -1.5, 6.5, 6.5), 0.0);
    const double c = w / 2;  // centre lines y = c and x = 4 + c
    // Both legs are driven with the body along them.
    EXPECT_TRUE(v.edgeTraversable({0.5, c, 0.75}, {4 + c, c, 0.75})) << w;
    EXPECT_TRUE(v.edgeTraversable({4 + c, c, 0.75}, {4 + c, 5.5, 0.75})) << w;
    // Cutting the corner diagonally the body hits the inner corner.
    EXPECT_FALSE(v.edgeTraversable({2.5, c, 0.75}, {4 + c, 2.5, 0.75})) << w;
    // Turning in place at the corner: the 0.5 m turning circle fits 1.1 m, not 0.8 m.
    EXPECT_EQ(v.edgeTraversable({4 + c, c, 0.75}, {4 + c, c, 0.75}), w > 1.0) << w;
  }
}

TEST(LocalView, FineObstaclesBlockEdgesTheVoxelsMiss) {
  // Open floor at 0.3 m voxels; a post 1 m east of the path's middle is only in the
  // fine layer: the swept body (half width 0.375 m) misses it at 0.4 m, hits it at 0.3 m.
  OccupancyMap m(params(0.3));
  fill(m, {-5, -5, -0.6}, {5, 5, 0}, true);
  fill(m, {-5, -5, 0}, {5, 5, 2.4}, false);
  LocalView v;
  v.build(m, rect(-4, -4, 4, 4), 0.0);
  const Eigen::Vector2d post(0.0, 0.0);
  v.setFineObstacles([&](const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw) {
    const Eigen::Vector2d d = post - c;
    return std::abs(d.dot(u)) < hl && std::abs(d.x() * -u.y() + d.y() * u.x()) < hw;
  });
  EXPECT_TRUE(v.edgeTraversable({-2, 0.4, 0.75}, {2, 0.4, 0.75}));
  EXPECT_FALSE(v.edgeTraversable({-2, 0.3, 0.75}, {2, 0.3, 0.75}));
  EXPECT_FALSE(v.edgeTraversable({0, -2, 0.75}, {0, -0.2, 0.75}));  // the body's front reaches it
  EXPECT_TRUE(v.edgeTraversable({0, -2, 0.75}, {0, -0.5, 0.75}));
}

TEST(LocalView, WithFineWallsADoorIsAsWideAsItsJambsNotItsVoxels) {
  // A wall across x in [2.7, 3.0) at 0.3 m voxels with a door whose jambs' faces are at
  // y = -0.02 and -0.02 + width: the voxels holding them ([-0.3, 0) and [0.6, 0.9)) are
  // occupied, so the view's column at y 0.75 lies inside the 0.75 m body centred in an
  // 0.8 m door. The fine layer has the faces themselves.
  for (const double width : {0.8, 0.7}) {
    const double a = -0.02, b = a + width;
    OccupancyMap m(params(0.3));
    fill(m, {-5, -5, -0.6}, {8, 5, 0}, true);
    fill(m, {-5, -5, 0}, {8, 5, 2.4}, false);
    fill(m, {2.7, -5, 0}, {3.0, 0.0, 2.4}, true);
    fill(m, {2.7, 0.6, 0}, {3.0, 5, 2.4}, true);
    LocalView v;
    v.build(m, rect(-4, -4, 7, 4), 0.0);
    ASSERT_TRUE(v.cell(2.85, 0.75)->obstacle);
    const Eigen::Vector3d from(1.0, a + 0.5 * width, 0.75), to(4.7, a + 0.5 * width, 0.75);
    const auto jamb = [&](double x0, double x1, double y0, double y1) {  // strictly overlapping
      return x1 > 2.7 && x0 < 3.0 && (y0 < a || y1 > b);
    };
    v.setFineObstacles([&](const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw) {
      const double ex = std::abs(u.x()) * hl + std::abs(u.y()) * hw, ey = std::abs(u.y()) * hl + std::abs(u.x()) * hw;
      return jamb(c.x() - ex, c.x() + ex, c.y() - ey, c.y() + ey);
    });
    EXPECT_FALSE(v.edgeTraversable(from, to)) << width;  // the column's centre is in the body
    v.setFineWalls([&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
      return jamb(lo.x(), hi.x(), lo.y(), hi.y());
    });
    EXPECT_EQ(v.edgeTraversable(from, to), width > 0.75) << width;
    // Through the wall beside the door the fine layer still refuses it.
    EXPECT_FALSE(v.edgeTraversable({1.0, 2.0, 0.75}, {4.7, 2.0, 0.75})) << width;
  }
}

TEST(LocalView, WithFineStepsAChairIsAsWideAsItsPointsNotItsCellsAndTheirRing) {
  // Floor at z 0 (0.3 m voxels) and a chair, 0.5 x 0.5 x 0.45 m at x 1.85-2.35, y 0.05-0.55:
  // its voxels (x 1.8-2.4, y 0-0.6, z 0-0.6) read a surface 0.6 m up, a step that refuses
  // the floor cells around it as well. The fine layer has the chair's box itself.
  OccupancyMap m(params(0.3));
  fill(m, {-5, -5, -0.6}, {8, 5, 0}, true);
  fill(m, {-5, -5, 0}, {8, 5, 2.4}, false);
  fill(m, {1.8, 0.0, 0}, {2.4, 0.6, 0.6}, true);
  const auto chair = [](double x0, double x1, double y0, double y1) {
    return x1 > 1.85 && x0 < 2.35 && y1 > 0.05 && y0 < 0.55;
  };
  const FineObstacles fine = [&](const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw) {
    const double ex = std::abs(u.x()) * hl + std::abs(u.y()) * hw, ey = std::abs(u.y()) * hl + std::abs(u.x()) * hw;
    return chair(c.x() - ex, c.x() + ex, c.y() - ey, c.y() + ey);
  };
  const FineCover cover = [&](const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
    return chair(lo.x(), hi.x(), lo.y(), hi.y());
  };
  // Past the chair with the body (0.375 m half width with the margin) 7.5 cm off its face.
  const Eigen::Vector3d from(0.0, 1.0, 0.75), to(4.0, 1.0, 0.75);
  for (const bool on : {false, true}) {
    TerrainParams tp;
    tp.fine_steps = on;
    LocalView v(tp);
    v.build(m, rect(-4, -4, 7, 4), 0.0);
    ASSERT_FALSE(v.cell(2.05, 0.75)->traversable);  // the floor beside the chair: a step
    ASSERT_FALSE(v.cell(2.05, 0.75)->obstacle);
    v.setFineObstacles(fine);
    v.setFineWalls(cover);
    EXPECT_EQ(v.edgeTraversable(from, to), on) << on;
    // Over the chair the fine layer still refuses it.
    EXPECT_FALSE(v.edgeTraversable({0.0, 0.3, 0.75}, {4.0, 0.3, 0.75})) << on;
    // Without a fine layer the option changes nothing.
    LocalView bare(tp);
    bare.build(m, rect(-4, -4, 7, 4), 0.0);
    EXPECT_FALSE(bare.edgeTraversable(from, to)) << on;
  }
}

class RampTest : public ::testing::TestWithParam<double> {};

TEST_P(RampTest, FifteenDegreeRampSlopeWithinTwoDegrees) {
  const double res = GetParam();
  OccupancyMap m(params(res));
  const double k = std::tan(15.0 * M_PI / 180.0);
  // Ramp rising along a direction 30 deg off x, so the staircase is not axis-aligned.
  const double cx = std::cos(M_PI / 6), cy = std::sin(M_PI / 6);
  heightField(m, -8, 8, -8, 8, [&](double x, double y) { return k * (cx * x + cy * y); });
  LocalView v;
  v.build(m, rect(-6, -6, 6, 6), 0.0);
  double worst = 0;
  int n = 0;
  for (double x = -1.5; x <= 1.5; x += 0.5)
    for (double y = -1.5; y <= 1.5; y += 0.5) {
      const SurfaceCell* c = v.cell(x, y);
      ASSERT_NE(c, nullptr);
      ASSERT_TRUE(c->known);
      worst = std::max(worst, std::abs(c->slope_deg - 15.0));
      EXPECT_TRUE(c->traversable) << x << "," << y << " slope " << c->slope_deg;
      ++n;
    }
  EXPECT_LT(worst, 2.0);
  // Straight up the ramp and across it.
  EXPECT_TRUE(v.edgeTraversable({-1.5 * cx, -1.5 * cy, 0}, {1.5 * cx, 1.5 * cy, 0}));
  EXPECT_TRUE(v.edgeTraversable({-1.5 * cy, 1.5 * cx, 0}, {1.5 * cy, -1.5 * cx, 0}));
}

INSTANTIATE_TEST_SUITE_P(Resolutions, RampTest, ::testing::Values(0.3, 0.35, 0.2));

TEST(LocalView, SteepRampIsNotTraversable) {
  OccupancyMap m(params(0.3));
  const double k = std::tan(30.0 * M_PI / 180.0);
  heightField(m, -8, 8, -8, 8, [&](double x, double) { return k * x; });
  LocalView v;
  v.build(m, rect(-4, -4, 4, 4), 0.0);
  const SurfaceCell* c = v.cell(0.2, 0.2);
  ASSERT_TRUE(c && c->known);
  EXPECT_GT(c->slope_deg, 25.0);
  EXPECT_FALSE(c->traversable);
  EXPECT_FALSE(v.edgeTraversable({-1, 0, 0}, {1, 0, 0}));
}

TEST(LocalView, UnknownGroundInTheFootprintNeedsSomeKnownSupport) {
  OccupancyMap m(params(0.3));
  // Floor and air everywhere but a 0.9 x 0.9 m patch around the origin, never seen.
  for (bool occ : {true, false}) {
    const double z0 = occ ? -0.3 : 0.0, z1 = occ ? 0.0 : 2.4;
    fill(m, {-5, -5, z0}, {-0.3, 5, z1}, occ);
    fill(m, {0.6, -5, z0}, {5, 5, z1}, occ);
    fill(m, {-0.3, -5, z0}, {0.6, -0.3, z1}, occ);
    fill(m, {-0.3, 0.6, z0}, {0.6, 5, z1}, occ);
  }
  LocalView v;
  v.build(m, rect(-4, -4, 4, 4), 0.0);
  EXPECT_FALSE(v.cell(0.1, 0.1)->known);
  EXPECT_FALSE(v.nodeValid({0.1, 0.1, 0}));  // footprint entirely unknown
  EXPECT_TRUE(v.nodeValid({0.5, 0.1, 0}));   // partly known, nothing known bad
  ASSERT_TRUE(v.nodeAt(0.5, 0.1).has_value());
  EXPECT_NEAR(v.nodeAt(0.5, 0.1)->z(), 0.75, 1e-6);
}

// A stray block of hits 0.6-0.9 m over the floor (as a door jamb's edge gives): its top is a
// "surface" with clearance, a step up from the floor cells beside it (lower than
// vehicle_height: a step under either tall-neighbour rule), which are then not
// traversable. A robot standing on one of them still stands there: with `standing`, the
// cells under it at its level are traversable and edges leave its node.
TEST(LocalView, TheRobotStandsOnTheCellsUnderIt) {
  OccupancyMap m(params(0.3));
  fill(m, {-5, -5, -0.3}, {5, 5, 0}, true);
  fill(m, {-5, -5, 0}, {5, 5, 2.4}, false);
  fill(m, {0.6, 0, 0.6}, {0.9, 0.3, 0.9}, true);
  const Eigen::Vector3d robot(0.15, 0.15, 0), away(-2.0, 0.15, 0);
  LocalView plain;
  plain.build(m, rect(-4, -4, 4, 4), 0.0);
  ASSERT_NEAR(*plain.surfaceHeight(0.75, 0.15), 0.9, 1e-6);  // the stray "surface"
  EXPECT_FALSE(plain.cell(0.45, 0.15)->traversable);          // beside it: a step
  EXPECT_FALSE(plain.nodeValid(robot));
  EXPECT_FALSE(plain.edgeTraversable(robot, away));
  LocalView v;
  v.build(m, rect(-4, -4, 4, 4), 0.0, Eigen::Vector2d(robot.head<2>()));
  EXPECT_TRUE(v.cell(0.45, 0.15)->traversable);
  EXPECT_FALSE(v.cell(0.75, 0.15)->traversable);  // not its level: stays a step
  EXPECT_TRUE(v.nodeValid(robot));
  EXPECT_TRUE(v.edgeTraversable(robot, away));
  // Away from the robot nothing changes.
  EXPECT_EQ(v.cell(1.05, 0.15)->traversable, plain.cell(1.05, 0.15)->traversable);
}

// Brute-force oracle: per cell, voxel states by OccupancyMap::state() (one search each),
// the same surface rule, and a plane fit solved with Eigen.
TEST(LocalView, MatchesABruteForceOracleOnRandomMaps) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 4; ++trial) {
    const double res = trial % 2 ? 0.35 : 0.3;
    OccupancyMap m(params(res));
    std::uniform_real_distribution<double> u(-6, 6), uh(-1.0, 1.5), us(0.3, 3.0);
    heightField(m, -8, 8, -8, 8, [&](double x, double y) { return 0.1 * x + 0.05 * y; });
    for (int i = 0; i < 25; ++i) {  // random boxes (steps, tables, walls) and free pockets
      const double x = u(rng), y = u(rng), z = uh(rng), sx = us(rng), sy = us(rng);
      fill(m, {x, y, z}, {x + sx, y + sy, z + us(rng) * 0.5}, i % 5 != 4);
    }
    // Prune what can be pruned, so that big leaves are exercised too.
    m.tree().updateInnerOccupancy();
    m.tree().prune();
    TerrainParams tp;
    tp.tall_neighbour_is_step = trial >= 2;  // both rules for tall neighbours
    LocalView v(tp);
    const double ref = 0.2 * trial;
    v.build(m, rect(-5.3, -4.9, 5.2, 5.1), ref);
    const double step = v.stepLimit();
    const int nz = 64;
    const double zb = (std::floor((ref - tp.search_down - res) / res)) * res;  // bottom of the column
    int known = 0;
    for (int iy = 0; iy < v.ny(); ++iy)
      for (int ix = 0; ix < v.nx(); ++ix) {
        const Eigen::Vector2d c = v.cellCentre(ix, iy);
        std::vector<CellState> col(nz);
        for (int k = 0; k < nz; ++k) col[k] = m.state({c.x(), c.y(), zb + (k + 0.5) * res});
        const double top_max = ref + tp.search_up, top_min = ref - tp.search_down;
        const double col_top = std::floor((ref + tp.search_up + tp.vehicle_height + res) / res) * res + res;
        int best = -1, best_any = -1;
        double bd = 1e9, bad = 1e9, bc = 0, bac = 0;
        for (int k = 0; k + 1 < nz; ++k) {
          const double top = zb + (k + 1) * res;
          if (col[k] == CellState::Free || col[k + 1] != CellState::Free) continue;
          if (top < top_min - 1e-9 || top > top_max + 1e-9) continue;
          int o = k + 1;
          while (o < nz && col[o] != CellState::Occupied && zb + o * res < col_top - 1e-9) ++o;
          const double clear = (o - (k + 1)) * res;
          const double d = std::abs(top - ref);
          if (clear >= tp.vehicle_height && d < bd) bd = d, best = k, bc = clear;
          if (d < bad) bad = d, best_any = k, bac = clear;
        }
        if (best < 0) best = best_any, bc = bac;
        const SurfaceCell& cell = v.at(ix, iy);
        ASSERT_EQ(cell.known, best >= 0) << trial << " " << ix << "," << iy;
        if (best >= 0) {
          EXPECT_EQ(cell.inferred, col[best] == CellState::Unknown);
        }
        if (best < 0) {
          bool obst = false;
          for (int k = 0; k < nz; ++k) {
            const double zc = zb + (k + 0.5) * res;
            if (col[k] == CellState::Occupied && zc >= std::floor((ref + tp.obstacle_height) / res) * res &&
                zc < std::floor((ref + tp.vehicle_height) / res) * res + res)
              obst = true;
          }
          EXPECT_EQ(cell.obstacle, obst) << trial << " " << ix << "," << iy;
          continue;
        }
        ++known;
        EXPECT_NEAR(cell.z, zb + (best + 1) * res, 1e-4) << trial << " " << ix << "," << iy;
        EXPECT_NEAR(cell.clearance, bc, 1e-4) << trial << " " << ix << "," << iy;
      }
    ASSERT_GT(known, 200);
    // Slope and traversability from the cells (checked above) by a direct plane fit.
    const int r = std::max(1, int(std::lround(tp.slope_radius / res)));
    for (int iy = 0; iy < v.ny(); ++iy)
      for (int ix = 0; ix < v.nx(); ++ix) {
        const SurfaceCell& c = v.at(ix, iy);
        if (!c.known) continue;
        // Fit over the neighbours within `band` of the cell's height (all of them first;
        // if that plane is too steep or misses the cell, those at about its level).
        bool step_ok = true, lower = false;
        const auto fit = [&](double band, bool& ok, Eigen::Vector3d& sol) {
          Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
          Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
          int n = 0;
          for (int dy = -r; dy <= r; ++dy)
            for (int dx = -r; dx <= r; ++dx) {
              const int x = ix + dx, y = iy + dy;
              if (x < 0 || y < 0 || x >= v.nx() || y >= v.ny() || !v.at(x, y).known) continue;
              const double z = v.at(x, y).z - c.z;
              if (std::abs(dx) <= 1 && std::abs(dy) <= 1 && std::abs(z) > step &&
                  (tp.tall_neighbour_is_step || z <= tp.vehicle_height))
                step_ok = false;
              if (z < -band) lower = true;
              if (std::abs(z) > band) continue;
              const Eigen::Vector3d row(dx, dy, 1);
              A += row * row.transpose();
              rhs += row * z;
              ++n;
            }
          ok = n >= 3 && std::abs(A.determinant()) >= 1e-6;  // degenerate: any answer
          if (ok) sol = A.ldlt().solve(rhs);
        };
        bool ok = false;
        Eigen::Vector3d sol;
        fit(1e9, ok, sol);
        if (!ok) continue;
        double slope = std::atan(std::hypot(sol[0], sol[1]) / res) * 180 / M_PI;
        const bool clear_ok = c.clearance >= tp.vehicle_height - 1e-6;
        bool flat = slope <= tp.max_slope_deg && std::abs(sol[2]) <= step;
        if (!flat && step_ok && clear_ok) {
          Eigen::Vector3d level_sol;
          fit(step + std::tan(tp.max_slope_deg * M_PI / 180) * tp.slope_radius, ok, level_sol);
          if (!lower) {  // what was left out is all higher: floor beside an object
            if (!ok) continue;
            slope = std::atan(std::hypot(level_sol[0], level_sol[1]) / res) * 180 / M_PI;
            flat = slope <= tp.max_slope_deg && std::abs(level_sol[2]) <= step;
          }
        }
        EXPECT_NEAR(c.slope_deg, slope, 1e-2) << trial << " " << ix << "," << iy;
        const bool trav = step_ok && flat && clear_ok;
        if (std::abs(slope - tp.max_slope_deg) > 0.05 && std::abs(std::abs(sol[2]) - step) > 1e-3) {
          EXPECT_EQ(c.traversable, trav) << trial << " " << ix << "," << iy;
        }
      }
  }
}

// nodeValid and nodeAt (interior fast path and border path) against a
// direct evaluation of the footprint rule from the cells, at every cell and beyond.
TEST(LocalView, FootprintQueriesMatchABruteForceOracle) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 3; ++trial) {
    const double res = trial == 1 ? 0.35 : 0.3;
    OccupancyMap m(params(res));
    std::uniform_real_distribution<double> u(-5, 5), us(0.3, 2.0);
    heightField(m, -6, 6, -6, 6, [&](double x, double y) { return 0.05 * x - 0.04 * y; });
    for (int i = 0; i < 20; ++i) {
      const double x = u(rng), y = u(rng), sx = us(rng), sy = us(rng);
      fill(m, {x, y, -0.3}, {x + sx, y + sy, 0.4 + us(rng)}, i % 3 != 2);
    }
    TerrainParams tp;
    tp.footprint_radius = trial == 2 ? 0.7 : 0.35;  // 5 and 21 cell footprints
    LocalView v(tp);
    v.build(m, rect(-4.6, -4.1, 4.4, 4.3), 0.0);
    const int fr = int(std::ceil(tp.footprint_radius / res));
    int valid = 0, invalid = 0, averaged = 0;
    for (int iy = -1; iy <= v.ny(); ++iy)
      for (int ix = -1; ix <= v.nx(); ++ix) {
        const Eigen::Vector2d c = v.cellCentre(ix, iy);
        bool ok = ix >= 0 && iy >= 0 && ix < v.nx() && iy < v.ny();
        const bool inside = ok;
        int good = 0, n = 0;
        double sum = 0;
        for (int dy = -fr; dy <= fr; ++dy)
          for (int dx = -fr; dx <= fr; ++dx) {
            if (std::hypot(dx * res, dy * res) > tp.footprint_radius + 1e-9) continue;
            const int x = ix + dx, y = iy + dy;
            if (x < 0 || y < 0 || x >= v.nx() || y >= v.ny()) {
              ok = false;
              continue;
            }
            const SurfaceCell& s = v.at(x, y);
            if (s.obstacle || (s.known && !s.traversable)) ok = false;
            good += s.known;
            if (s.known && s.traversable) sum += s.z, ++n;
          }
        ok = ok && good > 0;
        ASSERT_EQ(v.nodeValid({c.x(), c.y(), 0.0}), ok) << trial << " " << ix << "," << iy;
        (ok ? valid : invalid) += 1;
        // nodeAt = the footprint's surface + sensor height.
        const auto p = v.nodeAt(c.x(), c.y());
        if (!inside) {
          EXPECT_FALSE(p);
          continue;
        }
        const SurfaceCell& s0 = v.at(ix, iy);
        if (s0.known) {
          ASSERT_TRUE(p);
          EXPECT_EQ(p->z(), double(s0.z) + tp.sensor_height);
        } else if (n == 0) {
          EXPECT_FALSE(p);
        } else {
          ASSERT_TRUE(p);
          EXPECT_EQ(p->z(), sum / n + tp.sensor_height);  // same summation order: bit-identical
          ++averaged;
        }
      }
    EXPECT_GT(valid, 100) << trial;
    EXPECT_GT(invalid, 100) << trial;
    if (trial != 2) {
      EXPECT_GT(averaged, 0) << trial;
    }
  }
}

TEST(LocalView, FloorSeenOnlyAsFreeSpaceAboveUnknownIsASurface) {
  // As a 16-channel LiDAR leaves it: the floor voxels were never hit twice (unknown),
  // the air above is free. Plus one occupied patch (hit floor) at the same level.
  OccupancyMap m(params(0.3));
  fill(m, {-5, -5, 0}, {5, 5, 2.4}, false);
  fill(m, {1, 1, -0.3}, {2, 2, 0}, true);
  LocalView v;
  v.build(m, rect(-4, -4, 4, 4), 0.0);
  const SurfaceCell* a = v.cell(-1.0, -1.0);
  const SurfaceCell* b = v.cell(1.5, 1.5);
  ASSERT_TRUE(a && a->known && b && b->known);
  EXPECT_TRUE(a->inferred);
  EXPECT_FALSE(b->inferred);
  EXPECT_NEAR(a->z, 0.0, 1e-6);
  EXPECT_NEAR(b->z, 0.0, 1e-6);
  EXPECT_TRUE(a->traversable && b->traversable);
  EXPECT_TRUE(v.edgeTraversable({-3, -3, 0}, {3, 3, 0}));
}

// terrain.hit_surfaces: a deck beyond a ramp's crest whose thin slab reads free in every
// voxel (seen from below and voted free by the rays through it) but held the hits of its
// floor is a surface where the column has none; elsewhere the view is as without.
TEST(LocalView, AFreeVoxelThatHeldHitsIsASurfaceWhereTheColumnHasNone) {
  const double r = 0.35, top = 11 * r;  // 3.85 m: the deck's floor, a voxel face
  MapParams mp = params(r);
  mp.record_hits = true;
  OccupancyMap m(mp);
  Scan s;  // the deck's floor hit from above, x 1.2 .. 6, y -2 .. 2
  s.sensor_pose.position = {3.0, 0.0, 5.0};
  for (double x = 1.2; x < 6.0; x += 0.1)
    for (double y = -2.0; y < 2.0; y += 0.1) {
      ScanRay ray;
      ray.hit = true;
      ray.p_world = Eigen::Vector3f(float(x), float(y), float(top - 0.05));
      ray.range = (ray.p_world.cast<double>() - s.origin()).cast<float>().norm();
      s.rays.push_back(ray);
    }
  m.insertScan(s);
  ASSERT_NE(m.hits(), nullptr);
  fill(m, {-3.5, -3, top - r}, {1.05, 3, top}, true);     // the crest the robot stands on
  fill(m, {-3.5, -3, top}, {6.3, 3, top + 2.5}, false);   // air above both
  fill(m, {1.05, -3, 0.7}, {6.3, 3, top}, false);         // the deck's slab and the air below, free
  for (const bool on : {false, true}) {
    TerrainParams tp;
    tp.hit_surfaces = on;
    LocalView v(tp);
    v.build(m, rect(-3, -3, 6, 3), top, Eigen::Vector2d(0.0, 0.0));
    const SurfaceCell* deck = v.cell(3.0, 0.0);
    ASSERT_NE(deck, nullptr);
    EXPECT_EQ(deck->known, on);
    EXPECT_EQ(deck->from_hits, on);
    if (on) {
      EXPECT_NEAR(deck->z, top, 1e-6);
      EXPECT_FALSE(deck->inferred);
      EXPECT_TRUE(deck->traversable);
    }
    EXPECT_EQ(v.edgeTraversable({0.0, 0.0, top + 0.75}, {3.0, 0.0, top + 0.75}), on) << on;
    // Where the column has a surface of its own nothing changes: the crest.
    EXPECT_NEAR(v.cell(-1.0, 0.0)->z, top, 1e-6);
    EXPECT_FALSE(v.cell(-1.0, 0.0)->from_hits);
    // A free column without hits stays without a surface (y 2.5: no ray ended there).
    EXPECT_FALSE(v.cell(3.0, 2.5)->known);
    EXPECT_EQ(v.buildStats().hit_surfaces > 0, on);
  }
}

// terrain.follow_ground: a floor (z 0, x < 0), a ramp rising 3 m over 8.4 m (19.7 deg)
// and, beyond its top, a deck at z 3 over the floor (the air between 0 and 2.7 m free).
// The ramp is its surface voxels (seen from above; its inside unknown, as a LiDAR leaves it).
// The ramp's surface voxels, x 0 .. 8.4, rising 3 m, over y0 .. y1, with 3 m of air above.
void rampSurface(OccupancyMap& m, double y0, double y1) {
  for (double x = 0.15; x < 8.4; x += 0.3) {
    const double h = x * 3.0 / 8.4, top = std::ceil(h / 0.3 - 1e-9) * 0.3;
    fill(m, {x - 0.1, y0, top - 0.3}, {x + 0.1, y1, top}, true);
    fill(m, {x - 0.1, y0, top}, {x + 0.1, y1, top + 3.0}, false);
  }
}

void floorRampDeck(OccupancyMap& m) {
  heightField(m, -4, 0, -3, 3, [](double, double) { return 0.0; });
  rampSurface(m, -3, 3);
  fill(m, {8.4, -3, -1}, {13, 3, 0}, true);      // the floor under the deck
  fill(m, {8.4, -3, 0}, {13, 3, 2.7}, false);    // the air under the deck
  fill(m, {8.4, -3, 2.7}, {13, 3, 3.0}, true);   // the deck's slab
  fill(m, {8.4, -3, 3.0}, {13, 3, 6.0}, false);  // the air above it
}

TEST(LocalView, FollowingTheGroundGoesUpARampPastTheBandAndOntoTheDeck) {
  OccupancyMap m(params(0.3));
  floorRampDeck(m);
  for (const double follow : {0.0, 4.0}) {
    TerrainParams tp;
    tp.follow_ground = follow;
    LocalView v(tp);
    // On the floor: the ramp above the band (1.5 m) has a surface only when followed; the
    // deck's columns keep the floor, at the robot's level.
    v.build(m, rect(-3, -3, 12.5, 3), 0.0, Eigen::Vector2d(-1.5, 0.0));
    const SurfaceCell* up = v.cell(7.0, 0.0);  // the ramp at 2.5 m
    ASSERT_NE(up, nullptr);
    EXPECT_EQ(up->known, follow > 0) << follow;
    if (follow > 0) {
      EXPECT_NEAR(up->z, 7.0 * 3.0 / 8.4, 0.31);
      EXPECT_TRUE(up->traversable);
      EXPECT_GT(v.buildStats().followed, 0);
    }
    EXPECT_EQ(v.edgeTraversable({4.5, 0.0, 2.35}, {6.5, 0.0, 3.05}), follow > 0) << follow;
    EXPECT_NEAR(v.cell(10.0, 0.0)->z, 0.0, 1e-6) << follow;
    // There the ramp's top meets the deck's columns read as the floor: no edge over it.
    EXPECT_FALSE(v.edgeTraversable({7.0, 0.0, 3.25}, {9.5, 0.0, 3.75}));
    EXPECT_NEAR(v.cell(-1.0, 0.0)->z, 0.0, 1e-6) << follow;
    // Half way up (1.2 m), the deck's columns are nearer the floor below (1.2 m) than the
    // deck (1.8 m): followed from the ramp's top, they are the deck.
    v.build(m, rect(-3, -3, 12.5, 3), 1.2, Eigen::Vector2d(3.4, 0.0));
    EXPECT_NEAR(v.cell(10.0, 0.0)->z, follow > 0 ? 3.0 : 0.0, 1e-6) << follow;
    EXPECT_NEAR(v.cell(-1.0, 0.0)->z, 0.0, 1e-6) << follow;  // the floor is followed down to
    EXPECT_EQ(v.edgeTraversable({8.0, 0.0, 3.6}, {10.5, 0.0, 3.75}), follow > 0) << follow;
  }
}

// A ramp (|y| < 1.2 m) up to a deck whose floor was seen only from below: its slab's
// underside is occupied, its top and the 0.6 m of air above it unknown, the air higher up
// free (seen from the ramp). Beside the ramp the floor goes on under the deck.
void rampToAnUnseenDeck(OccupancyMap& m) {
  heightField(m, -4, 8.4, -3, 3, [](double, double) { return 0.0; });
  rampSurface(m, -1.2, 1.2);
  fill(m, {8.4, -3, -1}, {13, 3, 0}, true);      // the floor under the deck
  fill(m, {8.4, -3, 0}, {13, 3, 2.4}, false);    // the air under the deck
  fill(m, {8.4, -3, 2.4}, {13, 3, 2.7}, true);   // the slab's underside
  fill(m, {8.4, -3, 3.6}, {13, 3, 6.0}, false);  // the air above, but not its lowest 0.6 m
  fill(m, {10.5, -3, 2.7}, {13, 3, 3.0}, true);  // farther on, the slab's top voxel seen from below
}

// The view's follow up to 4 m from the robot's level, with follow_unseen on or off.
TerrainParams followParams(bool unseen) {
  TerrainParams tp;
  tp.follow_ground = 4.0;
  tp.follow_unseen = unseen;
  return tp;
}

// TerrainParams::follow_unseen: beyond the ramp's top the deck's columns have no surface
// within a step of the ramp. Without the option the floor under the deck, followed round
// the ramp's sides, takes them and the ramp's top reads as a 3 m cliff; with it they are
// unknown (the flood goes on through them at the ramp top's height, before the floor's
// way round arrives) and the top is traversable up to them.
TEST(LocalView, FollowUnseenLeavesTheUnseenDeckBeyondARampsTopUnknown) {
  OccupancyMap m(params(0.3));
  rampToAnUnseenDeck(m);
  for (const bool unknown : {false, true}) {
    LocalView v(followParams(unknown));
    v.build(m, rect(-3, -3, 12.5, 3), 2.4, Eigen::Vector2d(6.7, 0.0));
    const SurfaceCell* deck = v.cell(10.0, 0.0);
    ASSERT_NE(deck, nullptr);
    EXPECT_EQ(deck->known, !unknown);
    if (!unknown) {
      EXPECT_NEAR(deck->z, 0.0, 1e-6);
    }
    EXPECT_FALSE(v.cell(8.7, 0.0)->known && unknown);
    EXPECT_EQ(v.cell(11.5, 0.0)->known, !unknown);  // where the slab's top voxel is occupied
    EXPECT_EQ(v.buildStats().unknown_ground > 0, unknown);
    const SurfaceCell* top = v.cell(8.25, 0.0);
    ASSERT_TRUE(top->known);
    EXPECT_NEAR(top->z, 3.0, 1e-6);
    EXPECT_EQ(top->traversable, unknown) << unknown;
    // Beside the ramp, before the deck, the floor stays the floor: its air at the ramp's
    // height is seen. Under the deck, the floor beside the ramp is the deck unseen too.
    EXPECT_NEAR(v.cell(5.0, 2.5)->z, 0.0, 1e-6);
    EXPECT_TRUE(v.cell(5.0, 2.5)->known);
    EXPECT_EQ(v.cell(10.0, 2.5)->known, !unknown);
  }
}

// follow_unseen with hit_surfaces: the deck's slab was voted free but its top voxel held
// hits. The follow takes it for the ground from the ramp's top. Without the option the band
// took it too, but the floor under the deck, followed round the ramp's sides, took it over.
TEST(LocalView, FollowUnseenTakesAHitSurfaceWithinAStepBeforeTheFloorBelow) {
  MapParams mp = params(0.3);
  mp.record_hits = true;
  OccupancyMap m(mp);
  Scan s;  // the deck's floor hit from above
  s.sensor_pose.position = {11.5, 0.0, 5.0};
  for (double x = 8.45; x < 13.0; x += 0.1)
    for (double y = -2.9; y < 3.0; y += 0.1) {
      ScanRay ray;
      ray.hit = true;
      ray.p_world = Eigen::Vector3f(float(x), float(y), 2.95f);
      ray.range = (ray.p_world.cast<double>() - s.origin()).cast<float>().norm();
      s.rays.push_back(ray);
    }
  m.insertScan(s);
  rampToAnUnseenDeck(m);
  fill(m, {8.4, -3, 0}, {13, 3, 3.6}, false);  // the slab voted free, the air below and above seen
  for (const bool unseen : {false, true}) {
    TerrainParams tp = followParams(unseen);
    tp.hit_surfaces = true;
    LocalView v(tp);
    v.build(m, rect(-3, -3, 12.5, 3), 2.4, Eigen::Vector2d(6.7, 0.0));
    const SurfaceCell* deck = v.cell(11.5, 0.0);
    ASSERT_NE(deck, nullptr);
    ASSERT_TRUE(deck->known);
    EXPECT_NEAR(deck->z, unseen ? 3.0 : 0.0, 1e-6) << unseen;
    EXPECT_EQ(deck->from_hits, unseen);
  }
}

// follow_unseen leaves a parked car as it was: its floor is unseen (the LiDAR does not see
// under it) but its body stands at the vehicle's level above that floor, so the car keeps
// its roof (a step, untraversable) and is not taken for unseen ground.
TEST(LocalView, FollowUnseenKeepsACarOverItsUnseenFloor) {
  OccupancyMap m(params(0.3));
  const auto flat = [](double, double) { return 0.0; };
  heightField(m, -3, 2.1, -3, 3, flat);  // the floor round the car (x 2.1-3.3, y -0.9..0.9)
  heightField(m, 3.3, 6, -3, 3, flat);
  heightField(m, 2.1, 3.3, -3, -0.9, flat);
  heightField(m, 2.1, 3.3, 0.9, 3, flat);
  fill(m, {2.1, -0.9, 0.3}, {3.3, 0.9, 1.5}, true);    // the car's body, its roof at 1.5 m
  fill(m, {2.1, -0.9, 1.5}, {3.3, 0.9, 3.0}, false);   // the air over it
  for (const bool unseen : {false, true}) {
    LocalView v(followParams(unseen));
    v.build(m, rect(-3, -3, 6, 3), 0.0, Eigen::Vector2d(0.0, 0.0));
    const SurfaceCell* car = v.cell(2.75, 0.0);
    ASSERT_NE(car, nullptr);
    EXPECT_TRUE(car->known) << unseen;
    EXPECT_NEAR(car->z, 1.5, 1e-6);
    EXPECT_FALSE(car->traversable);
    EXPECT_FALSE(v.edgeTraversable({0.0, 0.0, 0.75}, {5.0, 0.0, 0.75})) << unseen;
  }
  // The rule from the voxel above the ground's keeps the car too (its body from 0.3 m);
  // with no rule the follow takes the car's columns for unseen ground.
  for (const char* from : {"above", "none"}) {
    TerrainParams tp = followParams(true);
    tp.follow_unseen_cars = from;
    LocalView v(tp);
    v.build(m, rect(-3, -3, 6, 3), 0.0, Eigen::Vector2d(0.0, 0.0));
    const bool rule = std::string(from) == "above";
    EXPECT_EQ(v.cell(2.75, 0.0)->known, rule) << from;
    EXPECT_FALSE(v.edgeTraversable({0.0, 0.0, 0.75}, {5.0, 0.0, 0.75})) << from;
  }
}

// The car rule's start (follow_unseen_cars). A 20 deg slope up from the floor, then one
// column where the ground rises into the voxel above the slope's top (z 1.5-1.8), seen at
// a grazing angle: unseen below it and above it; beyond it the ground at 1.8, seen, but
// above the view's band. From the ground's own voxel the rule takes that rising voxel for
// a car's body: the column is not followed, nor the ground beyond it. From the voxel above
// it ("above", or with none) the column is unseen ground, left unknown, and the follow
// goes on through it to the ground beyond.
TEST(LocalView, FollowUnseenCarRuleFromAboveTheGroundFollowsARisingSlope) {
  OccupancyMap m(params(0.3));
  const double slope = std::tan(20.0 * M_PI / 180.0);
  // Seen 1 m past the view's area on every side, so that the follow cannot go round.
  heightField(m, -4, 0, -4, 4, [](double, double) { return 0.0; });
  heightField(m, 0, 3.9, -4, 4, [&](double x, double) { return x * slope; });  // top 1.5 at its end
  fill(m, {3.9, -4, 1.5}, {4.2, 4, 1.8}, true);   // the rising voxel, nothing seen below or above
  fill(m, {4.2, -4, 1.5}, {7, 4, 1.8}, true);     // the ground beyond, top 1.8
  fill(m, {4.2, -4, 1.8}, {7, 4, 3.6}, false);
  for (const char* from : {"ground", "above", "none"}) {
    TerrainParams tp = followParams(true);
    tp.follow_unseen_cars = from;
    LocalView v(tp);
    v.build(m, rect(-3, -3, 6, 3), 0.0, Eigen::Vector2d(-1.0, 0.0));
    const bool followed = std::string(from) != "ground";
    const SurfaceCell* top = v.cell(3.75, 0.0);
    ASSERT_TRUE(top->known);
    EXPECT_NEAR(top->z, 1.5, 1e-6);
    const SurfaceCell* rising = v.cell(4.05, 0.0);
    EXPECT_FALSE(rising->known) << from;
    EXPECT_FALSE(rising->obstacle) << from;
    const SurfaceCell* beyond = v.cell(5.0, 0.0);
    EXPECT_EQ(beyond->known, followed) << from;
    if (followed) {
      EXPECT_NEAR(beyond->z, 1.8, 1e-6) << from;
    }
  }
}

TEST(LocalView, EmptyAreaAndEmptyMap) {
  OccupancyMap m(params(0.3));
  LocalView v;
  v.build(m, rect(0, 0, 0, 0), 0.0);
  EXPECT_EQ(v.cell(0, 0), nullptr);
  EXPECT_FALSE(v.nodeValid({0, 0, 0}));
  v.build(m, rect(-3, -3, 3, 3), 0.0);
  EXPECT_FALSE(v.cell(0, 0)->known);
  EXPECT_FALSE(v.nodeValid({0, 0, 0}));
  EXPECT_FALSE(v.edgeTraversable({0, 0, 0}, {1, 0, 0}));
}

// The incremental build (the last build's columns the map did not change, the rest from
// the tree) gives the very view a rebuild gives: scans of a room with tables and a
// raised platform, the area moving with the robot, its level changing, and direct edits.
TEST(LocalView, IncrementalBuildMatchesARebuild) {
  for (const double res : {0.3, 0.35, -0.3}) {  // negative: 0.3 m with the slope cone
    const double cone = res < 0 ? 4.0 : 0.0;
    std::mt19937 rng(5);
    std::vector<testing::Box> boxes = testing::boxRoom(24, 16, 2.7, 6, rng);
    boxes.push_back({{-4, -3, 0}, {-1, 1, 0.9}});   // a platform to stand on (ref_z 0.9)
    boxes.push_back({{3, 2, 0.7}, {4.5, 3, 0.75}});  // a table top
    OccupancyMap m(params(std::abs(res)));
    TerrainParams tp;
    tp.search_up_far = cone;
    LocalView inc(tp);
    tp.incremental = false;
    LocalView full(tp);
    long compared = 0;
    for (int k = 0; k < 40; ++k) {
      const double t = k / 39.0;
      const Eigen::Vector3d at(-10 + 20 * t, -5 + 8 * t * t, 0.75);
      Pose pose;
      pose.position = at;
      m.insertScan(testing::syntheticScan(boxes, pose, 180, 15.0));
      if (k == 25) fill(m, {at.x() + 1.0, at.y(), 0.3}, {at.x() + 1.6, at.y() + 0.6, 0.6}, true);  // a direct edit
      if (k % 3 == 2) continue;  // two scans between some builds
      const double half = 6.0 + (k % 4);
      const Rect area = rect(at.x() - half, at.y() - half + 0.1 * (k % 5), at.x() + half, at.y() + half);
      const double ref = (k / 8) % 2 ? 0.9 : 0.0;  // the column's z extent changes with the level
      const Eigen::Vector2d standing = at.head<2>();
      inc.build(m, area, ref, standing);
      full.build(m, area, ref, standing);
      ASSERT_EQ(inc.nx(), full.nx());
      ASSERT_EQ(inc.ny(), full.ny());
      for (int iy = 0; iy < inc.ny(); ++iy)
        for (int ix = 0; ix < inc.nx(); ++ix) {
          const SurfaceCell &a = inc.at(ix, iy), &b = full.at(ix, iy);
          ASSERT_EQ(a.known, b.known) << res << " " << k << " " << ix << "," << iy;
          ASSERT_EQ(a.z, b.z);
          ASSERT_EQ(a.slope_deg, b.slope_deg);
          ASSERT_EQ(a.clearance, b.clearance);
          ASSERT_EQ(a.traversable, b.traversable);
          ASSERT_EQ(a.obstacle, b.obstacle);
          ASSERT_EQ(a.inferred, b.inferred);
          compared += a.known;
        }
    }
    EXPECT_GT(compared, 10000);
    // Both paths ran: rebuilds (first build, level changes, the edit) and incremental
    // builds that left some tiles to the copy.
    const LocalView::BuildStats& st = inc.buildStats();
    EXPECT_GE(st.rebuilds, 3) << res;
    EXPECT_GE(st.incremental, 10) << res;
    EXPECT_LT(st.tiles_filled, st.tiles_total) << res;
    EXPECT_GT(st.tiles_filled, 0) << res;
    EXPECT_EQ(full.buildStats().incremental, 0);
  }
}

}  // namespace
}  // namespace explore
