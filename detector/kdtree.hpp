#pragma once
// Incremental exact 3D nearest-neighbour indexes for the RRT.
//
// NearestGrid3 (used by the RRT): points bucketed in a uniform x,y grid (linked
// lists per cell, and the occupied x range of each row). A query visits the cells
// in square rings around its own cell (rows only over their occupied range) and
// stops once the next ring's x,y distance (a lower bound of the 3D distance)
// exceeds the best found. Most RRT queries land within a ring or two of a node,
// where this beats the kd-tree by about 2x (forest, garage); queries far from all
// nodes (the corridor's samples beyond the walls) cost about as much as the
// kd-tree's. Exact; at equal distance (duplicate points) the smaller index wins.
// KdTree3 (the nanoflann kd-tree plus a linear tail it replaced) stays for the
// benchmark comparison.
#include "detector/types.hpp"

#include <Eigen/Core>
#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

namespace explore {

// Static nanoflann kd-tree over the first points plus a short linear tail of
// recent inserts, rebuilt when the tail reaches `chunk` points. Exact.
class KdTree3 {
 public:
  explicit KdTree3(std::size_t chunk = 32) : chunk_(chunk == 0 ? 1 : chunk), cloud_{&points_} {}
  KdTree3(const KdTree3&) = delete;
  KdTree3& operator=(const KdTree3&) = delete;

  void clear() {
    points_.clear();
    index_.reset();
    indexed_ = 0;
  }

  // Adds a point; returns its index (insertion order).
  int add(const Eigen::Vector3d& p) {
    points_.push_back(p);
    if (points_.size() - indexed_ >= chunk_) rebuild();
    return static_cast<int>(points_.size()) - 1;
  }

  std::size_t size() const { return points_.size(); }
  const Eigen::Vector3d& point(int i) const { return points_[static_cast<std::size_t>(i)]; }

  // Index of the nearest point (Euclidean); ties go to the smaller index
  // between the kd part and the tail. -1 when empty. dist2 receives the squared distance.
  int nearest(const Eigen::Vector3d& q, double* dist2 = nullptr) const {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    if (index_ && indexed_ > 0) {
      std::size_t idx = 0;
      double d = 0.0;
      nanoflann::KNNResultSet<double, std::size_t> rs(1);
      rs.init(&idx, &d);
      const double qq[3] = {q.x(), q.y(), q.z()};
      index_->findNeighbors(rs, qq, nanoflann::SearchParams(32, 0.0f, false));
      best = static_cast<int>(idx);
      best_d = d;
    }
    for (std::size_t i = indexed_; i < points_.size(); ++i) {
      const double d = (points_[i] - q).squaredNorm();
      if (d < best_d) {  // tail indices are larger: strict < keeps ties on the smaller index
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    if (dist2) *dist2 = best_d;
    return best;
  }

 private:
  struct Cloud {
    const std::vector<Eigen::Vector3d>* pts;
    std::size_t n = 0;  // points visible to the index (those present at build time)
    std::size_t kdtree_get_point_count() const { return n; }
    double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*pts)[i][static_cast<int>(dim)]; }
    template <class B>
    bool kdtree_get_bbox(B&) const { return false; }
  };
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3,
                                                     std::size_t>;

  void rebuild() {
    cloud_.n = points_.size();
    index_ = std::make_unique<Index>(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(8));
    indexed_ = points_.size();
  }

  std::size_t chunk_;
  std::vector<Eigen::Vector3d> points_;
  Cloud cloud_;
  std::unique_ptr<Index> index_;
  std::size_t indexed_ = 0;
};


class NearestGrid3 {
 public:
  // cell: bucket side in metres; margin: extent around the first point the grid starts with.
  explicit NearestGrid3(double cell = 2.0, double margin = 20.0)
      : cell_(cell > 0 ? cell : 1.0), inv_(1.0 / cell_), margin_cells_(long(std::ceil(margin * inv_)) + 1) {}

  void clear() {
    points_.clear();
    next_.clear();
    std::fill(head_.begin(), head_.end(), -1);
    resetBounds();
  }

  // Adds a point; returns its index (insertion order).
  int add(const Eigen::Vector3d& p) {
    const int i = static_cast<int>(points_.size());
    points_.push_back(p);
    next_.push_back(-1);
    const long cx = cellOf(p.x()) - ox_, cy = cellOf(p.y()) - oy_;
    if (head_.empty() || cx < 0 || cy < 0 || cx >= gx_ || cy >= gy_) {
      regrow(p);
    } else {
      link(i, cx, cy);
    }
    return i;
  }

  std::size_t size() const { return points_.size(); }
  const Eigen::Vector3d& point(int i) const { return points_[static_cast<std::size_t>(i)]; }

