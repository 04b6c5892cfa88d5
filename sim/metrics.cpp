#include "sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace explore {

namespace {
// 21 bits per axis, offset so that negative voxel indices pack too (+-1e6 voxels).
std::uint64_t packVoxel(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t kOff = std::int64_t(1) << 20;
  constexpr std::uint64_t kMask = (std::uint64_t(1) << 21) - 1;
  return ((std::uint64_t(x + kOff) & kMask) << 42) | ((std::uint64_t(y + kOff) & kMask) << 21) |
         (std::uint64_t(z + kOff) & kMask);
}
}  // namespace

void ExploredVolume::addScan(const Scan& scan) {
  for (const ScanRay& r : scan.rays)
    if (r.hit) addPoint(r.p_world);
}

ExploredVolume::ExploredVolume(double voxel, const Eigen::AlignedBox3d& box) : voxel_(voxel) {
  if (box.isEmpty() || !(voxel > 0)) return;
  // Sized in double first: a huge box must not overflow the integer indices.
  double cells_d = 1;
  for (int a = 0; a < 3; ++a)
    cells_d *= std::floor(box.max()[a] / voxel) - std::floor(box.min()[a] / voxel) + 1;
  const double reach = std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff()) / voxel;
  if (!(cells_d <= double(std::int64_t(1) << 32)) || !(reach < 1e15)) return;  // beyond 512 MB of bits: hash set only
  std::int64_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    lo_[a] = std::int64_t(std::floor(box.min()[a] / voxel));
    n_[a] = std::int64_t(std::floor(box.max()[a] / voxel)) - lo_[a] + 1;
    cells *= n_[a];
  }
  bits_.assign(static_cast<std::size_t>((cells + 63) / 64), 0);
}

bool ExploredVolume::addPoint(const Eigen::Vector3f& p) {
  if (!p.allFinite()) return false;
  const double inv = 1.0 / voxel_;
  const std::int64_t ix = std::int64_t(std::floor(p.x() * inv)), iy = std::int64_t(std::floor(p.y() * inv)),
                     iz = std::int64_t(std::floor(p.z() * inv));
  const std::int64_t dx = ix - lo_[0], dy = iy - lo_[1], dz = iz - lo_[2];
  if (dx >= 0 && dy >= 0 && dz >= 0 && dx < n_[0] && dy < n_[1] && dz < n_[2]) {
    const std::uint64_t bit = static_cast<std::uint64_t>((dz * n_[1] + dy) * n_[0] + dx);
    std::uint64_t& word = bits_[bit >> 6];
    const std::uint64_t m = std::uint64_t(1) << (bit & 63);
    const bool added = (word & m) == 0;
    dense_count_ += added;
    word |= m;
    return added;
  }
  return keys_.insert(packVoxel(ix, iy, iz)).second;
}

double ExploredVolume::volume() const { return voxel_ * voxel_ * voxel_ * double(voxels()); }

LevelBands::LevelBands(const std::vector<double>& floors, double below) {
  for (double f : floors) lower_.push_back(f - below);
}

std::size_t LevelBands::of(double z) const {
  const auto it = std::upper_bound(lower_.begin(), lower_.end(), z);
  return it == lower_.begin() ? 0 : std::size_t(it - lower_.begin()) - 1;
}

SurfaceCoverage::SurfaceCoverage(const std::vector<VoxelIndex>& ground_truth, double voxel, double tolerance,
                                 const LevelBands& levels)
    : voxel_(voxel),
      tolerance_(std::max(0.0, tolerance)),
      levels_(levels),
      level_gt_(levels.size(), 0),
      level_observed_(levels.size(), 0) {
  if (ground_truth.empty()) return;
  VoxelIndex lo = ground_truth.front(), hi = ground_truth.front();
  for (const VoxelIndex& k : ground_truth) {
    lo = lo.cwiseMin(k);
    hi = hi.cwiseMax(k);
  }
  double cells = 1;
  for (int a = 0; a < 3; ++a) cells *= double(hi[a] - lo[a] + 1);
  dense_ = cells <= double(1L << 28);
  if (dense_) {
    for (int a = 0; a < 3; ++a) {
      lo_[a] = lo[a];
      n_[a] = hi[a] - lo[a] + 1;
    }
    state_.assign(static_cast<std::size_t>(n_[0] * n_[1] * n_[2]), 0);
  }
  for (const VoxelIndex& k : ground_truth) {
    bool fresh;
    if (dense_) {
      std::uint8_t& s = state_[static_cast<std::size_t>(((k.z() - lo_[2]) * n_[1] + (k.y() - lo_[1])) * n_[0] +
                                                        (k.x() - lo_[0]))];
      fresh = (s & 1) == 0;
      s |= 1;
    } else {
      fresh = gt_keys_.insert(packVoxel(k.x(), k.y(), k.z())).second;
    }
    ground_truth_ += fresh;
    if (fresh && levels_.size() > 0) ++level_gt_[levels_.of((double(k.z()) + 0.5) * voxel_)];
  }
}

int SurfaceCoverage::state(long x, long y, long z) const {
  if (dense_) {
    const long dx = x - lo_[0], dy = y - lo_[1], dz = z - lo_[2];
    if (dx < 0 || dy < 0 || dz < 0 || dx >= n_[0] || dy >= n_[1] || dz >= n_[2]) return 0;
    return state_[static_cast<std::size_t>((dz * n_[1] + dy) * n_[0] + dx)];
  }
  const std::uint64_t k = packVoxel(x, y, z);
  return gt_keys_.count(k) ? (observed_keys_.count(k) ? 3 : 1) : 0;
}

void SurfaceCoverage::observe(long x, long y, long z) {
  if (state(x, y, z) != 1) return;  // not ground truth, or observed already
  ++observed_;
  if (levels_.size() > 0) ++level_observed_[levels_.of((double(z) + 0.5) * voxel_)];
  if (dense_)
    state_[static_cast<std::size_t>(((z - lo_[2]) * n_[1] + (y - lo_[1])) * n_[0] + (x - lo_[0]))] = 3;
  else
    observed_keys_.insert(packVoxel(x, y, z));
}

void SurfaceCoverage::addPoint(const Eigen::Vector3f& p) {
  if (!p.allFinite() || ground_truth_ == 0) return;
  long k[3], lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double c = double(p[a]);
    if (!(std::abs(c) < 1e12)) return;
    k[a] = long(std::floor(c / voxel_));
    lo[a] = long(std::floor((c - tolerance_) / voxel_));
    hi[a] = long(std::floor((c + tolerance_) / voxel_));
  }
  // A hit in a ground-truth voxel observes that voxel; one in any other voxel observes
  // the ground-truth voxels within the tolerance of it (the surface it measured).
  if (state(k[0], k[1], k[2]) != 0) {
    observe(k[0], k[1], k[2]);
    return;
  }
  for (long z = lo[2]; z <= hi[2]; ++z)
    for (long y = lo[1]; y <= hi[1]; ++y)
      for (long x = lo[0]; x <= hi[0]; ++x) observe(x, y, z);
}

void TravelDistance::update(const Eigen::Vector3d& p) {
  if (!has_last_) {
    last_ = p;
    has_last_ = true;
    return;
  }
  const double d = (p - last_).norm();
  if (d >= step_) {
    distance_ += d;
    last_ = p;
  }
}

CsvWriter::CsvWriter(const std::string& path, const std::string& header)
    : file_(std::make_unique<AppendFile>(path)) {
  file_->write(header + '\n');
}

void CsvWriter::row(const std::string& line) { file_->write(line + '\n'); }

}  // namespace explore
