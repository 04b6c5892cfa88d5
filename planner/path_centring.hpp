#pragma once
// Path centring (planner.centre_shift, our option, off by default): the planned path's
// waypoints moved away from the obstacles, so that the robot turns where its turning
// circle fits and drives through a narrow place (a door) in its middle. Why: the trees'
// nodes lie anywhere the body fits, so in the office's 1.8 m corridor the robot drove
// 0.45-0.5 m from a wall, where its corners could not swing, and met the 0.8-0.9 m doors
// up to 0.12 m off their middle (README, "Narrow doors").
#include "detector/types.hpp"
#include "planner/planner.hpp"

#include <functional>
#include <optional>
#include <utility>
#include <vector>

namespace explore {

// The path turns at b (between a and c) by more than turn_in_place_deg: the follower turns
// on the spot there.
bool turnsInPlace(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  double turn_in_place_deg);

struct PathCentringParams {
  double shift = 0.0;            // m a waypoint may move (planner.centre_shift); 0: off
  double enough = 0.65;          // m from the nearest obstacle: far enough (planner.centre_enough)
  double reach = 6.0;            // m of the path centred (planner.revalidate_distance)
  double turn_in_place_deg = 60; // the follower turns on the spot above this (follower.turn_in_place_deg)
  double turn_clearance = 0.0;   // m: below it the robot cannot turn where it stands (planner.turn_clearance)
};

class PathCentring {
 public:
  // Distance (x,y) from a point to the nearest obstacle, capped by `enough`.
  using ClearanceFn = std::function<double(const Eigen::Vector2d&)>;

  explicit PathCentring(const PathCentringParams& params);
  void setClearance(ClearanceFn fn) { clearance_ = std::move(fn); }
  bool active() const { return p_.shift > 0.0 && clearance_ != nullptr; }

  // Where the waypoint p between prev and next goes: the lattice point (0.05 m, within
  // `shift`) nearest p among those farthest (up to `enough`) from the obstacles whose
  // edges to prev and next pass the check, and, if the robot turns in place at p
  // (`turn`), the turning circle (a zero-length check) too. p itself when none is better
  // by 2 cm. `checks` counts the edge checks made.
  Eigen::Vector3d centred(const Eigen::Vector3d& prev, const Eigen::Vector3d& p, const Eigen::Vector3d& next,
                          bool turn, const EdgeCheck& check, long& checks);
  // The path (pts[0]: the robot, heading yaw) centred within `reach`: a turn place first
  // if the robot cannot turn where it stands (turnPlace), each inner waypoint in `area`
  // centred after its predecessor, and a narrow place a segment passes given its middle,
  // with a run-up and run-out through it where there is room.
  void centrePath(std::vector<Eigen::Vector3d>& pts, const EdgeCheck& check, const Rect& area, double yaw,
                  long& checks);
  // A straight run through the narrow place (a door) that the segment pts[k]-pts[k+1]
  // passes (planner.door_runs): the place's middle across its axis (the direction in
  // which the clearance opens on both sides), and the run along that axis from `from`,
  // the last of pts[0..k] at least 0.45 m before the middle, to `to`, the first of
  // pts[k+1..] at least 0.45 m past it, through `via` (two points 0.45-0.6 m either side
  // of the middle), if the three edges pass the check. None when the segment passes no
  // narrow place or no such run passes.
  struct DoorRun {
    std::size_t from = 0, to = 0;
    std::vector<Eigen::Vector3d> via;
  };
  std::optional<DoorRun> doorRun(const std::vector<Eigen::Vector3d>& pts, std::size_t k, const EdgeCheck& check,
                                 long& checks) const;
  // turnsInPlace() with the params' threshold.
  bool turnsInPlace(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) const {
    return explore::turnsInPlace(a, b, c, p_.turn_in_place_deg);
  }

 private:
  std::optional<Eigen::Vector3d> turnPlace(const Eigen::Vector3d& p, double yaw, const Eigen::Vector3d& next,
                                           const EdgeCheck& check, long& checks) const;
  // The point a + t d (t = i / n, i = 0..n) nearest the obstacles: (t, its clearance).
  std::pair<double, double> narrowest(const Eigen::Vector2d& a, const Eigen::Vector2d& d, int n) const;
  // Of the points x + s across (1 cm steps within `shift`, nearest first, + before -), the
  // one farthest (clearance capped at `enough`) from the obstacles, each beating the best so
  // far (from `beat`) by more than `eps`; none when no point beats `beat`.
  std::optional<Eigen::Vector2d> farthestAcross(const Eigen::Vector2d& x, const Eigen::Vector2d& across, double beat,
                                                double eps) const;
  std::vector<Eigen::Vector3d> narrowsCentred(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                              const EdgeCheck& check, long& checks) const;

  PathCentringParams p_;
  ClearanceFn clearance_;
  std::vector<Eigen::Vector2d> offsets_;  // the lattice within `shift`, nearest first
};

}  // namespace explore
