#include "detector/local_view.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace explore {

namespace {
constexpr std::uint8_t kUnknown = 0, kFree = 1, kOcc = 2;
constexpr double kPi = 3.14159265358979323846;
constexpr double kNotComputed = -std::numeric_limits<double>::infinity();  // surface_ memo
constexpr long kKeyOffset = 32768;  // octomap's tree_max_val (16-level tree): key = index + offset

// The surface nearest a height among those offered (voxel index k, distance d, clearance):
// the nearest with `need` of clearance, else the nearest of all. build()'s band,
// hitSurface and followGround choose so.
struct NearestSurface {
  double need;
  int best = -1, any = -1;
  double best_d = 1e300, any_d = 1e300, best_clear = 0.0, any_clear = 0.0;
  void offer(int k, double d, double clear) {
    if (clear >= need && d < best_d) best_d = d, best = k, best_clear = clear;
    if (d < any_d) any_d = d, any = k, any_clear = clear;
  }
  // The chosen voxel index (-1: none offered) and its clearance.
  int pick(double& clear) const {
    clear = best >= 0 ? best_clear : any_clear;
    return best >= 0 ? best : any;
  }
};

// Writes the state of every map voxel in a box into dense columns (z fastest).
struct ColumnFill {
  const octomap::OcTree& tree;
  std::uint8_t* out;
  long base[3];  // octree key of the box's first voxel
  long size[3];  // box size in voxels (x, y, z)
  float occ_thres;
  long stride;   // columns per row of `out` (size[0] for a box of its own)

  // node covers keys [k, k + n) per axis.
  void visit(const octomap::OcTreeNode* node, long n, long kx, long ky, long kz) {
    if (!tree.nodeHasChildren(node)) {
      const std::uint8_t s = node->getLogOdds() >= occ_thres ? kOcc : kFree;
      const long x0 = std::max(kx - base[0], 0L), x1 = std::min(kx + n - base[0], size[0]);
      const long y0 = std::max(ky - base[1], 0L), y1 = std::min(ky + n - base[1], size[1]);
      const long z0 = std::max(kz - base[2], 0L), z1 = std::min(kz + n - base[2], size[2]);
      for (long y = y0; y < y1; ++y)
        for (long x = x0; x < x1; ++x) {
          std::uint8_t* col = out + (std::size_t(y) * stride + x) * size[2];
          std::fill(col + z0, col + z1, s);
        }
      return;
    }
    const long h = n / 2;
    const octomap::OcTreeNode* child[8];
    for (unsigned i = 0; i < 8; ++i) {
      child[i] = nullptr;
      const long cx = kx + (i & 1 ? h : 0), cy = ky + (i & 2 ? h : 0), cz = kz + (i & 4 ? h : 0);
      if (cx >= base[0] + size[0] || cx + h <= base[0] || cy >= base[1] + size[1] || cy + h <= base[1] ||
          cz >= base[2] + size[2] || cz + h <= base[2])
        continue;
      if (!tree.nodeChildExists(node, i)) continue;
      child[i] = tree.getNodeChild(node, i);
      __builtin_prefetch(child[i]);
    }
    for (unsigned i = 0; i < 8; ++i)
      if (child[i] != nullptr) visit(child[i], h, kx + (i & 1 ? h : 0), ky + (i & 2 ? h : 0), kz + (i & 4 ? h : 0));
  }
};

}  // namespace

double LocalView::stepLimit() const { return std::max(params_.max_step, cell_ * 1.001); }

Eigen::Vector2d LocalView::cellCentre(int ix, int iy) const {
  return {(double(kx0_ + ix) + 0.5) * cell_, (double(ky0_ + iy) + 0.5) * cell_};
}

bool LocalView::index(double x, double y, int& ix, int& iy) const {
  // Same discretisation as octomap::OcTreeBaseImpl::coordToKey.
  const long kx = floorToLong(inv_cell_ * x) - kx0_;
  const long ky = floorToLong(inv_cell_ * y) - ky0_;
  if (kx < 0 || ky < 0 || kx >= nx_ || ky >= ny_) return false;
  ix = int(kx);
  iy = int(ky);
  return true;
}

