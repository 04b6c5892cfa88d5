#pragma once
// Plain value types shared by every module. The detector module is the lowest
// layer (sim and planner depend on it), so these live here.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace explore {

// A rigid pose in the world (map) frame: z up, yaw about z, then pitch about y,
// then roll about x (ZYX, as ROS/the CMU environment report it).
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;

  Eigen::Matrix3d rotation() const {
    return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
        .toRotationMatrix();
  }
  Eigen::Vector3d transform(const Eigen::Vector3d& p_local) const {
    return position + rotation() * p_local;
  }
};

// One LiDAR return. Misses are reported too (hit = false) with the point at
// the sensor's max range along the ray, so that the map can clear free space.
struct ScanRay {
  Eigen::Vector3f p_sensor = Eigen::Vector3f::Zero();  // sensor frame
  Eigen::Vector3f p_world = Eigen::Vector3f::Zero();   // world frame
  float range = 0.0f;                                  // m (max range on a miss)
  bool hit = false;
};

// One full revolution of the LiDAR.
struct Scan {
  double time_s = 0.0;
  Pose sensor_pose;  // the sensor's pose in the world at the time of the scan
  std::vector<ScanRay> rays;

  Eigen::Vector3d origin() const { return sensor_pose.position; }
};

// Axis-aligned rectangle in the map's x,y plane (sliding windows).
struct Rect {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();

  double width() const { return max.x() - min.x(); }
  double height() const { return max.y() - min.y(); }
  double area() const { return width() > 0 && height() > 0 ? width() * height() : 0.0; }
  bool empty() const { return !(max.x() > min.x() && max.y() > min.y()); }
  bool contains(const Eigen::Vector2d& p) const {
    return p.x() >= min.x() && p.x() <= max.x() && p.y() >= min.y() && p.y() <= max.y();
  }
  Rect intersect(const Rect& o) const {
    Rect r;
    r.min = min.cwiseMax(o.min);
    r.max = max.cwiseMin(o.max);
    if (r.empty()) r.max = r.min;
    return r;
  }
};

// floor(v) as a long without the libm call (the same value for |v| < 2^62): cell
// indices in the detectors' hot loops.
inline long floorToLong(double v) {
  const long i = static_cast<long>(v);
  return i - static_cast<long>(v < static_cast<double>(i));
}

}  // namespace explore
