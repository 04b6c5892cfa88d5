// The shipped worlds: they load, meet the minimum sizes, are deterministic,
// and the robot can drive everywhere they are meant to be explored (2.5D flood fill
// with the vehicle's footprint, checked exactly with triangle-box overlap).
#include "sim/tessellate.hpp"
#include "sim/world.hpp"
#include "sim/world_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>
#include <unordered_map>

namespace explore {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<const WorldItem*> tagged(const World& w, const std::string& tag) {
  std::vector<const WorldItem*> out;
  for (const auto& it : w.items)
    if (it.tag == tag) out.push_back(&it);
  return out;
}

TriangleMesh itemMesh(const World& w, const WorldItem& it) {
  TriangleMesh m;
  m.vertices = w.mesh.vertices;
  m.triangles.assign(w.mesh.triangles.begin() + static_cast<long>(it.first_triangle),
                     w.mesh.triangles.begin() + static_cast<long>(it.first_triangle + it.triangle_count));
  return m;
}

// Where the vehicle (0.6 x 0.6 m, 0.7 m tall, climbs 15 deg) can drive from the start:
// nodes are (0.5 m cell, standable surface height).
class Reach {
 public:
  static constexpr double kCell = 0.5;
  static constexpr double kHalf = 0.3;       // footprint half-width
  static constexpr double kLow = 0.15;       // box bottom above the ground (rocks/kerbs below pass)
  static constexpr double kHigh = 0.7;       // box top above the ground
  static constexpr double kMaxSlopeDeg = 16; // slightly above the 15 deg design limit

  explicit Reach(const World& w) : w_(w), index_(w.mesh, 2.0) {
    origin_ = w.bounds.min().head<2>();
    nx_ = static_cast<int>(std::floor(w.bounds.sizes().x() / kCell));
    ny_ = static_cast<int>(std::floor(w.bounds.sizes().y() / kCell));
    const int sx = static_cast<int>(std::floor((w.start.position.x() - origin_.x()) / kCell));
    const int sy = static_cast<int>(std::floor((w.start.position.y() - origin_.y()) / kCell));
    const auto& lv = levels(sx, sy);
    int best = -1;
    for (std::size_t k = 0; k < lv.size(); ++k)
      if (best < 0 || std::abs(lv[k] - w.start.position.z()) < std::abs(lv[static_cast<std::size_t>(best)] - w.start.position.z()))
        best = static_cast<int>(k);
    if (best < 0 || std::abs(lv[static_cast<std::size_t>(best)] - w.start.position.z()) > 0.2 || !free(sx, sy, lv[static_cast<std::size_t>(best)]))
      return;  // start cell not standable: nothing reachable (the test then fails)
    std::deque<std::pair<long, int>> queue{{cellId(sx, sy), best}};
    seen_[{cellId(sx, sy), best}] = true;
    const double step = kCell * std::tan(kMaxSlopeDeg * kPi / 180) + 0.02;
    while (!queue.empty()) {
      const auto [id, level] = queue.front();
      queue.pop_front();
      const int x = static_cast<int>(id % nx_), y = static_cast<int>(id / nx_);
      const double z = levels(x, y)[static_cast<std::size_t>(level)];
      points_.emplace_back(origin_.x() + (x + 0.5) * kCell, origin_.y() + (y + 0.5) * kCell, z);
      const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
      for (int d = 0; d < 4; ++d) {
        const int qx = x + dx[d], qy = y + dy[d];
        if (qx < 0 || qy < 0 || qx >= nx_ || qy >= ny_) continue;
        const auto& ql = levels(qx, qy);
        int pick = -1;
        for (std::size_t k = 0; k < ql.size(); ++k)
          if (std::abs(ql[k] - z) <= step &&
              (pick < 0 || std::abs(ql[k] - z) < std::abs(ql[static_cast<std::size_t>(pick)] - z)))
            pick = static_cast<int>(k);
        if (pick < 0) continue;
        const std::pair<long, int> node{cellId(qx, qy), pick};
        if (seen_.count(node)) continue;
        seen_[node] = true;
        if (free(qx, qy, ql[static_cast<std::size_t>(pick)])) queue.push_back(node);
      }
    }
  }

  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  double area() const { return static_cast<double>(points_.size()) * kCell * kCell; }
  double areaNear(double z, double tol) const {
    double a = 0;
    for (const auto& p : points_) a += std::abs(p.z() - z) <= tol ? kCell * kCell : 0.0;
    return a;
  }
  // Distance in x, y from p to the nearest reachable node.
  double distanceTo(const Eigen::Vector2d& p) const {
    double best = 1e30;
    for (const auto& q : points_) best = std::min(best, (q.head<2>() - p).norm());
    return best;
  }

