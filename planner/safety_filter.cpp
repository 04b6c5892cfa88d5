#include "planner/safety_filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace explore {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEscapeHold = 0.5;  // s an escape motion is kept up once it starts
// m: a motion whose closest gap equals the gap now (to rounding; alongside a face) does
// not come closer. Without it, a body overlapping a cell beside it by 5 mm could
// not drive along it (the roll-out read the same gap, 1 ulp less) and stood until the
// run ended stuck (corridor, Ada seed 1, 543 s).
constexpr double kSame = 1e-9;
constexpr double kStopTurnSpeed = 0.5;  // m/s (stop_turning)
}  // namespace

SafetyFilter::SafetyFilter(const SafetyParams& params, const SafetyBody& body)
    : p_(params), body_(body), half_diag_(0.5 * std::hypot(body.length, body.width)) {
  side_clearance_ = std::max(p_.side_clearance, 1e-6);
  side_extra_ = std::max(0.0, p_.clearance - p_.side_clearance);
}

void SafetyFilter::gather(const LocalView& view, const ObstacleGrid* grid, const Eigen::Vector2d& p, double radius) {
  cells_.clear();
  boxes_.clear();
  const bool points = grid && grid->pointWalls();
  if (grid && points) {
    thread_local std::vector<ObstacleGrid::Box> found;
    found.clear();
    grid->boxesNear(p, radius, found);
    for (const auto& b : found) boxes_.emplace_back(b.centre.x(), b.centre.y(), b.half.x(), b.half.y());
  } else if (grid) {
    scratch_.clear();
    grid->obstaclesNear(p, radius, scratch_);
    for (const auto& c : scratch_) cells_.emplace_back(c.x(), c.y(), 0.5 * grid->cellSize());
  }
  if (view.nx() <= 0 || view.ny() <= 0) return;
  const double s = view.cellSize();
  const Eigen::Vector2d o = view.cellCentre(0, 0);
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - radius - o.x()) / s)));
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - radius - o.y()) / s)));
  const int x1 = std::min(view.nx() - 1, static_cast<int>(std::ceil((p.x() + radius - o.x()) / s)));
  const int y1 = std::min(view.ny() - 1, static_cast<int>(std::ceil((p.y() + radius - o.y()) / s)));
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix)
      if (view.at(ix, iy).obstacle) {
        const Eigen::Vector2d c = view.cellCentre(ix, iy);
        // A column whose raw hits are in the grid is there, to the point.
        if (points && grid->anyCellIn(c.array() - 0.5 * s, c.array() + 0.5 * s)) continue;
        cells_.emplace_back(c.x(), c.y(), p_.view_cell_extent * 0.5 * s);
      }
}

void SafetyFilter::setLean(const Pose& robot) {
  lean_.setZero();
  if (!p_.lean) return;
  // The body's up axis, tilted with the ground; the top stands `height` along it.
  const Eigen::Vector3d up = robot.rotation().col(2);
  lean_ = body_.height * up.head<2>();
}

SafetyFilter::BodyRect SafetyFilter::bodyAt(const Eigen::Vector2d& p, double c, double s) const {
  BodyRect b{p, c, s, 0.5 * body_.length, 0.5 * body_.width};
  if (lean_.x() == 0.0 && lean_.y() == 0.0) return b;
  // The footprint and the same rectangle moved by the lean: their bounding rectangle
  // along the body's axes (the ground's normal is taken as fixed over a roll-out).
  b.centre += 0.5 * lean_;
  b.hl += 0.5 * std::abs(c * lean_.x() + s * lean_.y());
  b.hw += 0.5 * std::abs(-s * lean_.x() + c * lean_.y());
  return b;
}

double SafetyFilter::nearestGap(const Eigen::Vector2d& p, double yaw) const {
  const BodyRect b = bodyAt(p, std::cos(yaw), std::sin(yaw));
  double best = kInf;
  for (const auto& cell : cells_) best = std::min(best, gap(cell, b));
  for (const auto& box : boxes_) best = std::min(best, boxGap(box, b));
  return best;
}

