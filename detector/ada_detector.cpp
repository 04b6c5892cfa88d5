// Ada-Detector (paper Section III): adaptive sliding window (III-A) and
// non-uniform sampling (Alg. 2 and 3) on the shared RRT core; with AdaVariant,
// the two ablations (uniform sampling in the adaptive window; Alg. 2-3 in DSVP's box).
#include "detector/ada_detector.hpp"

#include "detector/rrt.hpp"
#include "detector/window_geometry.hpp"

#include <random>

namespace explore {

namespace {

class AdaDetector final : public FrontierDetector {
 public:
  AdaDetector(const AdaParams& ada, const RrtParams& rrt, const GainParams& gain, std::uint64_t seed,
              const AdaVariant& variant)
      : ada_(ada), rrt_(rrt), variant_(variant), core_(rrt, gain), rng_(seed) {}

  std::string name() const override {
    if (variant_.fixed_window) return "ada-sampling";
    return variant_.uniform_sampling ? "ada-window" : "ada";
  }

  WindowResult detect(const DetectorInput& in) override {
    const WindowClock clock;
    const WindowGeom cur = windowOf(in);
    const bool oriented = ada_.oriented_window && !variant_.fixed_window;

    // Alg. 2 line 1: discard nodes outside the new window (N_o remain, + the root).
    const long n_o = core_.begin(in, cur.box, oriented ? std::optional<OrientedRect>(cur.oriented) : std::nullopt);
    // Alg. 2 lines 2-5.
    const AdaBudget b = oriented ? orientedBudget(cur.oriented, n_o)
                                 : adaBudget(has_prev_ ? prev_.box : Rect{}, cur.box, n_o, ada_.tau);
    const bool split = !variant_.uniform_sampling && has_prev_;
    const RegionSampler non_overlap(split && !oriented ? nonOverlap(cur.box, prev_.box)
                                                       : std::vector<Rect>{cur.box});
    const Rect overlap = split ? cur.box.intersect(prev_.box) : Rect{};
    const RegionSampler overlap_sampler(overlap.empty() ? std::vector<Rect>{} : std::vector<Rect>{overlap});

    // Alg. 3. The paper's second condition, N_total / S_total < theta, is the same
    // bound as N_total < tau since theta = tau / S_total.
    WindowStats st;
    st.nodes_kept = n_o;
    st.eta_n = variant_.uniform_sampling ? std::numeric_limits<double>::quiet_NaN() : b.eta_n;
    const bool count_kept = ada_.stop_rule == "window_nodes";
    st.stop = "nodes";
    while ((count_kept ? n_o : 0) + st.successes < ada_.tau) {
      if (!mayDraw(st)) {
        st.stop = "attempts";
        break;
      }
      Eigen::Vector2d s;
      if (!drawSample(cur, split && !oriented, non_overlap, overlap_sampler, b.eta_n, st, s)) {
        st.stop = st.attempts > 0 && !mayDraw(st) ? "attempts" : "empty";
        break;
      }
      if (core_.grow(s)) ++st.successes;
    }
    prev_ = cur;
    has_prev_ = true;
    clock.stop(st);
    return core_.finish(st);
  }

 private:
  struct WindowGeom {
    Rect box;                  // axis-aligned window (the oriented one's bounds with the option)
    OrientedRect oriented;     // the window itself with ada.oriented_window
  };

  static OrientedRect orientedOf(const Rect& r) {
    OrientedRect o;
    o.center = 0.5 * (r.min + r.max);
    o.half = 0.5 * (r.max - r.min);
    return o;
  }

