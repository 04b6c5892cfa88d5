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

void ExploredVolume::addPoint(const Eigen::Vector3f& p) {
  if (!p.allFinite()) return;
  const double inv = 1.0 / voxel_;
  const std::uint64_t key = packVoxel(std::int64_t(std::floor(p.x() * inv)), std::int64_t(std::floor(p.y() * inv)),
                                     std::int64_t(std::floor(p.z() * inv)));
  std::uint64_t& slot = recent_[(key * 0x9E3779B97F4A7C15ull) >> 52];  // top 12 bits: 4096 slots
  if (slot == key) return;
  keys_.insert(key);
  slot = key;
}

double ExploredVolume::volume() const { return voxel_ * voxel_ * voxel_ * double(keys_.size()); }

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

CsvWriter::CsvWriter(const std::string& path, const std::string& header) : out_(path), path_(path) {
  if (!out_) throw std::runtime_error("cannot open for writing: " + path);
  out_ << header << '\n';
  out_.flush();
}

void CsvWriter::row(const std::string& line) {
  out_ << line << '\n';
  out_.flush();
  if (!out_) throw std::runtime_error("write failed: " + path_);
}

}  // namespace explore