// The voxel states of the view's columns, kz0 .. kz0 + nz - 1, into column_. A rebuild
// descends the tree once over the whole box; the incremental path copies each column of
// the last build that the map did not change since (OccupancyMap::changedColumnsSince)
// and descends only over the 8 x 8 column tiles holding the others. The same bytes either
// way (tested against the rebuild).
void LocalView::fillColumns(const OccupancyMap& map, long kz0, int nz) {
  const octomap::OcTree& tree = map.tree();
  const long off = kKeyOffset;
  const std::uint64_t revision = map.revision();
  const std::size_t n = std::size_t(nx_) * ny_ * nz;
  // One descent over the nodes that overlap the box; pruned leaves cover several cells.
  // Hand-written instead of leaf_bbx_iterator: the cost is the cache miss on each node,
  // so the children are prefetched before the descent into them.
  auto fill = [&](long x0, long y0, long sx, long sy) {  // box in view cells
    ColumnFill f{tree, column_.data() + (std::size_t(y0) * nx_ + x0) * nz, {kx0_ + x0 + off, ky0_ + y0 + off, kz0 + off},
                 {sx, sy, nz}, tree.getOccupancyThresLog(), nx_};
    if (tree.getRoot() != nullptr) f.visit(tree.getRoot(), long(1) << tree.getTreeDepth(), 0, 0, 0);
  };
  changes_.clear();
  const bool reuse = params_.incremental && last_.valid && last_.map == map.instance() && last_.kz0 == kz0 &&
                     last_.nz == nz && last_.cell == cell_ && map.changedColumnsSince(last_.revision, changes_);
  if (!reuse) {
    column_.assign(n, kUnknown);
    fill(0, 0, nx_, ny_);
  } else {
    // The last build's columns the map changed since.
    dirty_.assign(std::size_t(last_.nx) * last_.ny, 0);
    for (const std::uint32_t c : changes_) {
      const long x = long(c >> 16) - off - last_.kx0, y = long(c & 0xffff) - off - last_.ky0;
      if (x >= 0 && y >= 0 && x < last_.nx && y < last_.ny) dirty_[std::size_t(y) * last_.nx + x] = 1;
    }
    // Tiles of 8 x 8 columns, aligned to the octree's nodes of 8 voxels.
    const auto tile = [](long v) { return v >= 0 ? v / 8 : -((7 - v) / 8); };  // floor(v / 8)
    const long tx0 = tile(kx0_), ty0 = tile(ky0_);
    const long ntx = tile(kx0_ + nx_ - 1) - tx0 + 1, nty = tile(ky0_ + ny_ - 1) - ty0 + 1;
    tiles_.assign(std::size_t(ntx) * nty, 0);
    last_column_.swap(column_);  // column_ still held the last build's columns
    column_.resize(n);
    for (int iy = 0; iy < ny_; ++iy) {
      const long ly = ky0_ + iy - last_.ky0;
      for (int ix = 0; ix < nx_; ++ix) {
        const long lx = kx0_ + ix - last_.kx0;
        if (lx >= 0 && ly >= 0 && lx < last_.nx && ly < last_.ny && !dirty_[std::size_t(ly) * last_.nx + lx]) {
          std::copy_n(&last_column_[(std::size_t(ly) * last_.nx + lx) * nz], nz,
                      &column_[(std::size_t(iy) * nx_ + ix) * nz]);
        } else {
          tiles_[std::size_t(tile(ky0_ + iy) - ty0) * ntx + std::size_t(tile(kx0_ + ix) - tx0)] = 1;
        }
      }
    }
    for (long ty = 0; ty < nty; ++ty)
      for (long tx = 0; tx < ntx; ++tx) {
        if (!tiles_[std::size_t(ty) * ntx + tx]) continue;
        const long x0 = std::max(0L, (tx0 + tx) * 8 - kx0_), x1 = std::min(long(nx_), (tx0 + tx + 1) * 8 - kx0_);
        const long y0 = std::max(0L, (ty0 + ty) * 8 - ky0_), y1 = std::min(long(ny_), (ty0 + ty + 1) * 8 - ky0_);
        for (long y = y0; y < y1; ++y)
          std::fill_n(&column_[(std::size_t(y) * nx_ + x0) * nz], std::size_t(x1 - x0) * nz, kUnknown);
        fill(x0, y0, x1 - x0, y1 - y0);
        ++stats_.tiles_filled;
      }
    stats_.tiles_total += ntx * nty;
  }
  ++(reuse ? stats_.incremental : stats_.rebuilds);
  // column_ keeps this build's columns until the next build reuses them.
  last_ = {params_.incremental, map.instance(), revision, kx0_, ky0_, nx_, ny_, kz0, nz, cell_};
}

