// LiDAR tests: analytic ranges and angles, packets vs single rays, noise statistics, poses.
#include "sim/lidar.hpp"
#include "sim/vehicle.hpp"

#include "sensing_meshes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>
#include <random>

namespace explore {
namespace {

using test::addBox;
using test::addFloor;
using test::addQuad;

constexpr double kDeg = M_PI / 180.0;

// Wall: the plane x = 1, facing -x, 20 m wide and tall.
TriangleMesh wallAt1m() {
  TriangleMesh m;
  addQuad(m, {1, -10, -10}, {1, -10, 10}, {1, 10, 10}, {1, 10, -10});
  return m;
}

// Inside of a closed room [-10,10] x [-8,8] x [-3,5] (faces seen from inside).
TriangleMesh room() {
  TriangleMesh m;
  addBox(m, {-10, -8, -3}, {10, 8, 5});
  return m;
}

LidarParams noiseless() {
  LidarParams p;
  p.noise_sigma = 0.0;
  return p;
}

TEST(RayScene, WallOneMetreAway) {
  RayScene scene(wallAt1m());
  EXPECT_FLOAT_EQ(scene.cast({0, 0, 0}, {1, 0, 0}, 0.0f, 100.0f), 1.0f);
  // Beyond tfar or pointing away: a miss.
  EXPECT_TRUE(std::isinf(scene.cast({0, 0, 0}, {1, 0, 0}, 0.0f, 0.5f)));
  EXPECT_TRUE(std::isinf(scene.cast({0, 0, 0}, {-1, 0, 0}, 0.0f, 100.0f)));
}

// lidar.embree_isa: every kernel set this CPU has reads the wall at 1 m, packets included;
// one it lacks, or an unknown name, is an error naming the key.
TEST(RayScene, EveryIsaTheCpuHasReadsTheWallAt1m) {
  const RayScene automatic(wallAt1m());
  bool past_widest = false;
  std::string widest;  // the widest accepted
  for (const std::string& isa : embreeIsas()) {
    SCOPED_TRACE(isa);
    try {
      const RayScene scene(wallAt1m(), isa);
      EXPECT_FALSE(past_widest) << "a narrower ISA was refused before";
      widest = isa;
      EXPECT_EQ(scene.isa(), isa);
      EXPECT_FLOAT_EQ(scene.cast({0, 0, 0}, {1, 0, 0}, 0.0f, 100.0f), 1.0f);
      std::vector<Eigen::Vector3f> dirs;
      for (int i = 0; i < 40; ++i) dirs.push_back(Eigen::Vector3f(1.0f, 0.02f * (i - 20), 0.01f * i).normalized());
      std::vector<float> out(dirs.size());
      scene.castMany(Eigen::Vector3f::Zero(), dirs.data(), int(dirs.size()), 0.0f, 100.0f, out.data());
      for (std::size_t i = 0; i < dirs.size(); ++i) EXPECT_NEAR(out[i] * dirs[i].x(), 1.0f, 1e-5f) << i;
    } catch (const std::runtime_error& e) {
      past_widest = true;
      EXPECT_NE(std::string(e.what()).find("lidar.embree_isa: this CPU has no " + isa), std::string::npos) << e.what();
    }
  }
  // auto is the widest that was accepted.
  EXPECT_EQ(automatic.isa(), widest);
  EXPECT_FALSE(widest.empty()) << "every x86-64 CPU has sse2";
  try {
    RayScene scene(wallAt1m(), "avx3");
    ADD_FAILURE() << "an unknown ISA was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("lidar.embree_isa: unknown ISA 'avx3' (" + embreeIsaList() + ")"),
              std::string::npos)
        << e.what();
    EXPECT_EQ(embreeIsaList(), "auto, sse2, sse4.2, avx, avx2 or avx512");
  }
}

TEST(Lidar, WallOneMetreReadsOneMetre) {
  RayScene scene(wallAt1m());
  LidarParams p = noiseless();
  p.vertical_angles_deg = {0.0};
  p.azimuth_samples = 360;
  Lidar lidar(scene, p, 1);
  const Scan s = lidar.scan(Pose{}, 2.5);
  ASSERT_EQ(s.rays.size(), 360u);
  EXPECT_EQ(s.time_s, 2.5);
  ASSERT_TRUE(s.rays[0].hit);
  EXPECT_NEAR(s.rays[0].range, 1.000, 1e-6);
  EXPECT_NEAR(s.rays[0].p_sensor.x(), 1.000, 1e-6);
  // Azimuth a deg hits at 1 / cos(a) up to 84 deg (the wall is 10 m wide on each side).
  for (int a = -84; a <= 84; ++a) {
    const ScanRay& r = s.rays[(a + 360) % 360];
    ASSERT_TRUE(r.hit) << a;
    EXPECT_NEAR(r.range, 1.0 / std::cos(a * kDeg), 1e-5) << a;
    EXPECT_NEAR(r.p_world.x(), 1.0, 1e-5) << a;
  }
  // Rays looking away from the wall miss.
  EXPECT_FALSE(s.rays[180].hit);
}

TEST(Lidar, Vlp16ChannelsAndAzimuths) {
  RayScene scene(room());
  Lidar lidar(scene, noiseless(), 1);
  const std::vector<double> v = lidar.verticalAnglesDeg();
  ASSERT_EQ(v.size(), 16u);
  for (int c = 0; c < 16; ++c) EXPECT_DOUBLE_EQ(v[c], -15.0 + 2.0 * c);
  const Scan s = lidar.scan(Pose{}, 0.0);
  ASSERT_EQ(s.rays.size(), 16u * 350u);
  for (int a = 0; a < 350; ++a)
    for (int c = 0; c < 16; ++c) {
      const ScanRay& r = s.rays[a * 16 + c];
      ASSERT_TRUE(r.hit);  // closed room
      const Eigen::Vector3d q = r.p_sensor.cast<double>();
      EXPECT_NEAR(q.norm(), r.range, 1e-4);
      const double az = std::atan2(q.y(), q.x());
      const double want_az = std::remainder(2.0 * M_PI * a / 350.0, 2.0 * M_PI);
      EXPECT_NEAR(std::remainder(az - want_az, 2.0 * M_PI), 0.0, 1e-5) << a << " " << c;
      EXPECT_NEAR(std::asin(q.z() / q.norm()), (-15.0 + 2.0 * c) * kDeg, 1e-5) << a << " " << c;
    }
}

TEST(Lidar, ExplicitVerticalAnglesOverride) {
  RayScene scene(room());
  LidarParams p = noiseless();
  p.vertical_angles_deg = {-30.0, -10.0, 0.0, 12.5};
  p.channels = 16;  // ignored when the list is given
  p.azimuth_samples = 100;
  Lidar lidar(scene, p, 1);
  EXPECT_EQ(lidar.verticalAnglesDeg(), p.vertical_angles_deg);
  const Scan s = lidar.scan(Pose{}, 0.0);
  ASSERT_EQ(s.rays.size(), 400u);
  // Channel 0 (-30 deg) at azimuth 0 hits the floor z = -3 at 3 / sin(30 deg) = 6 m.
  EXPECT_NEAR(s.rays[0].range, 6.0, 1e-4);
  // Evenly spaced channels from min/max when no list is given.
  LidarParams q = noiseless();
  q.channels = 32;
  q.vertical_min_deg = -25.0;
  q.vertical_max_deg = 15.0;
  Lidar l32(scene, q, 1);
  const auto v = l32.verticalAnglesDeg();
  ASSERT_EQ(v.size(), 32u);
  EXPECT_DOUBLE_EQ(v.front(), -25.0);
  EXPECT_DOUBLE_EQ(v.back(), 15.0);
  EXPECT_NEAR(v[1] - v[0], 40.0 / 31.0, 1e-12);
}

// Random triangle soup and random rays: packets must agree with single rays.
TEST(RayScene, PacketsEqualSingleRays) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<float> u(-10.0f, 10.0f);
  std::uniform_real_distribution<float> small(-1.0f, 1.0f);
  TriangleMesh m;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3f c(u(rng), u(rng), u(rng));
    const int b = static_cast<int>(m.vertices.size());
    for (int k = 0; k < 3; ++k) m.vertices.push_back(c + Eigen::Vector3f(small(rng), small(rng), small(rng)));
    m.triangles.emplace_back(b, b + 1, b + 2);
  }
  RayScene scene(m);
  const int n = 20011;  // not a multiple of 16: exercises the partial last packet
  std::vector<Eigen::Vector3f> org(n), dir(n);
  for (int i = 0; i < n; ++i) {
    org[i] = Eigen::Vector3f(u(rng), u(rng), u(rng));
    Eigen::Vector3f d;
    do d = Eigen::Vector3f(small(rng), small(rng), small(rng));
    while (d.norm() < 0.1f || d.norm() > 1.0f);
    dir[i] = d.normalized();
  }
  std::vector<float> many(n), fan(n);
  scene.castMany(org.data(), dir.data(), n, 0.05f, 30.0f, many.data());
  scene.castMany(org[0], dir.data(), n, 0.05f, 30.0f, fan.data());
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    const float one = scene.cast(org[i], dir[i], 0.05f, 30.0f);
    const float one_fan = scene.cast(org[0], dir[i], 0.05f, 30.0f);
    ASSERT_EQ(std::isinf(one), std::isinf(many[i])) << i;
    ASSERT_EQ(std::isinf(one_fan), std::isinf(fan[i])) << i;
    if (!std::isinf(one)) {
      ++hits;
      EXPECT_NEAR(many[i], one, 1e-5f * one) << i;
    }
    if (!std::isinf(one_fan)) {
      EXPECT_NEAR(fan[i], one_fan, 1e-5f * one_fan) << i;
    }
  }
  // The soup is dense enough that both outcomes are well represented.
  EXPECT_GT(hits, n / 5);
  EXPECT_LT(hits, n - n / 5);
}

