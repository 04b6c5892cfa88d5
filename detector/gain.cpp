#include "detector/gain.hpp"
#include "detector/ray_dda.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <utility>

namespace explore {

namespace {

constexpr double kEps = 1e-9;  // tolerance on the radius and band tests (ties at exact boundaries)
// kHitFree: free, but it held a hit (GainParams::hits_occlude): blocks the gain's lines
// of sight (>= kOccupied) and is free for every other query.
constexpr std::uint8_t kUnknown = 0, kFree = 1, kOccupied = 2, kHitFree = 3;

// The hit record the gain's lines of sight also stop at (null: none, or off).
const octomap::OcTree* hitTree(const OccupancyMap& map, const GainParams& params) {
  return params.hits_occlude ? map.hits() : nullptr;
}

// Exact comparison of the next boundary crossings along axes i and j:
// crossing k of an axis with |d| = a happens at t = (2k+1) / (2a).
// Returns <0, 0, >0 as t_i <, ==, > t_j. Axes that are done compare as +inf.
int compareCrossing(int ki, int ai, int kj, int aj) {
  const bool di = ki >= ai, dj = kj >= aj;
  if (di || dj) return di == dj ? 0 : (di ? 1 : -1);
  const long lhs = static_cast<long>(2 * ki + 1) * aj;
  const long rhs = static_cast<long>(2 * kj + 1) * ai;
  return lhs < rhs ? -1 : (lhs > rhs ? 1 : 0);
}

}  // namespace

bool gainFovAccepts(const GainParams& params, double dx, double dy, double dz) {
  if (params.fov_rule == "off") return true;
  const double limit = std::hypot(dx, dy) * std::tan(params.vertical_fov_deg * M_PI / 360.0);
  return params.fov_rule == "symmetric" ? std::abs(dz) < limit : dz < limit;
}

std::vector<Eigen::Vector3i> supercoverRay(const Eigen::Vector3i& d) {
  std::vector<Eigen::Vector3i> out;
  const std::array<int, 3> a = {std::abs(d.x()), std::abs(d.y()), std::abs(d.z())};
  const std::array<int, 3> s = {d.x() > 0 ? 1 : -1, d.y() > 0 ? 1 : -1, d.z() > 0 ? 1 : -1};
  std::array<int, 3> k = {0, 0, 0};
  Eigen::Vector3i cur(0, 0, 0);
  while (cur != d) {
    // Axes whose next crossing comes first (all of them at an exact tie).
    int first = 0;
    for (int i = 1; i < 3; ++i)
      if (compareCrossing(k[i], a[i], k[first], a[first]) < 0) first = i;
    int mask = 0;
    for (int i = 0; i < 3; ++i)
      if (k[i] < a[i] && compareCrossing(k[i], a[i], k[first], a[first]) == 0) mask |= 1 << i;
    // At a tie the segment touches every voxel around the shared edge/corner.
    for (int sub = 1; sub < mask; ++sub) {
      if ((sub & mask) != sub) continue;
      Eigen::Vector3i v = cur;
      for (int i = 0; i < 3; ++i)
        if (sub & (1 << i)) v[i] += s[i];
      out.push_back(v);
    }
    for (int i = 0; i < 3; ++i)
      if (mask & (1 << i)) {
        cur[i] += s[i];
        ++k[i];
      }
    if (cur != d) out.push_back(cur);
  }
  return out;
}

// ---------------------------------------------------------------- reference

long referenceCount(const OccupancyMap& map, const Eigen::Vector3d& node, const GainParams& params,
                    const GainWindow* window) {
  if (!params.clip_to_window) window = nullptr;
  const octomap::OcTree& tree = map.tree();
  const double res = tree.getResolution();
  octomap::OcTreeKey c;
  if (!tree.coordToKeyChecked(octomap::point3d(static_cast<float>(node.x()), static_cast<float>(node.y()),
                                                static_cast<float>(node.z())),
                              c))
    return 0;
  auto occupied = [&tree](const octomap::OcTreeKey& k) {
    const octomap::OcTreeNode* n = tree.search(k);
    return n != nullptr && tree.isNodeOccupied(n);
  };
  const octomap::OcTree* hits = hitTree(map, params);
  auto blocks = [&](const octomap::OcTreeKey& k) { return occupied(k) || (hits && hits->search(k) != nullptr); };
  if (occupied(c)) return 0;  // every line starts in the node's voxel
  const Eigen::Vector3d cc(tree.keyToCoord(c[0]), tree.keyToCoord(c[1]), tree.keyToCoord(c[2]));
  const int rxy = static_cast<int>(std::ceil(params.radius / res)) + 1;
  const int rz_lo = static_cast<int>(std::ceil(params.z_minus / res)) + 1;
  const int rz_hi = static_cast<int>(std::ceil(params.z_plus / res)) + 1;
  const double r2 = params.radius * params.radius;
  long count = 0;
  for (int dz = -rz_lo; dz <= rz_hi; ++dz)
    for (int dy = -rxy; dy <= rxy; ++dy)
      for (int dx = -rxy; dx <= rxy; ++dx) {
        octomap::OcTreeKey k(static_cast<octomap::key_type>(c[0] + dx), static_cast<octomap::key_type>(c[1] + dy),
                             static_cast<octomap::key_type>(c[2] + dz));
        const Eigen::Vector3d p(tree.keyToCoord(k[0]), tree.keyToCoord(k[1]), tree.keyToCoord(k[2]));
        const Eigen::Vector3d dir = p - cc;
        if (dir.squaredNorm() > r2 + kEps) continue;
        if (dir.z() < -params.z_minus - kEps || dir.z() > params.z_plus + kEps) continue;
        if (!gainFovAccepts(params, dx * res, dy * res, dz * res)) continue;
        if (window && !window->contains(cc + Eigen::Vector3d(dx, dy, dz) * res)) continue;
        if (tree.search(k) != nullptr) continue;  // known: free or occupied
        bool visible = true;
        for (const Eigen::Vector3i& v : supercoverRay(Eigen::Vector3i(dx, dy, dz))) {
          octomap::OcTreeKey kv(static_cast<octomap::key_type>(c[0] + v.x()),
                                static_cast<octomap::key_type>(c[1] + v.y()),
                                static_cast<octomap::key_type>(c[2] + v.z()));
          if (blocks(kv)) {
            visible = false;
            break;
          }
        }
        if (visible) ++count;
      }
  return count;
}

double referenceGain(const OccupancyMap& map, const Eigen::Vector3d& node, const GainParams& params,
                     const GainWindow* window) {
  const long n = referenceCount(map, node, params, window);
  if (static_cast<double>(n) < params.min_effective_gain) return 0.0;
  const double res = map.tree().getResolution();
  return static_cast<double>(n) * res * res * res;
}

// ---------------------------------------------------------------- fast path

struct GainEvaluator::Cache {
  // Offset table (depends on params and resolution only).
  struct Target {
    Eigen::Vector3i d;
    std::uint32_t ray_begin = 0, ray_end = 0;
  };
  double table_res = -1.0;
  std::vector<Target> targets;
  std::vector<Eigen::Vector3i> ray_cells;
  int reach_xy = 0, reach_z = 0;

