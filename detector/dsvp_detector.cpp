// DSVP baseline on the shared RRT core, following HongbiaoZ/dsv_planner
// (drrtp.cpp plannerServiceCallback, drrt.cpp plannerIterate and
// generateRrtNodeToLocalFrontier):
//  - window: the local box +-half_extent around the robot;
//  - each iteration draws one sample: with probability bias_fraction (code: 25%)
//    near one of the three best frontiers (DSVP: the three local frontiers; here
//    the best three of the previous window), else uniform in the box;
//  - a biased candidate is frontier + offset, offset uniform in a disk, kept when
//    it is in the window, on a known surface, within bias_radius of the frontier,
//    in free space and with line of sight to it; up to bias_tries draws, then the
//    iteration falls back to a uniform sample (as DSVP);
//  - loop (drrtp.cpp): while new < cutoff_new_nodes and
//    !(new >= min_nodes_with_gain && best gain > 0), break once
//    iterations > loop_count_factor * (new + 1). "new" is DSVP's nodeCounter_,
//    the nodes added in this window; the best gain includes kept nodes.
// Counters: every random point drawn is an attempt (biased candidates included).
#include "detector/dsvp_detector.hpp"

#include "detector/rrt.hpp"
#include "detector/window_geometry.hpp"

#include <chrono>
#include <random>

namespace explore {

namespace {

constexpr int kBiasTries = 300;      // drrt.cpp generateRrtNodeToLocalFrontier: count >= 300 fails
constexpr std::size_t kBiasFrontiers = 3;  // drrt.cpp getThreeLocalFrontierPoint

class DsvpDetector final : public FrontierDetector {
 public:
  DsvpDetector(const DsvpParams& dsvp, const RrtParams& rrt, const GainParams& gain, std::uint64_t seed)
      : dsvp_(dsvp), core_(rrt, gain), rng_(seed) {}

  std::string name() const override { return "dsvp"; }

  WindowResult detect(const DetectorInput& in) override {
    const auto t0 = std::chrono::steady_clock::now();
    Rect box;
    box.min = in.robot.position.head<2>().array() - dsvp_.half_extent;
    box.max = in.robot.position.head<2>().array() + dsvp_.half_extent;

    const long n_o = core_.begin(in, box);
    WindowStats st;
    st.nodes_kept = n_o;

    long iterations = 0;
    while (core_.newNodes() < dsvp_.cutoff_new_nodes &&
           !(core_.newNodes() >= dsvp_.min_nodes_with_gain && core_.bestGain() > 0.0)) {
      if (iterations > dsvp_.loop_count_factor * (core_.newNodes() + 1)) break;
      ++iterations;
      const Eigen::Vector2d s = drawSample(in, box, st.attempts);
      if (core_.grow(s)) ++st.successes;
    }
    frontiers_ = core_.bestFrontiers(kBiasFrontiers);
    st.duration_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return core_.finish(st);
  }

 private:
  Eigen::Vector2d drawSample(const DetectorInput& in, const Rect& box, long& attempts) {
    if (!frontiers_.empty() && uniform01(rng_) < dsvp_.bias_fraction) {
      const double r = dsvp_.bias_radius;
      for (int k = 0; k < kBiasTries; ++k) {
        // Offset uniform in the disk (rejection from the square, as DSVP).
        const Eigen::Vector2d off(uniform(rng_, -r, r), uniform(rng_, -r, r));
        ++attempts;
        if (off.squaredNorm() > r * r) continue;
        for (const Eigen::Vector3d& f : frontiers_) {
          const Eigen::Vector2d c = f.head<2>() + off;
          if (!box.contains(c)) continue;
          const auto p = in.view.nodeAt(c.x(), c.y());
          if (!p || (*p - f).squaredNorm() > r * r) continue;
          // Same answers as in.map.state / lineOfSight, from the window's voxel cache.
          if (core_.gainEvaluator().state(in.map, *p) != CellState::Free) continue;
          if (!core_.gainEvaluator().lineOfSight(in.map, *p, f)) continue;
          return c;
        }
      }
    }
    ++attempts;
    return {uniform(rng_, box.min.x(), box.max.x()), uniform(rng_, box.min.y(), box.max.y())};
  }

  DsvpParams dsvp_;
  RrtWindow core_;
  std::mt19937_64 rng_;
  std::vector<Eigen::Vector3d> frontiers_;  // best frontiers of the previous window
};

}  // namespace

std::unique_ptr<FrontierDetector> makeDsvpDetector(const DsvpParams& dsvp, const RrtParams& rrt,
                                                   const GainParams& gain, std::uint64_t seed) {
  return std::make_unique<DsvpDetector>(dsvp, rrt, gain, seed);
}

}  // namespace explore