 private:
  long cellId(int x, int y) const { return static_cast<long>(y) * nx_ + x; }

  // Standable heights in a cell: upward-facing, not steep, with 0.7 m of headroom.
  const std::vector<double>& levels(int x, int y) {
    auto it = levels_.find(cellId(x, y));
    if (it != levels_.end()) return it->second;
    std::vector<double> out;
    const auto cs = index_.crossings(origin_.x() + (x + 0.5) * kCell, origin_.y() + (y + 0.5) * kCell);
    for (std::size_t i = 0; i < cs.size(); ++i) {
      if (cs[i].normal.z() < std::cos(kMaxSlopeDeg * kPi / 180)) continue;
      double head = 1e30;
      for (std::size_t j = 0; j < cs.size(); ++j) {
        if (j == i) continue;
        const bool above = cs[j].z > cs[i].z + 1e-4 || (cs[j].normal.z() < 0 && cs[j].z >= cs[i].z - 1e-4);
        if (above) head = std::min(head, cs[j].z - cs[i].z);
      }
      if (head >= kHigh && (out.empty() || cs[i].z - out.back() > 1e-3)) out.push_back(cs[i].z);
    }
    return levels_.emplace(cellId(x, y), out).first->second;
  }

  bool free(int x, int y, double z) const {
    const Eigen::Vector3d c(origin_.x() + (x + 0.5) * kCell, origin_.y() + (y + 0.5) * kCell, z + (kLow + kHigh) / 2);
    const Eigen::Vector3d h(kHalf, kHalf, (kHigh - kLow) / 2);
    for (int i : index_.trianglesNear(c.x() - kHalf, c.y() - kHalf, c.x() + kHalf, c.y() + kHalf)) {
      const auto& t = w_.mesh.triangles[static_cast<std::size_t>(i)];
      if (geom::triangleBoxOverlap(c, h, w_.mesh.vertices[t[0]].cast<double>(), w_.mesh.vertices[t[1]].cast<double>(),
                                   w_.mesh.vertices[t[2]].cast<double>()))
        return false;
    }
    return true;
  }

  const World& w_;
  geom::VerticalIndex index_;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::unordered_map<long, std::vector<double>> levels_;
  std::map<std::pair<long, int>, bool> seen_;
  std::vector<Eigen::Vector3d> points_;
};

// Loaded once per test binary: loading and flood-filling take a second or two each.
const World& shipped(const std::string& name) {
  static std::map<std::string, World> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, loadWorld(name)).first;
  return it->second;
}

TEST(WorldFiles, GeneratorOutputIsCommitted) {
  const std::string cmd = "python3 " EXPLORE_SOURCE_DIR "/tools/gen_worlds.py --check --out " EXPLORE_SOURCE_DIR
                          "/worlds";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << "worlds/*.yaml differ from tools/gen_worlds.py's output";
}

TEST(WorldFiles, AllShippedWorldsLoadWithModerateTriangleCounts) {
  for (const char* name : {"corridor", "forest", "garage", "office", "decks", "hillside"}) {
    const World& w = shipped(name);
    EXPECT_EQ(w.name, name);
    EXPECT_FALSE(w.description.empty());
    EXPECT_GT(w.mesh.triangles.size(), 1000u) << name;
    EXPECT_LT(w.mesh.triangles.size(), 300000u) << name;
    EXPECT_TRUE(w.bounds.contains(w.start.position)) << name;
    const double gt = groundTruthSurfaceVolume(w, 0.5);
    EXPECT_GT(gt, 1000.0) << name;  // the office: 1241 m^3
    EXPECT_LT(gt, w.bounds.volume()) << name;
  }
}

TEST(WorldFiles, LoadingTwiceGivesTheSameMesh) {
  const World a = loadWorld("forest");
  const World& b = shipped("forest");
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
}

