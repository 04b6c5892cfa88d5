#pragma once
// Fine 2D obstacle grid from the raw LiDAR points, for the safety layer, as the
// CMU environment's terrain analysis feeds its local planner: a cell is an obstacle
// when the points that fell into it span more than obstacle_height vertically (a
// wall, a trunk, the face of a rock), while ground cells, even on slopes, span a few
// centimetres. Why not the OctoMap view: at its 0.35 m voxels a 0.3 m rock is one
// voxel of terrain staircase, and the forest's collisions were with such rocks and
// low bushes.
#include "detector/types.hpp"

#include <cstdint>
#include <vector>

namespace explore {

struct ObstacleGridParams {
  double cell = 0.1;              // m; our choice (CMU's terrain analysis uses 0.2 m planar voxels):
                                  // at 0.1 m ground on a 13 deg slope spans <= 0.033 m per cell
  double obstacle_height = 0.06;  // m; vertical extent that makes an obstacle. Our choice: the wheels
                                  // (0.1 m spheres) meet a step's face below their centre; at 0.2 m
                                  // cells and 0.1 m a 9 cm rock went unseen and was hit 5 times in
                                  // a 1800 s forest run (DSVP, seed 1), at 0.1 m / 0.06 m none
  double band_below = 1.5;        // m below the robot's ground: points lower are not terrain near it
  double band_above = 1.0;        // m above the robot's ground: the vehicle's height (overhangs
                                  // higher than this do not touch it)
  double max_range = 12.0;        // m; farther points are not inserted (only the neighbourhood matters)

  template <class V>
  void visit(V& v) {
    v("cell", cell);
    v("obstacle_height", obstacle_height);
    v("band_below", band_below);
    v("band_above", band_above);
    v("max_range", max_range);
  }
};

class ObstacleGrid {
 public:
  // Dense over `bounds` (x,y); points outside are ignored.
  ObstacleGrid(const ObstacleGridParams& params, const Rect& bounds);

  // Adds the hits of a scan taken with the robot's ground at ground_z.
  void insert(const Scan& scan, double ground_z);
  // Adds one point (tests; insert() calls it per hit within range and band).
  void addPoint(const Eigen::Vector3f& p);

  bool obstacle(double x, double y) const;
  // Centres of the obstacle cells within the square of half-size `radius` around p.
  void obstaclesNear(const Eigen::Vector2d& p, double radius, std::vector<Eigen::Vector2d>& out) const;
  // Whether an obstacle cell's centre lies in the rectangle centred at c with unit axis u
  // and half extents hl (along u) and hw (across): the planner's body check (LocalView's
  // FineObstacles).
  bool anyInRect(const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw) const;
  double cellSize() const { return p_.cell; }

 private:
  struct Cell {
    float zmin = 1e30f;
    float zmax = -1e30f;
  };
  bool index(double x, double y, int& ix, int& iy) const;
  bool isObstacle(const Cell& c) const { return c.zmax - c.zmin > p_.obstacle_height; }

  ObstacleGridParams p_;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<Cell> cells_;
};

}  // namespace explore
