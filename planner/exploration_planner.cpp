#include "planner/exploration_planner.hpp"

#include "planner/astar.hpp"
#include "planner/path_centring.hpp"
#include "planner/path_follower.hpp"
#include "planner/roadmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

namespace explore {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;
bool inRect(const Rect& r, const Eigen::Vector3d& p) { return r.contains(p.head<2>()); }
}  // namespace

struct ExplorationPlanner::Impl {
  PlannerParams pp;
  FollowerParams fp;
  ExplorationPlanner::GainFn fresh_gain;  // planner.relocation_gain "fresh"; set per update
  PathCentring centring;  // planner.centre_shift
  Roadmap graph;
  PathFollower follower;

  // Frontier memory, per roadmap node: the gain of its latest evaluation (0 = not a frontier).
  std::vector<double> gain;
  std::vector<char> visited;  // the robot reached this node as a goal (or stood on it)
  std::set<int> frontiers;    // nodes with gain > 0, in index order (deterministic)
  std::vector<int> local;     // frontier nodes of the latest window
  std::vector<Eigen::Vector3d> blacklist;
  std::vector<int> tries;  // per blacklist entry: how often its position was already retried
  // Lifted entries (position, retries so far): a goal abandoned again near one of them
  // inherits its count, so that each place is retried at most retry_abandoned times.
  std::vector<std::pair<Eigen::Vector3d, int>> lifted;
  double last_lift = -kInf;
  std::vector<std::pair<int, int>> removed;  // edges the view found blocked (restored as a last resort)
  std::set<std::pair<int, int>> driven;      // edges the robot drove along: never removed
  std::set<int> door_nodes;                  // the ends of door runs (planner.door_runs): never shortcut
  int last_visited = -1;                     // roadmap node the robot last passed
  // Wedge recovery: commanded but not moving for wedge_time -> reverse a little.
  Eigen::Vector3d wedge_pos = Eigen::Vector3d::Constant(kInf);
  double wedge_yaw = 0.0, wedge_since = 0.0, recover_until = -kInf;
  long recoveries = 0;
  double recover_dir = -1.0;  // -1 reverse, +1 forward (recovery_flip)
  Eigen::Vector3d recover_from = Eigen::Vector3d::Zero();  // where the last recovery began
  bool recovering = false;
  double recovery_moved = kInf;  // m the last finished recovery moved the robot
  int wedges = 0;  // wedges so far in the run (see PlannerParams::wedge_abandon)
  Eigen::Vector3d last_mark = Eigen::Vector3d::Constant(kInf);
  double last_restore = -kInf;
  std::map<int, double> skip_until;  // goals whose path was found blocked: not before this time

  bool has_goal = false;
  int goal_node = -1;
  Eigen::Vector3d goal_pos = Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector3d> path;
  double sensor_height = 0.75;  // robot pose is the ground contact; nodes are at sensor height

  // Stuck handling: the best distances so far to the current goal and when they last improved.
  double best_euclid = kInf, best_remaining = kInf, last_progress = 0.0;
  bool idle_timing = false;  // no selectable goal although frontiers remain
  double idle_since = 0.0;
  long abandoned = 0;
  PlannerStatus status = PlannerStatus::Exploring;
  std::string reason;
  FrontierCounts counts;
  PlannerStats stats;
  // Progress of the robot itself (honest end): where it last moved progress_distance
  // away from, and when; whether it ever left its start; whether it ever had a
  // reachable frontier.
  Eigen::Vector3d anchor = Eigen::Vector3d::Constant(kInf), start_pos = Eigen::Vector3d::Constant(kInf);
  double anchor_t = 0.0;
  bool moved = false, ever_reachable = false;
  double highest_z = -kInf;  // highest robot point of the run (planner.climb_from "highest")

  Impl(const PlannerParams& p, const FollowerParams& f)
      : pp(p),
        fp(f),
        centring(PathCentringParams{p.centre_shift, p.centre_enough, p.revalidate_distance, f.turn_in_place_deg,
                                     p.turn_clearance}),
        graph(std::max(p.connect_radius, 0.5)),
        follower(f) {}

  Eigen::Vector3d robotPoint(const Pose& robot) const {
    return robot.position + Eigen::Vector3d(0.0, 0.0, sensor_height);
  }

  bool blacklisted(const Eigen::Vector3d& p) const {
    const double r2 = pp.blacklist_radius * pp.blacklist_radius;
    return std::any_of(blacklist.begin(), blacklist.end(),
                       [&](const Eigen::Vector3d& b) { return (b - p).squaredNorm() <= r2; });
  }
  bool open(int n) const {
    return gain[static_cast<size_t>(n)] > 0.0 && !visited[static_cast<size_t>(n)] && !blacklisted(graph.position(n));
  }
  bool skipped(int n, double t) const {
    const auto it = skip_until.find(n);
    return it != skip_until.end() && t < it->second;
  }

  void growMemory() {
    const size_t n = static_cast<size_t>(graph.size());
    gain.resize(n, 0.0);
    visited.resize(n, 0);
  }

  void setGain(int node, double g) {
    gain[static_cast<size_t>(node)] = g;
    if (g > 0.0)
      frontiers.insert(node);
    else
      frontiers.erase(node);
  }

  void abandonGoal() {
    int n = 0;
    const double r2 = pp.blacklist_radius * pp.blacklist_radius;
    for (const auto& l : lifted)
      if ((l.first - goal_pos).squaredNorm() <= r2) n = std::max(n, l.second);
    blacklist.push_back(goal_pos);
    tries.push_back(n);
    ++abandoned;
    clearGoal();
  }