// The scan (tiled packets, reordered back) agrees with one single ray per beam.
TEST(Lidar, ScanEqualsSingleRays) {
  TriangleMesh m = room();
  addBox(m, {2, -1, -3}, {3, 1, 1});  // a pillar
  addBox(m, {-4, 3, -3}, {-3.5f, 6, 0});
  RayScene scene(m);
  Lidar lidar(scene, noiseless(), 1);
  Pose pose;
  pose.position = {0.5, -0.3, 0.2};
  pose.yaw = 0.7;
  pose.pitch = 0.1;
  pose.roll = -0.05;
  const Scan s = lidar.scan(pose, 0.0);
  const Eigen::Matrix3d R = pose.rotation();
  for (std::size_t i = 0; i < s.rays.size(); ++i) {
    const ScanRay& r = s.rays[i];
    const Eigen::Vector3f d = (R * r.p_sensor.cast<double>().normalized()).cast<float>();
    const float one = scene.cast(pose.position.cast<float>(), d, 0.1f, 130.0f);
    ASSERT_TRUE(r.hit);
    EXPECT_NEAR(r.range, one, 1e-4) << i;
  }
}

// Odd channel and azimuth counts: partial tiles and a partial last packet.
TEST(Lidar, OddPatternEqualsSingleRays) {
  TriangleMesh m = room();
  addBox(m, {2, -1, -3}, {3, 1, 1});
  RayScene scene(m);
  LidarParams p = noiseless();
  p.vertical_angles_deg = {-20.0, -7.5, 0.0, 3.0, 24.0};
  p.azimuth_samples = 97;
  Lidar lidar(scene, p, 1);
  Pose pose;
  pose.position = {-1.0, 0.4, 0.3};
  pose.yaw = -0.3;
  const Scan s = lidar.scan(pose, 0.0);
  ASSERT_EQ(s.rays.size(), 5u * 97u);
  for (int a = 0; a < 97; ++a)
    for (int c = 0; c < 5; ++c) {
      const double az = 2.0 * M_PI * a / 97 + pose.yaw, el = p.vertical_angles_deg[c] * kDeg;
      const Eigen::Vector3f d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      const float one = scene.cast(pose.position.cast<float>(), d, 0.1f, 130.0f);
      const ScanRay& r = s.rays[a * 5 + c];
      ASSERT_TRUE(r.hit);
      EXPECT_NEAR(r.range, one, 1e-4) << a << " " << c;
    }
}

