#pragma once
// The planner seen by the episode: a roadmap kept across detector windows,
// goal selection among frontiers, A* on the roadmap, relocation to remembered
// frontiers, a path follower and stuck handling.
#include "detector/frontier_detector.hpp"
#include "detector/local_view.hpp"
#include "detector/types.hpp"
#include "planner/planner.hpp"

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace explore {

enum class PlannerStatus {
  Exploring,  // a goal is being pursued or will be chosen at the next window
  Complete,   // no frontier remains anywhere the roadmap reaches from the robot
  Stuck,      // frontiers remain, but the robot made no progress for no_progress_time
};

// Frontiers at a termination check (or at the end of a run).
struct FrontierCounts {
  long left = 0;         // remembered frontier nodes not yet visited (blacklisted ones included)
  long reachable = 0;    // of these, reachable on the roadmap from the robot
  long abandoned = 0;    // of these, near an abandoned (blacklisted) goal
  // Of the unreachable ones, reachable once the edges the view refused (or a wedge
  // removed) are counted: what keeps them is a refusal, not the world's end.
  long behind_refused = 0;
  bool checked_start = false;  // the check accepted an edge from the robot to a start node
  bool start_reachable = true; // the roadmap node nearest the run's start is reachable from the robot
};

// What the latest update() did (for logs and tests).
struct PlannerStats {
  long nodes_added = 0;            // roadmap nodes created by the window
  long edges_added = 0;            // roadmap edges created by the window
  long edges_removed = 0;          // roadmap edges found blocked on the planned path
  long edges_restored = 0;         // removed edges put back when no frontier was reachable
  long door_runs = 0;              // runs through doors added for refused edges (planner.door_runs)
  long edge_checks = 0;            // edge traversability checks made
  long frontiers_dropped = 0;      // remembered frontiers whose node the view now refuses
  long local_frontiers = 0;        // open frontiers of this window
  long frontiers_remembered = 0;   // open frontiers anywhere on the roadmap
  long goal_changes = 0;           // 1 when a new goal was chosen
  long blacklist_lifts = 0;        // 1 when abandoned goals were made selectable again
  long fresh_gains = 0;            // gains recomputed for relocation (relocation_gain "fresh")
  bool relocating = false;         // the goal was chosen among remembered frontiers
  double path_length = 0.0;        // m, roadmap path to the goal (incl. the robot's start edge)
};

class ExplorationPlanner {
 public:
  ExplorationPlanner(const PlannerParams& planner, const FollowerParams& follower);
  ~ExplorationPlanner();
  ExplorationPlanner(ExplorationPlanner&&) noexcept;
  ExplorationPlanner& operator=(ExplorationPlanner&&) noexcept;

  // Each planning cycle, after the detector's window: merge the tree into the
  // roadmap, remember frontiers, (re)select a goal and plan a path to it.
  void update(const WindowResult& window, const LocalView& view, const Pose& robot, double time_s);
  // The same with the traversability check given directly: `check` is trusted
  // only for edges with both ends inside `checkable`; nodes sit sensor_height
  // above the robot's ground contact. (Tests and benchmarks use this one.)
  void update(const WindowResult& window, const EdgeCheck& check, const Rect& checkable, double sensor_height,
              const Pose& robot, double time_s);
  // The gain of a point on the current map, for planner.relocation_gain "fresh"; used
  // only inside update(), so it may refer to the map of that cycle. Empty: none.
  using GainFn = std::function<double(const Eigen::Vector3d&)>;
  void setFreshGain(GainFn fn);
  // Distance (x,y) from a point to the nearest obstacle, for planner.centre_shift (capped
  // by the caller's reach). Empty: no centring.
  using ClearanceFn = std::function<double(const Eigen::Vector2d&)>;
  void setClearance(ClearanceFn fn);
  // Velocity command for the current pose; called every physics step (dt seconds).
  VelocityCommand command(const Pose& robot, double time_s, double dt);

  PlannerStatus status() const;
  // Why the status is Complete or Stuck, one line (empty while exploring).
  const std::string& statusReason() const;
  // Frontier nodes left (gain > 0, not visited), in node order, and their counts
  // as of the latest update().
  std::vector<Eigen::Vector3d> frontiersLeft() const;
  const FrontierCounts& frontierCounts() const;
  const std::vector<Eigen::Vector3d>& path() const;  // current path, robot to goal
  bool hasGoal() const;
  Eigen::Vector3d goal() const;
  long goalsAbandoned() const;  // goals blacklisted by stuck handling
  long recoveries() const;      // times the vehicle backed off after being wedged
  const PlannerStats& stats() const;
  const std::vector<Eigen::Vector3d>& blacklist() const;  // abandoned goal positions
  double rememberedGain(int node) const;  // latest gain of a roadmap node (0 = not a frontier)
  // Roadmap, for snapshots and tests.
  const std::vector<Eigen::Vector3d>& roadmapNodes() const;
  const std::vector<std::pair<int, int>>& roadmapEdges() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace explore
