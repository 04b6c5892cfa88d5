#include "planner/path_centring.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace explore {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

PathCentring::PathCentring(const PathCentringParams& params) : p_(params) {
  // The lattice within `shift`, nearest first (ties in the order built: deterministic).
  const int n = static_cast<int>(std::floor(p_.shift / 0.05 + 1e-9));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      if ((i != 0 || j != 0) && i * i + j * j <= n * n) offsets_.emplace_back(0.05 * i, 0.05 * j);
  std::stable_sort(offsets_.begin(), offsets_.end(),
                   [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.squaredNorm() < b.squaredNorm(); });
}

// Where the waypoint p between prev and next goes (planner.centre_shift): the lattice
// point nearest p among those farthest (up to centre_enough) from the obstacles whose
// edges to prev and next pass the check, and, if the robot turns in place at p (`turn`),
// the turning circle too. p itself when none is better by 2 cm.
Eigen::Vector3d PathCentring::centred(const Eigen::Vector3d& prev, const Eigen::Vector3d& p,
                                      const Eigen::Vector3d& next, bool turn, const EdgeCheck& check, long& checks) {
  const double d0 = std::min(clearance_(p.head<2>()), p_.enough);
  if (d0 >= p_.enough) return p;
  // Candidates by clearance (capped), nearest first among equals; a few are checked.
  std::vector<std::pair<double, std::size_t>> cand;
  for (std::size_t k = 0; k < offsets_.size(); ++k) {
    const double d = std::min(clearance_(p.head<2>() + offsets_[k]), p_.enough);
    if (d > d0 + 0.02) cand.emplace_back(-d, k);
  }
  std::stable_sort(cand.begin(), cand.end(),
                   [](const std::pair<double, std::size_t>& a, const std::pair<double, std::size_t>& b) {
                     return a.first < b.first;
                   });
  int tries = 0;
  for (const auto& c : cand) {
    if (++tries > 6) break;
    Eigen::Vector3d q = p;
    q.head<2>() += offsets_[c.second];
    checks += 2 + turn;
    if (check(prev, q) && check(q, next) && (!turn || check(q, q))) return q;
  }
  return p;
}

bool turnsInPlace(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                  double turn_in_place_deg) {
  const Eigen::Vector2d in = (b - a).head<2>(), out = (c - b).head<2>();
  if (in.norm() < 1e-6 || out.norm() < 1e-6) return false;
  return in.normalized().dot(out.normalized()) < std::cos(turn_in_place_deg * kPi / 180.0);
}

// The robot at p (heading yaw) would turn in place towards `next` but its turning
// circle does not fit there (it stopped beside a wall): the nearest lattice point ahead
// (within 50 deg of its heading, 0.3 m to 2 centre_enough away, so that it drives there
// without turning on the spot: out of a door into the room) where it does, with the
// edge on passing the check. The way there is an arc the body's check along a straight
// edge would misjudge (the body turns on it as it goes); the safety layer watches it.
std::optional<Eigen::Vector3d> PathCentring::turnPlace(const Eigen::Vector3d& p, double yaw,
                                                       const Eigen::Vector3d& next, const EdgeCheck& check,
                                                       long& checks) const {
  const Eigen::Vector2d heading(std::cos(yaw), std::sin(yaw)), out = (next - p).head<2>();
  if (out.norm() < 1e-6 || heading.dot(out.normalized()) >= std::cos(p_.turn_in_place_deg * kPi / 180.0))
    return std::nullopt;
  // It can turn here when far enough from the obstacles, or when not nearer than
  // turn_clearance and the turning circle passes the check (asked only then).
  const double c0 = clearance_(p.head<2>());
  if (c0 >= p_.enough) return std::nullopt;
  if (c0 >= p_.turn_clearance) {
    ++checks;
    if (check(p, p)) return std::nullopt;
  }
  const double reach = 2.0 * p_.enough;
  const int n = static_cast<int>(std::floor(reach / 0.05 + 1e-9));
  std::vector<std::pair<double, Eigen::Vector2d>> cand;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) {
      const Eigen::Vector2d o(0.05 * i, 0.05 * j);
      const double r = o.norm();
      if (r < 0.3 || r > reach + 1e-9 || heading.dot(o / r) < std::cos(50.0 * kPi / 180.0)) continue;
      cand.emplace_back(r, o);
    }
  std::stable_sort(cand.begin(), cand.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  int tries = 0;
  for (const auto& c : cand) {
    Eigen::Vector3d q = p;
    q.head<2>() += c.second;
    if (clearance_(q.head<2>()) < p_.enough - 1e-9) continue;
    if (++tries > 6) break;
    checks += 2;
    if (check(q, q) && check(q, next)) return q;
  }
  return std::nullopt;
}