void LocalView::build(const OccupancyMap& map, const Rect& area, double ref_z,
                      const std::optional<Eigen::Vector2d>& standing) {
  const octomap::OcTree& tree = map.tree();
  area_ = area;
  cell_ = tree.getResolution();
  inv_cell_ = 1.0 / cell_;
  const double f = inv_cell_;
  const TerrainParams& P = params_;
  kx0_ = long(std::floor(f * area.min.x()));
  ky0_ = long(std::floor(f * area.min.y()));
  nx_ = std::max(0, int(long(std::floor(f * area.max.x())) - kx0_ + 1));
  ny_ = std::max(0, int(long(std::floor(f * area.max.y())) - ky0_ + 1));
  if (area.empty()) nx_ = ny_ = 0;
  cells_.assign(std::size_t(nx_) * ny_, SurfaceCell{});
  surface_.clear();

  footprint_.clear();
  const int fr = int(std::ceil(P.footprint_radius / cell_));
  for (int dy = -fr; dy <= fr; ++dy)
    for (int dx = -fr; dx <= fr; ++dx)
      if (std::hypot(dx * cell_, dy * cell_) <= P.footprint_radius + 1e-9) footprint_.emplace_back(dx, dy);
  footprint_reach_ = 0;
  footprint_lin_.clear();
  for (const auto& [dx, dy] : footprint_) {
    footprint_reach_ = std::max({footprint_reach_, std::abs(dx), std::abs(dy)});
    footprint_lin_.push_back(dy * nx_ + dx);
  }
  if (nx_ == 0 || ny_ == 0) return;

  // Column extent in z (voxel indices): surfaces with their top in
  // [ref_z - search_down, ref_z + search_up], plus vehicle_height above for clearance.
  const long kz0 = long(std::floor(f * (ref_z - std::max(P.search_down, P.follow_ground) - cell_)));
  // The cone (search_up_far) needs the robot's position: without one the band is flat.
  const double up_far = standing ? std::max(P.search_up, P.search_up_far) : P.search_up;
  // follow_ground looks for surfaces that far above the reference level too.
  const long kz1 = long(std::floor(f * (ref_z + std::max(up_far, P.follow_ground) + P.vehicle_height + cell_)));
  const int nz = int(kz1 - kz0 + 1);
  fillColumns(map, kz0, nz);

  // Per column: the surface nearest ref_z among occupied voxels with known free just above,
  // preferring those with vehicle_height of clearance (so a table top or the slab of the
  // floor above is not taken for the floor under the robot).
  const double zlo = ref_z - P.search_down, zhi = ref_z + P.search_up;
  const long kob0 = long(std::floor(f * (ref_z + P.obstacle_height))) - kz0;
  const long kob1 = long(std::floor(f * (ref_z + P.vehicle_height))) - kz0;
  const double tan_cone = std::tan(P.max_slope_deg * kPi / 180.0);
  const octomap::OcTree* hits = P.hit_surfaces ? map.hits() : nullptr;
  const bool follow = P.follow_ground > 0.0;
  if (follow) {
    cand_.resize(cells_.size() * kMaxCandidates);
    ncand_.assign(cells_.size(), 0);
  }
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix) {
      const std::uint8_t* col = &column_[(std::size_t(iy) * nx_ + ix) * nz];
      // The cone above the flat band (search_up_far): farther columns may hold a surface
      // higher up, reachable up a slope. Only a fallback: used where the flat band found no
      // surface, and never where an occupied voxel at the vehicle's level makes the column
      // an obstacle (a trunk or a wall whose top lies within the cone stays an obstacle).
      double cone_hi = -1e300;
      if (up_far > P.search_up) {
        const double r = (cellCentre(ix, iy) - *standing).norm();
        cone_hi = ref_z + std::min(r * tan_cone, up_far);
      }
      const std::size_t ci = std::size_t(iy) * nx_ + ix;
      SurfaceCell& c = cells_[ci];
      if (follow) ncand_[ci] = 0;
      int occ_above = nz;  // lowest occupied voxel index seen above the current one
      NearestSurface band{P.vehicle_height};
      int cone = -1, cone_any = -1;
      double cone_clear = 0.0, cone_any_clear = 0.0;
      for (int k = nz - 1; k >= 0; --k) {
        if (col[k] == kFree) continue;
        if (k + 1 < nz && col[k + 1] == kFree) {
          const double top = double(kz0 + k + 1) * cell_;
          const double clear = double(occ_above - (k + 1)) * cell_;
          if (follow && ncand_[ci] < kMaxCandidates) cand_[ci * kMaxCandidates + ncand_[ci]++] = {k, float(clear)};
          if (top >= zlo && top <= zhi) {
            band.offer(k, std::abs(top - ref_z), clear);
          } else if (top > zhi && top <= cone_hi) {  // downward scan: the last one is the lowest
            if (clear >= P.vehicle_height) cone = k, cone_clear = clear;
            cone_any = k, cone_any_clear = clear;
          }
        }
        if (col[k] == kOcc) occ_above = k;
      }
      double best_clear = 0.0;
      int best = band.pick(best_clear);
      if (best < 0) {
        for (long k = std::max(kob0, 0L); k <= std::min(kob1, long(nz - 1)); ++k)
          if (col[k] == kOcc) {
            c.obstacle = true;
            break;
          }
        if (!c.obstacle) {
          best = cone >= 0 ? cone : cone_any;
          best_clear = cone >= 0 ? cone_clear : cone_any_clear;
        }
      }
      if (best < 0 && !c.obstacle && hits != nullptr) {
        best = hitSurface(*hits, ix, iy, kz0, nz, col, zlo, zhi, ref_z, best_clear);
        c.from_hits = best >= 0;
        stats_.hit_surfaces += c.from_hits;
      }
      if (best >= 0) {
        c.known = true;
        c.inferred = col[best] != kOcc && !c.from_hits;
        c.z = float(double(kz0 + best + 1) * cell_);
        c.clearance = float(best_clear);
      }
    }

  if (follow) followGround(kz0, nz, ref_z, hits);

  // Slope: least-squares plane over the known cells within slope_radius (sums from
  // summed-area tables, O(1) per cell); traversability.
  const int r = std::max(1, int(std::lround(P.slope_radius / cell_)));
  const double tan_max = std::tan(P.max_slope_deg * kPi / 180.0);
  const double step = stepLimit();
  constexpr int K = 9;  // 1, x, y, z, xx, yy, xy, xz, yz (x, y in cells)
  const int W = nx_ + 1;
  sat_.assign(std::size_t(W) * (ny_ + 1) * K, 0.0);
  for (int iy = 0; iy < ny_; ++iy) {
    double row[K] = {0};
    for (int ix = 0; ix < nx_; ++ix) {
      const SurfaceCell& c = cells_[std::size_t(iy) * nx_ + ix];
      if (c.known) {
        const double x = ix, y = iy, z = c.z;
        const double v[K] = {1, x, y, z, x * x, y * y, x * y, x * z, y * z};
        for (int k = 0; k < K; ++k) row[k] += v[k];
      }
      const double* up = &sat_[(std::size_t(iy) * W + ix + 1) * K];
      double* o = &sat_[(std::size_t(iy + 1) * W + ix + 1) * K];
      for (int k = 0; k < K; ++k) o[k] = up[k] + row[k];
    }
  }
  // Least squares z = a x + b y + c over sums S (see K); grad = |(a, b)| / cell. The cell
  // must also lie on that plane within one step (offset): the flat top of a box or car
  // whose neighbourhood is floor fits a tilted or low plane, not its own height.
  const auto planeFit = [this](const double* S, int ix, int iy, float cz, double& grad, double& offset) {
    const double n = S[0];
    double a = 0.0, b = 0.0;
    offset = 0.0;
    if (n >= 3) {
      const double cuu = S[4] - S[1] * S[1] / n, cvv = S[5] - S[2] * S[2] / n, cuv = S[6] - S[1] * S[2] / n;
      const double cuz = S[7] - S[1] * S[3] / n, cvz = S[8] - S[2] * S[3] / n;
      const double det = cuu * cvv - cuv * cuv;
      if (det > 1e-9 * std::max(1.0, cuu * cvv)) {
        a = (cuz * cvv - cvz * cuv) / det;
        b = (cvz * cuu - cuz * cuv) / det;
      } else if (cuu > 1e-9) {
        a = cuz / cuu;
      } else if (cvv > 1e-9) {
        b = cvz / cvv;
      }
      offset = S[3] / n + a * (ix - S[1] / n) + b * (iy - S[2] / n) - double(cz);
    }
    grad = std::hypot(a, b) / cell_;
  };
  const double level_band = step + tan_max * P.slope_radius;
  for (int iy = 0; iy < ny_; ++iy)
    for (int ix = 0; ix < nx_; ++ix) {
      SurfaceCell& c = cells_[std::size_t(iy) * nx_ + ix];
      if (!c.known) continue;
      bool step_ok = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int x = ix + dx, y = iy + dy;
          if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
          const SurfaceCell& o = cells_[std::size_t(y) * nx_ + x];
          if (!o.known || std::abs(o.z - c.z) <= step) continue;
          if (!P.tall_neighbour_is_step && o.z - c.z > P.vehicle_height) continue;
          step_ok = false;
        }
      const int x0 = std::max(ix - r, 0), x1 = std::min(ix + r + 1, nx_);
      const int y0 = std::max(iy - r, 0), y1 = std::min(iy + r + 1, ny_);
      double S[K];
      const double* A = &sat_[(std::size_t(y1) * W + x1) * K];
      const double* B = &sat_[(std::size_t(y0) * W + x1) * K];
      const double* C = &sat_[(std::size_t(y1) * W + x0) * K];
      const double* D = &sat_[(std::size_t(y0) * W + x0) * K];
      for (int k = 0; k < K; ++k) S[k] = A[k] - B[k] - C[k] + D[k];
      double grad = 0.0, offset = 0.0;
      planeFit(S, ix, iy, c.z, grad, offset);
      const bool clear_ok = c.clearance >= P.vehicle_height - 1e-6;
      bool flat = grad <= tan_max && std::abs(offset) <= step;
      if (!flat && step_ok && clear_ok) {
        // The neighbourhood may mix levels: a car's roof 1 m above the floor in front of
        // it tilted that floor's plane past the slope limit, and a robot standing there
        // found no edge out (garage, DSVP, seed 1). Refit over the cells at about this
        // cell's level (within a step plus what the steepest slope rises over the radius).
        // Only when what is left out is higher: a cell with much lower ones around is the
        // top of a table, a box or a car, not floor.
        double L[K] = {0};
        bool lower = false;
        for (int y = y0; y < y1; ++y)
          for (int x = x0; x < x1; ++x) {
            const SurfaceCell& o = cells_[std::size_t(y) * nx_ + x];
            if (!o.known) continue;
            if (o.z < c.z - level_band) lower = true;
            if (std::abs(o.z - c.z) > level_band) continue;
            const double u = x, w = y, z = o.z;
            const double v[K] = {1, u, w, z, u * u, w * w, u * w, u * z, w * z};
            for (int k = 0; k < K; ++k) L[k] += v[k];
          }
        if (!lower) {
          planeFit(L, ix, iy, c.z, grad, offset);
          flat = grad <= tan_max && std::abs(offset) <= step;
        }
      }
      c.slope_deg = float(std::atan(grad) * 180.0 / kPi);
      c.traversable = step_ok && flat && clear_ok;
    }

  // Under the robot: it stands there, whatever the voxels say. (In a doorway, stray hits
  // of the jamb made a step next to the floor cells the robot stood on: no edge left its
  // node, no tree grew, and the run ended "complete" at 133 s.)
  // The cells are those under its turning circle or its body (whichever way it heads).
  if (standing) {
    int ix, iy;
    const double hl = 0.5 * P.body_length + P.body_margin, hw = 0.5 * P.body_width + P.body_margin;
    const double R = std::max(P.footprint_radius, std::hypot(hl, hw));
    const int rr = int(std::ceil(R / cell_));
    if (index(standing->x(), standing->y(), ix, iy))
      for (int dy = -rr; dy <= rr; ++dy)
        for (int dx = -rr; dx <= rr; ++dx) {
          if (std::hypot(dx * cell_, dy * cell_) > R + 1e-9) continue;
          const int x = ix + dx, y = iy + dy;
          if (x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
          SurfaceCell& c = cells_[std::size_t(y) * nx_ + x];
          // Its own level only: not a stray "surface" a metre up beside it.
          if (c.known && !c.obstacle && std::abs(c.z - ref_z) <= P.max_step + cell_) c.traversable = true;
        }
  }

  // The footprint surface per cell, computed on first use: nodeAt and edgeTraversable
  // ask for the same cells tens of thousands of times per window (DSVP's biased draws,
  // every edge step), but only a part of the view's cells.
  surface_.assign(cells_.size(), kNotComputed);
}

