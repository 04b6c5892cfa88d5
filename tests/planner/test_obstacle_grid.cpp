// Obstacle grid: walls and faces are obstacles, ground (flat or sloped) is not; the
// scan filter (band, range, bounds); obstaclesNear against a brute-force scan.
#include "planner/obstacle_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace explore {
namespace {

Rect bounds(double x0, double y0, double x1, double y1) {
  Rect r;
  r.min = {x0, y0};
  r.max = {x1, y1};
  return r;
}

ScanRay hit(float x, float y, float z) {
  ScanRay r;
  r.hit = true;
  r.p_world = {x, y, z};
  return r;
}

TEST(ObstacleGrid, WallIsAnObstacleGroundIsNot) {
  ObstacleGrid g(ObstacleGridParams{}, bounds(-5, -5, 5, 5));
  for (int k = 0; k <= 20; ++k) g.addPoint({1.05f, 0.05f, 0.05f * k});  // a wall face, 0..1 m
  for (double x = -2; x < 0; x += 0.05)
    for (double y = -1; y < 1; y += 0.05) g.addPoint({float(x), float(y), 0.0f});
  EXPECT_TRUE(g.obstacle(1.05, 0.05));
  EXPECT_FALSE(g.obstacle(-1.0, 0.0));
  EXPECT_FALSE(g.obstacle(3.0, 3.0));  // never seen
}

TEST(ObstacleGrid, SlopesWithinTheVehicleLimitAreNotObstacles) {
  // 13 deg (the forest's steepest), diagonally across the cells: <= 0.033 m per 0.1 m cell.
  ObstacleGrid g(ObstacleGridParams{}, bounds(-5, -5, 5, 5));
  const double k = std::tan(13.0 * M_PI / 180.0);
  for (double x = -2; x < 2; x += 0.02)
    for (double y = -2; y < 2; y += 0.02) g.addPoint({float(x), float(y), float(k * (x + y) / std::sqrt(2.0))});
  for (double x = -1.95; x < 1.9; x += 0.1)
    for (double y = -1.95; y < 1.9; y += 0.1) EXPECT_FALSE(g.obstacle(x, y)) << x << "," << y;
}

TEST(ObstacleGrid, AStepBelowTheWheelCentreIsAnObstacle) {
  ObstacleGrid g(ObstacleGridParams{}, bounds(-5, -5, 5, 5));
  // The edge of an 8 cm rock: ground and rock top points in one 0.1 m cell.
  g.addPoint({0.02f, 0.02f, 0.0f});
  g.addPoint({0.08f, 0.02f, 0.08f});
  EXPECT_TRUE(g.obstacle(0.05, 0.05));
  // 4 cm: below obstacle_height (0.06 m), not an obstacle.
  g.addPoint({1.02f, 0.02f, 0.0f});
  g.addPoint({1.08f, 0.02f, 0.04f});
  EXPECT_FALSE(g.obstacle(1.05, 0.05));
}

// obstacle_grid.raised: a chair's top seen alone (its points span 2 cm) beside seen floor
// 0.43 m below is an obstacle; without the option it reads as ground. A 20 deg slope
// sampled sparsely (a point per cell at its far corner) and a 10 cm step are not.
TEST(ObstacleGrid, RaisedMarksATopSeenAboveTheFloorBesideIt) {
  ObstacleGridParams on;
  on.raised = 0.2;
  ObstacleGrid plain(ObstacleGridParams{}, bounds(-5, -5, 5, 5)), g(on, bounds(-5, -5, 5, 5));
  for (ObstacleGrid* q : {&plain, &g}) {
    for (double x = 0.0; x < 0.5; x += 0.02) q->addPoint({float(x), 0.05f, 0.88f + 0.02f * float(x > 0.2)});  // the top
    for (double x = 0.5; x < 1.0; x += 0.02) q->addPoint({float(x), 0.05f, 0.45f});                         // the floor
    // A 10 cm step two metres off.
    for (double x = 0.0; x < 0.5; x += 0.02) q->addPoint({float(x), 2.05f, 0.55f});
    for (double x = 0.5; x < 1.0; x += 0.02) q->addPoint({float(x), 2.05f, 0.45f});
  }
  EXPECT_FALSE(plain.obstacle(0.45, 0.05));
  EXPECT_TRUE(g.obstacle(0.45, 0.05));    // the top's edge cell, beside the floor
  EXPECT_FALSE(g.obstacle(0.25, 0.05));   // the top's inner cells have no floor beside them
  EXPECT_FALSE(g.obstacle(0.55, 0.05));   // the floor is not raised
  EXPECT_FALSE(g.obstacle(0.45, 2.05));   // 10 cm: within the wheels' step height
  // 20 deg, one point per cell at alternating corners (the far ones of each pair).
  ObstacleGrid s(on, bounds(-5, -5, 5, 5));
  const double k = std::tan(20.0 * M_PI / 180.0);
  for (int ix = 0; ix < 20; ++ix)
    for (int iy = 0; iy < 20; ++iy) {
      const double x = -2.0 + 0.1 * ix + ((ix + iy) % 2 ? 0.0 : 0.099), y = -2.0 + 0.1 * iy + ((ix + iy) % 2 ? 0.0 : 0.099);
      s.addPoint({float(x), float(y), float(k * x)});
    }
  for (double x = -1.95; x < 0.0; x += 0.1)
    for (double y = -1.95; y < 0.0; y += 0.1) EXPECT_FALSE(s.obstacle(x, y)) << x << "," << y;
}

TEST(ObstacleGrid, InsertKeepsTheBandAndRangeAroundTheRobot) {
  ObstacleGrid g(ObstacleGridParams{}, bounds(-50, -50, 50, 50));
  Scan s;
  s.sensor_pose.position = {0, 0, 0.75};
  s.rays = {hit(2.05f, 0.05f, 0.0f), hit(2.05f, 0.05f, 3.0f),    // floor + ceiling 3 m up: no obstacle
            hit(4.05f, 0.05f, 0.0f), hit(4.05f, 0.05f, 0.5f),    // floor + box side: obstacle
            hit(30.05f, 0.05f, 0.0f), hit(30.05f, 0.05f, 0.5f),  // beyond max_range: ignored
            hit(60.0f, 0.0f, 0.0f), hit(60.0f, 0.0f, 0.5f)};     // outside the bounds: ignored
  ScanRay miss;
  miss.p_world = {6.05f, 0.05f, 0.9f};
  s.rays.push_back(miss);
  s.rays.push_back(hit(6.05f, 0.05f, 0.0f));  // a miss adds nothing
  g.insert(s, 0.0);
  EXPECT_FALSE(g.obstacle(2.05, 0.05));
  EXPECT_TRUE(g.obstacle(4.05, 0.05));
  EXPECT_FALSE(g.obstacle(30.05, 0.05));
  EXPECT_FALSE(g.obstacle(6.05, 0.05));
}

// obstacle_grid.levels: the garage's cells beyond a ramp's crest held deck 0's floor (seen
// from deck 0) and deck 1's (seen from the crest), a 3.5 m "wall" on deck 1. A cell keeps
// the ground it was seen from; another level's points are no obstacle and make way.
TEST(ObstacleGrid, LevelsKeepOneLevelPerCell) {
  for (const bool levels : {false, true}) {
    ObstacleGridParams gp;
    gp.levels = levels ? 1.5 : 0.0;
    gp.walls = levels ? "points" : "cell";  // both layouts of the cells
    ObstacleGrid g(gp, bounds(-50, -50, 50, 50));
    Scan below;  // the robot on deck 0 (ground 0.45): the floor at x 2, a car's side at x 4
    below.sensor_pose.position = {0, 0, 1.2};
    below.rays = {hit(2.05f, 0.05f, 0.45f), hit(4.05f, 0.05f, 0.45f), hit(4.05f, 0.05f, 1.2f)};
    g.insert(below, 0.45);
    EXPECT_TRUE(g.obstacle(4.05, 0.05));
    Scan above;  // on deck 1 (ground 3.95): its floor at x 2; nothing new at x 4
    above.sensor_pose.position = {0, 0, 4.7};
    above.rays = {hit(2.05f, 0.05f, 3.95f), hit(2.08f, 0.05f, 3.96f)};
    g.insert(above, 3.95);
    // Deck 0's floor and deck 1's in one cell: a wall only when the cell keeps every level.
    EXPECT_EQ(g.obstacle(2.05, 0.05), !levels) << levels;
    // The car on deck 0, 2.75 m below the robot's band: no obstacle for it on deck 1.
    EXPECT_EQ(g.obstacle(4.05, 0.05), !levels) << levels;
    // Back on deck 0 the car counts again (its points reach into the band), and a wall
    // seen from both levels stays a wall.
    Scan back;
    back.sensor_pose.position = {0, 0, 1.2};
    back.rays = {hit(6.05f, 0.05f, 0.45f), hit(6.05f, 0.05f, 1.4f)};
    g.insert(back, 0.45);
    EXPECT_TRUE(g.obstacle(4.05, 0.05));
    EXPECT_TRUE(g.obstacle(6.05, 0.05));
    Scan up;
    up.sensor_pose.position = {0, 0, 2.0};
    up.rays = {hit(6.05f, 0.05f, 1.5f), hit(6.05f, 0.05f, 2.2f)};
    g.insert(up, 1.3);  // half way up a ramp: the wall's points of both scans are in its band
    EXPECT_TRUE(g.obstacle(6.05, 0.05));
    // The decks: a ramp's tall end (its wedge's face, 3.45-4.45 m, seen from the deck
    // below at ground 3.45) lies under the ramp's top; from there (ground 5.5), with no new
    // point in its cell, it is no wall. A robot back on that deck meets it again.
    Scan deck;
    deck.sensor_pose.position = {0, 0, 4.2};
    deck.rays = {hit(8.05f, 0.05f, 3.45f), hit(8.05f, 0.05f, 4.45f)};
    g.insert(deck, 3.45);
    EXPECT_TRUE(g.obstacle(8.05, 0.05));
    Scan top;
    top.sensor_pose.position = {0, 0, 6.25};
    top.rays = {hit(9.05f, 0.05f, 5.5f)};
    g.insert(top, 5.5);
    EXPECT_EQ(g.obstacle(8.05, 0.05), !levels) << levels;
    g.insert(deck, 3.45);
    EXPECT_TRUE(g.obstacle(8.05, 0.05));
  }
}

TEST(ObstacleGrid, ObstaclesNearMatchesBruteForce) {
  ObstacleGridParams gp;
  gp.cell = 0.2;  // the brute force below steps 0.2 m cells
  ObstacleGrid g(gp, bounds(-10, -10, 10, 10));
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-10.5f, 10.5f), z(0.0f, 0.3f);
  for (int i = 0; i < 4000; ++i) g.addPoint({u(rng), u(rng), z(rng)});
  const Eigen::Vector2d p(1.3, -2.7);
  const double r = 2.1;
  std::vector<Eigen::Vector2d> near;
  g.obstaclesNear(p, r, near);
  int brute = 0;
  for (double x = -9.9; x < 10; x += 0.2)
    for (double y = -9.9; y < 10; y += 0.2) {
      // A cell is listed when its index range overlaps the square.
      const int ix = int(std::floor((x + 10) / 0.2)), iy = int(std::floor((y + 10) / 0.2));
      const int x0 = int(std::floor((p.x() - r + 10) / 0.2)), x1 = int(std::floor((p.x() + r + 10) / 0.2));
      const int y0 = int(std::floor((p.y() - r + 10) / 0.2)), y1 = int(std::floor((p.y() + r + 10) / 0.2));
      if (ix >= x0 && ix <= x1 && iy >= y0 && iy <= y1 && g.obstacle(x, y)) ++brute;
    }
  EXPECT_GT(brute, 10);
  EXPECT_EQ(static_cast<int>(near.size()), brute);
  for (const auto& c : near) {
    EXPECT_TRUE(g.obstacle(c.x(), c.y()));
    EXPECT_LE(std::abs(c.x() - p.x()), r + 0.2);
    EXPECT_LE(std::abs(c.y() - p.y()), r + 0.2);
  }
}


