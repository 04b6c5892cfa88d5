#include "detector/rrt.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

namespace explore {

void RrtTree::clear() {
  nodes_.clear();
  parents_.clear();
  nearest_.clear();
}

int RrtTree::add(const Eigen::Vector3d& p, int parent) {
  nodes_.push_back(p);
  parents_.push_back(parent);
  return nearest_.add(p);
}

std::optional<Eigen::Vector2d> steer(const Eigen::Vector3d& from, const Eigen::Vector2d& sample,
                                     const RrtParams& params) {
  Eigen::Vector2d dir = sample - from.head<2>();
  const double len = dir.norm();
  if (len < params.steer_min) return std::nullopt;  // DSVP: too close to an existing node
  if (len > params.steer_max) dir *= params.steer_max / len;
  return Eigen::Vector2d(from.head<2>() + dir);
}

namespace {

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

}  // namespace

WindowClock::WindowClock() : wall0_(std::chrono::steady_clock::now()), cpu0_s_(threadCpuSeconds()) {}

void WindowClock::stop(WindowStats& stats) const {
  stats.duration_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0_).count();
  stats.cpu_ms = 1000.0 * (threadCpuSeconds() - cpu0_s_);
}

ExtendResult extend(RrtTree& tree, const LocalView& view, const Eigen::Vector2d& sample, double sample_z,
                    const Rect& window, double z_ref, const RrtParams& params, const OrientedRect* region,
                    const EdgeTest* edge_test) {
  ExtendResult r;
  const int parent = tree.nearest(Eigen::Vector3d(sample.x(), sample.y(), sample_z));
  if (parent < 0) return r;
  const Eigen::Vector3d& from = tree.node(parent);
  const auto xy = steer(from, sample, params);
  if (!xy) {
    r.outcome = ExtendOutcome::TooShort;
    return r;
  }
  if (!window.contains(*xy) || (region && !region->contains(*xy))) {
    r.outcome = ExtendOutcome::OutsideWindow;
    return r;
  }
  const auto p = view.nodeAt(xy->x(), xy->y());
  if (!p) {
    r.outcome = ExtendOutcome::NoSurface;
    return r;
  }
  if (std::abs(p->z() - z_ref) > params.window_z) {
    r.outcome = ExtendOutcome::OutOfBand;
    return r;
  }
  if (!view.edgeTraversable(from, *p) || (edge_test && !(*edge_test)(from, *p))) {
    r.outcome = ExtendOutcome::Blocked;
    return r;
  }
  r.outcome = ExtendOutcome::Added;
  r.node = tree.add(*p, parent);
  return r;
}

bool RrtWindow::edgeOk(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return in_->view.edgeTraversable(a, b) && (!box_test_ || box_test_(a, b));
}

bool RrtWindow::keepsNothing(const Eigen::Vector3d& root, const KeepRule& keep,
                             const std::vector<Eigen::Vector3d>& old_nodes) const {
  if (keep.kind != KeepRule::Kind::Graph || old_nodes.empty()) return false;
  // pruneGraph: the old vertex nearest the robot must be close and reachable from it.
  std::size_t best = 0;
  for (std::size_t i = 1; i < old_nodes.size(); ++i)
    if ((old_nodes[i] - root).squaredNorm() < (old_nodes[best] - root).squaredNorm()) best = i;
  if ((old_nodes[best] - root).norm() > keep.max_dist_to_root) return true;
  return !edgeOk(root, old_nodes[best]);
}