TEST(Lidar, NoiseHasConfiguredSigma) {
  TriangleMesh m;
  addQuad(m, {5, -50, -50}, {5, -50, 50}, {5, 50, 50}, {5, 50, -50});
  RayScene scene(m);
  LidarParams p;  // default sigma 0.008 m
  p.azimuth_samples = 350;
  Lidar lidar(scene, p, 7);
  Pose pose;
  double sum = 0, sum2 = 0;
  long n = 0;
  for (int k = 0; k < 10; ++k) {
    const Scan s = lidar.scan(pose, 0.2 * k);
    for (const ScanRay& r : s.rays) {
      if (!r.hit) continue;
      const Eigen::Vector3f d = r.p_sensor.normalized();
      const double truth = 5.0 / d.x();
      const double e = r.range - truth;
      sum += e;
      sum2 += e * e;
      ++n;
      // Points follow the noisy range along the true beam.
      EXPECT_NEAR((r.p_world - r.p_sensor).norm(), 0.0, 1e-5);
    }
  }
  ASSERT_GT(n, 20000);
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  // For n ~ 28000 samples: the standard error of sd is sigma / sqrt(2n) ~ 0.4%.
  EXPECT_NEAR(sd, 0.008, 0.008 * 0.03);
  EXPECT_NEAR(mean, 0.0, 4 * 0.008 / std::sqrt(double(n)));
}

