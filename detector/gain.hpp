#pragma once
// Exploration gain of a node, as DSVP computes it (shared by both detectors).
//
// Definition (both implementations): let c be the centre of the map voxel that
// contains the node. Count the voxels v with
//   |centre(v) - c| <= radius (3D distance, as DSVP's `dir.dot(dir) > rangeSq` test),
//   |centre(v).z - c.z| <= z_band (DSVP's kRangeZMinus/kRangeZPlus band),
//   v unknown (no octree node),
//   v visible from c: no occupied voxel on the segment c -> centre(v), the
//   voxel of c included and v itself excluded. The segment's voxels are its
//   "supercover" (every voxel whose closed cube the segment touches; at exact
//   edge/corner crossings all touching voxels count, so diagonal gaps in walls
//   do not leak).
// Below min_effective_gain voxels the gain is 0, else count x resolution^3.
// Differences to DSVP, on purpose: measured from the voxel centre (DSVP steps
// from the raw node position); no VLP-16 vertical field-of-view cut (it only
// drops |dz| = 1 voxel within ~1.1 m of the node).
#include "detector/map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace explore {

// Defaults: DSVP (reference-setup.md).
struct GainParams {
  double radius = 5.0;            // m; unknown voxels within 5 m of the node
  double z_band = 0.4;            // m; and within +-0.4 m of the node's height
  double min_effective_gain = 10; // voxels; DSVP indoor 10, forest 5, garage 10 (config/worlds)

  template <class V>
  void visit(V& v) {
    v("radius", radius);
    v("z_band", z_band);
    v("min_effective_gain", min_effective_gain);
  }
};

// Plain reference implementation: loops over every voxel in the cylinder, checks
// visibility with a ray through the map. Returns count x resolution^3, or 0 below min.
double referenceGain(const OccupancyMap& map, const Eigen::Vector3d& node, const GainParams& params);
// The unthresholded count of the reference implementation.
long referenceCount(const OccupancyMap& map, const Eigen::Vector3d& node, const GainParams& params);

// Voxels (integer offsets from the start voxel) on the supercover of the
// segment from voxel centre 0 to voxel centre d, in order, start and end excluded.
std::vector<Eigen::Vector3i> supercoverRay(const Eigen::Vector3i& d);

// Fast implementation used by the detectors; must equal referenceGain.
// Speed-up: the target set and every target's ray are precomputed once as
// voxel offsets; per window, prepare() sets up a dense byte grid over a box
// that is filled lazily from the octree (leaf_bbx_iterator, chunk by chunk) the
// first time a node needs it, so counting is array lookups with early exit.
// Nodes whose neighbourhood leaves the prepared box are counted directly on the
// octree (same result, slower). Not thread safe (the cache is mutable state).
class GainEvaluator {
 public:
  GainEvaluator(const GainParams& params = {});
  ~GainEvaluator();
  GainEvaluator(const GainEvaluator& o);
  GainEvaluator& operator=(const GainEvaluator& o);

  const GainParams& params() const { return params_; }
  // Number of unknown, visible voxels (not thresholded).
  long countVisibleUnknown(const OccupancyMap& map, const Eigen::Vector3d& node) const;
  // Gain in m^3 (0 below the minimum effective gain).
  double gain(const OccupancyMap& map, const Eigen::Vector3d& node) const;

  // OccupancyMap::state and ::lineOfSight, with the same result, read from the
  // prepared cache where it covers the voxels (the map must not have changed
  // since prepare()), else from the octree.
  CellState state(const OccupancyMap& map, const Eigen::Vector3d& p) const;
  bool lineOfSight(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  // Per-window preparation: cache the map inside [box_min, box_max] (grown by the
  // gain's reach). Call again whenever the map changed; until then results for
  // that map come from the cache.
  void prepare(const OccupancyMap& map, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max);
  // Drop the cache (later calls go to the octree directly).
  void release();

  // Diagnostics: chunks copied from the octree since prepare(); targets per node.
  long chunksFilled() const;
  std::size_t targetCount(double resolution) const;

 private:
  struct Cache;
  GainParams params_;
  std::unique_ptr<Cache> cache_;  // lazily built; mutable state behind const methods
};

}  // namespace explore
