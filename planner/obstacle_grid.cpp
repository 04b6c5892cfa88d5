#include "planner/obstacle_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace explore {

ObstacleGrid::ObstacleGrid(const ObstacleGridParams& params, const Rect& bounds) : p_(params) {
  if (!(p_.cell > 0.0)) throw std::invalid_argument("obstacle grid: cell must be > 0");
  if (p_.walls != "cell" && p_.walls != "points")
    throw std::invalid_argument("obstacle grid: walls must be cell or points");
  if (p_.levels < 0.0) throw std::invalid_argument("obstacle grid: levels must be >= 0");
  if (p_.raised < 0.0) throw std::invalid_argument("obstacle grid: raised must be >= 0");
  points_ = p_.walls == "points";
  origin_ = bounds.min;
  nx_ = std::max(1, static_cast<int>(std::ceil(bounds.width() / p_.cell)));
  ny_ = std::max(1, static_cast<int>(std::ceil(bounds.height() / p_.cell)));
  cells_.assign(static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_), Cell{});
  if (points_) rises_.assign(cells_.size(), Rise{});
  if (p_.levels > 0.0) levels_.assign(cells_.size(), 0.0f);
  if (p_.raised > 0.0) raised_.assign(cells_.size(), 0);
}

void ObstacleGrid::markRaised(int ix, int iy) {
  const std::size_t i = at(ix, iy);
  const Cell& c = cells_[i];
  const float h = static_cast<float>(p_.raised);
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int jx = ix + dx, jy = iy + dy;
      if ((dx == 0 && dy == 0) || jx < 0 || jy < 0 || jx >= nx_ || jy >= ny_) continue;
      const std::size_t j = at(jx, jy);
      const Cell& n = cells_[j];
      if (n.zmax < n.zmin) continue;  // no points
      if (!levels_.empty() && std::abs(levels_[j] - levels_[i]) > static_cast<float>(p_.levels)) continue;
      if (c.zmin > n.zmax + h) raised_[i] = 1;
      if (n.zmin > c.zmax + h) raised_[j] = 1;
    }
}

ObstacleGrid::Range ObstacleGrid::cellsTouching(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  return {std::max(0, static_cast<int>(std::floor((lo.x() - origin_.x()) / p_.cell))),
          std::max(0, static_cast<int>(std::floor((lo.y() - origin_.y()) / p_.cell))),
          std::min(nx_ - 1, static_cast<int>(std::floor((hi.x() - origin_.x()) / p_.cell))),
          std::min(ny_ - 1, static_cast<int>(std::floor((hi.y() - origin_.y()) / p_.cell)))};
}

bool ObstacleGrid::index(double x, double y, int& ix, int& iy) const {
  const double fx = std::floor((x - origin_.x()) / p_.cell), fy = std::floor((y - origin_.y()) / p_.cell);
  if (!(fx >= 0 && fy >= 0 && fx < nx_ && fy < ny_)) return false;
  ix = static_cast<int>(fx);
  iy = static_cast<int>(fy);
  return true;
}

void ObstacleGrid::addPoint(const Eigen::Vector3f& p) {
  int ix, iy;
  if (!index(p.x(), p.y(), ix, iy)) return;
  Cell& c = cells_[at(ix, iy)];
  if (!levels_.empty()) {
    float& level = levels_[at(ix, iy)];
    if (c.zmax >= c.zmin && std::abs(level - ground_) > static_cast<float>(p_.levels)) {
      c = Cell{};  // another level's points
      if (points_) rises_[at(ix, iy)] = Rise{};
      if (!raised_.empty()) raised_[at(ix, iy)] = 0;
    }
    if (c.zmax < c.zmin) level = ground_;  // the cell's first point
  }
  const bool first = c.zmax < c.zmin;
  c.zmin = std::min(c.zmin, p.z());
  c.zmax = std::max(c.zmax, p.z());
  // A pair of cells is a step up at the first moment both hold points or never: later
  // points only lower zmin and raise zmax. So a cell's first point is where to look.
  if (first && !raised_.empty()) markRaised(ix, iy);
  if (!points_) return;
  // The point's place within the cell, rounded outwards to 1/255 of it.
  Rise& r = rises_[at(ix, iy)];
  const double fx = std::clamp((p.x() - origin_.x()) / p_.cell - ix, 0.0, 1.0) * 255.0;
  const double fy = std::clamp((p.y() - origin_.y()) / p_.cell - iy, 0.0, 1.0) * 255.0;
  const auto lo = [](double f) { return static_cast<std::uint8_t>(std::floor(f)); };
  const auto hi = [](double f) { return static_cast<std::uint8_t>(std::min(255.0, std::ceil(f))); };
  const float h = static_cast<float>(p_.obstacle_height);
  if (p.z() > c.zmin + h) {
    r.high.add(lo(fx), hi(fx), lo(fy), hi(fy));
  } else {
    r.low.add(lo(fx), hi(fx), lo(fy), hi(fy));
    r.low_zmax = std::max(r.low_zmax, p.z());
  }
  if (r.low_zmax > c.zmin + h) {  // zmin fell: some of `low` now rise above it
    r.high.add(r.low);
    r.low = Extent{};
    r.low_zmax = -1e30f;
  }
}

