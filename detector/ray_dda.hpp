#pragma once
// The start of octomap's ray walk (OcTreeBaseImpl::computeRayKeys, octomap 1.9.7)
// with the same float / double arithmetic, shared by the map's fast insertion and
// the gain's line-of-sight walk: both then step exactly the keys computeRayKeys lists.
#include <octomap/OcTree.h>

#include <cmath>
#include <limits>

namespace explore {

struct RayDda {
  float length = 0.0f;  // |end - origin| as computeRayKeys computes it
  int step[3] = {0, 0, 0};
  double tMax[3] = {0, 0, 0};
  double tDelta[3] = {0, 0, 0};
};

inline RayDda startRayDda(const octomap::OcTree& t, double resolution, const octomap::point3d& origin,
                          const octomap::point3d& end, const octomap::OcTreeKey& key_origin) {
  RayDda r;
  octomap::point3d direction = (end - origin);
  r.length = (float)direction.norm();
  direction /= r.length;
  for (unsigned int i = 0; i < 3; ++i) {
    if (direction(i) > 0.0)
      r.step[i] = 1;
    else if (direction(i) < 0.0)
      r.step[i] = -1;
    else
      r.step[i] = 0;
    if (r.step[i] != 0) {
      double voxelBorder = t.keyToCoord(key_origin[i]);
      voxelBorder += (float)(r.step[i] * resolution * 0.5);
      r.tMax[i] = (voxelBorder - origin(i)) / direction(i);
      r.tDelta[i] = resolution / std::fabs(direction(i));
    } else {
      r.tMax[i] = std::numeric_limits<double>::max();
      r.tDelta[i] = std::numeric_limits<double>::max();
    }
  }
  return r;
}

}  // namespace explore