// TerrainParams::follow_ground: from the cells at the robot's level, each neighbour (8
// around) not yet reached takes, among its column's surfaces within follow_ground of the
// reference level, the one nearest the cell it is reached from, if that lies within a
// step (those with the vehicle's clearance first); breadth first, in index order.
void LocalView::followGround(long kz0, int nz, double ref_z, const octomap::OcTree* hits) {
  const TerrainParams& P = params_;
  const double step = stepLimit();
  const double lo = ref_z - P.follow_ground, hi = ref_z + P.follow_ground;
  flood_.assign(cells_.size(), 0);
  if (P.follow_unseen) carry_.assign(cells_.size(), 0.0f);
  // The car rule's first voxel above the unseen ground's (-1: no rule).
  const long car_from = P.follow_unseen_cars == "none" ? -1 : P.follow_unseen_cars == "above" ? 1 : 0;
  queue_.clear();
  for (std::size_t i = 0; i < cells_.size(); ++i)
    if (cells_[i].known && std::abs(cells_[i].z - ref_z) <= step) {
      flood_[i] = 1;
      queue_.push_back(int(i));
    }
  for (std::size_t head = 0; head < queue_.size(); ++head) {
    const int i = queue_[head];
    const int ix = i % nx_, iy = i / nx_;
    // A cell left unknown (follow_unseen) passes on the height of the ground it was
    // reached from.
    const double z = cells_[std::size_t(i)].known ? cells_[std::size_t(i)].z : carry_[std::size_t(i)];
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = ix + dx, y = iy + dy;
        if ((dx == 0 && dy == 0) || x < 0 || y < 0 || x >= nx_ || y >= ny_) continue;
        const std::size_t n = std::size_t(y) * nx_ + x;
        if (flood_[n] || cells_[n].obstacle) continue;
        NearestSurface near{P.vehicle_height};
        for (int j = 0; j < ncand_[n]; ++j) {
          const Candidate& c = cand_[n * kMaxCandidates + std::size_t(j)];
          const double top = double(kz0 + c.k + 1) * cell_;
          const double d = std::abs(top - z);
          if (top >= lo && top <= hi && d <= step) near.offer(c.k, d, c.clear);
        }
        double best_clear = 0.0;
        int best = near.pick(best_clear);
        SurfaceCell& c = cells_[n];
        bool from_hits = false;
        if (best < 0 && P.follow_unseen) {
          // follow_unseen: a free voxel that held a hit (hit_surfaces) within a step is the
          // ground; else, where the voxel the ground would be in is unknown, or occupied
          // with unknown above (a slab seen from below only), the cell is left unknown and
          // the flood goes on through it at that height, so that a surface of another
          // level, brought by another way of the flood, does not take it.
          const std::uint8_t* col = &column_[n * std::size_t(nz)];
          if (hits != nullptr) {
            best = hitSurface(*hits, x, y, kz0, nz, col, z - step, z + step, z, best_clear);
            from_hits = best >= 0;
          }
          const long top = std::lround(z / cell_) - kz0;
          // Not where something solid stands at the vehicle's level above that ground (a
          // parked car over its unseen floor keeps its roof, a step).
          const auto solidAbove = [&] {
            const long kv = std::min(long(nz), top + long(std::ceil(P.vehicle_height / cell_)));
            for (long k = top + car_from; k < kv; ++k)
              if (col[k] == kOcc) return true;
            return false;
          };
          if (best < 0 && top >= 1 && top <= nz &&
              (col[top - 1] == kUnknown || (col[top - 1] == kOcc && top < nz && col[top] == kUnknown)) &&
              !(car_from >= 0 && solidAbove())) {
            c = SurfaceCell{};
            carry_[n] = float(z);
            flood_[n] = 1;
            queue_.push_back(int(n));
            ++stats_.unknown_ground;
            continue;
          }
        }
        if (best < 0) continue;  // maybe from another neighbour
        const float top = float(double(kz0 + best + 1) * cell_);
        if (!c.known || c.z != top || c.from_hits != from_hits) {
          ++stats_.followed;
          c.known = true;
          c.z = top;
          c.clearance = float(best_clear);
          c.inferred = column_[n * std::size_t(nz) + std::size_t(best)] != kOcc && !from_hits;
          c.from_hits = from_hits;
          stats_.hit_surfaces += from_hits;
        }
        flood_[n] = 1;
        queue_.push_back(int(n));
      }
  }
}