std::pair<double, double> PathCentring::narrowest(const Eigen::Vector2d& a, const Eigen::Vector2d& d, int n) const {
  double tmin = 0.0, cmin = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) {
    const double t = double(i) / n;
    const double c = clearance_(a + t * d);
    if (c < cmin) cmin = c, tmin = t;
  }
  return {tmin, cmin};
}

std::optional<Eigen::Vector2d> PathCentring::farthestAcross(const Eigen::Vector2d& x, const Eigen::Vector2d& across,
                                                            double beat, double eps) const {
  const int steps = static_cast<int>(std::floor(p_.shift / 0.01 + 1e-9));
  std::optional<Eigen::Vector2d> out;
  for (int k = 1; k <= steps; ++k)
    for (const int sgn : {1, -1}) {
      const Eigen::Vector2d q = x + (0.01 * k * sgn) * across;
      const double c = std::min(clearance_(q), p_.enough);
      if (c > beat + eps) beat = c, out = q;
    }
  return out;
}

// Where a segment a-b passes closest to the obstacles (a door), the waypoints to add:
// that point moved across the segment to where it is farthest from them (a door's
// middle), as a straight run through it where there is room, if the edges pass the
// check; none when no place is better by 1 cm or the narrowest lies within 0.3 m of an end.
std::vector<Eigen::Vector3d> PathCentring::narrowsCentred(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                          const EdgeCheck& check, long& checks) const {
  const Eigen::Vector2d d = (b - a).head<2>();
  const double len = d.norm();
  if (len < 0.7) return {};
  const auto [tmin, cmin] = narrowest(a.head<2>(), d, static_cast<int>(std::ceil(len / 0.1)));
  if (cmin >= p_.enough || tmin * len < 0.3 || (1.0 - tmin) * len < 0.3) return {};
  const Eigen::Vector3d m = a + tmin * (b - a);
  const Eigen::Vector2d normal(-d.y() / len, d.x() / len);
  // Offsets across the segment: better by 1 cm.
  const auto across = farthestAcross(m.head<2>(), normal, cmin + 0.01, 0.0);
  if (!across) return {};
  Eigen::Vector3d out = m;
  out.head<2>() = *across;
  // Driven straight through: a run-up and a run-out across the narrow place, each
  // 0.45 m from its middle along the segment (the follower then needs no turn in it).
  const Eigen::Vector3d step = (0.45 / len) * (b - a);
  std::vector<Eigen::Vector3d> via;
  if (tmin * len > 0.6 && (1.0 - tmin) * len > 0.6) {
    checks += 3;
    if (check(a, out - step) && check(out - step, out + step) && check(out + step, b))
      via = {out - step, out + step};
  }
  if (via.empty()) {
    checks += 2;
    if (!check(a, out) || !check(out, b)) return {};
    via = {out};
  }
  return via;
}