TEST(Lidar, SameSeedSameScanOtherSeedOther) {
  RayScene scene(room());
  LidarParams p;
  Lidar a(scene, p, 11), b(scene, p, 11), c(scene, p, 12);
  const Scan sa = a.scan(Pose{}, 0), sb = b.scan(Pose{}, 0), sc = c.scan(Pose{}, 0);
  int differ = 0;
  for (std::size_t i = 0; i < sa.rays.size(); ++i) {
    ASSERT_EQ(sa.rays[i].range, sb.rays[i].range);
    differ += sa.rays[i].range != sc.rays[i].range;
  }
  EXPECT_GT(differ, static_cast<int>(sa.rays.size()) / 2);
}

// Pitched, rolled and yawed sensor above a floor: world points lie on the floor,
// equal pose.transform(p_sensor), and upward beams are misses at max range.
TEST(Lidar, PitchedPoseGivesConsistentWorldPoints) {
  TriangleMesh m;
  addFloor(m, -200, 200, -200, 200, 0.0f);
  RayScene scene(m);
  LidarParams p = noiseless();
  p.max_range = 60.0;
  Lidar lidar(scene, p, 3);
  Pose pose;
  pose.position = {3.0, -2.0, 0.75};
  pose.pitch = 15.0 * kDeg;  // nose down
  pose.roll = 5.0 * kDeg;
  pose.yaw = 40.0 * kDeg;
  const Scan s = lidar.scan(pose, 1.0);
  EXPECT_EQ(s.sensor_pose.position, pose.position);
  int hits = 0, misses = 0;
  for (const ScanRay& r : s.rays) {
    const Eigen::Vector3d w = pose.transform(r.p_sensor.cast<double>());
    EXPECT_NEAR((w - r.p_world.cast<double>()).norm(), 0.0, 1e-4);
    const Eigen::Vector3d dir_w = pose.rotation() * r.p_sensor.cast<double>().normalized();
    // Analytic floor distance along the beam.
    const double t = dir_w.z() < 0 ? -pose.position.z() / dir_w.z() : INFINITY;
    if (t >= p.min_range && t <= p.max_range) {
      ASSERT_TRUE(r.hit);
      ++hits;
      EXPECT_NEAR(r.p_world.z(), 0.0, 1e-4);
      EXPECT_NEAR(r.range, t, 1e-4 * t);
    } else {
      ASSERT_FALSE(r.hit);
      ++misses;
      EXPECT_FLOAT_EQ(r.range, 60.0f);
      EXPECT_NEAR(r.p_sensor.norm(), 60.0, 1e-3);
    }
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(misses, 1000);
  // Pitched nose down: the front (azimuth 0) sees the floor on more channels than the back.
  auto hitsAt = [&](int a) {
    int h = 0;
    for (int c = 0; c < 16; ++c) h += s.rays[a * 16 + c].hit;
    return h;
  };
  EXPECT_GT(hitsAt(0), hitsAt(175));
}

// The sensor riding on the vehicle parked on a 15 deg ramp: every return lies on
// one of the known surfaces (lower floor, ramp, upper slab), so the vehicle's
// sensorPose and the LiDAR's frames agree.
TEST(Lidar, ScanFromVehicleOnRampLiesOnSurfaces) {
  const double h = 1.5, deg = 15.0, x1 = 2.0, x2 = x1 + h / std::tan(deg * kDeg);
  TriangleMesh m;
  addFloor(m, -30, static_cast<float>(x1), -30, 30, 0.0f);
  addQuad(m, {float(x1), -30, 0}, {float(x2), -30, float(h)}, {float(x2), 30, float(h)}, {float(x1), 30, 0});
  addFloor(m, static_cast<float>(x2), 40, -30, 30, static_cast<float>(h));
  Pose start;
  start.position = {3.5, 0, (3.5 - x1) * std::tan(deg * kDeg)};
  start.pitch = -deg * kDeg;
  start.yaw = 0.4;
  Vehicle v(m, start, VehicleParams{});
  for (int i = 0; i < 100; ++i) v.step();
  const Pose sp = v.sensorPose();
  // Heading 0.4 rad off the fall line: pitch = -atan(tan(15 deg) cos(0.4)).
  EXPECT_NEAR(sp.pitch, -std::atan(std::tan(deg * kDeg) * std::cos(0.4)), 0.5 * kDeg);
  // The mast is perpendicular to the ramp.
  const Eigen::Vector3d n(-std::sin(deg * kDeg), 0, std::cos(deg * kDeg));
  EXPECT_NEAR((sp.position - v.pose().position).normalized().dot(n), 1.0, 1e-3);
  RayScene scene(m);
  Lidar lidar(scene, noiseless(), 1);
  const Scan s = lidar.scan(sp, 0.0);
  int hits = 0;
  for (const ScanRay& r : s.rays) {
    if (!r.hit) continue;
    ++hits;
    const Eigen::Vector3d p = r.p_world.cast<double>();
    const double d_floor = std::abs(p.z()), d_slab = std::abs(p.z() - h);
    const double d_ramp = std::abs((p - Eigen::Vector3d(x1, 0, 0)).dot(n));
    double d = 1e9;
    if (p.x() <= x1 + 1e-3) d = std::min(d, d_floor);
    if (p.x() >= x1 - 1e-3 && p.x() <= x2 + 1e-3) d = std::min(d, d_ramp);
    if (p.x() >= x2 - 1e-3) d = std::min(d, d_slab);
    EXPECT_LT(d, 2e-3) << p.transpose();
  }
  EXPECT_GT(hits, 2000);
}

TEST(Lidar, MissInEmptySky) {
  TriangleMesh m;
  addFloor(m, -1, 1, -1, 1, -100.0f);  // a small patch far below: no beam points at it
  RayScene scene(m);
  Lidar lidar(scene, noiseless(), 1);
  const Scan s = lidar.scan(Pose{}, 0);
  for (const ScanRay& r : s.rays) {
    EXPECT_FALSE(r.hit);
    EXPECT_FLOAT_EQ(r.range, 130.0f);
    EXPECT_NEAR(r.p_world.norm(), 130.0, 1e-3);
  }
}

TEST(Lidar, MinRangeClampsNoisyReturns) {
  // A wall just beyond min range: noise may push below it, the clamp holds.
  TriangleMesh m;
  addQuad(m, {0.102f, -10, -10}, {0.102f, -10, 10}, {0.102f, 10, 10}, {0.102f, 10, -10});
  RayScene scene(m);
  LidarParams p;
  p.noise_sigma = 0.05;
  Lidar lidar(scene, p, 5);
  const Scan s = lidar.scan(Pose{}, 0);
  int clamped = 0;
  for (const ScanRay& r : s.rays)
    if (r.hit) {
      EXPECT_GE(r.range, 0.1f);
      clamped += r.range == 0.1f;
    }
  EXPECT_GT(clamped, 0);
}

TEST(Lidar, RejectsBadParams) {
  RayScene scene(room());
  LidarParams p;
  p.azimuth_samples = 0;
  EXPECT_THROW(Lidar(scene, p, 1), std::invalid_argument);
  p = LidarParams{};
  p.channels = 0;
  EXPECT_THROW(Lidar(scene, p, 1), std::invalid_argument);
  p = LidarParams{};
  p.min_range = 5;
  p.max_range = 1;
  EXPECT_THROW(Lidar(scene, p, 1), std::invalid_argument);
  p = LidarParams{};
  p.vertical_angles_deg = {0, 95};
  EXPECT_THROW(Lidar(scene, p, 1), std::invalid_argument);
}

TEST(RayScene, RejectsBadIndices) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 3}};
  EXPECT_THROW(RayScene{m}, std::invalid_argument);
}

}  // namespace
}  // namespace explore