  // Dense grid over the prepared box (key space), filled chunk by chunk.
  static constexpr int CX = 8, CY = 8, CZ = 2;
  const octomap::OcTree* tree = nullptr;
  const octomap::OcTree* hits = nullptr;  // hitTree() at prepare(), or null
  std::array<int, 3> kmin{0, 0, 0};
  int nx = 0, ny = 0, nz = 0;
  int ncx = 0, ncy = 0, ncz = 0;
  std::vector<std::uint8_t> cells;
  std::vector<std::uint8_t> filled;
  // Per target, packed for the counting loop: its linear offset for the grid's strides
  // and its ray's range in lin_ray (12 bytes: the table stays in L1).
  struct LinTarget {
    std::int32_t offset;
    std::uint32_t ray_begin, ray_end;
  };
  std::vector<LinTarget> lin_target;
  std::vector<std::int32_t> lin_ray;  // linear offsets of the ray cells
  long chunks_filled = 0;

  void buildTable(const GainParams& p, double res) {
    table_res = res;
    tree = nullptr;  // linear offsets below belong to the old table: re-prepare
    targets.clear();
    ray_cells.clear();
    const int rxy = static_cast<int>(std::ceil(p.radius / res)) + 1;
    const int rz_lo = static_cast<int>(std::ceil(p.z_minus / res)) + 1;
    const int rz_hi = static_cast<int>(std::ceil(p.z_plus / res)) + 1;
    const double r2 = p.radius * p.radius;
    reach_xy = reach_z = 0;
    for (int dz = -rz_lo; dz <= rz_hi; ++dz)
      for (int dy = -rxy; dy <= rxy; ++dy)
        for (int dx = -rxy; dx <= rxy; ++dx) {
          const double ddx = dx * res, ddy = dy * res, ddz = dz * res;
          if (ddx * ddx + ddy * ddy + ddz * ddz > r2 + kEps) continue;
          if (ddz < -p.z_minus - kEps || ddz > p.z_plus + kEps) continue;
          if (!gainFovAccepts(p, ddx, ddy, ddz)) continue;
          Target t;
          t.d = Eigen::Vector3i(dx, dy, dz);
          t.ray_begin = static_cast<std::uint32_t>(ray_cells.size());
          for (const auto& v : supercoverRay(t.d)) ray_cells.push_back(v);
          t.ray_end = static_cast<std::uint32_t>(ray_cells.size());
          targets.push_back(t);
          reach_xy = std::max({reach_xy, std::abs(dx), std::abs(dy)});
          reach_z = std::max(reach_z, std::abs(dz));
        }
    lin_target.clear();
    lin_ray.clear();
  }