  // III-A: the window is the bounding rectangle of the scan's points within the
  // mapping range, in the map frame. It always contains the robot; with no point in
  // range (nothing within 15 m) it falls back to DSVP's +-range box. ada-sampling:
  // DSVP's fixed box.
  WindowGeom windowOf(const DetectorInput& in) const {
    const Eigen::Vector2d robot = in.robot.position.head<2>();
    WindowGeom cur;
    if (variant_.fixed_window) {
      cur.box.min = robot.array() - variant_.fixed_half_extent;
      cur.box.max = robot.array() + variant_.fixed_half_extent;
      cur.oriented = orientedOf(cur.box);
      return cur;
    }
    const std::vector<Eigen::Vector2d> pts = scanPointsXY(in.scan, rrt_.mapping_range);
    if (pts.empty()) {
      cur.box.min = robot.array() - rrt_.mapping_range;
      cur.box.max = robot.array() + rrt_.mapping_range;
      cur.oriented = orientedOf(cur.box);
    } else if (ada_.oriented_window) {
      std::vector<Eigen::Vector2d> with_robot = pts;
      with_robot.push_back(robot);
      cur.oriented = *minAreaRect(with_robot);
      cur.box = cur.oriented.bounds();
    } else {
      Rect r;
      r.min = r.max = robot;
      for (const auto& p : pts) r = include(r, p);
      cur.box = r;
      cur.oriented = orientedOf(r);
    }
    return cur;
  }

  // Whether the attempt limit allows another draw.
  bool mayDraw(const WindowStats& st) const {
    if (ada_.attempt_limit == "cap") return st.attempts < ada_.attempt_cap;
    return !loopCountExceeded(st.attempts, st.successes, rrt_.loop_count_factor);
  }

  // Alg. 2 with oriented windows: the same arithmetic, S_o by polygon clipping.
  AdaBudget orientedBudget(const OrientedRect& cur, long n_o) const {
    return adaBudgetFromAreas(cur.area(), has_prev_ ? intersectionArea(prev_.oriented, cur) : 0.0, n_o, ada_.tau);
  }

  // One random point (counted in attempts). Alg. 3 lines 3-6: r > eta_n samples
  // the overlap, else the non-overlap region (with `split`; else uniform in the
  // window). False when nothing can be drawn.
  bool drawSample(const WindowGeom& cur, bool split, const RegionSampler& non_overlap,
                  const RegionSampler& overlap, double eta_n, WindowStats& st, Eigen::Vector2d& s) {
    if (!ada_.oriented_window || variant_.fixed_window) {
      const bool use_overlap = split && !overlap.empty() && (non_overlap.empty() || uniform01(rng_) > eta_n);
      if (use_overlap) {
        s = overlap.sample(rng_);
      } else if (!non_overlap.empty()) {
        s = non_overlap.sample(rng_);
      } else {
        return false;
      }
      ++st.attempts;
      return true;
    }
    // Oriented windows: uniform in the rectangle, then by region; the region test is
    // exact, the non-overlap is not a union of boxes so it is drawn by rejection (each
    // rejected draw is an attempt too: one point drawn).
    if (cur.oriented.area() <= 0.0) return false;
    const bool want_overlap = has_prev_ && !variant_.uniform_sampling && uniform01(rng_) > eta_n;
    for (int k = 0; k < 64 && mayDraw(st); ++k) {
      s = cur.oriented.at(uniform(rng_, -1.0, 1.0), uniform(rng_, -1.0, 1.0));
      ++st.attempts;
      if (variant_.uniform_sampling) return true;
      const bool in_prev = has_prev_ && prev_.oriented.contains(s, 0.0);
      if (in_prev == want_overlap) return true;
    }
    return mayDraw(st);  // region too thin: take the last point anyway
  }

  AdaParams ada_;
  RrtParams rrt_;
  AdaVariant variant_;
  RrtWindow core_;
  std::mt19937_64 rng_;
  WindowGeom prev_;
  bool has_prev_ = false;
};

}  // namespace

std::unique_ptr<FrontierDetector> makeAdaDetector(const AdaParams& ada, const RrtParams& rrt,
                                                  const GainParams& gain, std::uint64_t seed,
                                                  const AdaVariant& variant) {
  return std::make_unique<AdaDetector>(ada, rrt, gain, seed, variant);
}

}  // namespace explore
