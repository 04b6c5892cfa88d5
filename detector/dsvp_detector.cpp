// DSVP baseline on the shared RRT core, following HongbiaoZ/dsv_planner
// (src/dsvplanner/dsvplanner/src/drrtp.cpp plannerServiceCallback, drrt.cpp
// plannerInit, plannerIterate, generateRrtNodeToLocalFrontier, inSensorRange,
// getThreeLocalFrontierPoint; dual_state_graph.cpp pruneGraph; dual_state_frontier.cpp):
//  - window: the local box +-half_extent around the robot;
//  - kept nodes: the pruned local graph (KeepRule::Kind::Graph), gains recomputed;
//  - bias targets: the three local frontier voxels closest in angle to the
//    exploration direction (the last goal's direction);
//  - each loop iteration draws one candidate (one attempt, DSVP's sampledPoint_):
//    with probability bias_fraction near a bias target (dsvpBiasedSample; after
//    bias_tries failed offsets a uniform draw), else uniform in the box;
//  - loop (drrtp.cpp): while new < cutoff_new_nodes and
//    !(new >= min_nodes_with_gain && best gain > 0), break once
//    iterations > loop_count_factor x (new + 1). "new" is DSVP's nodeCounter_, the
//    nodes added in this window; the best gain includes kept nodes.
//  - without any local frontier voxel DSVP still grows the tree "once more"
//    (plannerInit: loopCount_ = 3 x kLoopCountThres, no vertexSize stop): so here.
#include "detector/dsvp_detector.hpp"

#include "detector/rrt.hpp"
#include "detector/window_geometry.hpp"

#include <cmath>
#include <random>

namespace explore {

KeepRule DsvpParams::keepRule() const {
  KeepRule k;
  k.kind = keep == "window" ? KeepRule::Kind::Window : KeepRule::Kind::Graph;
  k.min_vertex_dist = min_vertex_dist;
  k.max_dist_to_root = max_dist_to_root;
  k.max_node_dist = max_node_dist;
  k.max_edge = max_edge;
  return k;
}

DsvpFrontierParams DsvpParams::frontierParams() const {
  DsvpFrontierParams f;
  f.resolution = frontier_resolution;
  f.filter_size = frontier_filter;
  f.search_box = frontier_search_box;
  return f;
}

std::optional<Eigen::Vector2d> dsvpBiasedSample(const BiasContext& c, const std::vector<Eigen::Vector3d>& targets,
                                                const DsvpParams& p, std::mt19937_64& rng) {
  const double range = p.bias_radius;
  const double r = std::sqrt(2.0) * range;  // generateRrtNodeToLocalFrontier's disk
  for (long count = 1; count < p.bias_tries; ++count) {
    const Eigen::Vector2d off(uniform(rng, -r, r), uniform(rng, -r, r));
    if (off.squaredNorm() > r * r) continue;
    bool in_fov = false;  // inSensorRange: set once, not reset per target
    for (const Eigen::Vector3d& f : targets) {
      const Eigen::Vector2d xy = f.head<2>() + off;
      if (!c.window.contains(xy)) continue;
      const auto node = c.in.view.nodeAt(xy.x(), xy.y());
      if (!node || std::abs(node->z() - c.root_z) > c.window_z) continue;
      const Eigen::Vector3d dir = f - *node;
      if (dir.squaredNorm() > range * range) continue;
      if (gainFovAccepts(c.gain, dir.x(), dir.y(), dir.z())) in_fov = true;
      if (!in_fov) continue;
      if (c.map_state.state(c.in.map, *node) != CellState::Free) continue;
      if (!c.map_state.lineOfSight(c.in.map, *node, f)) continue;
      return xy;
    }
  }
  return std::nullopt;
}

namespace {

class DsvpDetector final : public FrontierDetector {
 public:
  DsvpDetector(const DsvpParams& dsvp, const RrtParams& rrt, const GainParams& gain, std::uint64_t seed)
      : dsvp_(dsvp), rrt_(rrt), gain_(gain), core_(rrt, gain), rng_(seed) {}

  std::string name() const override { return "dsvp"; }

  WindowResult detect(const DetectorInput& in) override {
    const WindowClock clock;
    Rect box;
    box.min = in.robot.position.head<2>().array() - dsvp_.half_extent;
    box.max = in.robot.position.head<2>().array() + dsvp_.half_extent;

    const long n_o = core_.begin(in, box, std::nullopt, dsvp_.keepRule());
    WindowStats st;
    st.nodes_kept = n_o;

    // The bias targets of this window.
    const Eigen::Vector3d root = core_.root();
    const std::vector<Eigen::Vector3d> frontiers =
        dsvpLocalFrontiers(in.map, core_.gainEvaluator(), in.view, root, dsvp_.frontierParams());
    const Eigen::Vector2d dir = in.explore_direction && in.explore_direction->norm() > 0
                                    ? *in.explore_direction
                                    : Eigen::Vector2d(std::cos(in.robot.yaw), std::sin(in.robot.yaw));
    targets_ = closestInAngle(frontiers, root, dir, 3);
    const bool normal = !frontiers.empty();  // DSVP's normal_local_iteration_
    const long factor = normal ? rrt_.loop_count_factor : 3 * rrt_.loop_count_factor;

    const BiasContext ctx{in, core_.gainEvaluator(), gain_, box, root.z(), rrt_.window_z};
    long iterations = 0;
    st.stop = "nodes";
    while (core_.newNodes() < dsvp_.cutoff_new_nodes) {
      if (normal && core_.newNodes() >= dsvp_.min_nodes_with_gain && core_.bestGain() > 0.0) {
        st.stop = "gain";
        break;
      }
      if (loopCountExceeded(iterations, core_.newNodes(), factor)) {
        st.stop = "attempts";
        break;
      }
      ++iterations;
      if (core_.grow(drawSample(ctx, box))) ++st.successes;
    }
    st.attempts = iterations;
    clock.stop(st);
    return core_.finish(st);
  }

 private:
  Eigen::Vector2d drawSample(const BiasContext& ctx, const Rect& box) {
    if (!targets_.empty() && uniform01(rng_) < dsvp_.bias_fraction)
      if (const auto s = dsvpBiasedSample(ctx, targets_, dsvp_, rng_)) return *s;
    return {uniform(rng_, box.min.x(), box.max.x()), uniform(rng_, box.min.y(), box.max.y())};
  }

  DsvpParams dsvp_;
  RrtParams rrt_;
  GainParams gain_;
  RrtWindow core_;
  std::mt19937_64 rng_;
  std::vector<Eigen::Vector3d> targets_;  // this window's three bias targets
};

}  // namespace

std::unique_ptr<FrontierDetector> makeDsvpDetector(const DsvpParams& dsvp, const RrtParams& rrt,
                                                   const GainParams& gain, std::uint64_t seed) {
  return std::make_unique<DsvpDetector>(dsvp, rrt, gain, seed);
}

}  // namespace explore