// A door's middle is the saddle of the clearance (largest across its axis, smallest
// along it). From the segment's narrowest point, three rounds of: the axis, the direction
// (2 deg steps) in which the clearance opens on both sides (at 0.3 and 0.6 m both ways:
// along a door's axis both lead out of the wall, across it both into its frames); the
// point across it (within `shift`, 1 cm steps) farthest from the obstacles; the middle of
// the narrowest stretch along it (within 0.3 m). The run then goes along that axis.
std::optional<PathCentring::DoorRun> PathCentring::doorRun(const std::vector<Eigen::Vector3d>& pts, std::size_t k,
                                                           const EdgeCheck& check, long& checks) const {
  if (k + 1 >= pts.size()) return std::nullopt;
  const Eigen::Vector3d& a = pts[k];
  const Eigen::Vector3d& b = pts[k + 1];
  const Eigen::Vector2d d = (b - a).head<2>();
  const double len = d.norm();
  if (len < 1e-6) return std::nullopt;
  const auto [tmin, cmin] = narrowest(a.head<2>(), d, std::max(1, static_cast<int>(std::ceil(len / 0.05))));
  if (cmin >= p_.enough) return std::nullopt;
  const auto clear = [&](const Eigen::Vector2d& x) { return std::min(clearance_(x), p_.enough); };
  const auto opening = [&](const Eigen::Vector2d& c, const Eigen::Vector2d& u) {
    double o = p_.enough;
    for (const double r : {0.3, 0.6}) o = std::min({o, clear(c + r * u), clear(c - r * u)});
    return o;
  };
  Eigen::Vector2d x = a.head<2>() + tmin * d, axis(1.0, 0.0);
  for (int iter = 0; iter < 3; ++iter) {
    double best = -1.0;
    for (int k2 = 0; k2 < 90; ++k2) {  // 2 deg steps
      const double th = k2 * kPi / 90.0;
      const Eigen::Vector2d u(std::cos(th), std::sin(th));
      const double o = opening(x, u);
      if (o > best + 1e-9) best = o, axis = u;
    }
    if (const auto q = farthestAcross(x, Eigen::Vector2d(-axis.y(), axis.x()), clear(x), 1e-9)) x = *q;
    std::array<double, 61> row;  // the clearance along the axis, -0.30 .. 0.30 m
    for (int s2 = -30; s2 <= 30; ++s2) row[static_cast<std::size_t>(s2 + 30)] = clear(x + 0.01 * s2 * axis);
    const double lo = *std::min_element(row.begin(), row.end());
    double sum = 0.0;
    int cnt = 0;
    for (int s2 = -30; s2 <= 30; ++s2)
      if (row[static_cast<std::size_t>(s2 + 30)] <= lo + 0.01) sum += s2, ++cnt;
    x += 0.01 * (sum / cnt) * axis;
  }
  if (clear(x) >= p_.enough) return std::nullopt;  // a corridor, not a narrow place
  if (axis.dot(d) < 0.0) axis = -axis;
  Eigen::Vector3d mid = a + tmin * (b - a);
  mid.head<2>() = x;
  const auto along = [&](const Eigen::Vector3d& p) { return (p - mid).head<2>().dot(axis); };
  constexpr double kRun = 0.45;  // m either side of the middle: the 0.6 m body (0.3) out of a 0.3 m wall
  std::optional<std::size_t> from, to;
  for (std::size_t i = k + 1; i-- > 0 && k - i < 4;)
    if (along(pts[i]) <= -kRun) {
      from = i;
      break;
    }
  for (std::size_t j = k + 1; j < pts.size() && j - k <= 4; ++j)
    if (along(pts[j]) >= kRun) {
      to = j;
      break;
    }
  if (!from || !to) return std::nullopt;
  const Eigen::Vector3d& p = pts[*from];
  const Eigen::Vector3d& q = pts[*to];
  const Eigen::Vector3d ax3(axis.x(), axis.y(), 0.0);
  // The longer run first (more room to straighten before the door), as far as the ends allow.
  for (const double r : {0.6, kRun}) {
    const double r_in = std::min(r, -along(p)), r_out = std::min(r, along(q));
    const Eigen::Vector3d in = mid - r_in * ax3, out = mid + r_out * ax3;
    checks += 3;
    if (check(p, in) && check(in, out) && check(out, q)) return DoorRun{*from, *to, {in, out}};
  }
  return std::nullopt;
}

// The inner waypoints of the path (within `reach`) moved away from the
// obstacles (centred()), each after its predecessor, and a waypoint added where a
// segment passes a narrow place, in its middle (narrowsCentred()).
void PathCentring::centrePath(std::vector<Eigen::Vector3d>& pts, const EdgeCheck& check, const Rect& area,
                              double yaw, long& checks) {
  if (pts.size() >= 2 && area.contains(pts[0].head<2>())) {
    if (const auto q = turnPlace(pts[0], yaw, pts[1], check, checks)) pts.insert(pts.begin() + 1, *q);
  }
  double along = 0.0;
  for (std::size_t k = 1; k < pts.size() && along < p_.reach; ++k) {
    const auto in = [&](std::size_t j) { return area.contains(pts[j].head<2>()); };
    if (k + 1 < pts.size() && in(k) && in(k - 1) && in(k + 1))
      pts[k] = centred(pts[k - 1], pts[k], pts[k + 1], turnsInPlace(pts[k - 1], pts[k], pts[k + 1]), check, checks);
    if (in(k - 1) && in(k))
      if (const auto via = narrowsCentred(pts[k - 1], pts[k], check, checks); !via.empty()) {
        pts.insert(pts.begin() + static_cast<std::ptrdiff_t>(k), via.begin(), via.end());
        k += via.size() - 1;  // the last added; the old pts[k] is looked at next
        for (std::size_t j = k + 1 - via.size(); j <= k; ++j) along += (pts[j] - pts[j - 1]).norm();
        continue;
      }
    along += (pts[k] - pts[k - 1]).norm();
  }
}

}  // namespace explore
