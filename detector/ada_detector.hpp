#pragma once
// Ada-Detector: adaptive sliding window + non-uniform sampling RRT.
// Paper: Z. Sun, B. Wu, C. Xu, H. Kong, "Ada-Detector: Adaptive Frontier Detector
// for Rapid Exploration", Section III, Alg. 2 and 3.
#include "detector/frontier_detector.hpp"

#include <cstdint>
#include <string>

namespace explore {

struct AdaParams {
  // tau: the node budget of a window (theta = tau / window area, Alg. 2). 120 =
  // DSVP's vertexSize, the count DSVP stops at once some gain was found.
  double tau = 120;
  // Alg. 3's stop rule. "new_nodes" (default, as printed): N_total starts at 0 in each
  // window and counts its successful samples, so a window ends after tau new nodes.
  // "window_nodes" (the first version's reading): kept nodes and the root count
  // toward tau, so a window that keeps tau nodes samples nothing.
  std::string stop_rule = "new_nodes";
  // The attempt limit. "loop_count" (default): DSVP's rule with the scene's factor
  // (rrt.loop_count_factor), so that both detectors stop by one rule; the paper's
  // Table I shows Ada's windows end on an attempt limit too (its mean attempts are
  // 47-98% of that bound). "cap": a fixed attempt_cap per window (the first version).
  std::string attempt_limit = "loop_count";
  // With attempt_limit "cap". Measured on the first version: 5000 added as many nodes
  // per window as 20000 at 35-80% of the time (bench_detector).
  long attempt_cap = 5000;
  bool oriented_window = false;  // oriented minimum-area rectangle instead of axis-aligned (extension)

  template <class V>
  void visit(V& v) {
    v("tau", tau);
    v("stop_rule", stop_rule);
    v("attempt_limit", attempt_limit);
    v("attempt_cap", attempt_cap);
    v("oriented_window", oriented_window);
  }
};

// The two ablations (what the paper did not measure) share Ada's code:
//  ada-window:   the adaptive window, uniform sampling in it (no non-uniform split);
//  ada-sampling: Alg. 2-3's non-uniform sampling inside DSVP's fixed +-half_extent box.
struct AdaVariant {
  bool fixed_window = false;      // DSVP's box instead of the adaptive window
  double fixed_half_extent = 15;  // m; dsvp.half_extent
  bool uniform_sampling = false;  // uniform in the whole window instead of Alg. 3's split
};

std::unique_ptr<FrontierDetector> makeAdaDetector(const AdaParams& ada, const RrtParams& rrt,
                                                  const GainParams& gain, std::uint64_t seed,
                                                  const AdaVariant& variant = {});

}  // namespace explore
