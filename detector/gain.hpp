#pragma once
// Exploration gain of a node, as DSVP computes it (shared by both detectors).
//
// Definition (both implementations): let c be the centre of the map voxel that
// contains the node. Count the voxels v with
//   |centre(v) - c| <= radius (3D distance, as DSVP's `dir.dot(dir) > rangeSq` test),
//   -z_minus <= centre(v).z - c.z <= z_plus (DSVP's kRangeZMinus/kRangeZPlus band),
//   v unknown (no octree node),
//   v visible from c: no occupied voxel (with hits_occlude: nor one that held a hit)
//   on the segment c -> centre(v), the
//   voxel of c included and v itself excluded. The segment's voxels are its
//   "supercover" (every voxel whose closed cube the segment touches; at exact
//   edge/corner crossings all touching voxels count, so diagonal gaps in walls
//   do not leak).
//   v inside the sensor's vertical field of view (fov_rule, below),
//   v inside the detector's window when one is set (setWindow; DSVP drrt.cpp gain()
//   loops over [max(node - range, minX_), min(node + range, maxX_)), its local box).
// Below min_effective_gain voxels the gain is 0, else count x resolution^3.
// Difference to DSVP, on purpose: offsets are measured from the voxel centre (DSVP
// steps from the raw node position), so that the target table is fixed per resolution.
#include "detector/map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace explore {

// Defaults: DSVP (HongbiaoZ/dsv_planner dsvp_launch/config/exploration_*.yaml, drrt/gain/*).
struct GainParams {
  double radius = 5.0;            // m; unknown voxels within 5 m of the node
  double z_minus = 0.4;           // m; and at most 0.4 m below the node's height (kRangeZMinus)
  double z_plus = 0.4;            // m; and at most 0.4 m above it (kRangeZPlus; 0.4 both in every
                                  // DSVP config). The multi-level option file sets z_minus to the
                                  // sensor's height, down to the ground: beyond a ramp's crest the
                                  // air at the sensor's height is seen from the ramp below, the
                                  // deck's floor is not, and the crest had no gain (README)
  double min_effective_gain = 10; // voxels; DSVP indoor 10, forest 5, garage 10 (config/worlds)
  // Vertical field of view (DSVP rm/kSensorVertical = 30 deg, the VLP-16's). DSVP's
  // test reads `fabs(dir[2] < horizontal * tan(fov / 2))`: the fabs is applied to the
  // comparison, so what it computes is dz < horizontal * tan(fov / 2) (voxels below
  // the node always pass). "code": that (default, as DSVP runs); "symmetric": the
  // evident intent |dz| < horizontal * tan(fov / 2); "off": no test.
  std::string fov_rule = "code";
  double vertical_fov_deg = 30.0;
  // Clip the counted voxels to the detector's window (DSVP's gain loop bounds).
  bool clip_to_window = true;
  // Our option, both detectors alike: a voxel that ever held a LiDAR hit blocks the
  // line of sight too, even when the map voted it free since (OccupancyMap::hits; the
  // run records them when this is on). At 0.3-0.35 m a wall voxel that is more air
  // than wall is voted free by the rays passing beside the wall, and through it the
  // gain counts voxels no viewpoint observes (inside parked cars, beyond the garage's
  // parapets, inside its ramps). false: only occupied voxels block, as DSVP.
  bool hits_occlude = false;

  template <class V>
  void visit(V& v) {
    v("radius", radius);
    v("z_minus", z_minus);
    v("z_plus", z_plus);
    v("min_effective_gain", min_effective_gain);
    v("fov_rule", fov_rule);
    v("vertical_fov_deg", vertical_fov_deg);
    v("clip_to_window", clip_to_window);
    v("hits_occlude", hits_occlude);
  }
};

// The field-of-view rule for a target at offset (dx, dy, dz) metres from the node.
bool gainFovAccepts(const GainParams& params, double dx, double dy, double dz);

// A detector's window for the gain (x, y and z bounds; a voxel counts when its
// centre c satisfies lo <= c < hi on every axis).
struct GainWindow {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d hi = Eigen::Vector3d::Constant(1e300);
  bool contains(const Eigen::Vector3d& c) const {
    return (c.array() >= lo.array()).all() && (c.array() < hi.array()).all();
  }
};

// Plain reference implementation: loops over every voxel in the cylinder, checks
// visibility with a ray through the map. Returns count x resolution^3, or 0 below min.
// `window` clips the counted voxels when params.clip_to_window (null: no window).
double referenceGain(const OccupancyMap& map, const Eigen::Vector3d& node, const GainParams& params,
                     const GainWindow* window = nullptr);
// The unthresholded count of the reference implementation.
long referenceCount(const OccupancyMap& map, const Eigen::Vector3d& node, const GainParams& params,
                    const GainWindow* window = nullptr);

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
  // Every voxel of octomap's computeRayKeys(a, b) (start included, end excluded) is
  // known free: volumetric_mapping's getLineStatus == kFree, as DSVP calls it.
  bool lineFree(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  // getLineStatusBoundingBox == kFree: the lines between the same offsets of a and b,
  // offsets over a box of size `box` (centred on the line), all free.
  bool boxSweepFree(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& box) const;

  // Per-window preparation: cache the map inside [box_min, box_max] (grown by the
  // gain's reach). Call again whenever the map changed; until then results for
  // that map come from the cache.
  void prepare(const OccupancyMap& map, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max);
  // Drop the cache (later calls go to the octree directly).
  void release();
  // The detector's window, which clips the counted voxels when params.clip_to_window.
  void setWindow(const GainWindow& window);
  void clearWindow();

  // Diagnostics: chunks copied from the octree since prepare(); targets per node.
  long chunksFilled() const;
  std::size_t targetCount(double resolution) const;

 private:
  struct Cache;
  GainParams params_;
  std::optional<GainWindow> window_;
  std::unique_ptr<Cache> cache_;  // lazily built; mutable state behind const methods
};

}  // namespace explore