  // Only frontiers beside abandoned goals are left: lift the entries that may still be
  // retried (once per stuck_time). True when any was lifted.
  bool liftBlacklist(double time_s) {
    if (time_s - last_lift < pp.stuck_time) return false;
    bool any = false;
    for (size_t k = 0; k < blacklist.size();) {
      if (tries[k] < pp.retry_abandoned) {
        lifted.emplace_back(blacklist[k], tries[k] + 1);
        blacklist.erase(blacklist.begin() + static_cast<long>(k));
        tries.erase(tries.begin() + static_cast<long>(k));
        any = true;
      } else {
        ++k;
      }
    }
    if (any) last_lift = time_s;
    return any;
  }

  void clearGoal() {
    has_goal = false;
    goal_node = -1;
    path.clear();
    follower.clear();
  }

  // Roadmap nodes the robot can start from, with the straight-line cost to each:
  // those within connect_radius that the check accepts (or that are within
  // merge_radius). When none of them leads anywhere (the view cannot confirm the
  // robot's surroundings, or only an isolated root was added), the nearest
  // connected nodes are trusted by proximity, so that relocation still works.
  // checked: set to whether a start was accepted by the check (not only by proximity).
  std::vector<PathStart> starts(const Eigen::Vector3d& rp, const EdgeCheck& check, const Rect& area,
                                bool* checked = nullptr) const {
    std::vector<PathStart> out;
    if (checked) *checked = false;
    if (graph.empty()) return out;
    const auto near = graph.within(rp, pp.connect_radius);
    bool connected = false;
    int tried = 0;
    for (int id : near) {
      if (tried++ >= pp.max_connections) break;
      const Eigen::Vector3d& q = graph.position(id);
      const bool in = inRect(area, rp) && inRect(area, q);
      const bool ok = in && (check(rp, q) || ((q - rp).norm() <= pp.merge_radius && check(q, q)));
      if (!ok) continue;
      out.push_back({id, (q - rp).norm()});
      connected |= !graph.arcs(id).empty();
    }
    if (checked) *checked = !out.empty();
    if (connected) return out;
    // The view refuses the straight line from the robot (its footprint touches a
    // flagged cell): accept nodes that are valid and reached by a line that is
    // clear outside a small disc around the robot; else trust proximity.
    for (int pass = 0; pass < 2 && !connected; ++pass) {
      for (int id : near) {
        if (graph.arcs(id).empty()) continue;
        const Eigen::Vector3d& q = graph.position(id);
        if (pass == 0) {
          Eigen::Vector3d a = rp, b = q;
          if (!(inRect(area, rp) && inRect(area, q) && check(q, q))) continue;
          if (clipOutside(a, b, rp, std::min(pp.goal_reached, 0.5)) && !check(a, b)) continue;
        }
        out.push_back({id, (q - rp).norm()});
        connected = true;
        if (static_cast<int>(out.size()) >= pp.max_connections) break;
      }
    }
    if (connected) return out;
    // Nothing connected within connect_radius: the nearest connected node anywhere.
    int best = -1;
    double best_d = kInf;
    for (int id = 0; id < graph.size(); ++id) {
      const double d = (graph.position(id) - rp).norm();
      if (!graph.arcs(id).empty() && d < best_d) best_d = d, best = id;
    }
    if (best >= 0) out.push_back({best, best_d});
    if (out.empty()) {
      const int id = graph.nearest(rp);
      out.push_back({id, (graph.position(id) - rp).norm()});
    }
    return out;
  }

  // Greedy shortcutting inside the checkable area: from each point, jump to the
  // farthest of the next shortcut_max_skip points that a straight edge reaches.
  // Points flagged in `keep` (a door run's) are never jumped over.
  std::vector<Eigen::Vector3d> shortcut(const std::vector<Eigen::Vector3d>& pts, const std::vector<char>& keep,
                                        const EdgeCheck& check, const Rect& area) {
    if (pts.size() < 3 || pp.shortcut_max_skip < 2) return pts;
    std::vector<Eigen::Vector3d> out{pts.front()};
    size_t i = 0;
    while (i + 1 < pts.size()) {
      size_t next = i + 1;
      if (inRect(area, pts[i])) {
        size_t far = std::min(pts.size() - 1, i + static_cast<size_t>(pp.shortcut_max_skip));
        for (size_t m = i + 1; m < far; ++m)
          if (keep[m]) far = m;
        for (size_t j = far; j >= i + 2; --j) {
          if (!inRect(area, pts[j])) continue;
          ++stats.edge_checks;
          if (check(pts[i], pts[j])) {
            next = j;
            break;
          }
        }
      }
      out.push_back(pts[next]);
      i = next;
    }
    return out;
  }