  // Index of the nearest point (Euclidean); at equal distance the smallest index.
  // -1 when empty. dist2 receives the squared distance.
  int nearest(const Eigen::Vector3d& q, double* dist2 = nullptr) const {
    int best = -1;
    double best_d = std::numeric_limits<double>::infinity();
    if (points_.empty()) {
      if (dist2) *dist2 = best_d;
      return best;
    }
    const double fxq = q.x() * inv_, fyq = q.y() * inv_;
    const long fqx = floorToLong(fxq), fqy = floorToLong(fyq);
    const long qx = fqx - ox_, qy = fqy - oy_;
    // Distance from q to its own cell's borders, in cells (q may lie outside the grid:
    // then the cell is virtual, the bound stays valid).
    const double mx = fxq - double(fqx), my = fyq - double(fqy);
    const double m = std::min(std::min(mx, 1.0 - mx), std::min(my, 1.0 - my));
    // Rings from the first that touches the occupied cells' bounding box to the last that does.
    const long r0 = std::max({0L, bx0_ - qx, qx - bx1_, by0_ - qy, qy - by1_});
    const long r1 = std::max({qx - bx0_, bx1_ - qx, qy - by0_, by1_ - qy});
    for (long r = r0; r <= r1; ++r) {
      // Every point of ring r is at least lb away in x,y (a 1e-9 m slack against the
      // rounding of the cell arithmetic keeps the bound conservative).
      if (r > 0) {
        const double lb = std::max(0.0, (double(r - 1) + m) * cell_ - 1e-9);
        if (lb * lb > best_d) break;
      }
      if (r == 0) {  // r0 == 0: q's cell is inside the box
        scanCell(qx, qy, q, best, best_d);
        continue;
      }
      // Ring r: two rows, each over its occupied x range only, and two columns.
      const long x0 = qx - r, x1 = qx + r, y0 = qy - r, y1 = qy + r;
      if (y0 >= by0_) scanRow(y0, x0, x1, q, best, best_d);
      if (y1 <= by1_) scanRow(y1, x0, x1, q, best, best_d);
      const long cy0 = std::max(y0 + 1, by0_), cy1 = std::min(y1 - 1, by1_);
      for (long y = cy0; y <= cy1; ++y) {
        const long a = row_lo_[static_cast<std::size_t>(y)], b = row_hi_[static_cast<std::size_t>(y)];
        if (x0 >= a && x0 <= b) scanCell(x0, y, q, best, best_d);
        if (x1 >= a && x1 <= b) scanCell(x1, y, q, best, best_d);
      }
    }
    if (dist2) *dist2 = best_d;
    return best;
  }

 private:
  long cellOf(double v) const { return floorToLong(v * inv_); }
  void resetBounds() {
    row_lo_.assign(static_cast<std::size_t>(gy_), std::numeric_limits<int>::max());
    row_hi_.assign(static_cast<std::size_t>(gy_), std::numeric_limits<int>::min());
    bx0_ = by0_ = std::numeric_limits<long>::max();
    bx1_ = by1_ = std::numeric_limits<long>::min();
  }

  void link(int i, long cx, long cy) {
    int& lo = row_lo_[static_cast<std::size_t>(cy)];
    int& hi = row_hi_[static_cast<std::size_t>(cy)];
    lo = std::min(lo, int(cx));
    hi = std::max(hi, int(cx));
    bx0_ = std::min(bx0_, cx);
    bx1_ = std::max(bx1_, cx);
    by0_ = std::min(by0_, cy);
    by1_ = std::max(by1_, cy);
    int& h = head_[static_cast<std::size_t>(cy * gx_ + cx)];
    next_[static_cast<std::size_t>(i)] = h;
    h = i;
  }

  void scanRow(long y, long x0, long x1, const Eigen::Vector3d& q, int& best, double& best_d) const {
    const long a = std::max(x0, long(row_lo_[static_cast<std::size_t>(y)]));
    const long b = std::min(x1, long(row_hi_[static_cast<std::size_t>(y)]));
    for (long x = a; x <= b; ++x) scanCell(x, y, q, best, best_d);
  }

  // Cell (cx, cy) lies inside the grid.
  void scanCell(long cx, long cy, const Eigen::Vector3d& q, int& best, double& best_d) const {
    for (int i = head_[static_cast<std::size_t>(cy * gx_ + cx)]; i >= 0; i = next_[static_cast<std::size_t>(i)]) {
      const Eigen::Vector3d& p = points_[static_cast<std::size_t>(i)];
      const double dx = p.x() - q.x(), dy = p.y() - q.y(), dz = p.z() - q.z();
      const double d = dx * dx + dy * dy + dz * dz;
      if (d < best_d || (d == best_d && i < best)) {
        best_d = d;
        best = i;
      }
    }
  }

  // New bounds: the cells of the current points plus the margin (so the grid follows
  // the robot instead of growing over the whole run); every point is linked again.
  void regrow(const Eigen::Vector3d& p) {
    long lx = cellOf(p.x()), hx = lx, ly = cellOf(p.y()), hy = ly;
    for (const Eigen::Vector3d& o : points_) {
      const long cx = cellOf(o.x()), cy = cellOf(o.y());
      lx = std::min(lx, cx);
      hx = std::max(hx, cx);
      ly = std::min(ly, cy);
      hy = std::max(hy, cy);
    }
    lx -= margin_cells_;
    ly -= margin_cells_;
    hx += margin_cells_;
    hy += margin_cells_;
    ox_ = lx;
    oy_ = ly;
    gx_ = hx - lx + 1;
    gy_ = hy - ly + 1;
    head_.assign(static_cast<std::size_t>(gx_ * gy_), -1);
    resetBounds();
    for (std::size_t i = 0; i < points_.size(); ++i)
      link(static_cast<int>(i), cellOf(points_[i].x()) - ox_, cellOf(points_[i].y()) - oy_);
  }

  double cell_, inv_;
  long margin_cells_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<int> next_;  // next point in the same cell, -1 at the end
  std::vector<int> head_;  // first point per cell, -1 when empty
  long ox_ = 0, oy_ = 0;   // grid cell (0,0) in global cell indices
  long gx_ = 0, gy_ = 0;
  std::vector<int> row_lo_, row_hi_;  // occupied x range per grid row (empty: lo > hi)
  // Bounding box of the occupied cells (grid coordinates); empty when min > max.
  long bx0_ = std::numeric_limits<long>::max(), bx1_ = std::numeric_limits<long>::min();
  long by0_ = std::numeric_limits<long>::max(), by1_ = std::numeric_limits<long>::min();
};

}  // namespace explore
