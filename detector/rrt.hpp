#pragma once
// The RRT core shared by both detectors (same tree, steer, edge check, gain and
// counters; only the window and the sampling strategy differ, so that the
// comparison of Ada against DSVP measures the sampling strategy alone).
#include "detector/frontier_detector.hpp"
#include "detector/gain.hpp"
#include "detector/kdtree.hpp"
#include "detector/local_view.hpp"
#include "detector/window_geometry.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>
#include <vector>

namespace explore {

// Tree of (x, y, z) nodes, z = surface + sensor height; nearest via NearestGrid3.
class RrtTree {
 public:
  // grid_cell: bucket side of the nearest-neighbour grid (speed only, never the result).
  explicit RrtTree(double grid_cell = 2.0) : nearest_(grid_cell) {}
  void clear();
  int add(const Eigen::Vector3d& p, int parent);
  // Nearest node (3D Euclidean), -1 when empty.
  int nearest(const Eigen::Vector3d& q) const { return nearest_.nearest(q); }
  std::size_t size() const { return nodes_.size(); }
  bool empty() const { return nodes_.empty(); }
  const Eigen::Vector3d& node(int i) const { return nodes_[static_cast<std::size_t>(i)]; }
  int parent(int i) const { return parents_[static_cast<std::size_t>(i)]; }
  const std::vector<Eigen::Vector3d>& nodes() const { return nodes_; }
  const std::vector<int>& parents() const { return parents_; }

 private:
  std::vector<Eigen::Vector3d> nodes_;
  std::vector<int> parents_;
  NearestGrid3 nearest_;
};

// DSVP's steer: move in x,y from `from` towards `sample`; nullopt when the sample
// is closer than steer_min, clipped to steer_max. Returns the new x,y.
std::optional<Eigen::Vector2d> steer(const Eigen::Vector3d& from, const Eigen::Vector2d& sample,
                                     const RrtParams& params);

enum class ExtendOutcome { Added, EmptyTree, TooShort, OutsideWindow, NoSurface, OutOfBand, Blocked };

// An extra edge test on top of the 2.5D view's (the RRT core's box sweep).
using EdgeTest = std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>;

struct ExtendResult {
  ExtendOutcome outcome = ExtendOutcome::EmptyTree;
  int node = -1;  // index of the new node when Added
};

// One RRT step for a sample (x,y) at height sample_z: nearest, steer, node height
// from the view, window and z-band checks (|z - z_ref| <= window_z), edge check.
// With `region` (oriented windows) the new node must also lie inside it.
// `edge_test` (optional) must also accept the edge.
ExtendResult extend(RrtTree& tree, const LocalView& view, const Eigen::Vector2d& sample, double sample_z,
                    const Rect& window, double z_ref, const RrtParams& params,
                    const OrientedRect* region = nullptr, const EdgeTest* edge_test = nullptr);

// Which nodes of the previous window a new window keeps.
struct KeepRule {
  enum class Kind {
    Window,  // every node inside the new window (Ada, Alg. 2 line 1)
    Graph,   // DSVP's pruned local graph (dual_state_graph.cpp pruneGraph/addNewPrunedVertex)
  };
  Kind kind = Kind::Window;
  // Graph only, DSVP graph/* per scene (config/worlds): a node within min_vertex_dist
  // of one already kept is dropped (kMinVertexDist: indoor 0.6, forest 1.0, garage 0.8);
  // nothing is kept when the old node nearest the robot is farther than
  // max_dist_to_root (kMaxDistToPrunedRoot 10 m) or its edge to the robot is blocked;
  // nodes farther than max_node_dist from the robot go (kMaxPrunedNodeDist 15 m); a node
  // whose nearest kept one is farther than max_edge (kMaxLongEdgeDist 6 m) goes.
  double min_vertex_dist = 0.6;
  double max_dist_to_root = 10.0;
  double max_node_dist = 15.0;
  double max_edge = 6.0;
};

// Wall and thread-CPU time of a window: measured and reported, never used for a decision.
class WindowClock {
 public:
  WindowClock();
  // Sets stats.duration_ms and stats.cpu_ms to the time since construction.
  void stop(WindowStats& stats) const;

 private:
  std::chrono::steady_clock::time_point wall0_;
  double cpu0_s_ = 0.0;
};

// The attempt limit shared by every detector (DSVP drrtp.cpp's loop rule).
inline bool loopCountExceeded(long attempts, long new_nodes, long factor) {
  return attempts > factor * (new_nodes + 1);
}

// Per-window bookkeeping common to both detectors: keep/discard, root, gains,
// the result. A detector calls begin(), then grow() per sample, then finish().
class RrtWindow {
 public:
  // The nearest grid's cell follows the node spacing (steer_max): measured best at
  // about 1.5x (bench_detector BM_NearestGrid).
  RrtWindow(const RrtParams& rrt, const GainParams& gain)
      : rrt_(rrt), gain_(gain), tree_(std::max(0.5, 1.5 * rrt.steer_max)) {}

  // Starts a window: the robot's node becomes the root (index 0); nodes of the
  // previous window inside `window` (and the z band) are kept in their old order,
  // each re-attached to its old parent or else to the nearest kept node, only
  // over an edge that is traversable in the current view (the map changed);
  // nodes that cannot be attached are discarded. All gains are recomputed.
  // Returns N_o: the nodes present before sampling (kept + root).
  // With `region`, nodes must also lie inside that oriented rectangle (`window`
  // is then its bounding box).
  long begin(const DetectorInput& in, const Rect& window, const std::optional<OrientedRect>& region = {},
             const KeepRule& keep = {});

  // One sample: extend the tree; on success compute the new node's gain.
  bool grow(const Eigen::Vector2d& sample);

  // Finishes the window (stats filled except the detector's own fields).
  WindowResult finish(const WindowStats& stats) const;

  const RrtTree& tree() const { return tree_; }
  const std::vector<double>& gains() const { return gains_; }
  double bestGain() const { return best_gain_; }
  long newNodes() const { return new_nodes_; }
  const Eigen::Vector3d& root() const { return tree_.node(0); }
  const Rect& window() const { return window_; }
  const RrtParams& rrtParams() const { return rrt_; }
  const GainEvaluator& gainEvaluator() const { return gain_; }

  // Positions of the best frontiers of the last finished window, best first.
  std::vector<Eigen::Vector3d> bestFrontiers(std::size_t n) const;

  // The edge test of this window (rrt.edge_check) between two node positions.
  bool edgeOk(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  // KeepRule::Kind::Graph: nothing is kept when the old node nearest the robot is far or blocked.
  bool keepsNothing(const Eigen::Vector3d& root, const KeepRule& keep,
                    const std::vector<Eigen::Vector3d>& old_nodes) const;
  RrtParams rrt_;
  GainEvaluator gain_;
  RrtTree tree_;
  std::vector<double> gains_;
  Rect window_;
  std::optional<OrientedRect> region_;
  double best_gain_ = 0.0;
  long new_nodes_ = 0;
  const DetectorInput* in_ = nullptr;
  EdgeTest box_test_;  // the box sweep of rrt.edge_check "box", bound to the window's cache
};

// Frontier list of a result (nodes other than the root with gain > 0), best first.
std::vector<Frontier> frontiersOf(const std::vector<Eigen::Vector3d>& nodes, const std::vector<double>& gains);

}  // namespace explore
