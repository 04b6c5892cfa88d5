#pragma once
// Graph planner: roadmap kept across windows, goal selection, A*, relocation.
#include "detector/frontier_detector.hpp"
#include "detector/local_view.hpp"
#include "detector/types.hpp"

#include <functional>
#include <string>
#include <vector>

namespace explore {

struct PlannerParams {
  double path_cost_weight = 0.25;  // utility = gain * exp(-weight * path length) (DSVP-like; see README)
  double merge_radius = 0.5;       // m; roadmap nodes closer than this are merged
  double connect_radius = 2.0;     // m; new roadmap edges to existing nodes within this
  double goal_reached = 1.0;       // m; goal counted as reached within this distance
  double stuck_time = 20.0;        // s of sim time without progress before a goal is abandoned
  double stuck_progress = 0.5;     // m; progress needed within stuck_time
  double blacklist_radius = 2.0;   // m; frontiers near an abandoned goal are ignored
  // Our choice: when only frontiers beside abandoned goals are left, those goals are
  // tried again (at most once per stuck_time), each position this many times; 0 = an
  // abandoned goal is never retried (the earlier behaviour). A goal is often abandoned
  // for a passing reason (a veto streak at a door, a stale view), and with the
  // blacklist final, the default corridor run ended `stuck` with its last frontiers
  // beside abandoned goals (README, "Known limits").
  int retry_abandoned = 1;
  // Our option (off): those goals are tried again when no open frontier is reachable,
  // not only when none is open. Why: logged in the office (narrow-doors file, seeds 1-3),
  // five of the six runs ended `stuck` standing without a goal for 60 s, their reachable
  // frontiers all beside abandoned goals and the retry never made: open frontiers were
  // left, but none the roadmap reached.
  bool retry_when_unreachable = false;
  double wedge_time = 2.0;         // s commanded without moving (pressed against a wall) before backing off
  double recovery_time = 1.5;      // s of reversing to get free
  double recovery_speed = 0.3;     // m/s while reversing
  // Our option (off): a recovery that moved the robot less than a quarter of its way
  // (recovery_speed x recovery_time; the safety layer held it, or let it only creep)
  // makes the next one drive forward, the one after it back again; one that moved the
  // robot keeps its direction. Why: logged in the garage (multi-level file, Ada seed 3,
  // 1000 s), a robot beside a ramp's side wall, 8 deg off it with its nose away, was
  // refused the turn in place (a corner's swing) and the reverse (toward the wall); each
  // recovery got 21 cm down to 8 cm, and the run ended stuck at 1055 s.
  bool recovery_flip = false;
  // Wedges of the run before a wedge also abandons its goal (0: never): the first
  // wedge_abandon - 1 only back off, every later one abandons the goal it happened on.
  // The count is per run, not per goal: counted per goal (reset at each new goal), the
  // corridor/DSVP seed 2 robot shuttled at a door with a goal re-chosen every window and
  // ended `stuck` at 568 s (coverage 0.43; per run: 1800 s, 0.95).
  int wedge_abandon = 2;
  double complete_time = 5.0;      // s of sim time with no frontier anywhere before the run is complete
  // Honest end (our choice): frontiers left but the robot has not moved progress_distance
  // for no_progress_time: the run is stuck. Three goal abandonments (stuck_time each) fit in it.
  double no_progress_time = 60.0;  // s
  double progress_distance = 1.0;  // m the robot must move (from where it last did) to count as progress
  double switch_ratio = 1.5;       // hysteresis: a new goal must beat the current one's utility by this factor
  int max_connections = 6;         // roadmap neighbours checked per new node (bounds update() cost)
  double revalidate_distance = 6.0;  // m of the planned path re-checked against the current view
  int shortcut_max_skip = 6;       // path smoothing: farthest waypoint tried for a straight shortcut
  // m; 0 (default): off. Our option: each inner waypoint of the planned path (within
  // revalidate_distance) closer than centre_enough to an obstacle of the fine grid moves up
  // to this far (on a 0.05 m lattice) to where it is farthest from them, if the edges to
  // its neighbours still pass the check, and a waypoint where the robot turns in place
  // only to where the turning circle does. Why: the tree's nodes lie anywhere the body
  // fits, so in the office's 1.8 m corridor the robot drove 0.45-0.5 m from a wall and
  // could not turn into a door there (the safety layer refused the corners' swing).
  double centre_shift = 0.0;
  double centre_enough = 0.65;     // m from the nearest obstacle: far enough, not moved
  // With centre_shift: a robot whose centre is nearer than this to the fine grid's
  // obstacles cannot turn where it stands, whatever the view's turning circle says, and
  // first drives ahead to where it can (the turn place). 0: the view's check alone.
  double turn_clearance = 0.0;     // m
  // With centre_shift: a roadmap edge of the planned path that the view refuses where it
  // passes a narrow place (a door) goes as before and, if it can be, is replaced by a
  // straight run through the place along its axis (two new nodes, from the last path node
  // before it to the first past it; an existing run through it is joined instead). Why:
  // the trees' edges cross a door at any angle; seen from afar they passed, seen closer
  // (the door's frames) they did not, and logged in the office (Ada seed 2, 600 s) the
  // edges out of a room went one by one until the robot stood in the room, stranded with
  // 53 frontier nodes outside (our option, off by default).
  bool door_runs = false;
  // Our choice: frontier nodes farther than this from the robot (x,y) are not dropped when
  // the view refuses them; they are judged when the robot comes within it. The default is
  // the mapping range (map.max_range, 15 m): farther out the view holds only what grazing
  // rays left of the floor, at the view's edge. Without this range, corridor/Ada seed 3
  // dropped 4534 frontier nodes in 1531 s, 1679 of them beyond 15 m, and left whole side
  // corridors unvisited; over 10 seeds of 1800 s Ada's corridor coverage went from 0.63 to
  // 0.82 with it, DSVP's stayed 0.91 (README). 0: every node in the view is judged (the
  // earlier behaviour).
  double frontier_check_range = 15.0;  // m
  // How a frontier node within that range is judged. "turn": the turning circle at its cell
  // (the robot may turn in place there). "body": the body oriented along any of its roadmap
  // edges (the robot can drive onto it along that edge).
  std::string frontier_check = "turn";
  // Between detector windows (an update without a tree; episode.window_cadence goal),
  // whether a goal reached or abandoned there is followed at once by a new one chosen
  // from the remembered frontiers (true, default, as before), or waits for the next
  // window (false), as in DSVP's loop, where only a plan sends a goal
  // (exploration_with_graph_planner.cpp). With true the new goal's gain is as old as
  // the window that found it. Measured (Table I bench, 10 seeds x 1800 s, README):
  // false raised forest efficiency (DSVP 12.71 -> 13.04) and Ada's corridor coverage
  // (0.85 -> 0.91), but 3 of 20 garage runs ended 'complete' at 126-498 s, stranded
  // with hundreds of frontiers left (true: none of seeds 1-5 x both detectors at
  // b944047), so it is not the default.
  bool goal_between_windows = true;
  // The gain a relocation goal is chosen by. "stored": the one its latest window gave it
  // (as old as that window). "fresh": recomputed on the current map (the shared gain,
  // clipped to the exploration bounds, not to any window) for the candidates in order
  // of stored utility, until the next one's stored utility is below the best fresh one
  // found (gains only fall as the map fills in, except where the window had clipped
  // them), at most fresh_gain_max per cycle; a recomputed gain is stored. DSVP relocates
  // toward the frontier voxels its frontier module holds now (drrtp.cpp, global plan),
  // not by remembered gains. Measured (README): fresh left forest DSVP's efficiency as it
  // was (12.63 vs 12.71 over 10 seeds), raised DSVP's corridor coverage (0.91 -> 0.94 over
  // 5 seeds) and lowered Ada's (0.89 -> 0.86, four runs ending complete early), so
  // stored stays the default.
  std::string relocation_gain = "stored";
  int fresh_gain_max = 32;
  // m; 0 (default): off. Our option, for buildings of several levels: open frontier nodes
  // more than climb_first above the reference height (climb_from) are chosen first, by
  // utility among them from the whole roadmap (the robot relocates to them); then those
  // within climb_first of it (local first, as without the option); the lower ones only
  // when neither is left. Up before level, level before down. Why: logged in the garage
  // (buildings.yaml, seed 1, 1800 s), both detectors kept local frontiers on deck 0 to
  // the end (its parked cars' insides and the air beyond the parapets count as unknown)
  // and so never relocated to the ramp's frontier nodes (z 1.8-2.5 m against deck 0's
  // 1.1-1.45 m) 8 m from the start. Neither source has it: DSVP leaves its local tree
  // only when no local frontier is left (drrtp.cpp), as the default here does.
  double climb_first = 0.0;
  // The reference height of climb_first. "highest": the highest point the robot's node
  // height reached in the run (a level once reached stays the level until the ones above
  // are done). "robot": the robot's node height now. Measured (README, "Known limits"):
  // "robot" took the garage's robots to deck 2 in 5 of 6 runs (2 with "highest"), where
  // a robot that had driven part way up ramp B and back took the ramp's first nodes for
  // its level; in the decks it reached deck 2 in 3 of 6 (5 of 6), one robot grazed a
  // curb's end at 1.8 m/s and flipped, and one ended stuck.
  std::string climb_from = "highest";

