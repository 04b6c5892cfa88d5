#pragma once
// Fine 2D obstacle grid from the raw LiDAR points, for the safety layer, as the
// CMU environment's terrain analysis feeds its local planner: a cell is an obstacle
// when the points that fell into it span more than obstacle_height vertically (a
// wall, a trunk, the face of a rock), while ground cells, even on slopes, span a few
// centimetres. Why not the OctoMap view: at its 0.35 m voxels a 0.3 m rock is one
// voxel of terrain staircase, and the forest's collisions were with such rocks and
// low bushes.
#include "detector/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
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
  // Where an obstacle cell's obstacle lies. "cell": at the cell (its centre for the
  // planner's body check, the whole cell for the safety layer), as before. "points": the
  // bounding box of its points that rise above the cell's lowest point by more than
  // obstacle_height (the wall's face, not the floor in front of it), and the 2.5D view's
  // obstacle columns that hold such cells are left to them (the body check, the safety
  // layer). Our option, off: a door frame falls anywhere within its 0.1 m cell and its
  // 0.3 m view column, so an 0.8 m door read 0.5-0.7 m wide (issue 13's office).
  std::string walls = "cell";
  // m; 0 (default): off. Our option: the cells hold one level at a time. Each cell keeps
  // the robot's ground when its points came (the first of them); a new point from a scan
  // taken more than this higher or lower empties it first, and its obstacle counts only
  // while the robot's latest ground lies within this of that level (1.5: half the decks'
  // 3 m between levels; at 1.0 a forest run hit a rock, DSVP seed 2). Without it a cell keeps
  // every point it ever got: in the garage the cells beyond the ramp's crest held deck 0's
  // floor (z 0.45, seen from there) and deck 1's (3.95, seen from the crest), a 3.5 m
  // "wall" that refused every edge onto deck 1; in the decks the tall end of a ramp's wedge,
  // seen from the deck below, was a wall under the ramp's top (logged; README).
  double levels = 0.0;
  // m; 0 (default): off. Our option: a cell whose lowest point lies more than this above
  // the highest point of a neighbouring cell (of the same level) is an obstacle too, a step
  // up seen across two cells. Why: a chair seen only from above and from afar has its top
  // hit in cells whose points span 2 cm (its near faces hidden below the lowest beam),
  // which the span rule reads as ground; office, DSVP seed 1 with both option files:
  // turning in place beside it, a corner hit the chair at 34.5 s. At least 0.1 m plus the
  // step height: a 20 deg slope rises 0.10 m across two diagonal cells' far points (0.28 m).
  double raised = 0.0;

  template <class V>
  void visit(V& v) {
    v("cell", cell);
    v("obstacle_height", obstacle_height);
    v("band_below", band_below);
    v("band_above", band_above);
    v("max_range", max_range);
    v("walls", walls);
    v("levels", levels);
    v("raised", raised);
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
  bool pointWalls() const { return points_; }
  // An obstacle, where it lies (ObstacleGridParams::walls): the box centre and half sizes.
  struct Box {
    Eigen::Vector2d centre;
    Eigen::Vector2d half;
  };
  // The obstacles whose cells lie within the square of half-size `radius` around p.
  void boxesNear(const Eigen::Vector2d& p, double radius, std::vector<Box>& out) const;
  // Distance (x,y) from p to the nearest obstacle (its box, ObstacleGridParams::walls), at
  // most `reach` (also when none is nearer).
  double distanceToNearest(const Eigen::Vector2d& p, double reach) const;
  // Whether an obstacle cell lies within the axis-aligned box lo..hi (its cell overlaps).
  bool anyCellIn(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;

 private:
  // Extents within the cell in 1/255 of its size (lo rounded down, hi up): empty while lo > hi.
  struct Extent {
    std::uint8_t x0 = 255, x1 = 0, y0 = 255, y1 = 0;
    bool empty() const { return x0 > x1; }
    void add(std::uint8_t qx0, std::uint8_t qx1, std::uint8_t qy0, std::uint8_t qy1) {
      x0 = std::min(x0, qx0), x1 = std::max(x1, qx1), y0 = std::min(y0, qy0), y1 = std::max(y1, qy1);
    }
    void add(const Extent& e) {
      if (!e.empty()) add(e.x0, e.x1, e.y0, e.y1);
    }
  };
  struct Cell {
    float zmin = 1e30f;
    float zmax = -1e30f;
  };
  // Where a cell's points lie ("points" walls only): `high` holds every point more than
  // obstacle_height above the cell's zmin (and some lower: a point of `low` that comes to
  // rise above zmin moves into `high` with all of `low`), `low` the others.
  struct Rise {
    Extent high;
    Extent low;
    float low_zmax = -1e30f;  // highest point in `low`
  };
  // Clamped index ranges of the cells that the box lo..hi touches; empty if none.
  struct Range {
    int x0, y0, x1, y1;
  };
  Range cellsTouching(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const;
  bool index(double x, double y, int& ix, int& iy) const;
  bool isObstacle(std::size_t i) const {
    const Cell& c = cells_[i];
    return (c.zmax - c.zmin > p_.obstacle_height || (!raised_.empty() && raised_[i])) &&
           (levels_.empty() || std::abs(levels_[i] - ground_) <= static_cast<float>(p_.levels));
  }
  std::size_t at(int ix, int iy) const { return static_cast<std::size_t>(iy) * nx_ + ix; }

  Box boxOf(int ix, int iy) const;

  ObstacleGridParams p_;
  bool points_ = false;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<Cell> cells_;
  std::vector<Rise> rises_;  // per cell, "points" walls only (empty otherwise)
  // ObstacleGridParams::levels: per cell the robot's ground when its points came (empty
  // without the option), and the ground of the latest scan.
  std::vector<float> levels_;
  float ground_ = 0.0f;
  // ObstacleGridParams::raised: per cell, whether it was seen a step above a neighbour
  // (kept: points only add; cleared with the cell's points when another level's come).
  std::vector<std::uint8_t> raised_;
  // Compares the cell, just given its first point, with its neighbours both ways.
  void markRaised(int ix, int iy);
};

}  // namespace explore
