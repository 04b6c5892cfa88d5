#include "detector/map.hpp"
#include "detector/task_pool.hpp"
#include "detector/ray_dda.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace explore {

namespace {

// The cloud both insertion paths integrate. Hits within max_range stay as they are;
// misses are pushed beyond max_range (along their own ray) so that insertPointCloud's
// maxrange rule treats them as "clear up to max_range, mark nothing".
octomap::Pointcloud scanToCloud(const Scan& scan, double max_range) {
  octomap::Pointcloud cloud;
  cloud.reserve(scan.rays.size());
  const octomap::point3d o(float(scan.origin().x()), float(scan.origin().y()), float(scan.origin().z()));
  for (const ScanRay& r : scan.rays) {
    octomap::point3d p(r.p_world.x(), r.p_world.y(), r.p_world.z());
    if (!r.hit) {
      octomap::point3d d = p - o;
      const double n = d.norm();
      if (!(n > 0.0)) continue;  // degenerate ray: nothing to clear
      if (n <= max_range) p = o + d * float(2.0 * max_range / n);
    }
    cloud.push_back(p);
  }
  return cloud;
}

}  // namespace

OccupancyMap::OccupancyMap(const MapParams& params)
    : params_(params), tree_(std::make_unique<octomap::OcTree>(params.resolution)) {
  static std::atomic<std::uint64_t> instances{0};
  instance_ = ++instances;
  tree_->setProbHit(params.prob_hit);
  tree_->setProbMiss(params.prob_miss);
  tree_->setOccupancyThres(params.occ_threshold);
  tree_->setClampingThresMin(params.clamp_min);
  tree_->setClampingThresMax(params.clamp_max);
}

OccupancyMap::~OccupancyMap() = default;

void OccupancyMap::setThreads(int threads) {
  if (threads <= 1)
    pool_.reset();
  else if (!pool_ || pool_->threads() != threads)
    pool_ = std::make_unique<TaskPool>(threads);
}

void OccupancyMap::insertScan(const Scan& scan) {
  if (params_.fast_insert)
    insertScanFast(scan);
  else
    insertScanReference(scan);
  if (params_.record_hits) recordHits(scan);
}

void OccupancyMap::recordHits(const Scan& scan) {
  if (!hits_) hits_ = std::make_unique<octomap::OcTree>(tree_->getResolution());
  const double r2 = params_.max_range * params_.max_range;
  const Eigen::Vector3d o = scan.origin();
  for (const ScanRay& r : scan.rays) {
    if (!r.hit || (r.p_world.cast<double>() - o).squaredNorm() > r2) continue;
    octomap::OcTreeKey k;
    if (!hits_->coordToKeyChecked(octomap::point3d(r.p_world.x(), r.p_world.y(), r.p_world.z()), k)) continue;
    if (hits_->search(k) != nullptr) continue;
    hits_->setNodeValue(k, 1.0f, false);  // one value: full octants prune into one node
  }
}

void OccupancyMap::insertScanReference(const Scan& scan) {
  const octomap::Pointcloud cloud = scanToCloud(scan, params_.max_range);
  const octomap::point3d o(float(scan.origin().x()), float(scan.origin().y()), float(scan.origin().z()));
  tree_->insertPointCloud(cloud, o, params_.max_range, /*lazy_eval=*/false, /*discretize=*/false);
  known_volume_size_ = SIZE_MAX;  // recompute on the next knownVolume()
  invalidateLog();
  forgetClamped();
}

void OccupancyMap::invalidateLog() {
  log_start_ = revision() + 1;
  log_.clear();
  log_valid_from_ = log_start_;
}

bool OccupancyMap::changedColumnsSince(std::uint64_t since, std::vector<std::uint32_t>& out) const {
  if (since < log_valid_from_ || since > revision()) return false;
  out.insert(out.end(), log_.begin() + std::ptrdiff_t(since - log_start_), log_.end());
  return true;
}

