#include "sim/metrics.hpp"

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

void ExploredVolume::addPoint(const Eigen::Vector3f& p) {
  if (!p.allFinite()) return;
  const double inv = 1.0 / voxel_;
  const std::int64_t ix = std::int64_t(std::floor(p.x() * inv)), iy = std::int64_t(std::floor(p.y() * inv)),
                     iz = std::int64_t(std::floor(p.z() * inv));
  const std::int64_t dx = ix - lo_[0], dy = iy - lo_[1], dz = iz - lo_[2];
  if (dx >= 0 && dy >= 0 && dz >= 0 && dx < n_[0] && dy < n_[1] && dz < n_[2]) {
    const std::uint64_t bit = static_cast<std::uint64_t>((dz * n_[1] + dy) * n_[0] + dx);
    std::uint64_t& word = bits_[bit >> 6];
    const std::uint64_t m = std::uint64_t(1) << (bit & 63);
    dense_count_ += (word & m) == 0;
    word |= m;
    return;
  }
  keys_.insert(packVoxel(ix, iy, iz));
}

double ExploredVolume::volume() const { return voxel_ * voxel_ * voxel_ * double(voxels()); }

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