ObstacleGrid::Box ObstacleGrid::boxOf(int ix, int iy) const {
  const Eigen::Vector2d corner = origin_ + Eigen::Vector2d(ix * p_.cell, iy * p_.cell);
  if (!points_ || rises_[at(ix, iy)].high.empty()) {
    const double h = 0.5 * p_.cell;
    return {corner + Eigen::Vector2d(h, h), Eigen::Vector2d(h, h)};
  }
  const Extent& e = rises_[at(ix, iy)].high;
  const double k = p_.cell / 255.0;
  const Eigen::Vector2d lo = corner + k * Eigen::Vector2d(e.x0, e.y0);
  const Eigen::Vector2d hi = corner + k * Eigen::Vector2d(e.x1, e.y1);
  return {0.5 * (lo + hi), 0.5 * (hi - lo)};
}

void ObstacleGrid::insert(const Scan& scan, double ground_z) {
  const Eigen::Vector3f o = scan.origin().cast<float>();
  const float r2 = static_cast<float>(p_.max_range * p_.max_range);
  const float lo = static_cast<float>(ground_z - p_.band_below), hi = static_cast<float>(ground_z + p_.band_above);
  if (p_.levels > 0.0) ground_ = static_cast<float>(ground_z);
  for (const ScanRay& r : scan.rays) {
    if (!r.hit) continue;
    const Eigen::Vector3f& q = r.p_world;
    if (q.z() < lo || q.z() > hi) continue;
    if ((q - o).head<2>().squaredNorm() > r2) continue;
    addPoint(q);
  }
}

bool ObstacleGrid::obstacle(double x, double y) const {
  int ix, iy;
  if (!index(x, y, ix, iy)) return false;
  return isObstacle(at(ix, iy));
}

void ObstacleGrid::obstaclesNear(const Eigen::Vector2d& p, double radius, std::vector<Eigen::Vector2d>& out) const {
  const Range r = cellsTouching({p.x() - radius, p.y() - radius}, {p.x() + radius, p.y() + radius});
  for (int iy = r.y0; iy <= r.y1; ++iy)
    for (int ix = r.x0; ix <= r.x1; ++ix)
      if (isObstacle(at(ix, iy)))
        out.push_back(origin_ + Eigen::Vector2d((ix + 0.5) * p_.cell, (iy + 0.5) * p_.cell));
}

bool ObstacleGrid::anyInRect(const Eigen::Vector2d& c, const Eigen::Vector2d& u, double hl, double hw) const {
  const Eigen::Vector2d v(-u.y(), u.x());
  const double ex = std::abs(u.x()) * hl + std::abs(v.x()) * hw, ey = std::abs(u.y()) * hl + std::abs(v.y()) * hw;
  const Range r = cellsTouching({c.x() - ex, c.y() - ey}, {c.x() + ex, c.y() + ey});
  for (int iy = r.y0; iy <= r.y1; ++iy)
    for (int ix = r.x0; ix <= r.x1; ++ix) {
      if (!isObstacle(at(ix, iy))) continue;
      if (!points_) {
        const Eigen::Vector2d d = origin_ + Eigen::Vector2d((ix + 0.5) * p_.cell, (iy + 0.5) * p_.cell) - c;
        if (std::abs(d.dot(u)) < hl && std::abs(d.dot(v)) < hw) return true;
        continue;
      }
      // The points' box against the rectangle: they overlap unless an axis of either
      // separates them (strictly inside, as a centre is read above).
      const Box b = boxOf(ix, iy);
      const Eigen::Vector2d d = b.centre - c;
      if (std::abs(d.x()) >= ex + b.half.x() || std::abs(d.y()) >= ey + b.half.y()) continue;
      if (std::abs(d.dot(u)) >= hl + b.half.x() * std::abs(u.x()) + b.half.y() * std::abs(u.y())) continue;
      if (std::abs(d.dot(v)) >= hw + b.half.x() * std::abs(v.x()) + b.half.y() * std::abs(v.y())) continue;
      return true;
    }
  return false;
}

void ObstacleGrid::boxesNear(const Eigen::Vector2d& p, double radius, std::vector<Box>& out) const {
  const Range r = cellsTouching({p.x() - radius, p.y() - radius}, {p.x() + radius, p.y() + radius});
  for (int iy = r.y0; iy <= r.y1; ++iy)
    for (int ix = r.x0; ix <= r.x1; ++ix)
      if (isObstacle(at(ix, iy))) out.push_back(boxOf(ix, iy));
}

double ObstacleGrid::distanceToNearest(const Eigen::Vector2d& p, double reach) const {
  const Range r = cellsTouching({p.x() - reach, p.y() - reach}, {p.x() + reach, p.y() + reach});
  double best2 = reach * reach;
  for (int iy = r.y0; iy <= r.y1; ++iy)
    for (int ix = r.x0; ix <= r.x1; ++ix) {
      if (!isObstacle(at(ix, iy))) continue;
      const Box b = boxOf(ix, iy);
      const Eigen::Vector2d d = ((p - b.centre).cwiseAbs() - b.half).cwiseMax(0.0);
      best2 = std::min(best2, d.squaredNorm());
    }
  return std::sqrt(best2);
}

bool ObstacleGrid::anyCellIn(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) const {
  const Range r = cellsTouching(lo, hi);
  for (int iy = r.y0; iy <= r.y1; ++iy)
    for (int ix = r.x0; ix <= r.x1; ++ix)
      if (isObstacle(at(ix, iy))) return true;
  return false;
}

}  // namespace explore