  void ensureTable(const GainParams& p, double res) {
    if (table_res != res) buildTable(p, res);
  }

  int linear(const Eigen::Vector3i& d) const { return (d.z() * ny + d.y()) * nx + d.x(); }

  // Copies the octree into cells over the local box [lo, hi] (inclusive) by a
  // direct descent: only nodes overlapping the box are visited, and a pruned
  // leaf fills its whole extent at once (much cheaper than leaf_bbx_iterator).
  void fillBox(const std::array<int, 3>& lo, const std::array<int, 3>& hi) {
    const octomap::OcTreeNode* root = tree->getRoot();
    if (root == nullptr) return;
    const std::array<int, 3> glo = {kmin[0] + lo[0], kmin[1] + lo[1], kmin[2] + lo[2]};
    const std::array<int, 3> ghi = {kmin[0] + hi[0], kmin[1] + hi[1], kmin[2] + hi[2]};
    fillRec(root, {0, 0, 0}, 1 << tree->getTreeDepth(), glo, ghi);
    if (hits != nullptr && hits->getRoot() != nullptr)
      hitRec(hits->getRoot(), {0, 0, 0}, 1 << hits->getTreeDepth(), glo, ghi);
  }

  // The cells (local, inclusive) of a leaf at `corner` of `size` voxels inside the box
  // [glo, ghi] (global keys); fillRec and hitRec test that they overlap first.
  std::pair<std::array<int, 3>, std::array<int, 3>> leafCells(const std::array<int, 3>& corner, int size,
                                                             const std::array<int, 3>& glo,
                                                             const std::array<int, 3>& ghi) const {
    std::array<int, 3> lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(glo[a], corner[a]) - kmin[a];
      hi[a] = std::min(ghi[a], corner[a] + size - 1) - kmin[a];
    }
    return {lo, hi};
  }