ObstacleGridParams pointWalls() {
  ObstacleGridParams p;
  p.walls = "points";
  return p;
}

// Floor points all over the 0.1 m cell x 0.2..0.3, y 0..0.1 and a wall face at x = 0.27.
void faceInCell(ObstacleGrid& g, bool floor_first) {
  auto floor = [&] {
    for (double x = 0.2; x < 0.3; x += 0.01)
      for (double y = 0.0; y < 0.1; y += 0.01) g.addPoint({float(x), float(y), 0.0f});
  };
  if (floor_first) floor();
  for (int k = 0; k < 10; ++k)
    for (double z = 0.0; z <= 1.0; z += 0.1) g.addPoint({0.27f, float(0.005 + 0.01 * k), float(z)});
  if (!floor_first) floor();
}

TEST(ObstacleGrid, PointWallsLieAtTheFaceNotTheCell) {
  const Eigen::Vector2d ux(1, 0);
  for (const bool floor_first : {true, false}) {
    ObstacleGrid cells(ObstacleGridParams{}, bounds(-5, -5, 5, 5)), points(pointWalls(), bounds(-5, -5, 5, 5));
    faceInCell(cells, floor_first);
    faceInCell(points, floor_first);
    // A body reaching from x = -1 to 0.26 (1 cm short of the face) and one to 0.28.
    const Eigen::Vector2d c_short(-0.37, 0.05), c_long(-0.36, 0.05);
    EXPECT_FALSE(points.anyInRect(c_short, ux, 0.63, 0.3)) << floor_first;
    EXPECT_TRUE(points.anyInRect(c_long, ux, 0.64, 0.3)) << floor_first;
    // "cell" reads the cell's centre (0.25): the shorter body already reaches it.
    EXPECT_TRUE(cells.anyInRect(c_short, ux, 0.63, 0.3)) << floor_first;
    std::vector<ObstacleGrid::Box> boxes;
    points.boxesNear({0.25, 0.05}, 0.1, boxes);
    ASSERT_EQ(boxes.size(), 1u);
    EXPECT_NEAR(boxes[0].centre.x(), 0.27, 0.001);
    EXPECT_LE(boxes[0].half.x(), 0.001);
    EXPECT_NEAR(boxes[0].half.y(), 0.045, 0.001);  // y 0.005..0.095
    EXPECT_TRUE(points.anyCellIn({0.29, 0.09}, {0.4, 0.2}));  // the cell's corner
    EXPECT_FALSE(points.anyCellIn({0.31, 0.0}, {0.4, 0.2}));
  }
}