// The surface search of build() with the free voxels that held a hit taken for occupied
// ones: the voxel index of the chosen surface (-1: none), its clearance in clear.
int LocalView::hitSurface(const octomap::OcTree& hits, int ix, int iy, long kz0, int nz, const std::uint8_t* col,
                          double zlo, double zhi, double ref_z, double& clear_out) const {
  bool any_free = false;
  for (int k = 0; k < nz && !any_free; ++k) any_free = col[k] == kFree;
  if (!any_free) return -1;
  const auto solid = [&](int k) {
    if (col[k] == kOcc) return true;
    if (col[k] != kFree) return false;
    const octomap::OcTreeKey key(octomap::key_type(kx0_ + ix + kKeyOffset), octomap::key_type(ky0_ + iy + kKeyOffset),
                                 octomap::key_type(kz0 + k + kKeyOffset));
    return hits.search(key) != nullptr;
  };
  int occ_above = nz;
  NearestSurface band{params_.vehicle_height};
  bool above_solid = false;  // solid(k + 1)
  for (int k = nz - 1; k >= 0; --k) {
    const bool s = solid(k);
    if (s && k + 1 < nz && col[k + 1] == kFree && !above_solid) {
      const double top = double(kz0 + k + 1) * cell_;
      const double clear = double(occ_above - (k + 1)) * cell_;
      if (top >= zlo && top <= zhi) band.offer(k, std::abs(top - ref_z), clear);
    }
    if (s) occ_above = k;
    above_solid = s;
  }
  return band.pick(clear_out);
}

