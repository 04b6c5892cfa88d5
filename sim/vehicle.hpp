#pragma once
// Bullet ground vehicle with differential-drive behaviour on the world's triangle mesh.
#include "detector/types.hpp"
#include "sim/world.hpp"

#include <memory>

namespace explore {

// Defaults: CMU environment vehicle (HongbiaoZ/autonomous_exploration_development_environment).
struct VehicleParams {
  double length = 0.6;             // m, footprint
  double width = 0.6;              // m, footprint
  double body_height = 0.4;        // m, collision body height
  double sensor_height = 0.75;     // m, LiDAR above the ground contact
  double mass = 20.0;              // kg
  double max_speed = 2.0;          // m/s
  double max_accel = 2.5;          // m/s^2
  double max_yaw_rate_deg = 90.0;  // deg/s
  double physics_hz = 200.0;       // fixed physics step
  double max_slope_deg = 25.0;     // slopes the vehicle can hold on (steeper: no traction); our choice:
                                   // 20 deg ramps and hills plus the tilt of crests and voxel-read slopes
  // Collision counting (our choice, see Vehicle::collisions()).
  double obstacle_normal_z = 0.5;  // contact normals with |n.z| below this are obstacles (> 60 deg from vertical)
  double step_height = 0.10;       // m; CMU environment's ground threshold: a wheel touching a steep face
                                   // no higher than this (a curb, a step) is driving, not a collision
  double stall_time_s = 0.5;       // commanded > 0.5 m/s but < 10% of it for this long, touching: a hard stop
  double collision_gap_s = 0.25;   // s free of obstacle contact before a new collision counts

  template <class V>
  void visit(V& v) {
    v("length", length);
    v("width", width);
    v("body_height", body_height);
    v("sensor_height", sensor_height);
    v("mass", mass);
    v("max_speed", max_speed);
    v("max_accel", max_accel);
    v("max_yaw_rate_deg", max_yaw_rate_deg);
    v("physics_hz", physics_hz);
    v("max_slope_deg", max_slope_deg);
    v("obstacle_normal_z", obstacle_normal_z);
    v("step_height", step_height);
    v("stall_time_s", stall_time_s);
    v("collision_gap_s", collision_gap_s);
  }
};

// A Bullet rigid body (flat chassis box + four sphere "wheels" at the footprint's
// corners) on a static BVH of the world mesh. The drive is kinematic in the body's
// tangent plane (rate-limited forward speed, yaw rate about the body's up axis, no
// side slip); gravity and contacts set height, roll and pitch. Deterministic: a
// fixed step and single-threaded Bullet; two identical runs give identical poses.
class Vehicle {
 public:
  Vehicle(const TriangleMesh& mesh, const Pose& start, const VehicleParams& params);
  ~Vehicle();
  Vehicle(const Vehicle&) = delete;
  Vehicle& operator=(const Vehicle&) = delete;

  // Commanded forward speed (m/s) and yaw rate (rad/s); limited to the params.
  void setCommand(double forward, double yaw_rate);
  // One fixed physics step of 1/physics_hz seconds.
  void step();
  double dt() const;
  double time() const;

  Pose pose() const;        // ground contact point (body bottom centre) with the body's orientation
  Pose sensorPose() const;  // sensor_height above the ground contact along the body's up axis
  double forwardSpeed() const;  // m/s along the body's heading (negative when reversing)
  // Collision events (not steps in contact): an event starts when the body touches
  // an obstacle (contact normal more than ~60 deg from vertical: walls, trunks,
  // pillars) with its chassis, or with a wheel where the face rises higher than
  // step_height (a curb up to it is driven over), or stalls under command while
  // touching something, and ends after collision_gap_s without either.
  long collisions() const;
  const VehicleParams& params() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace explore
