#pragma once
// Ground-truth scoring of a run, exactly as the CMU environment computes it.
#include "detector/types.hpp"
#include "sim/checked_file.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <unordered_set>
#include <vector>

namespace explore {

// Accumulate every scan's hit points (world frame, any range), voxelise at 0.5 m.
class ExploredVolume {
 public:
  explicit ExploredVolume(double voxel = 0.5) : voxel_(voxel) {}
  // Same metric, with a dense bitset over `dense_box` (e.g. the world mesh's bounds)
  // for speed; points outside it fall back to the hash set.
  ExploredVolume(double voxel, const Eigen::AlignedBox3d& dense_box);
  void addScan(const Scan& scan);
  void addPoint(const Eigen::Vector3f& p);
  double volume() const;  // voxel^3 x occupied voxels
  std::size_t voxels() const { return keys_.size() + dense_count_; }

 private:
  double voxel_;
  std::unordered_set<std::uint64_t> keys_;
  // Dense part: voxel indices [lo, lo + n) per axis, one bit each.
  std::int64_t lo_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};
  std::vector<std::uint64_t> bits_;
  std::size_t dense_count_ = 0;
};

// 3D path length, accumulated in steps of at least `step` metres (CMU: 0.2 m).
class TravelDistance {
 public:
  explicit TravelDistance(double step = 0.2) : step_(step) {}
  void update(const Eigen::Vector3d& p);
  double distance() const { return distance_; }

 private:
  double step_;
  bool has_last_ = false;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  double distance_ = 0.0;
};

// CSV file written a whole row at a time, straight to the OS, so a killed run still
// leaves a valid file. Failed writes throw FileWriteError (file and OS reason), and
// leave the file valid up to the last whole row.
class CsvWriter {
 public:
  CsvWriter(const std::string& path, const std::string& header);
  void row(const std::string& line);
  void close() { file_->close(); }

 private:
  std::unique_ptr<AppendFile> file_;
};

}  // namespace explore
