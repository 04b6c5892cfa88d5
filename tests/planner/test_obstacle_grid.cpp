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

}  // namespace
}  // namespace explore
