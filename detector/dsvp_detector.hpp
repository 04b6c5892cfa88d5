#pragma once
// Baseline: the DSV Planner's dynamically extended RRT frontier detector
// (Zhu et al., "DSVP: Dual-Stage Viewpoint Planner for Rapid Exploration by
// Dynamic Expansion", IROS 2021), as the Ada-Detector paper compares against.
#include "detector/dsvp_frontier.hpp"
#include "detector/frontier_detector.hpp"
#include "detector/rrt.hpp"

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace explore {

// Defaults: DSVP indoor config (HongbiaoZ/dsv_planner dsvp_launch/config/
// exploration_indoor.yaml); per-world overrides in config/worlds. The loop-count
// attempt limit is rrt.loop_count_factor, shared with Ada.
struct DsvpParams {
  double half_extent = 15.0;      // m; lb/kMaxXLocal: local box +-15 m in x and y
  double bias_fraction = 0.25;    // drrt.cpp plannerIterate: rand > 0.75 (the paper says 20%)
  double bias_radius = 5.0;       // m; drrt/gain/kRange: a biased node lies within this of its frontier
  long bias_tries = 300;          // drrt.cpp generateRrtNodeToLocalFrontier: fails at count >= 300
  long cutoff_new_nodes = 200;    // drrt/tree/kCuttoffIterations; indoor 200, forest 200, garage 150
  long min_nodes_with_gain = 120; // drrt/vertexSize: stop once new nodes >= 120 and some gain was found
  // Kept nodes: "graph" (DSVP's pruned local graph, see KeepRule) or "window" (every
  // node inside the box, the first version's rule).
  std::string keep = "graph";
  double min_vertex_dist = 0.6;   // m; graph/kMinVertexDist: indoor 0.6, forest 1.0, garage 0.8
  double max_dist_to_root = 10.0; // m; graph/kMaxDistToPrunedRoot
  double max_node_dist = 15.0;    // m; graph/kMaxPrunedNodeDist
  double max_edge = 6.0;          // m; graph/kMaxLongEdgeDist
  // Frontier voxels (the bias targets), frontier/* of the same files.
  double frontier_resolution = 0.5;  // m; indoor 0.5, forest 0.8, garage 0.6
  double frontier_filter = 1.0;      // m; indoor 1.0, forest 2.5, garage 1.3
  double frontier_search_box = 42.0; // m; indoor 42, forest and garage 40

  template <class V>
  void visit(V& v) {
    v("half_extent", half_extent);
    v("bias_fraction", bias_fraction);
    v("bias_radius", bias_radius);
    v("bias_tries", bias_tries);
    v("cutoff_new_nodes", cutoff_new_nodes);
    v("min_nodes_with_gain", min_nodes_with_gain);
    v("keep", keep);
    v("min_vertex_dist", min_vertex_dist);
    v("max_dist_to_root", max_dist_to_root);
    v("max_node_dist", max_node_dist);
    v("max_edge", max_edge);
    v("frontier_resolution", frontier_resolution);
    v("frontier_filter", frontier_filter);
    v("frontier_search_box", frontier_search_box);
  }

  KeepRule keepRule() const;
  DsvpFrontierParams frontierParams() const;
};

std::unique_ptr<FrontierDetector> makeDsvpDetector(const DsvpParams& dsvp, const RrtParams& rrt,
                                                   const GainParams& gain, std::uint64_t seed);

// DSVP's biased draw (drrt.cpp generateRrtNodeToLocalFrontier + inSensorRange): up to
// bias_tries offsets uniform in a disk of radius sqrt(2) x bias_radius; an offset is
// taken at the first of `targets` f for which the node f + offset (on the view's
// surface + sensor height) lies in the window, within bias_radius of f, in the vertical
// field of view of f (gain.fov_rule; as in DSVP's code, once one target passed that
// test it counts as passed for the targets after it in the same try), in free space
// and with line of sight to f. Returns the node's x,y, or nullopt after the last try.
struct BiasContext {
  const DetectorInput& in;
  const GainEvaluator& map_state;  // the window's voxel cache
  const GainParams& gain;
  Rect window;
  double root_z = 0.0;
  double window_z = 5.0;
};
std::optional<Eigen::Vector2d> dsvpBiasedSample(const BiasContext& c, const std::vector<Eigen::Vector3d>& targets,
                                                const DsvpParams& p, std::mt19937_64& rng);

}  // namespace explore
