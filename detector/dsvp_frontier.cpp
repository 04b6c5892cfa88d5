#include "detector/dsvp_frontier.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

namespace explore {

namespace {

// DSVP's terrain height for a grid point: the known cell's surface; a cell seen as
// not traversable (DSVP: points spanning >= 0.4 m) is skipped; an unknown cell takes
// the nearest known cell's height (updateTerrainElevationForUnknow), searched here
// within `reach` cells, else the robot's ground level.
std::optional<double> terrainHeight(const LocalView& view, double x, double y, double robot_ground, int reach) {
  const SurfaceCell* c = view.cell(x, y);
  if (c == nullptr) return std::nullopt;
  if (c->obstacle || (c->known && !c->traversable)) return std::nullopt;
  if (c->known) return double(c->z);
  const double cs = view.cellSize();
  for (int r = 1; r <= reach; ++r) {
    double best = 0.0, best_d2 = 1e300;
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (std::max(std::abs(dx), std::abs(dy)) != r) continue;  // the ring only
        const SurfaceCell* n = view.cell(x + dx * cs, y + dy * cs);
        if (n == nullptr || !n->known || !n->traversable) continue;
        const double d2 = double(dx * dx + dy * dy);
        if (d2 < best_d2) best_d2 = d2, best = double(n->z);
      }
    if (best_d2 < 1e300) return best;
  }
  return robot_ground;
}

}  // namespace

std::vector<Eigen::Vector3d> voxelGridFilter(const std::vector<Eigen::Vector3d>& points, double leaf) {
  // PCL's VoxelGrid sorts the points by cube index (x fastest, then y, then z) and
  // writes one centroid per cube in that order.
  std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3d, int>> cubes;
  for (const Eigen::Vector3d& p : points) {
    const auto k = std::make_tuple(long(std::floor(p.z() / leaf)), long(std::floor(p.y() / leaf)),
                                   long(std::floor(p.x() / leaf)));
    auto& [sum, n] = cubes[k];
    if (n == 0) sum.setZero();
    sum += p;
    ++n;
  }
  std::vector<Eigen::Vector3d> out;
  out.reserve(cubes.size());
  for (const auto& [k, v] : cubes) out.push_back(v.first / double(v.second));
  return out;
}

std::vector<Eigen::Vector3d> dsvpLocalFrontiers(const OccupancyMap& map, const GainEvaluator& map_state,
                                                const LocalView& view, const Eigen::Vector3d& robot,
                                                const DsvpFrontierParams& params) {
  const double res = params.resolution;
  const double map_res = map.resolution();
  const double sensor = view.params().sensor_height;
  const double robot_ground = robot.z() - sensor;
  const int reach = std::max(1, int(std::ceil(2.0 / view.cellSize())));
  // getUnknowPointcloudInBoundingBox: the grid's centre is the robot's frontier cell.
  const Eigen::Vector2d centre(res * std::floor(robot.x() / res) + res / 2.0,
                               res * std::floor(robot.y() / res) + res / 2.0);
  const double half = params.search_box / 2.0 + 0.001;
  const int n = int(std::floor(2.0 * half / res + 1e-9));

  auto unknown = [&](const Eigen::Vector3d& p) { return map_state.state(map, p) == CellState::Unknown; };
  // frontierDetect: four horizontal neighbours one map voxel away.
  auto isFrontier = [&](const Eigen::Vector3d& p) {
    bool free = false;
    int unknowns = 0;
    const Eigen::Vector3d off[4] = {{0, -map_res, 0}, {0, map_res, 0}, {-map_res, 0, 0}, {map_res, 0, 0}};
    for (const Eigen::Vector3d& o : off) {
      const CellState s = map_state.state(map, p + o);
      if (s == CellState::Occupied) return false;
      if (s == CellState::Free) free = true;
      else ++unknowns;
    }
    return free && unknowns >= params.effective_unknown;
  };

  std::vector<Eigen::Vector3d> found;
  for (int i = 0; i <= n; ++i) {
    const double x = centre.x() - half + i * res;
    for (int j = 0; j <= n; ++j) {
      const double y = centre.y() - half + j * res;
      const std::optional<double> ground = terrainHeight(view, x, y, robot_ground, reach);
      if (!ground) continue;
      const Eigen::Vector3d p(x, y, *ground + sensor);
      if (unknown(p) && isFrontier(p)) found.push_back(p);
    }
  }
  // localFrontierUpdate: filtered, seen from the robot, filtered again.
  std::vector<Eigen::Vector3d> visible;
  for (const Eigen::Vector3d& f : voxelGridFilter(found, params.filter_size))
    if (map_state.lineOfSight(map, robot, f)) visible.push_back(f);
  return voxelGridFilter(visible, params.filter_size);
}

std::vector<Eigen::Vector3d> closestInAngle(const std::vector<Eigen::Vector3d>& frontiers,
                                            const Eigen::Vector3d& robot, const Eigen::Vector2d& direction,
                                            std::size_t n) {
  // angleDiff in degrees; strict comparisons keep the first of equal angles, as DSVP.
  std::vector<std::pair<double, std::size_t>> best;
  for (std::size_t i = 0; i < frontiers.size(); ++i) {
    const Eigen::Vector2d d = frontiers[i].head<2>() - robot.head<2>();
    const double denom = d.norm() * direction.norm();
    if (!(denom > 0)) continue;
    const double theta = std::acos(std::clamp(d.dot(direction) / denom, -1.0, 1.0)) * 180.0 / M_PI;
    auto pos = std::upper_bound(best.begin(), best.end(), theta,
                                [](double t, const std::pair<double, std::size_t>& b) { return t < b.first; });
    best.insert(pos, {theta, i});
    if (best.size() > n) best.pop_back();
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto& b : best) out.push_back(frontiers[b.second]);
  return out;
}

}  // namespace explore