std::optional<double> LocalView::surfaceHeight(double x, double y) const {
  const SurfaceCell* c = cell(x, y);
  if (c == nullptr || !c->known) return std::nullopt;
  return double(c->z);
}

const SurfaceCell* LocalView::cell(double x, double y) const {
  int ix, iy;
  if (!index(x, y, ix, iy)) return nullptr;
  return &cells_[std::size_t(iy) * nx_ + ix];
}

// Rule for unknown cells in the footprint: they are accepted (the LiDAR never sees the
// ground within ~2.8 m of the sensor, so the start pose and frontier nodes have unknown
// ground), provided no cell is known bad (obstacle, or known but not traversable) and at
// least one cell is known traversable (something to stand on, which gives the height).
bool LocalView::nodeValid(const Eigen::Vector3d& p) const {
  int ix, iy;
  if (!index(p.x(), p.y(), ix, iy)) return false;
  return nodeValidAt(ix, iy);
}

bool LocalView::interior(int ix, int iy) const {
  return ix >= footprint_reach_ && iy >= footprint_reach_ && ix < nx_ - footprint_reach_ &&
         iy < ny_ - footprint_reach_;
}

bool LocalView::nodeValidAt(int ix, int iy) const {
  int good = 0;
  if (interior(ix, iy)) {  // the whole footprint is inside: no bounds checks
    const SurfaceCell* c0 = &cells_[std::size_t(iy) * nx_ + ix];
    for (const int o : footprint_lin_) {
      const SurfaceCell& c = c0[o];
      if (c.obstacle || (c.known && !c.traversable)) return false;
      good += c.known;
    }
    return good > 0;
  }
  for (const auto& [dx, dy] : footprint_) {
    const int x = ix + dx, y = iy + dy;
    if (x < 0 || y < 0 || x >= nx_ || y >= ny_) return false;
    const SurfaceCell& c = cells_[std::size_t(y) * nx_ + x];
    if (c.obstacle || (c.known && !c.traversable)) return false;
    good += c.known;
  }
  return good > 0;
}

