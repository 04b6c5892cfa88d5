#pragma once
// Ray casting against many upright prisms (tree trunks), exactly and fast.
//
// Why: in the forest, Embree's BVH over the trunks' tall thin triangles was the largest cost
// of a LiDAR scan (rays near the horizon pass the boxes of many trunks). Prisms with a
// vertical axis have a cheap exact test, and for a fan of rays from one origin the trunks
// can be binned by the azimuth they cover, nearest first: a ray then tests only the few
// trunks in its azimuth bin, and stops at the first one beyond its current hit.
#include "sim/world.hpp"

#include <Eigen/Core>

#include <vector>

namespace explore {

class PrismField {
 public:
  PrismField() = default;
  explicit PrismField(const std::vector<UprightPrism>& prisms);

  bool empty() const { return prisms_.empty(); }
  std::size_t size() const { return prisms_.size(); }

  // Distance along unit `dir` to the first prism surface within [tnear, tfar], or +inf.
  // Tests every prism (a few ns each): for single queries, not for scans.
  float cast(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear, float tfar) const;

  // A fan of n rays from one origin: lowers dist[i] to the first prism hit along dirs[i] in
  // [tnear, min(dist[i], tfar)] (dist[i] = +inf: nothing hit yet). Same answers as cast().
  // Not thread-safe: keeps its scratch in the object.
  void castFan(const Eigen::Vector3f& origin, const Eigen::Vector3f* dirs, int n, float tnear, float tfar,
               float* dist);

  // The exact test, exposed for tests: first crossing of the surface of prism i.
  float hit(std::size_t i, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tnear,
            float tfar) const;

 private:
  struct Prism {
    float cx, cy, z0, z1;  // axis position, bottom and top
    float radius;          // circumradius
    float apothem;         // distance of the faces from the axis
    int faces;             // number of side faces
    int normals;           // offset of its face normals in nx_/ny_
  };
  // A prism as seen from the fan's origin, in one azimuth bin.
  struct Candidate {
    float near, far;  // horizontal distance band of its footprint from the origin
    float z0, z1;     // bottom and top relative to the origin
    int id;
  };

  float hitPrism(const Prism& p, float ox, float oy, float oz, float dx, float dy, float dz, float tnear,
                 float tfar) const;
  void bin(const Eigen::Vector3f& origin, float tfar);

  std::vector<Prism> prisms_;
  std::vector<float> nx_, ny_;  // outward face normals (x, y), per distinct polygon

  // castFan scratch, rebuilt per fan.
  std::vector<float> key_;
  std::vector<int> first_bin_, last_bin_;  // per prism; first_bin_ -1: not binned
  std::vector<int> order_;                 // all prisms, nearest first (kept between fans)
  std::vector<int> always_;                // prisms tested by every ray
  std::vector<int> bin_start_, bin_fill_;
  std::vector<Candidate> candidates_;
  std::vector<float> ray_dx_, ray_dy_, ray_dz_, ray_h_, ray_slope_;  // per ray of the fan
  std::vector<int> ray_bin_;
};

}  // namespace explore