TEST(WorldFiles, CorridorHasTwentyRoomsBehindDoorways) {
  const World& w = shipped("corridor");
  EXPECT_GE(w.bounds.sizes().x(), 100.0);
  EXPECT_GE(w.bounds.sizes().y(), 80.0);
  for (const auto* wall : tagged(w, "wall")) EXPECT_NEAR(wall->bounds.sizes().z(), 3.0, 1e-4);
  ASSERT_EQ(tagged(w, "ceiling").size(), 1u);
  EXPECT_NEAR(tagged(w, "ceiling")[0]->bounds.min().z() - w.start.position.z(), 3.0, 1e-4);
  const auto tables = tagged(w, "table");  // one per room
  EXPECT_GE(tables.size(), 20u);
  EXPECT_GE(tagged(w, "lintel").size(), tables.size());  // a doorway per room at least
  const Reach reach(w);
  std::printf("reachable %.0f m^2 (%zu nodes)\n", reach.area(), reach.points().size());
  for (const auto* t : tables)
    EXPECT_LT(reach.distanceTo(t->bounds.center().head<2>()), 2.0) << "room of table item " << t->index;
  for (const char* tag : {"pillar", "shelf"})
    for (const auto* t : tagged(w, tag)) EXPECT_LT(reach.distanceTo(t->bounds.center().head<2>()), 1.5) << tag;
  // Most of the floor is drivable (the rest: walls, furniture and the margins they need).
  EXPECT_GT(reach.area(), 0.6 * 100 * 80);
  for (const auto& p : reach.points()) ASSERT_NEAR(p.z(), w.start.position.z(), 1e-4);  // one floor
}

TEST(WorldFiles, ForestHasFourHundredTreesOnGentleGround) {
  const World& w = shipped("forest");
  EXPECT_GE(w.bounds.sizes().x(), 150.0);
  EXPECT_GE(w.bounds.sizes().y(), 150.0);
  const auto ground = tagged(w, "ground");
  ASSERT_EQ(ground.size(), 1u);
  const TriangleMesh g = itemMesh(w, *ground[0]);
  EXPECT_LE(tess::maxSlopeDeg(g), 15.0);
  EXPECT_GT(ground[0]->bounds.sizes().z(), 2.0);  // uneven, not flat
  const auto trees = tagged(w, "tree");
  EXPECT_GE(trees.size(), 400u);
  double rmin = 1e9, rmax = 0;
  for (const auto* t : trees) {
    rmin = std::min(rmin, t->bounds.sizes().x() / 2);
    rmax = std::max(rmax, t->bounds.sizes().x() / 2);
  }
  EXPECT_LT(rmin, 0.2);
  EXPECT_GT(rmax, 0.35);
  EXPECT_GE(tagged(w, "rock").size() + tagged(w, "bush").size(), 50u);
  // Open sky: nothing but trunks rises above the start.
  EXPECT_FALSE(geom::firstHit(w.mesh, w.start.position + Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::UnitZ()));
  const Reach reach(w);
  std::printf("reachable %.0f m^2 (%zu nodes)\n", reach.area(), reach.points().size());
  EXPECT_GT(reach.area(), 0.8 * w.bounds.sizes().x() * w.bounds.sizes().y());
}

TEST(WorldFiles, GarageHasThreeFloorsJoinedByGentleRamps) {
  const World& w = shipped("garage");
  EXPECT_GE(w.bounds.sizes().x(), 120.0);
  EXPECT_GE(w.bounds.sizes().y(), 110.0);
  std::vector<double> floors;
  for (const char* tag : {"floor0", "floor1", "floor2", "roof"}) {
    const auto f = tagged(w, tag);
    ASSERT_EQ(f.size(), 1u) << tag;
    EXPECT_GE(f[0]->bounds.sizes().x(), 120.0);
    floors.push_back(f[0]->bounds.max().z());
  }
  for (std::size_t i = 1; i < floors.size(); ++i) {
    EXPECT_GE(floors[i] - floors[i - 1], 3.0);
    EXPECT_LE(floors[i] - floors[i - 1], 3.6);
  }
  const auto ramps = tagged(w, "ramp");
  ASSERT_GE(ramps.size(), 2u);
  for (const auto* r : ramps) {
    const TriangleMesh m = itemMesh(w, *r);
    for (const auto& t : m.triangles) {  // the driving surface: the faces that look up
      const Eigen::Vector3d n = (m.vertices[t[1]] - m.vertices[t[0]]).cast<double>().cross(
          (m.vertices[t[2]] - m.vertices[t[0]]).cast<double>()).normalized();
      if (n.z() > 0.1) {
        EXPECT_LE(std::acos(n.z()) * 180 / kPi, 15.0);
      }
    }
  }
  EXPECT_GE(tagged(w, "pillar").size(), 100u);
  EXPECT_GE(tagged(w, "car").size(), 100u);
  // Every parking level is reached from the start, over the ramps.
  const Reach reach(w);
  std::printf("reachable %.0f m^2 (%zu nodes)\n", reach.area(), reach.points().size());
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_GT(reach.areaNear(floors[i], 0.01), 0.5 * 130 * 120) << "level " << i;
  EXPECT_LT(reach.areaNear(floors[3], 0.01), 1.0);  // the roof is no parking level
  EXPECT_NEAR(w.start.position.z(), floors[0], 1e-4);
}

}  // namespace
}  // namespace explore