  // The hit record over the box: free cells that held a hit become kHitFree.
  void hitRec(const octomap::OcTreeNode* n, const std::array<int, 3>& corner, int size, const std::array<int, 3>& glo,
              const std::array<int, 3>& ghi) {
    for (int a = 0; a < 3; ++a)
      if (corner[a] > ghi[a] || corner[a] + size - 1 < glo[a]) return;
    if (!hits->nodeHasChildren(n)) {
      const auto [lo, hi] = leafCells(corner, size, glo, ghi);
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y)
          for (int x = lo[0]; x <= hi[0]; ++x) {
            std::uint8_t& c = cells[static_cast<std::size_t>((z * ny + y) * nx + x)];
            if (c == kFree) c = kHitFree;
          }
      return;
    }
    const int half = size / 2;
    for (unsigned i = 0; i < 8; ++i) {
      if (!hits->nodeChildExists(n, i)) continue;
      const std::array<int, 3> c = {corner[0] + int(i & 1u) * half, corner[1] + int((i >> 1) & 1u) * half,
                                    corner[2] + int((i >> 2) & 1u) * half};
      hitRec(hits->getNodeChild(n, i), c, half, glo, ghi);
    }
  }

  void fillRec(const octomap::OcTreeNode* n, const std::array<int, 3>& corner, int size,
               const std::array<int, 3>& glo, const std::array<int, 3>& ghi) {
    for (int a = 0; a < 3; ++a)
      if (corner[a] > ghi[a] || corner[a] + size - 1 < glo[a]) return;
    if (!tree->nodeHasChildren(n)) {
      const std::uint8_t v = tree->isNodeOccupied(n) ? kOccupied : kFree;
      if (size == 1) {  // a finest leaf (most of them): one cell, inside the box (tested above)
        cells[static_cast<std::size_t>(((corner[2] - kmin[2]) * ny + corner[1] - kmin[1]) * nx + corner[0] -
                                       kmin[0])] = v;
        return;
      }
      const auto [lo, hi] = leafCells(corner, size, glo, ghi);
      for (int z = lo[2]; z <= hi[2]; ++z)
        for (int y = lo[1]; y <= hi[1]; ++y) {
          std::uint8_t* row = &cells[static_cast<std::size_t>((z * ny + y) * nx)];
          std::memset(row + lo[0], v, static_cast<std::size_t>(hi[0] - lo[0] + 1));
        }
      return;
    }
    const int half = size / 2;
    // Children overlapping the box, prefetched before the descent (the cost is the
    // cache miss on each node).
    const octomap::OcTreeNode* child[8];
    std::array<int, 3> cc[8];
    int k = 0;
    for (unsigned i = 0; i < 8; ++i) {
      if (!tree->nodeChildExists(n, i)) continue;  // unknown: cells stay kUnknown
      const std::array<int, 3> c = {corner[0] + int(i & 1u) * half, corner[1] + int((i >> 1) & 1u) * half,
                                    corner[2] + int((i >> 2) & 1u) * half};
      bool overlaps = true;
      for (int a = 0; a < 3; ++a)
        if (c[a] > ghi[a] || c[a] + half - 1 < glo[a]) overlaps = false;
      if (!overlaps) continue;
      child[k] = tree->getNodeChild(n, i);
      __builtin_prefetch(child[k]);
      cc[k++] = c;
    }
    for (int j = 0; j < k; ++j) fillRec(child[j], cc[j], half, glo, ghi);
  }

  // State of the voxel with octree key k from the dense grid (its chunk filled on
  // demand); -1 when k lies outside the prepared box.
  int denseState(const octomap::OcTreeKey& k) {
    const int x = int(k[0]) - kmin[0], y = int(k[1]) - kmin[1], z = int(k[2]) - kmin[2];
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return -1;
    const int cx = x / CX, cy = y / CY, cz = z / CZ;
    std::uint8_t& f = filled[static_cast<std::size_t>((cz * ncy + cy) * ncx + cx)];
    if (!f) {
      f = 1;
      ++chunks_filled;
      fillBox({cx * CX, cy * CY, cz * CZ},
              {std::min(nx, (cx + 1) * CX) - 1, std::min(ny, (cy + 1) * CY) - 1, std::min(nz, (cz + 1) * CZ) - 1});
    }
    return cells[static_cast<std::size_t>((z * ny + y) * nx + x)];
  }

  // The state as OccupancyMap::state reads it (search + isNodeOccupied), from the
  // grid when the key is inside the box.
  std::uint8_t stateOf(const octomap::OcTree& t, const octomap::OcTreeKey& k) {
    if (tree == &t) {
      const int s = denseState(k);
      if (s >= 0) return static_cast<std::uint8_t>(s);
    }
    const octomap::OcTreeNode* n = t.search(k);
    return n == nullptr ? kUnknown : (t.isNodeOccupied(n) ? kOccupied : kFree);
  }

  // Ensures the neighbourhood of local voxel l is filled; false if it leaves the box.
  bool ensure(const Eigen::Vector3i& l) {
    if (l.x() - reach_xy < 0 || l.y() - reach_xy < 0 || l.z() - reach_z < 0 || l.x() + reach_xy >= nx ||
        l.y() + reach_xy >= ny || l.z() + reach_z >= nz)
      return false;
    const int cx0 = (l.x() - reach_xy) / CX, cx1 = (l.x() + reach_xy) / CX;
    const int cy0 = (l.y() - reach_xy) / CY, cy1 = (l.y() + reach_xy) / CY;
    const int cz0 = (l.z() - reach_z) / CZ, cz1 = (l.z() + reach_z) / CZ;
    // One descent over the bounding box of the chunks not yet filled.
    std::array<int, 3> lo = {cx1 + 1, cy1 + 1, cz1 + 1}, hi = {cx0 - 1, cy0 - 1, cz0 - 1};
    for (int cz = cz0; cz <= cz1; ++cz)
      for (int cy = cy0; cy <= cy1; ++cy)
        for (int cx = cx0; cx <= cx1; ++cx) {
          std::uint8_t& f = filled[static_cast<std::size_t>((cz * ncy + cy) * ncx + cx)];
          if (f) continue;
          f = 1;
          ++chunks_filled;
          lo = {std::min(lo[0], cx), std::min(lo[1], cy), std::min(lo[2], cz)};
          hi = {std::max(hi[0], cx), std::max(hi[1], cy), std::max(hi[2], cz)};
        }
    if (lo[0] <= hi[0])
      fillBox({lo[0] * CX, lo[1] * CY, lo[2] * CZ},
              {std::min(nx, (hi[0] + 1) * CX) - 1, std::min(ny, (hi[1] + 1) * CY) - 1,
               std::min(nz, (hi[2] + 1) * CZ) - 1});
    return true;
  }

  // Whether every target around the voxel centre cc lies inside the window (then no
  // per-target test is needed), and the per-target test otherwise.
  bool allInside(const GainWindow& w, const Eigen::Vector3d& cc) const {
    const Eigen::Vector3d r(reach_xy * table_res, reach_xy * table_res, reach_z * table_res);
    return w.contains(cc - r) && w.contains(cc + r);
  }

  long countDense(const Eigen::Vector3i& l, const GainWindow* w, const Eigen::Vector3d& cc) const {
    const std::uint8_t* base = &cells[static_cast<std::size_t>(linear(l))];
    if (*base == kOccupied) return 0;
    if (w && allInside(*w, cc)) w = nullptr;
    long count = 0;
    for (std::size_t i = 0; i < lin_target.size(); ++i) {
      const LinTarget& t = lin_target[i];
      if (base[t.offset] != kUnknown) continue;
      if (w && !w->contains(cc + targets[i].d.cast<double>() * table_res)) continue;
      bool visible = true;
      for (std::uint32_t r = t.ray_begin; r < t.ray_end; ++r)
        if (base[lin_ray[r]] >= kOccupied) {  // occupied, or free after a hit
          visible = false;
          break;
        }
      count += visible;
    }
    return count;
  }

  // Same count as the dense path, straight on the octree (nodes outside the box).
  long countOnTree(const octomap::OcTree& t, const octomap::OcTree* h, const octomap::OcTreeKey& c,
                   const GainWindow* w, const Eigen::Vector3d& cc) const {
    auto state = [&t, h, &c](const Eigen::Vector3i& d) {
      const octomap::OcTreeKey k(static_cast<octomap::key_type>(c[0] + d.x()),
                                 static_cast<octomap::key_type>(c[1] + d.y()),
                                 static_cast<octomap::key_type>(c[2] + d.z()));
      const octomap::OcTreeNode* n = t.search(k);
      if (n == nullptr) return kUnknown;
      if (t.isNodeOccupied(n)) return kOccupied;
      return h != nullptr && h->search(k) != nullptr ? kHitFree : kFree;
    };
    if (state(Eigen::Vector3i::Zero()) == kOccupied) return 0;
    long count = 0;
    for (const Target& tg : targets) {
      if (w && !w->contains(cc + tg.d.cast<double>() * table_res)) continue;
      if (state(tg.d) != kUnknown) continue;
      bool visible = true;
      for (std::uint32_t r = tg.ray_begin; r < tg.ray_end; ++r)
        if (state(ray_cells[r]) >= kOccupied) {
          visible = false;
          break;
        }
      count += visible;
    }
    return count;
  }
};