double SafetyFilter::boxGap(const Eigen::Vector4d& box, const BodyRect& body) const {
  // Separating axes of the two rectangles (the body's and the box's): the largest
  // separation is the gap where a face is nearest (a wall's face: exact); when they
  // overlap, minus the smallest penetration. Beside the body the gap across it is
  // weighed with side_clearance.
  const Eigen::Vector2d& p = body.centre;
  const double c = body.c, s = body.s;
  const double dx = box.x() - p.x(), dy = box.y() - p.y(), hx = box.z(), hy = box.w();
  const double hl = body.hl, hw = body.hw, ac = std::abs(c), as = std::abs(s);
  const double su = std::abs(c * dx + s * dy) - (hl + hx * ac + hy * as);
  const double sv = std::abs(-s * dx + c * dy) - (hw + hx * as + hy * ac);
  const double sx = std::abs(dx) - (ac * hl + as * hw + hx);
  const double sy = std::abs(dy) - (as * hl + ac * hw + hy);
  const double sat = std::max(std::max(su, sv), std::max(sx, sy));
  // Beside the body (to within a 0.1 m grid cell of its ends), ahead of or behind it, or
  // overlapping it: the axes' bound.
  if (sat <= 0.0 || su <= 0.1 || sv <= 0.0) return std::max(std::max(su, sideGap(sv)), std::max(sx, sy));
  // Off a corner of the body the axes' bound reads short (a post 0.2 m out on the
  // corner's diagonal reads 0.141 m): the distance between the two rectangles, from the
  // nearest corner of either.
  double d2 = kInf;
  const double bx[2] = {box.x() - hx, box.x() + hx}, by[2] = {box.y() - hy, box.y() + hy};
  for (const double x : bx)
    for (const double y : by) {  // the box's corners to the body
      const double qx = x - p.x(), qy = y - p.y();
      const double ex = std::max(std::abs(c * qx + s * qy) - hl, 0.0), ey = std::max(std::abs(-s * qx + c * qy) - hw, 0.0);
      d2 = std::min(d2, ex * ex + ey * ey);
    }
  for (const double a : {-hl, hl})
    for (const double b : {-hw, hw}) {  // the body's corners to the box
      const double rx = p.x() + c * a - s * b, ry = p.y() + s * a + c * b;
      const double ex = std::max(std::abs(rx - box.x()) - hx, 0.0), ey = std::max(std::abs(ry - box.y()) - hy, 0.0);
      d2 = std::min(d2, ex * ex + ey * ey);
    }
  return std::sqrt(d2);
}

double SafetyFilter::gap(const Eigen::Vector3d& cell, const BodyRect& b) const {
  const Eigen::Vector2d& p = b.centre;
  const double c = b.c, s = b.s;
  const double dx = cell.x() - p.x(), dy = cell.y() - p.y();
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  // Signed distance from the body's rectangle, less the cell's half size: negative when
  // they overlap, by how much. (Clamped at 0, every motion of a body already touching a
  // cell looked harmless, and a turn in place there swung a corner into a wall.)
  const double ex = std::abs(lx) - b.hl, ey = std::abs(ly) - b.hw;
  if (ex <= 0.0 && side_extra_ > 0.0) return sideGap(ey - cell.z());  // alongside the body
  const double ox = std::max(ex, 0.0), oy = std::max(ey, 0.0);
  return std::sqrt(ox * ox + oy * oy) + std::min(std::max(ex, ey), 0.0) - cell.z();
}

double SafetyFilter::clearanceAt(const LocalView& view, const ObstacleGrid* grid, const Pose& robot, double radius) {
  setLean(robot);
  gather(view, grid, robot.position.head<2>(), radius);
  return nearestGap(robot.position.head<2>(), robot.yaw);
}