std::optional<double> LocalView::footprintSurface(double x, double y) const {
  int ix, iy;
  if (!index(x, y, ix, iy)) return std::nullopt;
  return footprintSurfaceAt(ix, iy);
}

std::optional<double> LocalView::footprintSurfaceAt(int ix, int iy) const {
  double& z = surface_[std::size_t(iy) * nx_ + ix];
  if (z == kNotComputed) {
    const std::optional<double> v = computeFootprintSurface(ix, iy);
    z = v ? *v : std::numeric_limits<double>::quiet_NaN();
  }
  if (std::isnan(z)) return std::nullopt;
  return z;
}

std::optional<double> LocalView::computeFootprintSurface(int ix, int iy) const {
  const SurfaceCell& c0 = cells_[std::size_t(iy) * nx_ + ix];
  if (c0.known) return double(c0.z);
  // Summed in footprint_ order on both paths (the same double result).
  double sum = 0;
  int n = 0;
  if (interior(ix, iy)) {
    for (const int o : footprint_lin_) {
      const SurfaceCell& c = (&c0)[o];
      if (c.known && c.traversable) sum += c.z, ++n;
    }
  } else {
    for (const auto& [dx, dy] : footprint_) {
      const int px = ix + dx, py = iy + dy;
      if (px < 0 || py < 0 || px >= nx_ || py >= ny_) continue;
      const SurfaceCell& c = cells_[std::size_t(py) * nx_ + px];
      if (c.known && c.traversable) sum += c.z, ++n;
    }
  }
  if (n == 0) return std::nullopt;
  return sum / n;
}