TEST(ObstacleGrid, AnEightyCentimetreDoorPassesTheBodyWithPointWallsOnly) {
  // Jambs (faces 0..1 m tall) at x = 0.105 and 0.105 + width, off the 0.1 m cells; floor everywhere.
  // The body plus 0.075 m margins (0.75 m) centred in the door, crossing it along y.
  for (const double width : {0.8, 0.7}) {
    const double a = 0.105, b = a + width;
    ObstacleGrid cells(ObstacleGridParams{}, bounds(-5, -5, 5, 5)), points(pointWalls(), bounds(-5, -5, 5, 5));
    for (ObstacleGrid* g : {&cells, &points}) {
      for (double x = -1.0; x < 2.0; x += 0.02)
        for (double y = -1.0; y < 1.0; y += 0.02) g->addPoint({float(x), float(y), 0.0f});
      for (double y = -0.1; y <= 0.1; y += 0.02)
        for (double z = 0.0; z <= 1.0; z += 0.1) {
          for (int k = 0; k <= 50; ++k) {  // each wall 0.5 m long, its end the jamb's face
            g->addPoint({float(a - 0.01 * k), float(y), float(z)});
            g->addPoint({float(b + 0.01 * k), float(y), float(z)});
          }
        }
    }
    const Eigen::Vector2d c(0.5 * (a + b), 0.0), uy(0, 1);
    EXPECT_EQ(points.anyInRect(c, uy, 1.0, 0.375), width < 0.75) << width;
    EXPECT_TRUE(cells.anyInRect(c, uy, 1.0, 0.375)) << width;  // the jamb's cell centre (0.15) 4.5 cm inside
  }
}