  // A* to `goal`; roadmap edges on the first revalidate_distance of the path
  // that the current view finds blocked are removed and the search repeated (a
  // few times at most). Farther edges are left alone: the map there is seen
  // from afar (grazing rays can erode a floor) and they are checked again on approach.
  PathSearch planTo(int goal, const std::vector<PathStart>& st, const EdgeCheck& check, const Rect& area,
                    const Eigen::Vector3d& rp) {
    PathSearch s;
    const double protect = std::min(pp.goal_reached, 0.5);
    for (int attempt = 0; attempt < 4; ++attempt) {
      s = astar(graph, st, goal);
      if (!s.found()) return s;
      bool blocked = false;
      double along = 0.0;
      size_t run_end = 0;
      for (size_t k = 0; k + 1 < s.nodes.size() && along < pp.revalidate_distance; ++k) {
        const Eigen::Vector3d& a = graph.position(s.nodes[k]);
        const Eigen::Vector3d& b = graph.position(s.nodes[k + 1]);
        along += (b - a).norm();
        if (!inRect(area, a) || !inRect(area, b)) continue;
        if (driven.count(edgeKey(s.nodes[k], s.nodes[k + 1]))) continue;  // the robot has been along it
        // Next to the robot the view often refuses what the robot stands on (its
        // footprint touches a cell flagged near an obstacle): check only the part
        // of the edge outside a small disc around the robot.
        Eigen::Vector3d a2 = a, b2 = b;
        if (!clipOutside(a2, b2, rp, protect)) continue;
        ++stats.edge_checks;
        if (!check(a2, b2)) {
          graph.removeEdge(s.nodes[k], s.nodes[k + 1]);
          removed.emplace_back(s.nodes[k], s.nodes[k + 1]);
          ++stats.edges_removed;
          blocked = true;
          // One run per door: the edges up to where a run just added ends are not tried.
          if (pp.door_runs && centring.active() && k >= run_end) run_end = addDoorRun(s.nodes, k, check);
        }
      }
      // Where the path turns by more than the follower's turn_in_place_deg the robot
      // turns on the spot: that node needs the turning circle (a zero-length check),
      // not only the body along the edges; else the edge out of the turn goes.
      along = 0.0;
      for (size_t k = 1; k + 1 < s.nodes.size() && along < pp.revalidate_distance; ++k) {
        const Eigen::Vector3d& a = graph.position(s.nodes[k - 1]);
        const Eigen::Vector3d& b = graph.position(s.nodes[k]);
        const Eigen::Vector3d& c = graph.position(s.nodes[k + 1]);
        along += (b - a).norm();
        if (!turnsInPlace(a, b, c, fp.turn_in_place_deg)) continue;
        if (!inRect(area, b) || (b - rp).head<2>().norm() <= protect) continue;
        ++stats.edge_checks;
        // With centring, the robot turns where the waypoint moves to.
        if (!check(b, b) && !(centring.active() && centring.centred(a, b, c, true, check, stats.edge_checks) != b)) {
          graph.removeEdge(s.nodes[k], s.nodes[k + 1]);
          removed.emplace_back(s.nodes[k], s.nodes[k + 1]);
          ++stats.edges_removed;
          blocked = true;
          break;
        }
      }
      if (!blocked) return s;
    }
    return astar(graph, st, goal);
  }

  // planner.door_runs: the refused edge nodes[k]-nodes[k+1] passes a door; the straight
  // run through it along its axis joins the path's nodes before and past it (two new
  // roadmap nodes), if its edges pass the check. Returns the index in `nodes` where the
  // run ends (0: none added).
  std::size_t addDoorRun(const std::vector<int>& nodes, std::size_t k, const EdgeCheck& check) {
    std::vector<Eigen::Vector3d> pts;
    pts.reserve(nodes.size());
    for (int n : nodes) pts.push_back(graph.position(n));
    const auto run = centring.doorRun(pts, k, check, stats.edge_checks);
    if (!run) return 0;
    // A run already through this door (its ends within 0.1 m of these, either way round)
    // is joined instead of a second one, if the edges to it pass.
    std::vector<int> ids;
    for (const Eigen::Vector3d& v : run->via) {
      int id = -1;
      for (int n : graph.within(v, 0.1))
        if (door_nodes.count(n)) id = n;
      ids.push_back(id);
    }
    const int from = nodes[run->from], to = nodes[run->to];
    if (ids.front() >= 0 && ids.back() >= 0 && graph.hasEdge(ids.front(), ids.back())) {
      stats.edge_checks += 2;
      if (check(graph.position(from), graph.position(ids.front())) &&
          check(graph.position(ids.back()), graph.position(to))) {
        graph.addEdge(from, ids.front());
        graph.addEdge(ids.back(), to);
        ++stats.door_runs;
        return run->to;
      }
    }
    int prev = from;
    for (const Eigen::Vector3d& v : run->via) {
      const int id = graph.addNode(v);
      door_nodes.insert(id);
      graph.addEdge(prev, id);
      prev = id;
    }
    graph.addEdge(prev, to);
    growMemory();
    ++stats.door_runs;
    return run->to;
  }

  // A remembered frontier node is still one the robot can stand on: the turning circle
  // at it, or with `body` (frontier_check) the body along one of its roadmap edges.
  bool frontierValid(int n, const EdgeCheck& check, bool body) {
    const Eigen::Vector3d& q = graph.position(n);
    ++stats.edge_checks;
    if (check(q, q)) return true;
    if (!body) return false;
    for (const Arc& a : graph.arcs(n)) {
      const Eigen::Vector3d d = q - graph.position(a.to);
      const double len = d.head<2>().norm();
      if (len < 1e-6) continue;
      ++stats.edge_checks;
      // A short edge ending at q: the body at q heading along the arc.
      if (check(q - d * (0.01 / len), q)) return true;
    }
    return false;
  }

