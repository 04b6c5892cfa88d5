// Vehicle tests: analytic motion on tiny meshes (flat floor, ramp + slab, wall, side slope).
#include "sim/vehicle.hpp"

#include "sensing_meshes.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace explore {
namespace {

using test::addBox;
using test::addFloor;
using test::addQuad;

constexpr double kDeg = M_PI / 180.0;

// Flat floor of 1 m tiles: the wheels cross internal triangle edges all the time.
TriangleMesh flatFloor() {
  TriangleMesh m;
  addFloor(m, -30, 30, -30, 30, 0.0f, 1.0f);
  return m;
}

void run(Vehicle& v, double forward, double yaw_rate, double seconds) {
  v.setCommand(forward, yaw_rate);
  const int n = static_cast<int>(std::lround(seconds / v.dt()));
  for (int i = 0; i < n; ++i) v.step();
}

// Lets the body settle onto the ground after being placed.
void settle(Vehicle& v) { run(v, 0, 0, 0.5); }

// Drives straight at `forward` for `steps` physics steps; the largest |roll| or |pitch| on the way.
double maxTiltDriving(Vehicle& v, double forward, int steps) {
  v.setCommand(forward, 0.0);
  double tilt = 0;
  for (int i = 0; i < steps; ++i) {
    v.step();
    const Pose p = v.pose();
    tilt = std::max({tilt, std::abs(p.roll), std::abs(p.pitch)});
  }
  return tilt;
}

TEST(Vehicle, RestsOnFlatGround) {
  Vehicle v(flatFloor(), Pose{}, VehicleParams{});
  EXPECT_DOUBLE_EQ(v.dt(), 1.0 / 200.0);
  settle(v);
  const Pose p = v.pose();
  EXPECT_NEAR(p.position.z(), 0.0, 0.01);
  EXPECT_NEAR(p.position.head<2>().norm(), 0.0, 1e-3);
  EXPECT_NEAR(v.sensorPose().position.z(), 0.75, 0.01);
  EXPECT_NEAR(v.time(), 0.5, 1e-9);
  EXPECT_EQ(v.collisions(), 0);
}

TEST(Vehicle, StraightTenSecondsAtTwoMetresPerSecond) {
  Pose start;
  start.position = {-20, 0, 0};
  Vehicle v(flatFloor(), start, VehicleParams{});
  settle(v);
  const Eigen::Vector3d p0 = v.pose().position;
  const double max_tilt = maxTiltDriving(v, 2.0, 2000);
  const Pose p = v.pose();
  // 0.8 s of acceleration at 2.5 m/s^2 (0.8 m) then 9.2 s at 2 m/s: 19.2 m.
  EXPECT_NEAR(p.position.x() - p0.x(), 19.2, 0.1);
  EXPECT_NEAR(p.position.y(), 0.0, 0.02);
  EXPECT_NEAR(p.position.z(), 0.0, 0.01);
  EXPECT_NEAR(v.forwardSpeed(), 2.0, 0.02);
  EXPECT_LT(max_tilt, 1.0 * kDeg);
  EXPECT_EQ(v.collisions(), 0);
}

TEST(Vehicle, CommandsAreLimited) {
  Vehicle v(flatFloor(), Pose{}, VehicleParams{});
  settle(v);
  run(v, 10.0, 0.0, 3.0);
  EXPECT_NEAR(v.forwardSpeed(), 2.0, 0.02);
  // After 0.2 s of a 10 m/s command from rest the speed is at most 0.2 * 2.5 m/s.
  Vehicle w(flatFloor(), Pose{}, VehicleParams{});
  settle(w);
  run(w, 10.0, 0.0, 0.2);
  EXPECT_NEAR(w.forwardSpeed(), 0.5, 0.03);
}

TEST(Vehicle, TurnsInPlaceNinetyDegreesInOneSecond) {
  Pose start;
  start.yaw = 0.3;
  Vehicle v(flatFloor(), start, VehicleParams{});
  settle(v);
  const Pose p0 = v.pose();
  run(v, 0.0, 90.0 * kDeg, 1.0);
  const Pose p = v.pose();
  EXPECT_NEAR(std::remainder(p.yaw - p0.yaw, 2 * M_PI), 90.0 * kDeg, 2.0 * kDeg);
  EXPECT_LT((p.position - p0.position).norm(), 0.02);
  // Yaw rate is clamped to 90 deg/s.
  run(v, 0.0, -10.0, 1.0);
  EXPECT_NEAR(std::remainder(v.pose().yaw - p.yaw, 2 * M_PI), -90.0 * kDeg, 2.0 * kDeg);
}

// Floor z = 0 up to x = 2, a 15 deg ramp up to z = h, then an upper slab.
TriangleMesh rampWorld(double h, double deg = 15.0) {
  TriangleMesh m;
  const float x1 = 2.0f, x2 = static_cast<float>(x1 + h / std::tan(deg * kDeg));
  const float z = static_cast<float>(h);
  addFloor(m, -10, x1, -3, 3, 0.0f, 1.0f);
  addQuad(m, {x1, -3, 0}, {x2, -3, z}, {x2, 3, z}, {x1, 3, 0});
  addQuad(m, {x1, -3, 0}, {x1, 3, 0}, {x2, 3, z}, {x2, -3, z});  // both faces: Bullet meshes are two-sided anyway
  m.triangles.resize(m.triangles.size() - 2);                     // keep only the up-facing ramp
  m.vertices.resize(m.vertices.size() - 4);
  addFloor(m, x2, x2 + 15, -3, 3, z, 1.0f);
  return m;
}

TEST(Vehicle, ClimbsFifteenDegreeRampOntoSlab) {
  const double h = 1.5;
  Pose start;
  start.position = {-2, 0, 0};
  Vehicle v(rampWorld(h), start, VehicleParams{});
  settle(v);
  double min_pitch = 0, max_roll = 0;
  bool on_ramp_seen = false;
  v.setCommand(1.5, 0.0);
  for (int i = 0; i < 200 * 10; ++i) {
    v.step();
    const Pose p = v.pose();
    min_pitch = std::min(min_pitch, p.pitch);
    max_roll = std::max(max_roll, std::abs(p.roll));
    // Mid-ramp: pitched nose-up by the ramp's angle.
    if (p.position.z() > 0.5 && p.position.z() < 1.0) {
      on_ramp_seen = true;
      EXPECT_NEAR(p.pitch, -15.0 * kDeg, 1.5 * kDeg);
    }
  }
  const Pose p = v.pose();
  EXPECT_TRUE(on_ramp_seen);
  const double x2 = 2.0 + h / std::tan(15.0 * kDeg);
  EXPECT_GT(p.position.x(), x2 + 1.0);
  EXPECT_NEAR(p.position.z(), h, 0.02);
  EXPECT_NEAR(p.pitch, 0.0, 1.0 * kDeg);
  EXPECT_GT(min_pitch, -17.0 * kDeg);
  EXPECT_LT(max_roll, 1.0 * kDeg);
  EXPECT_EQ(v.collisions(), 0);
}

TEST(Vehicle, ClimbsTwentyDegreeRampOntoSlab) {
  // The steepest ramps and hills of the worlds (decks: 19 deg, hillside: 20 deg).
  const double h = 3.0;
  Pose start;
  start.position = {-2, 0, 0};
  Vehicle v(rampWorld(h, 20.0), start, VehicleParams{});
  settle(v);
  run(v, 1.5, 0.0, 14.0);
  const Pose p = v.pose();
  EXPECT_GT(p.position.x(), 2.0 + h / std::tan(20.0 * kDeg) + 1.0);
  EXPECT_NEAR(p.position.z(), h, 0.02);
  EXPECT_EQ(v.collisions(), 0);
}

TEST(Vehicle, HoldsStillOnRamp) {
  // Parked mid-ramp with no command it neither slides nor tips.
  Pose start;
  start.position = {3.0, 0, std::tan(15.0 * kDeg) * 1.0};
  start.pitch = -15.0 * kDeg;
  Vehicle v(rampWorld(1.5), start, VehicleParams{});
  settle(v);
  const Pose p0 = v.pose();
  run(v, 0, 0, 5.0);
  const Pose p = v.pose();
  EXPECT_LT((p.position - p0.position).norm(), 0.02);
  EXPECT_NEAR(p.pitch, -15.0 * kDeg, 1.0 * kDeg);
}

TEST(Vehicle, DrivesAcrossSideSlopeUpright) {
  // A 15 deg slope rising towards +y, driven along x: rolled by 15 deg, no sliding off.
  TriangleMesh m;
  const float t = static_cast<float>(std::tan(15.0 * kDeg));
  addQuad(m, {-10, -5, -5 * t}, {20, -5, -5 * t}, {20, 5, 5 * t}, {-10, 5, 5 * t});
  Pose start;
  start.position = {-5, 0, 0};
  start.roll = 15.0 * kDeg;
  Vehicle v(m, start, VehicleParams{});
  settle(v);
  run(v, 2.0, 0.0, 6.0);
  const Pose p = v.pose();
  EXPECT_GT(p.position.x(), 5.0);
  EXPECT_NEAR(p.position.y(), 0.0, 0.05);
  EXPECT_NEAR(p.roll, 15.0 * kDeg, 1.0 * kDeg);
  EXPECT_NEAR(p.pitch, 0.0, 1.0 * kDeg);
  EXPECT_NEAR(p.position.z(), p.position.y() * t, 0.02);
}

TEST(Vehicle, StoppedByWallWithoutPenetration) {
  TriangleMesh m = flatFloor();
  addBox(m, {5.0f, -5, 0}, {5.2f, 5, 2});  // wall face at x = 5
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  run(v, 2.0, 0.0, 6.0);
  const Pose p = v.pose();
  const double front = p.position.x() + 0.3;
  EXPECT_GT(front, 4.9);   // it got there
  EXPECT_LE(front, 5.01);  // and stayed outside
  EXPECT_NEAR(v.forwardSpeed(), 0.0, 0.05);
  EXPECT_NEAR(p.pitch, 0.0, 2.0 * kDeg);
  EXPECT_NEAR(p.roll, 0.0, 2.0 * kDeg);
  // One event, not one per step in contact.
  EXPECT_EQ(v.collisions(), 1);
  // Backing off and driving in again: a second event.
  run(v, -1.0, 0.0, 1.5);
  EXPECT_EQ(v.collisions(), 1);
  run(v, 2.0, 0.0, 3.0);
  EXPECT_EQ(v.collisions(), 2);
}

TEST(Vehicle, ThinWallIsNotTunnelled) {
  // A zero-thickness wall (one quad) hit at full speed.
  TriangleMesh m = flatFloor();
  addQuad(m, {5, -5, 0}, {5, 5, 0}, {5, 5, 2}, {5, -5, 2});
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  run(v, 2.0, 0.0, 6.0);
  EXPECT_LE(v.pose().position.x() + 0.3, 5.01);
  EXPECT_GE(v.collisions(), 1);
}

TEST(Vehicle, HardStopAgainstLowObstacleCounts) {
  // A kerb too high to climb (0.25 m) but below the chassis' edge cannot hide a collision.
  TriangleMesh m = flatFloor();
  addBox(m, {4.0f, -5, 0}, {6.0f, 5, 0.25f});
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  run(v, 2.0, 0.0, 5.0);
  EXPECT_LT(v.pose().position.x() + 0.3, 4.02);
  EXPECT_GE(v.collisions(), 1);
}

TEST(Vehicle, DrivesOverAFiveCentimetreCurbWithoutACollision) {
  // A 5 cm curb (below step_height 0.10 m), 2 m deep: up, across and down again.
  TriangleMesh m = flatFloor();
  addBox(m, {4.0f, -5, 0}, {6.0f, 5, 0.05f});
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  double top = -1;
  v.setCommand(1.0, 0.0);
  for (int i = 0; i < 2000 && v.pose().position.x() < 9.0; ++i) {
    v.step();
    if (std::abs(v.pose().position.x() - 5.0) < 0.5) top = std::max(top, v.pose().position.z());
  }
  EXPECT_GT(v.pose().position.x(), 9.0);  // it got across in 10 s at 1 m/s
  EXPECT_NEAR(top, 0.05, 0.01);            // on the curb in between
  EXPECT_NEAR(v.pose().position.z(), 0.0, 0.01);
  EXPECT_EQ(v.collisions(), 0);
}

TEST(Vehicle, DrivesOverAFiveCentimetreCurbSlowlyAndAtAnAngle) {
  TriangleMesh m = flatFloor();
  addBox(m, {4.0f, -10, 0}, {12.0f, 10, 0.05f});
  for (const double yaw_deg : {0.0, 45.0}) {
    for (const double speed : {0.3, 2.0}) {
      Pose start;
      start.yaw = yaw_deg * kDeg;
      Vehicle v(m, start, VehicleParams{});
      settle(v);
      run(v, speed, 0.0, 6.0 / speed + 2.0);
      EXPECT_NEAR(v.pose().position.z(), 0.05, 0.01) << yaw_deg << " " << speed;  // up on the curb
      EXPECT_EQ(v.collisions(), 0) << yaw_deg << " " << speed;
    }
  }
}

TEST(Vehicle, ACurbMetSlightlyOffSquareIsClimbedAndDrivenOn) {
  // A 5 cm curb across the way, met 5-25 deg off square: one front wheel climbs first
  // and the body, rolled, is for a moment held on one side. The one-sided hold must
  // leave such an edge (across the body's way) alone: applied to every edge, it stopped
  // the body at the curb, even threw it back (least forward speed -0.38 to 0.18 m/s,
  // against 0.24-0.97 without; the decks, Ada seed 2 with the multi-level file, slid
  // along the curb before ramp A and did not reach deck 1 in 300 s).
  TriangleMesh m = flatFloor();
  addBox(m, {2.0f, -10, 0}, {12.0f, 10, 0.05f});
  for (const double yaw_deg : {5.0, 12.0, 20.0, 25.0}) {
    for (const double speed : {1.0, 2.0}) {
      Pose start;
      start.yaw = yaw_deg * kDeg;
      Vehicle v(m, start, VehicleParams{});
      settle(v);
      v.setCommand(speed, 0.0);
      double slowest = speed;
      for (int i = 0; i < static_cast<int>((5.0 / speed + 1.0) / v.dt()); ++i) {
        v.step();
        if (v.pose().position.x() > 1.0 && v.pose().position.x() < 3.0)
          slowest = std::min(slowest, v.forwardSpeed());
      }
      EXPECT_GT(slowest, 0.15 * speed) << yaw_deg << " " << speed;  // slowed by the climb, not stopped
      EXPECT_GT(v.pose().position.x(), 4.0) << yaw_deg << " " << speed;  // on across the curb
      EXPECT_NEAR(v.pose().position.z(), 0.05, 0.01) << yaw_deg << " " << speed;
      EXPECT_EQ(v.collisions(), 0) << yaw_deg << " " << speed;
    }
  }
}

TEST(Vehicle, AWheelGrazingACurbsEndAtSpeedNeitherTipsNorCounts) {
  // The end of a 5 cm curb (0.3 m deep, ending at y = 0) and the vehicle driving past it
  // with its left wheels over the end by 2-8 cm (the wheels' spheres, r 0.1 m, centred
  // 0.2 m from the body's axis). Before the wheels' edge normals (decks, DSVP seed 2 with
  // the buildings file), 2-4 cm at 1.8-2 m/s rolled it over and 8 cm pitched it 17-33 deg.
  TriangleMesh m = flatFloor();
  addBox(m, {4.0f, -5, 0}, {4.3f, 0.0f, 0.05f});
  for (const double offset : {0.22, 0.24, 0.26, 0.28}) {
    for (const double speed : {1.0, 1.8, 2.0}) {
      Pose start;
      start.position = {0, offset, 0};
      Vehicle v(m, start, VehicleParams{});
      settle(v);
      const double tilt = maxTiltDriving(v, speed, 1200);
      EXPECT_GT(v.pose().position.x(), 5.0) << offset << " " << speed;  // past the curb
      EXPECT_LT(tilt, 10 * kDeg) << offset << " " << speed;
      EXPECT_EQ(v.collisions(), 0) << offset << " " << speed;
    }
  }
}

TEST(Vehicle, DrivingAlongAKerbAngledTowardsItNeverRidesItsEdge) {
  // A 5 cm kerb along x (its face at y = 0.5), the vehicle beside it, heading 3-7 deg
  // towards it. Before the one-sided hold (decks, DSVP seed 1 with the buildings file),
  // 5 deg at 1.5-2 m/s tripped the body about the kerb's edge: rolled 24 deg, it rode the
  // edge with its far wheels in the air. Either climbing the kerb or staying beside it is
  // driving; the body stays level within the kerb's own tilt (7 deg).
  TriangleMesh m = flatFloor();
  addBox(m, {-20.0f, 0.5f, 0}, {20.0f, 3.0f, 0.05f});
  for (const double y0 : {0.12, 0.16, 0.18}) {
    for (const double yaw_deg : {3.0, 5.0, 7.0}) {
      for (const double speed : {1.5, 2.0}) {
        Pose start;
        start.position = {0, y0, 0};
        start.yaw = yaw_deg * kDeg;
        Vehicle v(m, start, VehicleParams{});
        settle(v);
        const double tilt = maxTiltDriving(v, speed, 1000);
        EXPECT_LT(tilt, 10 * kDeg) << y0 << " " << yaw_deg << " " << speed;
        EXPECT_EQ(v.collisions(), 0) << y0 << " " << yaw_deg << " " << speed;
      }
    }
  }
}

TEST(Vehicle, AFifteenCentimetreStepStopsTheVehicleAndCounts) {
  // A step of 0.15 m (above step_height, below the chassis bottom of 0.15 m): the
  // wheels are stopped by a face higher than the step height.
  TriangleMesh m = flatFloor();
  addBox(m, {4.0f, -5, 0}, {6.0f, 5, 0.15f});
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  run(v, 1.0, 0.0, 8.0);
  EXPECT_LT(v.pose().position.x() + 0.3, 4.02);
  EXPECT_GE(v.collisions(), 1);
}

TEST(Vehicle, SlidesAlongWallAtAnAngle) {
  // Approaching a wall at 30 deg: it stays outside, slides along it, counts one event.
  TriangleMesh m = flatFloor();
  addBox(m, {-10, 3.0f, 0}, {20, 3.2f, 2});  // wall face at y = 3
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  run(v, 0, 30.0 * kDeg, 1.0);  // turn to 30 deg
  double max_y = -1e9;
  v.setCommand(2.0, 0.0);
  for (int i = 0; i < 200 * 5; ++i) {
    v.step();
    const Pose p = v.pose();
    // The corner of the footprint farthest towards +y.
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    max_y = std::max(max_y, p.position.y() + 0.3 * std::abs(s) + 0.3 * std::abs(c));
    ASSERT_LT(std::abs(p.roll), 3.0 * kDeg);
    ASSERT_LT(std::abs(p.pitch), 3.0 * kDeg);
  }
  EXPECT_LE(max_y, 3.01);
  EXPECT_GT(max_y, 2.9);
  EXPECT_GT(v.pose().position.x(), 3.0);  // kept moving along the wall
  EXPECT_EQ(v.collisions(), 1);
}

TEST(Vehicle, TurnsInPlaceFlushAgainstAWall) {
  // Side flush with a wall: either turn sweeps a corner into it. The wall shoves the
  // body aside; it must neither penetrate, nor climb the wall, nor tip.
  TriangleMesh m = flatFloor();
  addBox(m, {-10, 0.31f, 0}, {10, 0.5f, 2});  // wall face 1 cm from the body's side
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  v.setCommand(0.0, 1.5);
  for (int i = 0; i < 200 * 3; ++i) {
    v.step();
    const Pose p = v.pose();
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    ASSERT_LE(p.position.y() + 0.3 * std::abs(s) + 0.3 * std::abs(c), 0.32) << i;
    ASSERT_LT(std::abs(p.roll), 3.0 * kDeg) << i;
    ASSERT_LT(std::abs(p.pitch), 3.0 * kDeg) << i;
    ASSERT_LT(p.position.z(), 0.02) << i;
  }
  EXPECT_NEAR(std::abs(std::remainder(v.pose().yaw - 4.5, 2 * M_PI)), 0.0, 0.1);  // it did turn
  EXPECT_GE(v.collisions(), 1);
}

TEST(Vehicle, TurnsInPlaceInACornerWithoutPenetration) {
  // In a corridor 0.8 m wide the footprint's diagonal (0.85 m) does not fit:
  // turning in place jams the corners against the walls.
  TriangleMesh m = flatFloor();
  addBox(m, {-10, 0.4f, 0}, {10, 0.6f, 2});
  addBox(m, {-10, -0.6f, 0}, {10, -0.4f, 2});
  Vehicle v(m, Pose{}, VehicleParams{});
  settle(v);
  v.setCommand(0.0, 90.0 * kDeg);
  for (int i = 0; i < 200 * 4; ++i) {
    v.step();
    const Pose p = v.pose();
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    const double half_y = 0.3 * std::abs(s) + 0.3 * std::abs(c);
    ASSERT_LE(p.position.y() + half_y, 0.41);
    ASSERT_GE(p.position.y() - half_y, -0.41);
  }
  EXPECT_GE(v.collisions(), 1);
  EXPECT_LT(std::abs(v.pose().roll), 3.0 * kDeg);
}

// Rolling ground z = A sin(kx x) cos(ky y) on a 0.5 m grid.
TEST(Vehicle, FollowsUnevenGround) {
  auto h = [](float x, float y) { return 0.3f * std::sin(0.4f * x) * std::cos(0.3f * y); };
  TriangleMesh m;
  const float g = 0.5f;
  for (float x = -20; x < 20; x += g)
    for (float y = -10; y < 10; y += g)
      addQuad(m, {x, y, h(x, y)}, {x + g, y, h(x + g, y)}, {x + g, y + g, h(x + g, y + g)}, {x, y + g, h(x, y + g)});
  Pose start;
  start.position = {-15, 1, h(-15, 1)};
  Vehicle v(m, start, VehicleParams{});
  settle(v);
  v.setCommand(2.0, 0.0);
  double max_dz = 0, max_tilt = 0;
  for (int i = 0; i < 200 * 12; ++i) {
    v.step();
    const Pose p = v.pose();
    // The ground contact stays on the surface (between the wheels: the chord sags a bit).
    max_dz = std::max(max_dz, std::abs(p.position.z() - h(p.position.x(), p.position.y())));
    max_tilt = std::max({max_tilt, std::abs(p.roll), std::abs(p.pitch)});
  }
  EXPECT_GT(v.pose().position.x(), 5.0);
  EXPECT_LT(max_dz, 0.05);
  EXPECT_LT(max_tilt, 10.0 * kDeg);  // max ground slope: atan(0.3 * 0.5) = 8.5 deg
  EXPECT_EQ(v.collisions(), 0);
}

TEST(Vehicle, SensorPoseFollowsBodyTilt) {
  Pose start;
  start.position = {3.0, 0, std::tan(15.0 * kDeg) * 1.0};
  start.pitch = -15.0 * kDeg;
  Vehicle v(rampWorld(1.5), start, VehicleParams{});
  settle(v);
  const Pose p = v.pose(), s = v.sensorPose();
  EXPECT_EQ(s.pitch, p.pitch);
  EXPECT_EQ(s.yaw, p.yaw);
  const Eigen::Vector3d d = s.position - p.position;
  EXPECT_NEAR(d.norm(), 0.75, 1e-9);
  // Tilted back with the nose-up body: the mast leans towards -x.
  EXPECT_NEAR(d.x(), -0.75 * std::sin(15.0 * kDeg), 0.01);
}

TEST(Vehicle, Deterministic) {
  TriangleMesh m = rampWorld(1.0);
  addBox(m, {-3, 2, 0}, {0, 2.5f, 1});
  auto drive = [&]() {
    Pose start;
    start.position = {-4, 0, 0};
    start.yaw = 0.1;
    Vehicle v(m, start, VehicleParams{});
    const double cmds[][3] = {{2.0, 0.3, 2.0}, {1.0, -0.5, 1.5}, {2.0, 0.0, 4.0}, {0.0, 1.5, 1.0}, {1.5, 0.2, 3.0}};
    for (const auto& c : cmds) run(v, c[0], c[1], c[2]);
    return std::make_pair(v.pose(), v.collisions());
  };
  const auto a = drive(), b = drive();
  EXPECT_EQ(a.first.position, b.first.position);
  EXPECT_EQ(a.first.roll, b.first.roll);
  EXPECT_EQ(a.first.pitch, b.first.pitch);
  EXPECT_EQ(a.first.yaw, b.first.yaw);
  EXPECT_EQ(a.second, b.second);
}

TEST(Vehicle, CannotClimbBeyondMaxSlope) {
  // A 30 deg ramp is beyond max_slope_deg (25): no traction, it does not get up.
  Pose start;
  start.position = {-2, 0, 0};
  Vehicle v(rampWorld(2.0, 30.0), start, VehicleParams{});
  settle(v);
  run(v, 2.0, 0.0, 10.0);
  EXPECT_LT(v.pose().position.z(), 0.5);
  EXPECT_LT(std::abs(v.pose().roll), 3.0 * kDeg);
  EXPECT_GE(v.collisions(), 1);  // a hard stop: commanded 2 m/s, not moving
}

TEST(Vehicle, EmptyWorldFallsFreely) {
  Vehicle v(TriangleMesh{}, Pose{}, VehicleParams{});
  run(v, 1.0, 0.0, 1.0);
  EXPECT_NEAR(v.pose().position.z(), -0.5 * 9.81 * 1.0, 0.1);
  EXPECT_NEAR(v.pose().position.x(), 0.0, 1e-6);  // no ground, no traction
}

TEST(Vehicle, RejectsBadParams) {
  VehicleParams p;
  p.physics_hz = 0;
  EXPECT_THROW(Vehicle(flatFloor(), Pose{}, p), std::invalid_argument);
  p = VehicleParams{};
  p.mass = -1;
  EXPECT_THROW(Vehicle(flatFloor(), Pose{}, p), std::invalid_argument);
}

}  // namespace
}  // namespace explore