bool LocalView::bodyValid(const Eigen::Vector2d& q, const Eigen::Vector2d& u) const {
  const double hl = 0.5 * params_.body_length + params_.body_margin;
  const double hw = 0.5 * params_.body_width + params_.body_margin;
  const Eigen::Vector2d v(-u.y(), u.x());
  const double ex = std::abs(u.x()) * hl + std::abs(v.x()) * hw;
  const double ey = std::abs(u.y()) * hl + std::abs(v.y()) * hw;
  const long x0 = floorToLong(inv_cell_ * (q.x() - ex)) - kx0_, x1 = floorToLong(inv_cell_ * (q.x() + ex)) - kx0_;
  const long y0 = floorToLong(inv_cell_ * (q.y() - ey)) - ky0_, y1 = floorToLong(inv_cell_ * (q.y() + ey)) - ky0_;
  if (x0 < 0 || y0 < 0 || x1 >= nx_ || y1 >= ny_) return false;
  // A cell counts when its centre is inside: an occupied voxel holds its surface
  // anywhere within it, so its centre is the unbiased estimate of where the surface is.
  int good = 0;
  bool deferred = false;  // obstacle columns left to the fine obstacles
  for (long iy = y0; iy <= y1; ++iy)
    for (long ix = x0; ix <= x1; ++ix) {
      const Eigen::Vector2d centre = cellCentre(int(ix), int(iy));
      const Eigen::Vector2d d = centre - q;
      if (!(std::abs(d.dot(u)) < hl && std::abs(d.dot(v)) < hw)) continue;
      const SurfaceCell& c = cells_[std::size_t(iy) * nx_ + ix];
      // An obstacle column with fine obstacles in it, or (terrain.fine_steps) a cell refused
      // for its height or a step to a neighbour with fine obstacles in it or beside it.
      const bool stepped = params_.fine_steps && c.known && !c.traversable && !c.obstacle;
      if ((c.obstacle || stepped) && fine_walls_ && fine_) {
        const double reach = (c.obstacle ? 0.5 : 1.5) * cell_;
        if (fine_walls_(centre.array() - reach, centre.array() + reach)) {
          deferred = true;
          continue;
        }
      }
      if (c.obstacle || (c.known && !c.traversable)) return false;
      good += c.known;
    }
  if (deferred && fine_(q, u, hl, hw)) return false;
  return good > 0;
}

bool LocalView::edgeTraversable(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  const Eigen::Vector2d a2 = a.head<2>(), b2 = b.head<2>();
  const double len = (b2 - a2).norm();
  const int n = std::max(1, int(std::ceil(len / cell_)));
  const double step = stepLimit();
  const bool turn = len < 1e-9;  // no direction: the turning circle
  const Eigen::Vector2d u = turn ? Eigen::Vector2d(1, 0) : Eigen::Vector2d((b2 - a2) / len);
  std::optional<double> prev, first, last;
  for (int i = 0; i <= n; ++i) {
    const Eigen::Vector2d q = a2 + (b2 - a2) * (double(i) / n);
    int ix, iy;  // one lookup for both checks (validity and footprintSurface of q)
    if (!index(q.x(), q.y(), ix, iy) || !(turn ? nodeValidAt(ix, iy) : bodyValid(q, u))) return false;
    const std::optional<double> z = footprintSurfaceAt(ix, iy);
    if (z && prev && std::abs(*z - *prev) > step) return false;
    if (z) {
      prev = z;
      if (!first) first = z;
      last = z;
    }
  }
  if (!turn && fine_) {  // the body swept along the edge
    const double hl = 0.5 * params_.body_length + params_.body_margin;
    const double hw = 0.5 * params_.body_width + params_.body_margin;
    if (fine_(0.5 * (a2 + b2), u, 0.5 * len + hl, hw)) return false;
  }
  if (len > 0 && first && last) {
    const double tan_max = std::tan(params_.max_slope_deg * kPi / 180.0);
    // The voxel staircase adds up to one voxel of height error over the edge.
    if (std::abs(*last - *first) > tan_max * len + cell_) return false;
  }
  return true;
}

std::optional<Eigen::Vector3d> LocalView::nodeAt(double x, double y) const {
  const std::optional<double> z = footprintSurface(x, y);
  if (!z) return std::nullopt;
  return Eigen::Vector3d(x, y, *z + params_.sensor_height);
}

}  // namespace explore