  void update(const WindowResult& window, const EdgeCheck& check, const Rect& area, double sensor_h,
              const Pose& robot, double time_s) {
    sensor_height = sensor_h;
    stats = PlannerStats{};
    const Eigen::Vector3d rp = robotPoint(robot);
    if (!std::isfinite(anchor.x())) anchor = start_pos = rp, anchor_t = time_s;
    if ((rp - anchor).head<2>().norm() >= pp.progress_distance) anchor = rp, anchor_t = time_s;
    if ((rp - start_pos).head<2>().norm() >= pp.progress_distance) moved = true;
    if (!ever_reachable) anchor_t = time_s;  // the clock runs from the first goal or reachable frontier
    highest_z = std::max(highest_z, rp.z());
    const double climb_ref = pp.climb_from == "robot" ? rp.z() : highest_z;

    // 1. Roadmap.
    RoadmapMergeParams mp;
    mp.merge_radius = pp.merge_radius;
    mp.connect_radius = pp.connect_radius;
    mp.max_connections = pp.max_connections;
    const RoadmapMerge merged = graph.merge(window, check, area, mp);
    growMemory();
    stats.nodes_added = static_cast<long>(merged.added.size());
    stats.edges_added = merged.edges_added;
    stats.edge_checks += merged.edge_checks;

    // 2. Frontier memory: every roadmap node this window evaluated takes the
    // window's gain (the best of the window nodes merged onto it); 0 if none was a frontier.
    std::vector<std::pair<int, double>> evaluated;  // (roadmap node, gain)
    evaluated.reserve(merged.node_of.size());
    for (int id : merged.node_of) evaluated.emplace_back(id, 0.0);
    for (const Frontier& f : window.frontiers) {
      if (!(f.gain > 0.0)) continue;
      int id = (f.node >= 0 && static_cast<size_t>(f.node) < merged.node_of.size())
                   ? merged.node_of[static_cast<size_t>(f.node)]
                   : graph.nearest(f.position, pp.merge_radius);
      if (id < 0) {  // a frontier outside the window's node list: keep it as an isolated node
        id = graph.addNode(f.position);
        growMemory();
      }
      evaluated.emplace_back(id, f.gain);
    }
    std::sort(evaluated.begin(), evaluated.end());
    local.clear();
    for (size_t k = 0; k < evaluated.size();) {
      const int id = evaluated[k].first;
      double g = 0.0;
      for (; k < evaluated.size() && evaluated[k].first == id; ++k) g = std::max(g, evaluated[k].second);
      setGain(id, g);
      if (g > 0.0) local.push_back(id);
    }
    // Standing on a frontier node: what is left there is not visible from there.
    for (int id : graph.within(rp, pp.goal_reached)) visited[static_cast<size_t>(id)] = 1;

    // Frontier nodes the current view refuses (a wall seen since they were
    // sampled into unknown space) are no frontiers any more. Only those within
    // frontier_check_range of the robot are judged (see PlannerParams).
    std::vector<int> invalid;
    const double check_r2 = pp.frontier_check_range > 0.0 ? pp.frontier_check_range * pp.frontier_check_range : kInf;
    const bool body_check = pp.frontier_check == "body";
    for (int n : frontiers) {
      const Eigen::Vector3d& q = graph.position(n);
      if (!inRect(area, q) || (q - rp).head<2>().squaredNorm() > check_r2) continue;
      if (!frontierValid(n, check, body_check)) invalid.push_back(n);
    }
    for (int n : invalid) setGain(n, 0.0);
    if (!invalid.empty())
      local.erase(std::remove_if(local.begin(), local.end(), [&](int n) { return gain[static_cast<size_t>(n)] <= 0.0; }),
                  local.end());
    stats.frontiers_dropped = static_cast<long>(invalid.size());

    // 3. Goal selection. Utility of a frontier node n (DSVP/NBVP-like):
    //      U(n) = gain(n) * exp(-path_cost_weight * L(n)),
    //    L(n) = roadmap path length from the robot (straight line to a start node,
    //    then shortest path). Local frontiers first; none left -> the best
    //    remembered one anywhere (relocation). The current goal is kept unless
    //    a candidate beats its utility by switch_ratio.
    // Up to three goals per cycle: one whose path turns out blocked is skipped
    // for stuck_time (else the detector re-adds the edge, the goal is chosen
    // again and the robot never moves), and the next best one is tried.
    // An update without a tree is one between windows (a window's tree holds its root).
    const bool choose = !window.nodes.empty() || pp.goal_between_windows;
    long remaining = 0;
    const auto countOpen = [&] {
      return static_cast<long>(std::count_if(frontiers.begin(), frontiers.end(), [&](int n) { return open(n); }));
    };
    for (int round = 0; round < 3; ++round) {
      bool planned_out = false;
      const std::vector<PathStart> st = starts(rp, check, area);
      const bool goal_open = has_goal && goal_node >= 0 && open(goal_node);
      // Local phase: Dijkstra only until the local frontiers (and the current goal) are settled.
      std::vector<int> targets;
      for (int n : local)
        if (open(n) && !skipped(n, time_s)) targets.push_back(n);
      stats.local_frontiers = static_cast<long>(targets.size());
      if (goal_open) targets.push_back(goal_node);
      // planner.climb_first: a frontier's tier by its height against climb_ref (climb_from):
      // 2 more than climb_first above it, 1 within climb_first of it, 0 lower. Only the
      // highest tier with an open reachable frontier is chosen from: tier 2 from the
      // whole roadmap at once (climb), tier 1 local first, as tier 0 (the level stood on
      // before the levels below). Off, every frontier is tier 0.
      const auto tier = [&](int n) {
        if (!(pp.climb_first > 0.0)) return 0;
        const double z = graph.position(n).z();
        return z > climb_ref + pp.climb_first ? 2 : z > climb_ref - pp.climb_first ? 1 : 0;
      };
      // The tiers need every frontier's reachability: then the search covers the whole
      // roadmap at once (the local one's distances are the same, only settled sooner).
      const bool whole = pp.climb_first > 0.0 && choose && !st.empty() &&
                         std::any_of(frontiers.begin(), frontiers.end(), [&](int n) { return open(n) && tier(n) > 0; });
      ShortestPaths sp;
      if (whole)
        sp = dijkstra(graph, st);
      else if (!targets.empty() && !st.empty())
        sp = dijkstra(graph, st, targets);
      auto reachable = [&](int n) {
        return static_cast<size_t>(n) < sp.dist.size() && sp.dist[static_cast<size_t>(n)] < kInf;
      };
      // A frontier a goal may be chosen from: open, not skipped this cycle, reachable.
      auto candidate = [&](int n) { return open(n) && !skipped(n, time_s) && reachable(n); };
      auto utility = [&](int n) {
        return gain[static_cast<size_t>(n)] * std::exp(-pp.path_cost_weight * sp.dist[static_cast<size_t>(n)]);
      };
      int top = 0;
      if (whole)
        for (int n : frontiers)
          if (candidate(n)) top = std::max(top, tier(n));
      auto best_of = [&](const auto& nodes) {
        int best = -1;
        double best_u = -1.0;
        for (int n : nodes) {
          if (!candidate(n) || tier(n) < top) continue;
          const double u = utility(n);
          if (u > best_u) best_u = u, best = n;  // ties: the lowest node index
        }
        return best;
      };
      // Relocation by fresh gains (planner.relocation_gain "fresh"): the candidates of
      // best_of in order of stored utility (ties: lower index); each one's gain is
      // recomputed and stored, until the next stored utility cannot beat the best fresh
      // one, or fresh_gain_max were recomputed. -1 when none keeps a gain.
      auto best_fresh = [&] {
        std::vector<std::pair<double, int>> cand;  // (-stored utility, node)
        for (int n : frontiers)
          if (candidate(n) && tier(n) >= top) cand.emplace_back(-utility(n), n);
        std::sort(cand.begin(), cand.end());
        int best = -1;
        double best_u = 0.0;
        long done = 0;
        for (const auto& [neg_u, n] : cand) {
          if (done >= pp.fresh_gain_max || (best >= 0 && -neg_u <= best_u)) break;
          setGain(n, fresh_gain(graph.position(n)));
          ++done;
          if (gain[static_cast<size_t>(n)] > 0.0 && utility(n) > best_u) best_u = utility(n), best = n;
        }
        stats.fresh_gains += done;
        return best;
      };
      const auto relocate = [&] {
        return fresh_gain && pp.relocation_gain == "fresh" ? best_fresh() : best_of(frontiers);
      };
      int best = top == 2 ? best_of(frontiers) : best_of(local);
      // Relocation: the whole roadmap. Skipped while a relocation goal is still open
      // and reachable: remembered frontiers only ever lose gain, new ones are local.
      const bool keep_relocating = goal_open && reachable(goal_node) && tier(goal_node) >= top;
      // Between windows (no tree) nothing new is chosen unless goal_between_windows:
      // the current goal is kept, and once it is gone the next window chooses.
      const bool hold = keep_relocating || !choose;
      if (best < 0 && !hold && !st.empty() && !frontiers.empty()) {
        if (!whole) sp = dijkstra(graph, st);
        best = relocate();
      }
      remaining = countOpen();
      // Open frontiers but none reachable: the removed edges may have been refused
      // by a transient view (once per stuck_time); stuck handling covers real blocks.
      if (best < 0 && !hold && remaining > 0 && !removed.empty() && time_s - last_restore >= pp.stuck_time) {
        for (const auto& e : removed) stats.edges_restored += graph.addEdge(e.first, e.second);
        removed.clear();
        last_restore = time_s;
        sp = dijkstra(graph, st);
        best = relocate();
      }
      // Nothing open is left (retry_when_unreachable: nothing open that the roadmap
      // reaches) but frontiers beside abandoned goals: try those goals again.
      if (best < 0 && !hold && (remaining == 0 || pp.retry_when_unreachable) && !st.empty() && !blacklist.empty() &&
          std::any_of(frontiers.begin(), frontiers.end(), [&](int n) { return !visited[static_cast<size_t>(n)]; }) &&
          liftBlacklist(time_s)) {
        sp = dijkstra(graph, st);
        best = relocate();
        remaining = countOpen();
        ++stats.blacklist_lifts;
      }
      stats.frontiers_remembered = remaining;

      int chosen = best;
      if (goal_open && reachable(goal_node) && tier(goal_node) >= top) {
        if (best < 0 || best == goal_node || !(utility(best) > pp.switch_ratio * utility(goal_node))) chosen = goal_node;
      }
      if (chosen != goal_node || !has_goal) {
        clearGoal();
        if (chosen >= 0) {
          has_goal = true;
          goal_node = chosen;
          goal_pos = graph.position(chosen);
          best_euclid = kInf;
          best_remaining = kInf;
          last_progress = time_s;
          ++stats.goal_changes;
        }
      }

      stats.relocating = has_goal && !std::binary_search(local.begin(), local.end(), goal_node);

      // 4. Path to the goal.
      if (has_goal) {
        const PathSearch s = planTo(goal_node, st, check, area, rp);
        if (!s.found()) {  // unreachable after blocked edges were removed: skip it for a while
          skip_until[goal_node] = time_s + pp.stuck_time;
          clearGoal();
          planned_out = true;
        } else {
          std::vector<Eigen::Vector3d> pts{rp};
          std::vector<char> keep{0};
          // Nodes the robot already stands at (within merge_radius) are not driven to,
          // nor anything before the last of them: replanned every cycle, such a node is
          // often just behind the robot, or the path leaves it and comes back to it, and
          // turning back each time made the robot spin or shuttle between two nodes for
          // minutes (corridor, DSVP, 1800 s).
          size_t from = 0;
          for (size_t k = 0; k + 1 < s.nodes.size(); ++k)
            if ((graph.position(s.nodes[k]) - rp).head<2>().norm() <= pp.merge_radius) from = k + 1;
          for (size_t k = from; k < s.nodes.size(); ++k) {
            pts.push_back(graph.position(s.nodes[k]));
            keep.push_back(static_cast<char>(door_nodes.count(s.nodes[k])));
          }
          path = shortcut(pts, keep, check, area);
          if (centring.active()) centring.centrePath(path, check, area, robot.yaw, stats.edge_checks);
          follower.setPath(path);
          stats.path_length = s.cost;
        }
      }
      if (!planned_out) break;
    }

    // 5. Termination (honest end). Complete: no frontier left that the roadmap
    // reaches from the robot, for complete_time (the first scans of a run give no
    // tree yet: one hit does not make a voxel occupied), or stuck_time when
    // unreachable ones are left (blocked edges are restored once per stuck_time).
    // Stuck: frontiers reachable but no progress_distance of motion for
    // no_progress_time (their goals abandoned, skipped, or the robot held). A robot
    // that never moved is complete only if it never had a reachable frontier.
    const bool no_progress = time_s - anchor_t >= pp.no_progress_time;
    if (graph.empty() || (has_goal && !no_progress)) {
      idle_timing = false;
      status = PlannerStatus::Exploring;
      reason.clear();
      if (has_goal) ever_reachable = true;
      return;
    }
    count(rp, check, area);
    ever_reachable |= counts.reachable > 0;
    if (!idle_timing) idle_timing = true, idle_since = time_s;
    status = PlannerStatus::Exploring;
    reason.clear();
    const std::string left = std::to_string(counts.left) + " frontier node(s) left, " +
                             std::to_string(counts.reachable) + " reachable, " + std::to_string(counts.abandoned) +
                             " beside abandoned goals; " + std::to_string(abandoned) + " goal(s) abandoned";
    if (counts.reachable > 0) {
      if (no_progress) {
        status = PlannerStatus::Stuck;
        reason = "no progress for " + std::to_string(long(std::lround(time_s - anchor_t))) + " s: " + left;
      }
    } else if (!moved && ever_reachable) {
      if (no_progress) {  // its frontiers went without it moving: not a finished exploration
        status = PlannerStatus::Stuck;
        reason = "never moved from the start; no reachable frontier left: " + left;
      }
    } else if (time_s - idle_since >= (counts.left == 0 ? pp.complete_time : pp.stuck_time)) {
      // Frontiers left but none reachable, and no edge out of the robot's own spot
      // passes the check (its tree is the root alone): the robot is boxed in, and what
      // it cannot reach says nothing about the world.
      if (counts.left > 0 && !counts.checked_start) {
        status = PlannerStatus::Stuck;
        reason = "boxed in: no roadmap edge out of the robot's spot passes the view's check; " + left;
        return;
      }
      // Frontiers left, none reachable, and the roadmap no longer leads back to where
      // the run started (the edges around the robot were refused one by one as it tried
      // its goals): the robot is stranded on a scrap of the roadmap, not done. Stuck once
      // it has made no progress for no_progress_time (garage, DSVP seed 3: standing
      // from 215 s with 1614 frontier nodes left, it ended complete at 234 s).
      if (counts.left > 0 && !counts.start_reachable) {
        if (no_progress) {
          status = PlannerStatus::Stuck;
          reason = "stranded: the roadmap from the robot no longer reaches the start; " + left;
        }
        return;
      }
      // Frontiers left that the roadmap reaches only over edges the view refused on the
      // way (the detector's tree passed them; the body check with what the robot has seen
      // since did not): a passage too narrow for the checked body, not a finished map
      // (office, DSVP seed 1: 11 frontier nodes in a room behind an 0.8 m door, which
      // ended `complete` at 55 s).
      if (counts.behind_refused > 0) {
        status = PlannerStatus::Stuck;
        reason = "blocked: " + std::to_string(counts.behind_refused) +
                 " frontier node(s) lie beyond roadmap edges the view's check refused; " + left;
        return;
      }
      status = PlannerStatus::Complete;
      if (!ever_reachable)
        reason = "nothing to explore from the start: no reachable frontier was ever found (" + left + ")";
      else if (counts.left == 0)
        reason = "no frontier left";
      else
        reason = "no reachable frontier left: " + left;
    }
  }