// ---------------------------------------------------------------------------------------
// Fast insertion. Same result as insertPointCloud (computeUpdate + updateNode per key):
//  1. the key sets: a copy of OcTreeBaseImpl::computeRayKeys' DDA (same float/double
//     arithmetic, so the same keys), deduplicated in a dense byte grid around the sensor
//     instead of an unordered_set; occupied wins over free, as in computeUpdate;
//  2. the tree update: all keys sorted in Morton (child) order and applied in one
//     recursive descent, each node visited once, with updateNodeRecurs' rules (expand a
//     pruned leaf, create missing children, the clamped early abort, prune or update the
//     parent afterwards). Each key gets exactly one update, so the leaf values do not
//     depend on the order; the test compares against insertPointCloud leaf by leaf.
// Keep this file compiled without FMA contraction differences from liboctomap (no
// -march flags): the DDA must round exactly as the library does.
// ---------------------------------------------------------------------------------------

namespace {
struct OccupancyMapScratchCell {
  std::uint32_t idx;
  std::uint64_t code;
};

// Append-only buffer written through a raw pointer: room for a whole ray is made
// before it is walked, so the DDA loop has no capacity check (and no call).
struct OccupancyMapCellBuffer {
  std::vector<OccupancyMapScratchCell> v;
  std::size_t n = 0;
  void clear() { n = 0; }
  void reserveFor(std::size_t k) {
    if (v.size() < n + k) v.resize(std::max(2 * v.size(), n + k));
  }
  const OccupancyMapScratchCell* begin() const { return v.data(); }
  const OccupancyMapScratchCell* end() const { return v.data() + n; }
};
}  // namespace

// Which voxels are known to sit at a clamping bound: a free update of a voxel at
// clamp_min, or an occupied one of a voxel at clamp_max, changes nothing (octomap's
// early abort, BatchUpdater::aborted), so the insertion drops such items before it
// sorts them and walks the tree. Kept by the tree update itself, voxel by voxel, from
// the values it reads and writes; cleared whenever the tree may change another way
// (reference insertion, direct edits). Conservative: a voxel not recorded is updated.
// Indexed by Morton code: a block is the 32 x 32 x 32 voxels of one code prefix, its
// cells in Morton order (the code's low 15 bits), so a lookup needs no key decoding.
class ClampCache {
 public:
  static constexpr std::uint8_t kNone = 0, kAtMin = 1, kAtMax = 2;
  std::uint8_t get(std::uint64_t code) {
    std::uint8_t* b = block(code >> kBits, false);
    return b != nullptr ? b[code & kMask] : kNone;
  }
  void set(std::uint64_t code, std::uint8_t v) {
    std::uint8_t* b = block(code >> kBits, v != kNone);
    if (b != nullptr) b[code & kMask] = v;
  }
  void clear() {
    blocks_.clear();
    for (Slot& s : slots_) s = Slot{};
  }

 private:
  static constexpr unsigned kBits = 15;  // 5 levels of 3 bits
  static constexpr std::uint64_t kMask = (std::uint64_t(1) << kBits) - 1;
  std::uint8_t* block(std::uint64_t id, bool create) {
    // A direct-mapped table of the blocks last used in front of the hash map: a scan's
    // cells come in ray order, from a few dozen blocks in turn.
    Slot& slot = slots_[(id * 0x9E3779B97F4A7C15ULL) >> (64 - kSlotBits)];
    if (slot.id == id) return slot.block;
    auto it = blocks_.find(id);
    if (it == blocks_.end()) {
      if (!create) return nullptr;
      it = blocks_.emplace(id, std::make_unique<std::uint8_t[]>(std::size_t(1) << kBits)).first;  // zeroed
    }
    slot = {id, it->second.get()};
    return slot.block;
  }
  static constexpr unsigned kSlotBits = 8;
  struct Slot {
    std::uint64_t id = ~std::uint64_t(0);
    std::uint8_t* block = nullptr;
  };
  Slot slots_[std::size_t(1) << kSlotBits];
  std::unordered_map<std::uint64_t, std::unique_ptr<std::uint8_t[]>> blocks_;
};

