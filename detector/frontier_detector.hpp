#pragma once
// The frontier detector interface (OMPL style: small, swappable, one contract test).
#include "detector/gain.hpp"
#include "detector/local_view.hpp"
#include "detector/map.hpp"
#include "detector/types.hpp"

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace explore {

// Shared RRT parameters. Defaults: DSVP indoor (HongbiaoZ/dsv_planner
// dsvp_launch/config/exploration_indoor.yaml, drrt/tree/*); per-world in config/worlds.
struct RrtParams {
  double steer_max = 0.8;        // m; DSVP indoor 0.8, forest 1.3, garage 1.5
  double steer_min = 0.6;        // m; DSVP indoor 0.6, forest 1.3, garage 1.2
  double window_z = 5.0;         // m; DSVP local box +-5 m in z
  double mapping_range = 15.0;   // m; scan points farther than this are ignored (paper III-A)
  // The attempt limit of a window, one rule for every detector: it ends once
  // attempts > loop_count_factor x (new nodes + 1) (DSVP drrtp.cpp, kLoopCountThres:
  // indoor 1500, forest and garage 1000).
  long loop_count_factor = 1500;
  // Edge check, shared by both detectors. "box": as DSVP's getLineStatusBoundingBox,
  // the robot's box (edge_box_x/y/z, DSVP rm/kBoundX/Y/Z = 0.5 x 0.5 x 0.4 m, at node
  // height) swept along the edge must cover only known free voxels, in addition to the
  // 2.5D view's footprint check. "view": the 2.5D view's check alone (unknown ground
  // under the footprint is accepted; the first version's rule).
  std::string edge_check = "box";
  double edge_box_x = 0.5;  // m; DSVP rm/kBoundX
  double edge_box_y = 0.5;  // m; DSVP rm/kBoundY
  double edge_box_z = 0.4;  // m; DSVP rm/kBoundZ

  template <class V>
  void visit(V& v) {
    v("steer_max", steer_max);
    v("steer_min", steer_min);
    v("window_z", window_z);
    v("mapping_range", mapping_range);
    v("loop_count_factor", loop_count_factor);
    v("edge_check", edge_check);
    v("edge_box_x", edge_box_x);
    v("edge_box_y", edge_box_y);
    v("edge_box_z", edge_box_z);
  }
};

struct Frontier {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double gain = 0.0;  // m^3
  int node = -1;      // index in WindowResult::nodes
};

// Counters of one detector window (one row of windows.csv).
struct WindowStats {
  long attempts = 0;       // every random point drawn
  long successes = 0;      // nodes added in this window
  long nodes_kept = 0;     // N_o: nodes kept from the previous window
  double area_m2 = 0.0;    // window area
  double eta_n = std::numeric_limits<double>::quiet_NaN();  // Ada only
  long frontiers = 0;      // nodes with gain above the minimum
  double duration_ms = 0.0;  // wall clock; never feeds back into behaviour
  double cpu_ms = 0.0;       // CPU time of the calling thread over the same span
  // Why sampling ended: "nodes" (the node target: Ada's tau, DSVP's cutoff),
  // "gain" (DSVP: vertexSize nodes with some gain), "attempts" (the loop-count rule
  // or Ada's fixed cap), "empty" (nothing to sample).
  std::string stop;
};

struct WindowResult {
  WindowStats stats;
  Rect window;                                // sampling window (x,y)
  std::vector<Eigen::Vector3d> nodes;         // all tree nodes in the window after this round
  std::vector<int> parents;                   // parent index per node (-1 for the root)
  std::vector<double> gains;                  // gain per node (m^3)
  std::vector<Frontier> frontiers;            // nodes with gain > min, best first
};

struct DetectorInput {
  const OccupancyMap& map;
  const LocalView& view;  // built by the caller around the robot
  const Scan& scan;       // the latest scan
  const Pose& robot;      // the vehicle's pose (ground contact)
  // Direction (x,y) of the last goal the planner chose, from where the robot was then:
  // DSVP's exploration direction (dual_state_graph.cpp updateExploreDirection). Unset
  // before the first goal (detectors then use the robot's heading).
  std::optional<Eigen::Vector2d> explore_direction = std::nullopt;
};

class FrontierDetector {
 public:
  virtual ~FrontierDetector() = default;
  virtual std::string name() const = 0;
  // One sliding window: update the window, keep/discard nodes, grow the tree, report frontiers.
  virtual WindowResult detect(const DetectorInput& in) = 0;
};

}  // namespace explore
