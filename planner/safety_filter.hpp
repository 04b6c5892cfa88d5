#pragma once
// Reactive safety layer between the path follower and the vehicle, as the CMU
// local planner checks its paths against the latest obstacles: every command is
// rolled out (held for hold_s, then braking at the vehicle's deceleration) and
// refused when the body would come closer than `clearance` to an obstacle: a cell
// of the fine ObstacleGrid (raw LiDAR points), or an obstacle column of the 2.5D
// view. Slower arcs (1/2, 1/4, 1/8 of the speed), turning in place (either way
// round), driving straight on and stopping are tried instead, in that order.
//
// Why: the roadmap edges are checked once and kept, on the view's 0.3-0.35 m cells,
// but the follower strays from them (arcs while it turns, corners), and thin trunks
// (0.26 m in the forest) fill a single cell. Without this layer long runs touched
// trunks and corners a few times per 10 minutes.
#include "detector/local_view.hpp"
#include "detector/types.hpp"
#include "planner/obstacle_grid.hpp"
#include "planner/planner.hpp"

#include <utility>
#include <vector>

namespace explore {

struct SafetyParams {
  bool enabled = true;
  // m between an obstacle cell (see view_cell_extent) and the body rectangle. Our
  // choice: runs plan edges with 0.15 m of body margin (config/base.yaml), so the
  // follower may stray 0.05 m from a path before the layer steps in.
  double clearance = 0.1;
  // m beside the body: an obstacle alongside it (within its length) that is this far
  // off counts as `clearance` off (gaps between 0 and this are scaled up to 0 ..
  // clearance, so touching still reads 0). Default: the clearance itself (no change).
  // Our option: the 0.6 m body in an 0.8 m door has 0.1 m a side when centred, which the
  // layer read as too close to drive in (issue 13's office).
  double side_clearance = 0.1;
  double hold_s = 0.25;    // s a candidate command is assumed held before braking (replanned every tick)
  double step_s = 0.05;    // s between rolled-out poses
  double tolerance = 0.01; // m; closer than the clearance, a command that comes no closer than this goes (down to escape_min)
  double escape_s = 2.0;      // s held at a stop with a motion wanted: then the least bad motion goes
  double escape_min = 0.02;   // m; ... but only when it keeps at least this gap
  // m/s; when no offered motion keeps escape_min either, a slow straight creep forward
  // or back (the one keeping more) goes instead if it does; 0: none. Our choice: in
  // 0.5 s it moves at most 0.05 m. Why: the offered motions are all the follower's
  // wish scaled down, so pressed 0.029 m against a wall behind it, every one of them
  // (reverse 0.0199 m, turns 0.010 / 0.0195 m) ended below escape_min and the robot
  // stood until the run ended `stuck` (corridor, DSVP seed 1, at 807 s).
  double creep_speed = 0.1;
  // Share of an obstacle column of the 2.5D view (of its half cell) that counts as
  // obstacle; fine grid cells always count whole. Our choice: 0, its centre, as the
  // planner's body check reads a cell (an occupied voxel holds its surface anywhere
  // within it; the centre is the unbiased estimate), and the fine grid has the seen
  // walls to 0.1 m. With 1 (the whole 0.3 m cell, as before) the layer kept the robot
  // up to 0.15 m farther from walls than the paths it was given: corridor, 10 seeds x
  // 1800 s, vetoes per run Ada 29957 -> 8187, DSVP 32543 -> 6390 with 0 (README).
  double view_cell_extent = 0.0;
  // Our option (off by default): a forced stop from 0.5 m/s or more brakes turning as the
  // least bad of the wanted turn, the other way round, the last command's turn and none
  // (the rollout with the largest gap), not always straight. Why: every command is rolled
  // out held, then braking straight, so a stop one tick later leaves out the turn the
  // accepted rollout had made. Logged (office, DSVP seed 5, 600 s, with the narrow-doors file): arcing away
  // from a door frame at 1.6 m/s, the robot was stopped straight 0.5 m before the frame
  // and slid into it (a collision).
  bool stop_turning = false;
  // Our option (off by default): on a slope the body leans with the ground, so its top
  // (SafetyBody::height above the wheels) stands off its footprint by height x sin(tilt)
  // downhill, and the layer checks the bounding rectangle of the footprint and the
  // top's outline (the robot's roll and pitch now, held over the roll-out) instead of
  // the footprint alone. Why: on the hillside's 20 deg slope, driving across it with the
  // narrow-doors file's side_clearance of 0.03 m, the footprint kept 0.12 m from a trunk
  // downhill while the top, 0.137 m out, touched it (Ada seed 3, a collision at
  // 1187.9 s). Off, runs are as they were to the bit.
  bool lean = false;
  // Our option (off by default): after the options above, the wanted speed with a quarter
  // and an eighth of the wanted turn. Why: from rest every offered turn is held for
  // hold_s at the full yaw rate while the speed ramps up, a pivot of 0.2 rad whose tail
  // swings 0.06 m sideways; 0.034 m from the decks' walkway parapet, heading 0.03 rad into
  // it, every turn and straight on were refused and the robot stood (DSVP seed 1 with
  // buildings.yaml, `stuck` at 165 s), where a turn of 0.05 rad aligns it.
  bool gentle_turns = false;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("clearance", clearance);
    v("side_clearance", side_clearance);
    v("hold_s", hold_s);
    v("step_s", step_s);
    v("tolerance", tolerance);
    v("escape_s", escape_s);
    v("escape_min", escape_min);
    v("creep_speed", creep_speed);
    v("view_cell_extent", view_cell_extent);
    v("stop_turning", stop_turning);
    v("lean", lean);
    v("gentle_turns", gentle_turns);
  }
};