struct OccupancyMap::Scratch {
  ClampCache clamped;              // voxels at a clamping bound (see ClampCache)
  std::vector<std::uint8_t> grid;  // 0 untouched, 1 free, 2 occupied (dense cube)
  int n = 0;                       // cube side in voxels
  OccupancyMapCellBuffer free_cells;
  std::vector<OccupancyMapCellBuffer> parts;  // free cells per thread (threads > 1)
  std::vector<OccupancyMapScratchCell> occ_cells;
  std::vector<std::uint64_t> items, tmp;  // Morton code, bit 63 = occupied
  std::vector<std::uint32_t> changed;     // this scan's changed columns (for the log)
  octomap::KeyRay ray;
};

namespace {

constexpr std::uint64_t kOccBit = std::uint64_t(1) << 63;
constexpr std::uint64_t kCodeMask = (std::uint64_t(1) << 48) - 1;

std::uint64_t spread3(std::uint64_t v) {  // 16 bits -> every third bit of 48
  v &= 0xffff;
  v = (v | (v << 16)) & 0x0000ff0000ffULL;
  v = (v | (v << 8)) & 0x00f00f00f00fULL;
  v = (v | (v << 4)) & 0x0c30c30c30c3ULL;
  v = (v | (v << 2)) & 0x249249249249ULL;
  return v;
}
std::uint64_t compact3(std::uint64_t v) {
  v &= 0x249249249249ULL;
  v = (v | (v >> 2)) & 0x0c30c30c30c3ULL;
  v = (v | (v >> 4)) & 0x00f00f00f00fULL;
  v = (v | (v >> 8)) & 0x0000ff0000ffULL;
  v = (v | (v >> 16)) & 0xffff;
  return v;
}
// x in bit 0, y in bit 1, z in bit 2 of each triple: the octree's child index order.
std::uint64_t morton(const octomap::OcTreeKey& k) {
  return spread3(k[0]) | (spread3(k[1]) << 1) | (spread3(k[2]) << 2);
}
// The column (x << 16 | y) of a Morton code.
std::uint32_t column(std::uint64_t c) {
  return std::uint32_t(compact3(c) << 16) | std::uint32_t(compact3(c >> 1) & 0xffff);
}
octomap::OcTreeKey unmorton(std::uint64_t c) {
  return octomap::OcTreeKey(octomap::key_type(compact3(c)), octomap::key_type(compact3(c >> 1)),
                            octomap::key_type(compact3(c >> 2)));
}

// OcTreeBaseImpl::computeRayKeys (octomap 1.9), same arithmetic, marking free cells in
// the dense cube (index maintained
// incrementally). Returns false if a key left the cube.
// kShared: several threads walk rays into one grid at once. A cell is claimed by
// an atomic exchange (0 -> 1), so each free cell lands in exactly one thread's buffer;
// the buffers' union is the same set whatever the split.
template <bool kShared>
bool rayKeysDense(const octomap::OcTree& t, double resolution, const octomap::point3d& origin,
                  const octomap::OcTreeKey& key_origin, const octomap::point3d& end, const long base[3],
                  long n, std::uint8_t* grid, OccupancyMapCellBuffer& buf) {
  octomap::OcTreeKey key_end;
  if (!t.coordToKeyChecked(end, key_end)) return true;
  if (key_origin == key_end) return true;
  // A ray inside the cube moves at most n times along each axis.
  buf.reserveFor(std::size_t(3 * n + 1));
  OccupancyMapScratchCell* w = buf.v.data() + buf.n;
  struct Commit {  // stores the write position back on every return
    OccupancyMapCellBuffer& b;
    OccupancyMapScratchCell*& w;
    ~Commit() { b.n = std::size_t(w - b.v.data()); }
  } commit{buf, w};
  const long stride[3] = {n * n, n, 1};
  long rel[3] = {long(key_origin[0]) - base[0], long(key_origin[1]) - base[1], long(key_origin[2]) - base[2]};
  long idx = rel[0] * stride[0] + rel[1] * stride[1] + rel[2];
  auto claim = [&]() {
    if constexpr (kShared) {
      return __atomic_load_n(&grid[idx], __ATOMIC_RELAXED) == 0 &&
             __atomic_exchange_n(&grid[idx], std::uint8_t(1), __ATOMIC_RELAXED) == 0;
    } else {
      if (grid[idx] != 0) return false;
      grid[idx] = 1;
      return true;
    }
  };
  auto mark = [&](const octomap::OcTreeKey& k) {
    if (claim()) *w++ = {std::uint32_t(idx), morton(k)};
  };
  mark(key_origin);
  const RayDda r = startRayDda(t, resolution, origin, end, key_origin);
  const float length = r.length;
  const int* step = r.step;
  const double* tDelta = r.tDelta;
  long lim[3];  // relative coordinate at which the cube is left
  for (int i = 0; i < 3; ++i) lim[i] = step[i] > 0 ? n : -1;
  const octomap::OcTreeKey& current_key = key_origin;
  // Keys packed 16 bits per axis, so that a step is one add and the end test one compare.
  auto pack = [](const octomap::OcTreeKey& k) {
    return (std::uint64_t(k[0]) << 32) | (std::uint64_t(k[1]) << 16) | std::uint64_t(k[2]);
  };
  const std::uint64_t packed_end = pack(key_end);
  std::uint64_t packed = pack(current_key);
  std::uint64_t dpacked[3];
  long didx[3];
  for (int i = 0; i < 3; ++i) {
    dpacked[i] = std::uint64_t(std::int64_t(step[i]) * (std::int64_t(1) << (32 - 16 * i)));
    didx[i] = step[i] * stride[i];
  }
  // The loop of computeRayKeys with the three axes unrolled into registers.
  double t0 = r.tMax[0], t1 = r.tMax[1], t2 = r.tMax[2];
  long r0 = rel[0], r1 = rel[1], r2 = rel[2];
  while (true) {
    // Same choice as "if (t0 < t1) dim = t0 < t2 ? 0 : 2; else dim = t1 < t2 ? 1 : 2;".
    bool out_of_cube;
    if (t0 < t1 ? t0 < t2 : false) {
      packed += dpacked[0];
      t0 += tDelta[0];
      r0 += step[0];
      idx += didx[0];
      out_of_cube = r0 == lim[0];
    } else if (!(t0 < t1) && t1 < t2) {
      packed += dpacked[1];
      t1 += tDelta[1];
      r1 += step[1];
      idx += didx[1];
      out_of_cube = r1 == lim[1];
    } else {
      packed += dpacked[2];
      t2 += tDelta[2];
      r2 += step[2];
      idx += didx[2];
      out_of_cube = r2 == lim[2];
    }
    if (packed == packed_end) break;
    const double dist_from_origin = std::min(std::min(t0, t1), t2);
    if (dist_from_origin > length) break;
    if (out_of_cube) return false;
    if (claim())
      *w++ = {std::uint32_t(idx), morton(octomap::OcTreeKey(octomap::key_type(packed >> 32),
                                                           octomap::key_type(packed >> 16), octomap::key_type(packed)))};
  }
  return true;
}

// LSD radix sort of the 48-bit codes, only over the bytes in which they differ.
void radixSort(std::vector<std::uint64_t>& v, std::vector<std::uint64_t>& tmp) {
  if (v.size() < 2) return;
  std::uint64_t diff = 0;
  for (std::uint64_t c : v) diff |= (c ^ v[0]) & kCodeMask;
  tmp.resize(v.size());
  for (int shift = 0; shift < 48 && (diff >> shift) != 0; shift += 8) {
    std::size_t count[257] = {0};
    for (std::uint64_t c : v) ++count[((c >> shift) & 0xff) + 1];
    for (int i = 0; i < 256; ++i) count[i + 1] += count[i];
    for (std::uint64_t c : v) tmp[count[(c >> shift) & 0xff]++] = c;
    v.swap(tmp);
  }
}

struct BatchUpdater {
  octomap::OcTree& t;
  float hit, miss, cmin, cmax;
  unsigned depth_max;
  float occ_thres;
  std::vector<std::uint32_t>& changed;  // columns of voxels whose state changed
  ClampCache* clamped;                  // kept voxel by voxel from the values seen (or null)
  std::size_t new_leaves = 0;  // finest-depth nodes created (newly known voxels)