  // Frontier counts of the roadmap now: left (not visited), reachable from the
  // robot (full Dijkstra from its start nodes), beside abandoned goals.
  void count(const Eigen::Vector3d& rp, const EdgeCheck& check, const Rect& area) {
    counts = FrontierCounts{};
    const std::vector<PathStart> st = starts(rp, check, area, &counts.checked_start);
    const ShortestPaths sp = st.empty() ? ShortestPaths{} : dijkstra(graph, st);
    const int home = graph.nearest(start_pos);
    counts.start_reachable =
        home >= 0 && static_cast<size_t>(home) < sp.dist.size() && sp.dist[static_cast<size_t>(home)] < kInf;
    // Where the roadmap would lead with the refused edges back (a flood fill; nothing
    // is changed).
    std::vector<char> refused_reach;
    if (!removed.empty() && !st.empty()) {
      std::vector<std::vector<int>> extra(static_cast<size_t>(graph.size()));
      for (const auto& [a, b] : removed) {
        extra[static_cast<size_t>(a)].push_back(b);
        extra[static_cast<size_t>(b)].push_back(a);
      }
      refused_reach.assign(static_cast<size_t>(graph.size()), 0);
      std::vector<int> todo;
      const auto visit = [&](int v) {
        if (!refused_reach[static_cast<size_t>(v)]) refused_reach[static_cast<size_t>(v)] = 1, todo.push_back(v);
      };
      for (const PathStart& s : st) visit(s.node);
      while (!todo.empty()) {
        const int u = todo.back();
        todo.pop_back();
        for (const Arc& a : graph.arcs(u)) visit(a.to);
        for (int v : extra[static_cast<size_t>(u)]) visit(v);
      }
    }
    for (int n : frontiers) {
      if (visited[static_cast<size_t>(n)]) continue;
      ++counts.left;
      const bool reach = static_cast<size_t>(n) < sp.dist.size() && sp.dist[static_cast<size_t>(n)] < kInf;
      counts.reachable += reach;
      counts.behind_refused += !reach && !refused_reach.empty() && refused_reach[static_cast<size_t>(n)];
      counts.abandoned += blacklisted(graph.position(n));
    }
  }