GainEvaluator::GainEvaluator(const GainParams& params) : params_(params), cache_(std::make_unique<Cache>()) {}
GainEvaluator::~GainEvaluator() = default;
GainEvaluator::GainEvaluator(const GainEvaluator& o)
    : params_(o.params_), window_(o.window_), cache_(std::make_unique<Cache>()) {}
GainEvaluator& GainEvaluator::operator=(const GainEvaluator& o) {
  if (this != &o) {
    params_ = o.params_;
    window_ = o.window_;
    cache_ = std::make_unique<Cache>();  // a copy starts without a prepared window
  }
  return *this;
}

void GainEvaluator::prepare(const OccupancyMap& map, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max) {
  Cache& c = *cache_;
  const octomap::OcTree& tree = map.tree();
  c.ensureTable(params_, tree.getResolution());
  c.tree = nullptr;
  octomap::OcTreeKey lo, hi;
  const auto pt = [](const Eigen::Vector3d& p) {
    return octomap::point3d(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  };
  if (!(box_max.array() >= box_min.array()).all()) return;
  if (!tree.coordToKeyChecked(pt(box_min), lo) || !tree.coordToKeyChecked(pt(box_max), hi)) return;
  // Grow by the gain's reach so that nodes anywhere in the box stay on the fast path.
  const int gx = c.reach_xy, gz = c.reach_z;
  const int lx = std::max(0, int(lo[0]) - gx), ly = std::max(0, int(lo[1]) - gx), lz = std::max(0, int(lo[2]) - gz);
  const int hx = std::min(65535, int(hi[0]) + gx), hy = std::min(65535, int(hi[1]) + gx),
            hz = std::min(65535, int(hi[2]) + gz);
  c.tree = &tree;
  c.hits = hitTree(map, params_);
  c.kmin = {lx, ly, lz};
  c.nx = hx - lx + 1;
  c.ny = hy - ly + 1;
  c.nz = hz - lz + 1;
  c.ncx = (c.nx + Cache::CX - 1) / Cache::CX;
  c.ncy = (c.ny + Cache::CY - 1) / Cache::CY;
  c.ncz = (c.nz + Cache::CZ - 1) / Cache::CZ;
  c.cells.assign(static_cast<std::size_t>(c.nx) * c.ny * c.nz, kUnknown);
  c.filled.assign(static_cast<std::size_t>(c.ncx) * c.ncy * c.ncz, 0);
  c.lin_target.resize(c.targets.size());
  for (std::size_t t = 0; t < c.targets.size(); ++t)
    c.lin_target[t] = {c.linear(c.targets[t].d), c.targets[t].ray_begin, c.targets[t].ray_end};
  c.lin_ray.resize(c.ray_cells.size());
  for (std::size_t r = 0; r < c.ray_cells.size(); ++r) c.lin_ray[r] = c.linear(c.ray_cells[r]);
  c.chunks_filled = 0;
}

void GainEvaluator::setWindow(const GainWindow& window) { window_ = window; }
void GainEvaluator::clearWindow() { window_.reset(); }

void GainEvaluator::release() {
  cache_->tree = nullptr;
  cache_->cells.clear();
  cache_->cells.shrink_to_fit();
  cache_->filled.clear();
}

long GainEvaluator::countVisibleUnknown(const OccupancyMap& map, const Eigen::Vector3d& node) const {
  Cache& c = *cache_;
  const octomap::OcTree& tree = map.tree();
  c.ensureTable(params_, tree.getResolution());
  octomap::OcTreeKey k;
  if (!tree.coordToKeyChecked(octomap::point3d(static_cast<float>(node.x()), static_cast<float>(node.y()),
                                                static_cast<float>(node.z())),
                              k))
    return 0;
  const GainWindow* w = params_.clip_to_window && window_ ? &*window_ : nullptr;
  const Eigen::Vector3d cc(tree.keyToCoord(k[0]), tree.keyToCoord(k[1]), tree.keyToCoord(k[2]));
  // The cache holds the hit record of its prepare() (none before the first scan).
  if (c.tree == &tree && c.hits == hitTree(map, params_)) {
    const Eigen::Vector3i l(k[0] - c.kmin[0], k[1] - c.kmin[1], k[2] - c.kmin[2]);
    if (c.ensure(l)) return c.countDense(l, w, cc);
  }
  return c.countOnTree(tree, hitTree(map, params_), k, w, cc);
}

double GainEvaluator::gain(const OccupancyMap& map, const Eigen::Vector3d& node) const {
  const long n = countVisibleUnknown(map, node);
  if (static_cast<double>(n) < params_.min_effective_gain) return 0.0;
  const double res = map.tree().getResolution();
  return static_cast<double>(n) * res * res * res;
}

CellState GainEvaluator::state(const OccupancyMap& map, const Eigen::Vector3d& p) const {
  const octomap::OcTree& tree = map.tree();
  octomap::OcTreeKey k;
  // As OcTree::search(double x, double y, double z): the key from the double coordinates.
  if (!tree.coordToKeyChecked(p.x(), p.y(), p.z(), k)) return CellState::Unknown;
  const std::uint8_t s = cache_->stateOf(tree, k);
  return s == kUnknown ? CellState::Unknown : (s == kOccupied ? CellState::Occupied : CellState::Free);  // kHitFree: free
}

namespace {

// Walks the keys of octomap's computeRayKeys(a, b) (its DDA copied in ray_dda.hpp
// with the same float / double arithmetic, so the same keys), origin first, end
// excluded, and calls stop(key) on each; returns true when the walk ends without
// stop() saying so. Each key is looked up as it is reached: the answer without
// building the key list.
template <class Stop>
bool walkRayKeys(const octomap::OcTree& tree, const octomap::point3d& origin, const octomap::point3d& end,
                 const octomap::OcTreeKey& key_origin, const octomap::OcTreeKey& key_end, Stop stop) {
  if (key_origin == key_end) return true;  // computeRayKeys: empty ray
  if (stop(key_origin)) return false;
  RayDda r = startRayDda(tree, tree.getResolution(), origin, end, key_origin);
  octomap::OcTreeKey current_key = key_origin;
  while (true) {
    unsigned int dim;
    if (r.tMax[0] < r.tMax[1])
      dim = r.tMax[0] < r.tMax[2] ? 0 : 2;
    else
      dim = r.tMax[1] < r.tMax[2] ? 1 : 2;
    current_key[dim] = static_cast<octomap::key_type>(current_key[dim] + r.step[dim]);
    r.tMax[dim] += r.tDelta[dim];
    if (current_key == key_end) return true;
    const double dist_from_origin = std::min(std::min(r.tMax[0], r.tMax[1]), r.tMax[2]);
    if (dist_from_origin > r.length) return true;
    if (stop(current_key)) return false;
  }
}

}  // namespace

namespace {

// The keys of computeRayKeys(a, b) on the float points (then the end key itself
// when `with_end`), stop(key) on each: false as soon as it says stop.
template <class Stop>
bool walkSegment(const octomap::OcTree& tree, const Eigen::Vector3d& a, const Eigen::Vector3d& b, bool with_end,
                 Stop stop) {
  const octomap::point3d origin(float(a.x()), float(a.y()), float(a.z()));
  const octomap::point3d end(float(b.x()), float(b.y()), float(b.z()));
  octomap::OcTreeKey key_origin, key_end;
  if (!tree.coordToKeyChecked(end, key_end) || !tree.coordToKeyChecked(origin, key_origin)) return false;
  if (with_end && stop(key_end)) return false;
  return walkRayKeys(tree, origin, end, key_origin, key_end, stop);
}

}  // namespace

bool GainEvaluator::lineOfSight(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  // The voxels of OccupancyMap::lineOfSight: computeRayKeys, then the end voxel;
  // false at the first occupied one.
  Cache& c = *cache_;
  const octomap::OcTree& tree = map.tree();
  return walkSegment(tree, a, b, true, [&](const octomap::OcTreeKey& k) { return c.stateOf(tree, k) == kOccupied; });
}

bool GainEvaluator::lineFree(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  Cache& c = *cache_;
  const octomap::OcTree& tree = map.tree();
  return walkSegment(tree, a, b, false, [&](const octomap::OcTreeKey& k) {
    const std::uint8_t s = c.stateOf(tree, k);
    return s != kFree && s != kHitFree;
  });
}

bool GainEvaluator::boxSweepFree(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& box) const {
  // volumetric_mapping's getLineStatusBoundingBox (which DSVP calls): lines between
  // the same offsets of start and end, offsets on a grid over the box whose step is
  // at most the resolution, so that no voxel of the sweep is missed.
  const double res = map.tree().getResolution();
  constexpr double kEpsilon = 0.001;
  int n[3];
  double disc[3];
  for (int i = 0; i < 3; ++i) {
    n[i] = static_cast<int>(std::ceil((box[i] + kEpsilon) / res));
    disc[i] = n[i] > 0 ? box[i] / n[i] : 1.0;
  }
  for (int ix = 0; ix <= n[0]; ++ix)
    for (int iy = 0; iy <= n[1]; ++iy)
      for (int iz = 0; iz <= n[2]; ++iz) {
        const Eigen::Vector3d off(-0.5 * box.x() + ix * disc[0], -0.5 * box.y() + iy * disc[1],
                                  -0.5 * box.z() + iz * disc[2]);
        if (!lineFree(map, a + off, b + off)) return false;
      }
  return true;
}

long GainEvaluator::chunksFilled() const { return cache_->chunks_filled; }

std::size_t GainEvaluator::targetCount(double resolution) const {
  cache_->ensureTable(params_, resolution);
  return cache_->targets.size();
}

}  // namespace explore