  // True when the update of this item cannot change a node of value lo (clamped).
  bool aborted(std::uint64_t item, float lo) const {
    return (item & kOccBit) ? lo >= cmax : lo <= cmin;
  }
  void record(std::uint64_t item, float lo) {
    if (clamped == nullptr) return;
    clamped->set(item & kCodeMask, lo <= cmin ? ClampCache::kAtMin : lo >= cmax ? ClampCache::kAtMax : ClampCache::kNone);
  }

  // Items [b, e) are sorted and all lie under `node` at `depth`. Returns true if
  // anything below changed (then node was pruned or its occupancy updated).
  bool apply(octomap::OcTreeNode* node, bool just_created, unsigned depth, std::uint64_t* b, std::uint64_t* e) {
    if (depth == depth_max) {  // one item per leaf: keys are unique
      new_leaves += just_created;
      const float lo = node->getLogOdds();
      if (aborted(*b, lo)) {
        record(*b, lo);
        return false;
      }
      t.updateNodeLogOdds(node, (*b & kOccBit) ? hit : miss);
      record(*b, node->getLogOdds());
      if (just_created || (lo >= occ_thres) != (node->getLogOdds() >= occ_thres)) changed.push_back(column(*b));
      return true;
    }
    if (!t.nodeHasChildren(node) && !just_created) {
      // An existing leaf above the finest depth (pruned): updateNode's early abort sees it.
      const float lo = node->getLogOdds();
      e = std::remove_if(b, e, [&](std::uint64_t it) {
        if (!aborted(it, lo)) return false;
        record(it, lo);
        return true;
      });
      if (b == e) return false;
      t.expandNode(node);
    }
    const unsigned shift = 3 * (depth_max - 1 - depth);
    bool changed = false;
    for (std::uint64_t* i = b; i != e;) {
      const unsigned pos = unsigned((*i >> shift) & 7);
      std::uint64_t* j = i + 1;
      while (j != e && unsigned((*j >> shift) & 7) == pos) ++j;
      if (t.nodeChildExists(node, pos))
        changed |= apply(t.getNodeChild(node, pos), false, depth + 1, i, j);
      else
        changed |= apply(t.createNodeChild(node, pos), true, depth + 1, i, j);
      i = j;
    }
    if (changed && !t.pruneNode(node)) node->updateOccupancyChildren();
    return changed;
  }
};

}  // namespace