  // The part of segment a-b outside the disc (x,y) of radius r around c, in
  // place; false when nothing is left. The segment's inside part is one interval.
  static bool clipOutside(Eigen::Vector3d& a, Eigen::Vector3d& b, const Eigen::Vector3d& c, double r) {
    const Eigen::Vector2d d = (b - a).head<2>(), f = (a - c).head<2>();
    const double A = d.squaredNorm(), B = 2.0 * f.dot(d), C = f.squaredNorm() - r * r;
    const double disc = B * B - 4.0 * A * C;
    if (A < 1e-12) return C > 0.0;
    if (disc <= 0.0) return true;  // the line misses the disc
    const double t0 = (-B - std::sqrt(disc)) / (2.0 * A), t1 = (-B + std::sqrt(disc)) / (2.0 * A);
    if (t1 <= 0.0 || t0 >= 1.0) return true;   // the disc lies beyond an end
    if (t0 <= 0.0 && t1 >= 1.0) return false;  // all inside
    const Eigen::Vector3d a0 = a, ab = b - a;
    if (t0 <= 0.0) {
      a = a0 + t1 * ab;  // a inside: keep [t1, 1]
    } else if (t1 >= 1.0) {
      b = a0 + t0 * ab;  // b inside: keep [0, t0]
    }  // else the disc cuts the middle: check the whole edge
    return true;
  }