TEST(ObstacleGrid, PointBoxesHoldEveryRisingPointWhateverTheOrder) {
  // Random points in a few cells, in random order: each box holds every point more than
  // obstacle_height above its cell's lowest, and anyInRect agrees with those points.
  ObstacleGridParams gp = pointWalls();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 0.4f), z(0.0f, 0.3f);
  for (int trial = 0; trial < 20; ++trial) {
    ObstacleGrid g(gp, bounds(0, 0, 0.4, 0.4));
    std::vector<Eigen::Vector3f> pts;
    for (int i = 0; i < 60; ++i) pts.emplace_back(u(rng), u(rng), z(rng));
    for (const auto& p : pts) g.addPoint(p);
    std::vector<ObstacleGrid::Box> boxes;
    g.boxesNear({0.2, 0.2}, 0.25, boxes);
    for (const auto& p : pts) {
      auto cellOf = [](float v) { return int(std::floor(double(v) / 0.1)); };
      float zmin = 1e9f;
      for (const auto& q : pts)
        if (cellOf(q.x()) == cellOf(p.x()) && cellOf(q.y()) == cellOf(p.y())) zmin = std::min(zmin, q.z());
      if (p.z() <= zmin + 0.06f) continue;
      bool held = false;
      for (const auto& b : boxes)
        held |= std::abs(p.x() - b.centre.x()) <= b.half.x() + 1e-6 && std::abs(p.y() - b.centre.y()) <= b.half.y() + 1e-6;
      EXPECT_TRUE(held) << trial << ": " << p.transpose();
      // A small rectangle around the point finds it.
      EXPECT_TRUE(g.anyInRect(p.head<2>().cast<double>(), Eigen::Vector2d(0.6, 0.8), 0.002, 0.002));
    }
  }
}

}  // namespace
}  // namespace explore