void OccupancyMap::insertScanFast(const Scan& scan) {
  if (!scratch_) scratch_ = std::make_unique<Scratch>();
  Scratch& S = *scratch_;
  const octomap::Pointcloud cloud = scanToCloud(scan, params_.max_range);
  const octomap::point3d o(float(scan.origin().x()), float(scan.origin().y()), float(scan.origin().z()));
  const double maxrange = params_.max_range;
  const double res = tree_->getResolution();
  S.free_cells.clear();
  S.occ_cells.clear();
  S.items.clear();

  // Dense cube around the sensor that holds every key of the scan (all rays end within
  // max_range), with a margin for the DDA's last step.
  octomap::OcTreeKey ko;
  const bool origin_ok = tree_->coordToKeyChecked(o, ko);
  const long R = maxrange > 0 ? long(std::ceil(maxrange / res)) + 4 : -1;
  const long n = 2 * R + 1;
  bool dense = origin_ok && R > 0 && n * n * n <= (long(1) << 26);
  if (dense) {
    if (S.n != int(n)) {
      S.n = int(n);
      S.grid.assign(std::size_t(n * n * n), 0);
    }
    const long bx = long(ko[0]) - R, by = long(ko[1]) - R, bz = long(ko[2]) - R;
    bool overflow = false;
    auto index = [&](const octomap::OcTreeKey& k, std::uint32_t& idx) {
      const long x = long(k[0]) - bx, y = long(k[1]) - by, z = long(k[2]) - bz;
      if (x < 0 || y < 0 || z < 0 || x >= n || y >= n || z >= n) return false;
      idx = std::uint32_t((x * n + y) * n + z);
      return true;
    };
    const long base[3] = {bx, by, bz};
    // Where a ray stops clearing: its end point, or max_range along it.
    auto rayEnd = [&](const octomap::point3d& p) {
      return (p - o).norm() <= maxrange ? p : o + (p - o).normalized() * float(maxrange);
    };
    auto hitKey = [&](const octomap::point3d& p) {  // an end point within range: occupied
      octomap::OcTreeKey key;
      if ((p - o).norm() > maxrange || !tree_->coordToKeyChecked(p, key)) return;
      std::uint32_t idx;
      if (!index(key, idx)) {
        overflow = true;
      } else if (S.grid[idx] != 2) {
        S.grid[idx] = 2;
        S.occ_cells.push_back({idx, morton(key)});
      }
    };
    const int parts = pool_ ? pool_->threads() : 1;
    if (parts == 1) {
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        if (!rayKeysDense<false>(*tree_, res, o, ko, rayEnd(cloud[i]), base, n, S.grid.data(), S.free_cells))
          overflow = true;
        hitKey(cloud[i]);
      }
    } else {
      // The free cells of contiguous slices of the rays, one slice per thread, then the
      // hits in ray order: the same sets as the one-thread loop (occupied wins over free
      // either way, and the items are sorted before the update).
      S.parts.resize(std::size_t(parts));
      std::vector<char> part_overflow(std::size_t(parts), 0);
      const std::size_t m = cloud.size();
      pool_->run([&](int k) {
        OccupancyMapCellBuffer& buf = S.parts[std::size_t(k)];
        buf.clear();
        for (std::size_t i = m * std::size_t(k) / parts, e = m * std::size_t(k + 1) / parts; i < e; ++i)
          if (!rayKeysDense<true>(*tree_, res, o, ko, rayEnd(cloud[i]), base, n, S.grid.data(), buf))
            part_overflow[std::size_t(k)] = 1;
      });
      for (char f : part_overflow) overflow |= f != 0;
      for (std::size_t i = 0; i < m; ++i) hitKey(cloud[i]);
    }
    const bool skip = params_.skip_clamped;
    auto takeFree = [&](const OccupancyMapCellBuffer& cells) {
      for (const auto& c : cells) {
        // Occupied wins over free; a voxel at clamp_min would not change.
        if (S.grid[c.idx] == 1 && !(skip && S.clamped.get(c.code) == ClampCache::kAtMin)) S.items.push_back(c.code);
        S.grid[c.idx] = 0;
      }
    };
    if (parts == 1)
      takeFree(S.free_cells);
    else
      for (const auto& buf : S.parts) takeFree(buf);
    for (const auto& c : S.occ_cells) {
      if (!(skip && S.clamped.get(c.code) == ClampCache::kAtMax)) S.items.push_back(c.code | kOccBit);
      S.grid[c.idx] = 0;
    }
    if (overflow) {  // cannot happen by construction; stay correct anyway
      S.items.clear();
      dense = false;
    }
  }
  if (!dense) {
    // General case (no max range, huge cube, sensor outside the tree): sort + unique.
    std::vector<std::uint64_t> fr, oc;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const octomap::point3d& p = cloud[i];
      if (maxrange < 0.0 || (p - o).norm() <= maxrange) {
        if (tree_->computeRayKeys(o, p, S.ray))
          for (const auto& k : S.ray) fr.push_back(morton(k));
        octomap::OcTreeKey key;
        if (tree_->coordToKeyChecked(p, key)) oc.push_back(morton(key));
      } else {
        const octomap::point3d dir = (p - o).normalized();
        const octomap::point3d end = o + dir * float(maxrange);
        if (tree_->computeRayKeys(o, end, S.ray))
          for (const auto& k : S.ray) fr.push_back(morton(k));
      }
    }
    std::sort(fr.begin(), fr.end());
    fr.erase(std::unique(fr.begin(), fr.end()), fr.end());
    std::sort(oc.begin(), oc.end());
    oc.erase(std::unique(oc.begin(), oc.end()), oc.end());
    std::size_t j = 0;
    for (std::uint64_t f : fr) {
      while (j < oc.size() && oc[j] < f) ++j;
      if (j < oc.size() && oc[j] == f) continue;
      S.items.push_back(f);
    }
    for (std::uint64_t c : oc) S.items.push_back(c | kOccBit);
  }
  if (S.items.empty()) return;

  radixSort(S.items, S.tmp);
  std::uint64_t* b = S.items.data();
  std::uint64_t* e = b + S.items.size();
  bool volume_valid = known_volume_size_ == tree_->size();
  S.changed.clear();
  struct LogChanges {  // the scan's changed columns, once each, on every return
    OccupancyMap& m;
    std::vector<std::uint32_t>& c;
    ~LogChanges() {
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
      // A consumer that lags this far rebuilds from scratch (a bound on the log's memory).
      if (m.log_.size() + c.size() > (std::size_t(1) << 24)) m.invalidateLog();
      m.log_.insert(m.log_.end(), c.begin(), c.end());
    }
  } log{*this, S.changed};
  if (tree_->getRoot() == nullptr) {
    // The first update creates the root (protected member): let octomap do that one.
    tree_->updateNode(unmorton(*b & kCodeMask), bool(*b & kOccBit), false);
    S.changed.push_back(column(*b));
    S.clamped.clear();  // an empty tree: nothing recorded to keep
    volume_valid = false;
    ++b;
    if (b == e) return;
  }
  BatchUpdater up{*tree_,
                  tree_->getProbHitLog(),
                  tree_->getProbMissLog(),
                  tree_->getClampingThresMinLog(),
                  tree_->getClampingThresMaxLog(),
                  tree_->getTreeDepth(),
                  tree_->getOccupancyThresLog(),
                  S.changed,
                  params_.skip_clamped ? &S.clamped : nullptr};
  up.apply(tree_->getRoot(), false, 0, b, e);
  if (volume_valid) {
    known_volume_ += double(up.new_leaves) * res * res * res;
    known_volume_size_ = tree_->size();
  }
}