  static std::pair<int, int> edgeKey(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

  // Records the roadmap nodes the robot passes (within merge_radius): consecutive
  // ones are joined by a "driven" edge, proven traversable by the robot itself.
  void markDriven(const Eigen::Vector3d& rp) {
    if ((rp - last_mark).squaredNorm() < 0.25 * 0.25) return;  // every 0.25 m of motion
    last_mark = rp;
    const int n = graph.nearest(rp, pp.merge_radius);
    if (n < 0 || n == last_visited) return;
    if (last_visited >= 0 && (graph.position(n) - graph.position(last_visited)).norm() <= pp.connect_radius) {
      graph.addEdge(n, last_visited);
      driven.insert(edgeKey(n, last_visited));
    }
    last_visited = n;
  }

  VelocityCommand command(const Pose& robot, double time_s) {
    const Eigen::Vector3d rp = robotPoint(robot);
    markDriven(rp);
    VelocityCommand c = steer(robot, rp, time_s);
    // A vehicle pressed against a wall can neither drive nor turn on the spot
    // (its corners stick out of the footprint): back off, then carry on.
    if (time_s < recover_until) return {recover_dir * pp.recovery_speed, 0.0};
    if (recovering) recovering = false, recovery_moved = (rp - recover_from).head<2>().norm();
    const bool moving_cmd = std::abs(c.forward) > 1e-3 || std::abs(c.yaw_rate) > 1e-3;
    const bool moved = (rp - wedge_pos).head<2>().norm() > 0.05 || std::abs(wrapAngle(robot.yaw - wedge_yaw)) > 0.05;
    if (!moving_cmd || moved) {
      wedge_pos = rp;
      wedge_yaw = robot.yaw;
      wedge_since = time_s;
    } else if (time_s - wedge_since >= pp.wedge_time) {
      recover_until = time_s + pp.recovery_time;
      ++recoveries;
      wedge_since = recover_until;
      // The last one got less than a quarter of its way (held or only let creep): the other way.
      if (pp.recovery_flip && recovery_moved < 0.25 * pp.recovery_speed * pp.recovery_time) recover_dir = -recover_dir;
      recover_from = rp;
      recovering = true;
      onWedged(robot, rp, time_s);
      return {recover_dir * pp.recovery_speed, 0.0};
    }
    return c;
  }

  // The vehicle could not drive on, whatever the view says (an obstacle it does
  // not show): the roadmap edges leading ahead from the nearest node go, and the
  // wedge_abandon-th wedge of the run, and every one after it, abandons the goal (PlannerParams).
  // They go with the view's refusals (`removed`), restored with them when nothing is
  // reachable: a wedge is often the approach, not the edge (corridor, Ada, seed 10 with
  // terrain.tall_neighbour_is_step false: wedged turning back at a door, the robot lost the
  // edge it had just driven in on, the room's roadmap was cut off and the run ended
  // stranded at 263 s).
  void onWedged(const Pose& robot, const Eigen::Vector3d& rp, double time_s) {
    const Eigen::Vector2d heading(std::cos(robot.yaw), std::sin(robot.yaw));
    for (int u : graph.within(rp, pp.merge_radius + 0.5)) {
      std::vector<int> ahead;
      for (const Arc& e : graph.arcs(u)) {
        const Eigen::Vector2d d = (graph.position(e.to) - rp).head<2>();
        if (d.norm() > 1e-6 && d.normalized().dot(heading) > std::cos(kPi / 4)) ahead.push_back(e.to);
      }
      for (int v : ahead) {
        if (graph.removeEdge(u, v)) removed.emplace_back(u, v);
        driven.erase(edgeKey(u, v));
        ++stats.edges_removed;
      }
    }
    if (has_goal && ++wedges >= pp.wedge_abandon && pp.wedge_abandon > 0) abandonGoal();
    (void)time_s;
  }

  VelocityCommand steer(const Pose& robot, const Eigen::Vector3d& rp, double time_s) {
    if (!has_goal) return {};
    const double euclid = (rp - goal_pos).norm();
    if (euclid <= pp.goal_reached) {
      visited[static_cast<size_t>(goal_node)] = 1;
      clearGoal();
      return {};
    }
    const double rem = follower.active() ? follower.remaining(robot) : euclid;
    bool progress = false;
    if (euclid < best_euclid - pp.stuck_progress || best_euclid == kInf) best_euclid = euclid, progress = true;
    if (rem < best_remaining - pp.stuck_progress || best_remaining == kInf) best_remaining = rem, progress = true;
    if (progress) last_progress = time_s;
    if (time_s - last_progress >= pp.stuck_time) {
      abandonGoal();
      return {};
    }
    return follower.command(robot);
  }
};

ExplorationPlanner::ExplorationPlanner(const PlannerParams& planner, const FollowerParams& follower)
    : impl_(std::make_unique<Impl>(planner, follower)) {}
ExplorationPlanner::~ExplorationPlanner() = default;
ExplorationPlanner::ExplorationPlanner(ExplorationPlanner&&) noexcept = default;
ExplorationPlanner& ExplorationPlanner::operator=(ExplorationPlanner&&) noexcept = default;

void ExplorationPlanner::update(const WindowResult& window, const LocalView& view, const Pose& robot, double time_s) {
  const EdgeCheck check = [&view](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return view.edgeTraversable(a, b);
  };
  impl_->update(window, check, view.area(), view.params().sensor_height, robot, time_s);
}

void ExplorationPlanner::update(const WindowResult& window, const EdgeCheck& check, const Rect& checkable,
                                double sensor_height, const Pose& robot, double time_s) {
  impl_->update(window, check, checkable, sensor_height, robot, time_s);
}

void ExplorationPlanner::setFreshGain(GainFn fn) { impl_->fresh_gain = std::move(fn); }
void ExplorationPlanner::setClearance(ClearanceFn fn) { impl_->centring.setClearance(std::move(fn)); }

VelocityCommand ExplorationPlanner::command(const Pose& robot, double time_s, double /*dt*/) {
  return impl_->command(robot, time_s);
}

PlannerStatus ExplorationPlanner::status() const { return impl_->status; }
const std::string& ExplorationPlanner::statusReason() const { return impl_->reason; }
const FrontierCounts& ExplorationPlanner::frontierCounts() const { return impl_->counts; }
std::vector<Eigen::Vector3d> ExplorationPlanner::frontiersLeft() const {
  std::vector<Eigen::Vector3d> out;
  for (int n : impl_->frontiers)
    if (!impl_->visited[static_cast<size_t>(n)]) out.push_back(impl_->graph.position(n));
  return out;
}
const std::vector<Eigen::Vector3d>& ExplorationPlanner::path() const { return impl_->path; }
bool ExplorationPlanner::hasGoal() const { return impl_->has_goal; }
Eigen::Vector3d ExplorationPlanner::goal() const { return impl_->goal_pos; }
long ExplorationPlanner::goalsAbandoned() const { return impl_->abandoned; }
const std::vector<Eigen::Vector3d>& ExplorationPlanner::roadmapNodes() const { return impl_->graph.positions(); }
const std::vector<std::pair<int, int>>& ExplorationPlanner::roadmapEdges() const { return impl_->graph.edges(); }
const PlannerStats& ExplorationPlanner::stats() const { return impl_->stats; }
long ExplorationPlanner::recoveries() const { return impl_->recoveries; }
const std::vector<Eigen::Vector3d>& ExplorationPlanner::blacklist() const { return impl_->blacklist; }
double ExplorationPlanner::rememberedGain(int node) const {
  return node >= 0 && node < impl_->graph.size() ? impl_->gain[static_cast<size_t>(node)] : 0.0;
}

}  // namespace explore
