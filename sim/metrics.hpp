#pragma once
// Ground-truth scoring of a run, exactly as the CMU environment computes it.
#include "detector/types.hpp"
#include "sim/checked_file.hpp"
#include "sim/world.hpp"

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
  // True when p's voxel was not explored before.
  bool addPoint(const Eigen::Vector3f& p);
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

// The level of a multi-level world (World::levels, floor heights rising) that a 0.5 m
// voxel belongs to: the highest level whose floor lies less than `below` above the
// voxel's centre (below the lowest floor: level 0). With below = one voxel, a deck's
// slab and the hits on its floor count to that deck, the underside to the one below.
class LevelBands {
 public:
  LevelBands() = default;
  LevelBands(const std::vector<double>& floors, double below);
  std::size_t size() const { return lower_.size(); }
  std::size_t of(double z) const;  // call only when size() > 0

 private:
  std::vector<double> lower_;  // floors - below
};

// Coverage of the ground truth: |ground-truth voxels observed| / |ground-truth voxels|,
// never above 1 by construction. A hit observes the voxel it lies in when that is
// ground truth, otherwise the ground-truth voxels within `tolerance` of it: a surface
// exactly on a voxel face, whose hits fall on either side of it by rounding and range
// noise, is observed although the ground truth counts it in one voxel only. Explored
// voxels off the ground truth (outside the bounds, or off the surfaces) never count.
class SurfaceCoverage {
 public:
  // `ground_truth`: groundTruthVoxels of the world at `voxel` (each once).
  // `levels`: the voxels are counted per level as well (groundTruthVoxels(level), ...).
  SurfaceCoverage(const std::vector<VoxelIndex>& ground_truth, double voxel, double tolerance,
                  const LevelBands& levels = LevelBands());
  void addPoint(const Eigen::Vector3f& p);
  std::size_t groundTruthVoxels() const { return ground_truth_; }
  std::size_t observedVoxels() const { return observed_; }
  std::size_t groundTruthVoxels(std::size_t level) const { return level_gt_.at(level); }
  std::size_t observedVoxels(std::size_t level) const { return level_observed_.at(level); }
  double coverage() const { return ground_truth_ > 0 ? double(observed_) / double(ground_truth_) : 0.0; }

 private:
  int state(long x, long y, long z) const;  // 0 not ground truth, 1 not yet observed, 3 observed
  void observe(long x, long y, long z);
  double voxel_, tolerance_;
  std::size_t ground_truth_ = 0, observed_ = 0;
  LevelBands levels_;
  std::vector<std::size_t> level_gt_, level_observed_;
  // One state per voxel of the ground truth's index box [lo, lo + n) (see state()).
  long lo_[3] = {0, 0, 0}, n_[3] = {0, 0, 0};
  std::vector<std::uint8_t> state_;
  // Beyond 256 M cells of that box: hash sets instead.
  std::unordered_set<std::uint64_t> gt_keys_, observed_keys_;
  bool dense_ = false;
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