  template <class V>
  void visit(V& v) {
    v("path_cost_weight", path_cost_weight);
    v("merge_radius", merge_radius);
    v("connect_radius", connect_radius);
    v("goal_reached", goal_reached);
    v("stuck_time", stuck_time);
    v("stuck_progress", stuck_progress);
    v("blacklist_radius", blacklist_radius);
    v("retry_abandoned", retry_abandoned);
    v("retry_when_unreachable", retry_when_unreachable);
    v("wedge_time", wedge_time);
    v("recovery_time", recovery_time);
    v("recovery_speed", recovery_speed);
    v("recovery_flip", recovery_flip);
    v("wedge_abandon", wedge_abandon);
    v("complete_time", complete_time);
    v("no_progress_time", no_progress_time);
    v("progress_distance", progress_distance);
    v("switch_ratio", switch_ratio);
    v("max_connections", max_connections);
    v("revalidate_distance", revalidate_distance);
    v("shortcut_max_skip", shortcut_max_skip);
    v("centre_shift", centre_shift);
    v("centre_enough", centre_enough);
    v("turn_clearance", turn_clearance);
    v("door_runs", door_runs);
    v("frontier_check_range", frontier_check_range);
    v("frontier_check", frontier_check);
    v("goal_between_windows", goal_between_windows);
    v("relocation_gain", relocation_gain);
    v("fresh_gain_max", fresh_gain_max);
    v("climb_first", climb_first);
    v("climb_from", climb_from);
  }
};

// Defaults: CMU vehicle limits (HongbiaoZ/autonomous_exploration_development_environment:
// 2 m/s, 90 deg/s).
struct FollowerParams {
  double cruise_speed = 2.0;       // m/s; CMU max speed
  double max_yaw_rate_deg = 90.0;  // deg/s; CMU max yaw rate
  double lookahead = 1.5;          // m; pure pursuit lookahead
  double turn_in_place_deg = 60.0; // heading error above which the vehicle turns in place
  double slow_heading_deg = 20.0;  // heading error at which speed starts to drop
  double corner_deg = 30.0;        // path vertices turning more than this are driven to before the
                                   // lookahead moves past them (no corner cutting near walls)
  double waypoint_radius = 0.15;   // m; a waypoint this close (or passed) is consumed
  double brake_decel = 1.5;        // m/s^2; planned braking before corners and the goal (CMU max 2.5)
  double min_speed = 0.3;          // m/s; floor of the braking profile so the goal is reached

  template <class V>
  void visit(V& v) {
    v("cruise_speed", cruise_speed);
    v("max_yaw_rate_deg", max_yaw_rate_deg);
    v("lookahead", lookahead);
    v("turn_in_place_deg", turn_in_place_deg);
    v("slow_heading_deg", slow_heading_deg);
    v("corner_deg", corner_deg);
    v("waypoint_radius", waypoint_radius);
    v("brake_decel", brake_decel);
    v("min_speed", min_speed);
  }
};

// Checks a straight edge a-b for traversability (LocalView::edgeTraversable in the loop).
using EdgeCheck = std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>;

struct VelocityCommand {
  double forward = 0.0;   // m/s
  double yaw_rate = 0.0;  // rad/s
};

}  // namespace explore
