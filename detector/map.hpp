#pragma once
// The robot's map: an OctoMap occupancy tree fed by every scan.
#include "detector/types.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace octomap {
class OcTree;
}

namespace explore {

class TaskPool;

// Defaults: DSVP / CMU environment (HongbiaoZ/dsv_planner dsvp_launch/config/octomap_*.yaml;
// HongbiaoZ/autonomous_exploration_development_environment).
struct MapParams {
  double resolution = 0.3;      // m; DSVP indoor 0.30, forest/garage 0.35 (config/worlds)
  double prob_hit = 0.65;       // DSVP octomap config
  double prob_miss = 0.4;       // DSVP octomap config
  double occ_threshold = 0.7;   // DSVP octomap config
  double clamp_min = 0.12;      // OctoMap default clamping, as DSVP
  double clamp_max = 0.97;      // OctoMap default clamping, as DSVP
  double max_range = 15.0;      // m; CMU/DSVP mapping range: farther rays only clear
  bool fast_insert = true;      // flat key-set insertion (same tree as insertPointCloud)
  // The fast insertion drops the updates of voxels it knows to sit at a clamping bound
  // (a miss on a voxel at clamp_min, a hit on one at clamp_max: octomap's early abort
  // leaves them as they are), before it sorts and applies the rest. Same tree either way.
  bool skip_clamped = true;
  // Keep the voxels that ever held a LiDAR hit within max_range (OccupancyMap::hits),
  // for GainParams::hits_occlude (a run sets it from there; not a config key).
  bool record_hits = false;

  template <class V>
  void visit(V& v) {
    v("resolution", resolution);
    v("prob_hit", prob_hit);
    v("prob_miss", prob_miss);
    v("occ_threshold", occ_threshold);
    v("clamp_min", clamp_min);
    v("clamp_max", clamp_max);
    v("max_range", max_range);
    v("fast_insert", fast_insert);
    v("skip_clamped", skip_clamped);
  }
};

enum class CellState : std::uint8_t { Unknown, Free, Occupied };

class OccupancyMap {
 public:
  explicit OccupancyMap(const MapParams& params);
  ~OccupancyMap();
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;

  // Integrate one scan (fast path when params.fast_insert, else the reference path).
  void insertScan(const Scan& scan);
  // Reference path: octomap::OcTree::insertPointCloud with maxrange = params.max_range.
  void insertScanReference(const Scan& scan);
  // Fast path: must give the same tree as insertScanReference.
  void insertScanFast(const Scan& scan);
  // Threads the fast path may use for its ray traversal (1: none besides the caller's).
  // The tree is the same for any count.
  void setThreads(int threads);

  CellState state(const Eigen::Vector3d& p) const;
  // True when no occupied voxel lies on the segment a-b (unknown does not block).
  bool lineOfSight(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // Volume of known space (free + occupied), summing leaf sizes (pruned leaves are larger).
  // Kept up to date by the fast insertion (new finest leaves); recomputed over all leaves
  // whenever the tree's node count changed in another way (reference insertion, pruning,
  // direct edits through tree()).
  double knownVolume() const;
  double resolution() const;
  const MapParams& params() const { return params_; }

  const octomap::OcTree& tree() const;
  // Direct edits: taking this reference tells every consumer of changedColumnsSince that
  // anything may have changed (edit before the next consumer reads the map).
  octomap::OcTree& tree();

  // The columns (x, y keys packed as x << 16 | y) in which a voxel changed state
  // (unknown, free, occupied), for consumers that keep what they derived from the map
  // (the local view reuses the columns of its last build). revision() counts changes;
  // changedColumnsSince(r, out) appends the columns changed since revision r and returns
  // true, or returns false when that is not known (reference insertion, direct edits, a
  // long log dropped): then anything may have changed. Each scan's columns are listed once.
  std::uint64_t revision() const { return log_start_ + log_.size(); }
  // Unique per map object in the process (a consumer's revision is of one map).
  std::uint64_t instance() const { return instance_; }
  bool changedColumnsSince(std::uint64_t since, std::vector<std::uint32_t>& out) const;
  // Writes a binary OctoMap file (.bt), readable by octovis and octomap-tools.
  void writeBinary(const std::string& path) const;
  // The voxels that ever held a hit (MapParams::record_hits): a node of this tree marks
  // its extent. Null while none is recorded. A wall voxel that is more air than wall is
  // voted free by the rays passing beside the wall, but it held the wall's hits.
  const octomap::OcTree* hits() const { return hits_.get(); }

 private:
  struct Scratch;  // fast-insertion buffers, reused across scans
  MapParams params_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<Scratch> scratch_;
  std::unique_ptr<TaskPool> pool_;  // null: one thread
  std::unique_ptr<octomap::OcTree> hits_;  // see hits()
  void recordHits(const Scan& scan);
  std::uint64_t instance_;
  std::vector<std::uint32_t> log_;  // changed columns, in order; log_[0] is revision log_start_
  std::uint64_t log_start_ = 0;
  std::uint64_t log_valid_from_ = 0;  // revisions before it: not known what changed
  void invalidateLog();
  void forgetClamped();  // the fast insertion's record of clamped voxels (map.cpp)
  mutable double known_volume_ = 0.0;                 // cache of knownVolume()
  mutable std::size_t known_volume_size_ = SIZE_MAX;  // tree size it is valid for
};

}  // namespace explore