void OccupancyMap::forgetClamped() {
  if (scratch_) scratch_->clamped.clear();
}

CellState OccupancyMap::state(const Eigen::Vector3d& p) const {
  const octomap::OcTreeNode* n = tree_->search(p.x(), p.y(), p.z());
  if (n == nullptr) return CellState::Unknown;
  return tree_->isNodeOccupied(n) ? CellState::Occupied : CellState::Free;
}

bool OccupancyMap::lineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  // Checks every voxel the segment passes through, both end voxels included.
  // A KeyRay allocates room for 100k keys: reuse one per thread (const stays thread safe).
  thread_local octomap::KeyRay ray;
  const octomap::point3d pa(float(a.x()), float(a.y()), float(a.z()));
  const octomap::point3d pb(float(b.x()), float(b.y()), float(b.z()));
  octomap::OcTreeKey kb;
  if (!tree_->coordToKeyChecked(pb, kb) || !tree_->computeRayKeys(pa, pb, ray)) return false;
  auto blocked = [&](const octomap::OcTreeKey& k) {
    const octomap::OcTreeNode* n = tree_->search(k);
    return n != nullptr && tree_->isNodeOccupied(n);
  };
  for (const auto& k : ray)
    if (blocked(k)) return false;
  return !blocked(kb);
}

