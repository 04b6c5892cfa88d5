#pragma once
// DSVP's local frontier voxels and its choice of three bias targets, following
// HongbiaoZ/dsv_planner src/dsvplanner/dsvplanner/src/dual_state_frontier.cpp
// (getUnknowPointcloudInBoundingBox, frontierDetect, localFrontierUpdate) and
// drrt.cpp (getThreeLocalFrontierPoint). DSVP's biased samples aim at these voxels,
// not at tree nodes.
#include "detector/gain.hpp"
#include "detector/local_view.hpp"
#include "detector/map.hpp"

#include <Eigen/Core>

#include <vector>

namespace explore {

// Defaults: DSVP indoor (exploration_indoor.yaml frontier/*); per scene in config/worlds.
struct DsvpFrontierParams {
  double resolution = 0.5;   // m; frontier/kFrontierResolution (indoor 0.5, forest 0.8, garage 0.6)
  double filter_size = 1.0;  // m; frontier/kFrontierFilterSize, voxel-grid filter (indoor 1.0, forest 2.5, garage 1.3)
  double search_box = 42.0;  // m; frontier/kSearchBoundingX/Y (indoor 42, forest and garage 40)
  int effective_unknown = 1; // frontier/kEffectiveUnknownNumAroundFrontier
};

// The local frontiers around `robot` (sensor position): on a grid of `resolution`
// over the search box (cell centres aligned as DSVP's), at the view's surface +
// sensor height, every unknown voxel whose four horizontal neighbours (one map
// voxel away) include no occupied one, at least one free one and at least
// `effective_unknown` unknown ones; voxel-grid filtered (centroid per filter cell),
// kept when visible from the robot (no occupied voxel on the line), filtered again.
// Not modelled: DSVP also keeps a frontier seen from a vertex of its local graph,
// and cuts by a terrain grid; we use the 2.5D view's surface only.
// `map_state` answers voxel states (the window's cached GainEvaluator).
std::vector<Eigen::Vector3d> dsvpLocalFrontiers(const OccupancyMap& map, const GainEvaluator& map_state,
                                                const LocalView& view, const Eigen::Vector3d& robot,
                                                const DsvpFrontierParams& params);

// The PCL VoxelGrid filter DSVP applies: the centroid of the points in each cube of
// side `leaf` (cube index floor(p / leaf)), in the order of the cubes' first points.
std::vector<Eigen::Vector3d> voxelGridFilter(const std::vector<Eigen::Vector3d>& points, double leaf);

// getThreeLocalFrontierPoint: the (at most) n frontiers whose x,y direction from the
// robot is closest in angle to `direction` (x,y), closest first. DSVP fills missing
// places with (0,0,0) and, before its first goal (zero direction), gets NaN angles and
// only those; here missing places stay empty and a zero direction is the caller's to avoid.
std::vector<Eigen::Vector3d> closestInAngle(const std::vector<Eigen::Vector3d>& frontiers,
                                            const Eigen::Vector3d& robot, const Eigen::Vector2d& direction,
                                            std::size_t n = 3);

}  // namespace explore