long RrtWindow::begin(const DetectorInput& in, const Rect& window, const std::optional<OrientedRect>& region,
                      const KeepRule& keep) {
  in_ = &in;
  window_ = window;
  region_ = region;
  new_nodes_ = 0;

  const double sensor = in.view.params().sensor_height;
  const Eigen::Vector3d& rp = in.robot.position;
  const auto at = in.view.nodeAt(rp.x(), rp.y());
  const Eigen::Vector3d root = at ? *at : Eigen::Vector3d(rp.x(), rp.y(), rp.z() + sensor);

  // Gain cache and window over the box and the z band nodes may take; the same cache
  // answers the box sweep of the edge check.
  const Eigen::Vector3d lo(window.min.x(), window.min.y(), root.z() - rrt_.window_z);
  const Eigen::Vector3d hi(window.max.x(), window.max.y(), root.z() + rrt_.window_z);
  gain_.prepare(in.map, lo, hi);
  gain_.setWindow(GainWindow{lo, hi});
  box_test_ = nullptr;
  if (rrt_.edge_check == "box") {
    const Eigen::Vector3d box(rrt_.edge_box_x, rrt_.edge_box_y, rrt_.edge_box_z);
    const OccupancyMap* map = &in.map;
    const GainEvaluator* g = &gain_;
    box_test_ = [map, g, box](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return g->boxSweepFree(*map, a, b, box);
    };
  }

  const std::vector<Eigen::Vector3d> old_nodes = tree_.nodes();
  const std::vector<int> old_parents = tree_.parents();
  tree_.clear();
  tree_.add(root, -1);
  const bool keep_none = keepsNothing(root, keep, old_nodes);

  // Old nodes are in insertion order, so a parent always precedes its children.
  const std::vector<double> old_gains = gains_;
  std::vector<int> remap(old_nodes.size(), -1);
  std::vector<double> kept_old_gain(1, 1.0);  // the root is always evaluated
  const bool graph = keep.kind == KeepRule::Kind::Graph;
  for (std::size_t i = 0; i < old_nodes.size() && !keep_none; ++i) {
    const Eigen::Vector3d& o = old_nodes[i];
    if (!window.contains(o.head<2>()) || (region && !region->contains(o.head<2>()))) continue;
    const auto p = in.view.nodeAt(o.x(), o.y());  // the surface may have moved with new data
    if (!p || std::abs(p->z() - root.z()) > rrt_.window_z) continue;
    if (graph) {
      if ((*p - root).norm() > keep.max_node_dist) continue;
      // addNewPrunedVertex: thinned at min_vertex_dist, no vertex far from all others.
      const int n = tree_.nearest(*p);
      const double d = (tree_.node(n) - *p).norm();
      if (d < keep.min_vertex_dist || d > keep.max_edge) continue;
    }
    int parent = -1;
    const int op = old_parents[i];
    if (op >= 0 && remap[static_cast<std::size_t>(op)] >= 0 &&
        edgeOk(tree_.node(remap[static_cast<std::size_t>(op)]), *p))
      parent = remap[static_cast<std::size_t>(op)];
    if (parent < 0) {
      const int n = tree_.nearest(*p);
      if (n >= 0 && edgeOk(tree_.node(n), *p)) parent = n;
    }
    if (parent < 0) continue;
    remap[i] = tree_.add(*p, parent);
    kept_old_gain.push_back(i < old_gains.size() ? old_gains[i] : 1.0);
  }

  gains_.assign(tree_.size(), 0.0);
  best_gain_ = 0.0;
  for (std::size_t i = 0; i < tree_.size(); ++i) {
    // As DSVP's pruneTree: a kept node is re-evaluated only if it had a gain
    // (unknown space only shrinks, so a zero gain stays zero up to sensor noise).
    if (kept_old_gain[i] <= 0.0) continue;
    gains_[i] = gain_.gain(in.map, tree_.node(static_cast<int>(i)));
    if (i > 0) best_gain_ = std::max(best_gain_, gains_[i]);
  }
  return static_cast<long>(tree_.size());
}

bool RrtWindow::grow(const Eigen::Vector2d& sample) {
  const ExtendResult r = extend(tree_, in_->view, sample, root().z(), window_, root().z(), rrt_,
                                region_ ? &*region_ : nullptr, box_test_ ? &box_test_ : nullptr);
  if (r.outcome != ExtendOutcome::Added) return false;
  const double g = gain_.gain(in_->map, tree_.node(r.node));
  gains_.push_back(g);
  best_gain_ = std::max(best_gain_, g);
  ++new_nodes_;
  return true;
}

std::vector<Frontier> frontiersOf(const std::vector<Eigen::Vector3d>& nodes, const std::vector<double>& gains) {
  std::vector<Frontier> f;
  for (std::size_t i = 1; i < nodes.size() && i < gains.size(); ++i)
    if (gains[i] > 0.0) f.push_back({nodes[i], gains[i], static_cast<int>(i)});
  std::stable_sort(f.begin(), f.end(), [](const Frontier& a, const Frontier& b) { return a.gain > b.gain; });
  return f;
}

WindowResult RrtWindow::finish(const WindowStats& stats) const {
  WindowResult r;
  r.stats = stats;
  r.window = window_;
  r.nodes = tree_.nodes();
  r.parents = tree_.parents();
  r.gains = gains_;
  r.frontiers = frontiersOf(r.nodes, r.gains);
  r.stats.frontiers = static_cast<long>(r.frontiers.size());
  r.stats.area_m2 = region_ ? region_->area() : window_.area();
  return r;
}

std::vector<Eigen::Vector3d> RrtWindow::bestFrontiers(std::size_t n) const {
  std::vector<Eigen::Vector3d> out;
  for (const Frontier& f : frontiersOf(tree_.nodes(), gains_)) {
    if (out.size() >= n) break;
    out.push_back(f.position);
  }
  return out;
}

}  // namespace explore