double SafetyFilter::rollout(const Eigen::Vector2d& p0, double yaw0, const VelocityCommand& c, double floor) const {
  const double a = std::max(body_.max_accel, 1e-3), h = std::max(p_.step_s, 1e-3);
  // The poses first (held for hold_s, then a straight stop: the filter can always
  // choose to stop next tick), then only the cells near their bounding box.
  thread_local std::vector<Eigen::Vector3d> poses;  // x, y, yaw
  thread_local std::vector<const Eigen::Vector3d*> near;
  poses.clear();
  Eigen::Vector2d p = p0, lo = p0, hi = p0;
  double yaw = yaw0, v = speed_;
  for (double t = h; t <= p_.hold_s + 1e-9 || std::abs(v) > 1e-9; t += h) {
    const bool hold = t <= p_.hold_s + 1e-9;
    const double target = hold ? c.forward : 0.0;
    const double v1 = std::clamp(target, v - a * h, v + a * h);
    const double w = hold ? c.yaw_rate : 0.0;
    const double mid = yaw + 0.5 * w * h;  // midpoint rule on the arc
    p += 0.5 * (v + v1) * h * Eigen::Vector2d(std::cos(mid), std::sin(mid));
    yaw += w * h;
    v = v1;
    poses.emplace_back(p.x(), p.y(), yaw);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // A cell farther than this from the box cannot set a gap below `floor`... nor any
  // gap the caller compares: it is at least reach - half_diag away from every pose.
  const double reach = half_diag_ + lean_.norm() + std::max(floor, p_.clearance) + 0.5;
  near.clear();
  for (const auto& cell : cells_)
    if (cell.x() >= lo.x() - reach && cell.x() <= hi.x() + reach && cell.y() >= lo.y() - reach &&
        cell.y() <= hi.y() + reach)
      near.push_back(&cell);
  thread_local std::vector<const Eigen::Vector4d*> near_boxes;
  near_boxes.clear();
  for (const auto& box : boxes_)
    if (box.x() >= lo.x() - reach && box.x() <= hi.x() + reach && box.y() >= lo.y() - reach &&
        box.y() <= hi.y() + reach)
      near_boxes.push_back(&box);
  double best = kInf;
  for (const Eigen::Vector3d& q : poses) {
    const BodyRect b = bodyAt(q.head<2>(), std::cos(q.z()), std::sin(q.z()));
    for (const Eigen::Vector3d* cell : near) best = std::min(best, gap(*cell, b));
    for (const Eigen::Vector4d* box : near_boxes) best = std::min(best, boxGap(*box, b));
    if (best < floor) break;  // below what any use of the margin needs
  }
  return best;
}

VelocityCommand SafetyFilter::filter(const LocalView& view, const ObstacleGrid* grid, const Pose& robot,
                                     const VelocityCommand& desired, double dt) {
  VelocityCommand out = desired;
  ++stats_.commands;
  const bool wants_motion = std::abs(desired.forward) > 1e-6 || std::abs(desired.yaw_rate) > 1e-6;
  bool forced_stop = false;
  if (p_.enabled && wants_motion) {
    setLean(robot);
    const Eigen::Vector2d p = robot.position.head<2>();
    const double a = std::max(body_.max_accel, 1e-3);
    const double vmax = std::max({body_.max_speed, std::abs(speed_), std::abs(desired.forward)});
    const double reach = vmax * p_.hold_s + vmax * vmax / (2.0 * a) + p_.step_s * vmax;
    gather(view, grid, p, half_diag_ + lean_.norm() + p_.clearance + reach + 0.25);
    if (!cells_.empty() || !boxes_.empty()) {
      const double now = nearestGap(p, robot.yaw);
      // Already closer than the clearance (a narrow passage, or the view changed):
      // anything that brings the body no more than `tolerance` closer still goes, but
      // not below escape_min. (Without that floor, approaches each within the tolerance
      // added up: a recovery reverse at 5 deg to a wall crept into it in a corridor run.)
      const double need =
          std::min(p_.clearance, std::max(now - p_.tolerance, std::min(now, p_.escape_min)));
      // At most nine options, tried in order, and two creeps (fixed storage: this runs
      // every physics step).
      std::array<VelocityCommand, 11> options;
      std::array<double, 11> margin{};
      std::size_t n = 0;
      options[n++] = desired;
      if (std::abs(desired.forward) > 1e-6) {
        options[n++] = {0.5 * desired.forward, desired.yaw_rate};
        options[n++] = {0.25 * desired.forward, desired.yaw_rate};
        options[n++] = {0.125 * desired.forward, desired.yaw_rate};
        if (std::abs(desired.yaw_rate) > 1e-6) options[n++] = {0.0, desired.yaw_rate};
      }
      // Turning in place the other way round: where one corner would swing into a
      // wall, the other direction often clears it (the follower then keeps turning
      // that way once the heading error passes 180 deg).
      if (std::abs(desired.yaw_rate) > 1e-6) options[n++] = {0.0, -desired.yaw_rate};
      // Last, straight on: close beside a wall no turn may go (a corner swings into it),
      // and only driving on at the slight angle away from it makes room to turn.
      if (std::abs(desired.forward) > 1e-6 && std::abs(desired.yaw_rate) > 1e-6)
        options[n++] = {desired.forward, 0.0};
      // gentle_turns: then the wanted speed with a quarter and an eighth of the turn.
      if (p_.gentle_turns && std::abs(desired.forward) > 1e-6 && std::abs(desired.yaw_rate) > 1e-6) {
        options[n++] = {desired.forward, 0.25 * desired.yaw_rate};
        options[n++] = {desired.forward, 0.125 * desired.yaw_rate};
      }
      out = VelocityCommand{};
      forced_stop = true;
      for (std::size_t i = 0; i < n; ++i) {
        margin[i] = rollout(p, robot.yaw, options[i], std::min(need, p_.escape_min));
        if (margin[i] >= need - kSame) {
          out = options[i];
          forced_stop = false;
          break;
        }
      }
      // stop_turning: a stop from speed brakes with the turn (or none) whose rollout keeps
      // the largest gap (evaluated in full: no floor). Slower than kStopTurnSpeed the stop is
      // short and a turn would be a motion of its own (a corner swung into a chair).
      if (forced_stop && p_.stop_turning && std::abs(speed_) >= kStopTurnSpeed) {
        double best_gap = -kInf;
        for (const double w : {0.0, desired.yaw_rate, -desired.yaw_rate, last_yaw_rate_}) {
          const VelocityCommand brake{0.0, w};
          const double g = rollout(p, robot.yaw, brake, -kInf);
          if (g > best_gap + kSame) best_gap = g, out = brake;
        }
      }
      // Held at a stop for escape_s although a motion is wanted (a passage narrower than
      // the clearance, or the view changed under the robot): the motion that keeps the
      // most clearance goes for a moment, if it stays escape_min clear of everything.
      if (forced_stop && (stopped_for_ >= p_.escape_s || escape_left_ > 0.0)) {
        auto best = static_cast<std::size_t>(std::max_element(margin.begin(), margin.begin() + n) - margin.begin());
        bool creep = false;
        if (margin[best] < p_.escape_min && p_.creep_speed > 0.0) {
          // None keeps the floor: creep straight, the way that keeps more.
          std::size_t k = n;
          for (const double v : {-p_.creep_speed, p_.creep_speed}) {
            options[k] = {v, 0.0};
            margin[k] = rollout(p, robot.yaw, options[k], p_.escape_min);
            ++k;
          }
          const std::size_t c = margin[n + 1] > margin[n] ? n + 1 : n;
          if (margin[c] >= p_.escape_min) best = c, creep = true;
        }
        if (margin[best] >= p_.escape_min) {
          if (escape_left_ <= 0.0) {
            escape_left_ = kEscapeHold;
            ++stats_.escapes;
            stats_.creeps += creep;
          }
          out = options[best];
          forced_stop = false;
          escape_left_ -= dt;
        }
      } else if (!forced_stop) {
        escape_left_ = 0.0;
      }
      const bool changed = out.forward != desired.forward || out.yaw_rate != desired.yaw_rate;
      stats_.vetoed += changed;
      stats_.stops += forced_stop;
    }
  }
  stopped_for_ = forced_stop ? stopped_for_ + dt : 0.0;
  last_yaw_rate_ = out.yaw_rate;
  const double dv = std::max(body_.max_accel, 1e-3) * dt;
  speed_ = std::clamp(std::clamp(out.forward, -body_.max_speed, body_.max_speed), speed_ - dv, speed_ + dv);
  return out;
}

}  // namespace explore