double OccupancyMap::knownVolume() const {
  if (known_volume_size_ == tree_->size()) return known_volume_;
  double v = 0.0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    const double s = it.getSize();
    v += s * s * s;
  }
  known_volume_ = v;
  known_volume_size_ = tree_->size();
  return v;
}

double OccupancyMap::resolution() const { return tree_->getResolution(); }

const octomap::OcTree& OccupancyMap::tree() const { return *tree_; }
octomap::OcTree& OccupancyMap::tree() {
  invalidateLog();
  forgetClamped();  // the edits may change any voxel
  return *tree_;
}

void OccupancyMap::writeBinary(const std::string& path) const {
  // The same bytes as OcTree::writeBinaryConst(path), which also prints " done."
  // on stderr at the end of every run: header as AbstractOccupancyOcTree writes it.
  std::ofstream out(path, std::ios_base::binary);
  if (!out) throw std::runtime_error("cannot write octomap file: " + path);
  out << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n";
  out << "id " << tree_->getTreeType() << std::endl;
  out << "size " << tree_->size() << std::endl;
  out << "res " << tree_->getResolution() << std::endl;
  out << "data" << std::endl;
  tree_->writeBinaryData(out);
  if (!out.good()) throw std::runtime_error("cannot write octomap file: " + path);
}

}  // namespace explore