// The body the filter protects (from the vehicle's parameters).
struct SafetyBody {
  double length = 0.6;     // m (CMU footprint)
  double width = 0.6;      // m
  double max_accel = 2.5;  // m/s^2, also the braking deceleration
  double max_speed = 2.0;  // m/s
  double height = 0.4;     // m, the top of the chassis above the ground contact (SafetyParams::lean)
};

struct SafetyStats {
  long commands = 0;  // commands checked
  long vetoed = 0;    // commands replaced by a safer one
  long stops = 0;     // commands replaced by a stop (nothing else was safe)
  long escapes = 0;   // least-bad motions after escape_s at a stop
  long creeps = 0;    // of these, creeps (creep_speed) where no offered motion kept escape_min
};

class SafetyFilter {
 public:
  SafetyFilter(const SafetyParams& params = {}, const SafetyBody& body = {});

  // The command to send instead of `desired`, for the robot at `robot` (x, y, yaw)
  // with obstacles from `grid` (may be null) and the obstacle columns of `view`.
  // dt: time until the next call (one physics step); the filter keeps its own model
  // of the vehicle's ramped forward speed. Cells the planner refuses for other
  // reasons (slopes, steps, surfaces inferred over unknown voxels) are no collisions.
  VelocityCommand filter(const LocalView& view, const ObstacleGrid* grid, const Pose& robot,
                         const VelocityCommand& desired, double dt);

  // Smallest gap (m) between an obstacle cell and the body of `robot` (negative when
  // they overlap: by how much); +inf when none is within `radius` of its centre.
  double clearanceAt(const LocalView& view, const ObstacleGrid* grid, const Pose& robot, double radius);

  const SafetyStats& stats() const { return stats_; }

 private:
  // The minimum over the roll-out of the distance to the gathered cells; it stops
  // early (returning a value below `floor`) once the minimum falls below floor.
  double rollout(const Eigen::Vector2d& p, double yaw, const VelocityCommand& c, double floor) const;
  // Smallest gap over cells_ to the body at p, yaw.
  double nearestGap(const Eigen::Vector2d& p, double yaw) const;
  // The rectangle checked for the body at p, heading (cos, sin): the footprint, or with
  // `lean` the bounding rectangle of the footprint and its top's outline.
  struct BodyRect {
    Eigen::Vector2d centre;
    double c, s;    // heading
    double hl, hw;  // half length, half width
  };
  BodyRect bodyAt(const Eigen::Vector2d& p, double cos_yaw, double sin_yaw) const;
  // Gap between the square cell (x, y, half size) and the body rectangle.
  double gap(const Eigen::Vector3d& cell, const BodyRect& b) const;
  // Gap between the axis-aligned box (x, y, half sizes) and the body rectangle
  // (ObstacleGridParams::walls "points").
  double boxGap(const Eigen::Vector4d& box, const BodyRect& b) const;
  // The horizontal offset of the body's top from its footprint (lean), set per call.
  void setLean(const Pose& robot);
  // A gap across the body to an obstacle alongside it, as the layer weighs it (side_clearance).
  double sideGap(double g) const {
    return g <= 0.0 ? g : g + side_extra_ * std::min(1.0, g / side_clearance_);
  }

  SafetyParams p_;
  double side_clearance_ = 0.1;
  double side_extra_ = 0.0;  // clearance - side_clearance
  SafetyBody body_;
  double half_diag_;                    // half the body's diagonal
  Eigen::Vector2d lean_ = Eigen::Vector2d::Zero();  // top's offset from the footprint (world x, y)
  void gather(const LocalView& view, const ObstacleGrid* grid, const Eigen::Vector2d& p, double radius);

  double speed_ = 0.0;                  // modelled forward speed (m/s)
  double stopped_for_ = 0.0;            // s at a forced stop with a motion wanted
  double last_yaw_rate_ = 0.0;          // rad/s of the last command let through (stop_turning)
  double escape_left_ = 0.0;            // s of an escape motion still to go
  std::vector<Eigen::Vector3d> cells_;  // obstacle cells near the robot: x, y, half size (scratch)
  std::vector<Eigen::Vector4d> boxes_;  // obstacles as boxes ("points" walls): x, y, half sizes (scratch)
  std::vector<Eigen::Vector2d> scratch_;
  SafetyStats stats_;
};

}  // namespace explore
