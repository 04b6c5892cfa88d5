// Upright prisms: analytic distances, the triangles of the same cylinders through Embree as
// the oracle, and the fan's binning against testing every prism.
#include "sim/lidar.hpp"
#include "sim/prism_field.hpp"
#include "sim/tessellate.hpp"
#include "sim/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

namespace explore {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
// Float vertices against float planes: rays that graze a face differ by up to ~0.1 mm here
// (the error grows as 1 / cos of the incidence); a wrong face or prism is off by centimetres.
constexpr float kTol = 1e-3f;

// Equal hit or miss, and equal distance within kTol.
::testing::AssertionResult sameDistance(float got, float want) {
  if (std::isinf(got) != std::isinf(want) || (!std::isinf(want) && std::abs(got - want) > kTol))
    return ::testing::AssertionFailure() << "got " << got << ", want " << want;
  return ::testing::AssertionSuccess();
}

UprightPrism prism(double x, double y, double z, double radius, double height, int segments, double yaw = 0) {
  UprightPrism p;
  p.base = {x, y, z};
  p.radius = radius;
  p.height = height;
  p.segments = segments;
  p.yaw = yaw;
  return p;
}

// The prism's triangles, placed as the world loader places a cylinder item.
TriangleMesh tessellated(const UprightPrism& p) {
  TriangleMesh m = tess::cylinder(p.radius, p.height, p.segments);
  tess::placeMesh(m, Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(), p.base,
                  Eigen::Vector3d::Ones());
  return m;
}

TEST(PrismField, FaceCornerAndCapDistances) {
  // Square with yaw 45 deg: faces at x = +-1 and y = +-1 (apothem 1, corners at sqrt 2).
  const PrismField f({prism(0, 0, 0, std::sqrt(2.0), 3, 4, M_PI / 4)});
  EXPECT_NEAR(f.cast({-5, 0, 1}, {1, 0, 0}, 0, 100), 4.0f, 1e-5);   // face x = -1
  EXPECT_NEAR(f.cast({0, 5, 2}, {0, -1, 0}, 0, 100), 4.0f, 1e-5);   // face y = +1
  EXPECT_NEAR(f.cast({0.5f, 0, 10}, {0, 0, -1}, 0, 100), 7.0f, 1e-5);  // top cap
  EXPECT_NEAR(f.cast({0.5f, 0, -4}, {0, 0, 1}, 0, 100), 4.0f, 1e-5);  // bottom cap
  const Eigen::Vector3f diag = Eigen::Vector3f(1, 1, 0).normalized();
  EXPECT_NEAR(f.cast({-4, -4, 1}, diag, 0, 100), 4 * std::sqrt(2.0f) - std::sqrt(2.0f), 1e-5);  // corner
  EXPECT_EQ(f.cast({-5, 0, 3.5f}, {1, 0, 0}, 0, 100), kInf);   // passes over the top
  EXPECT_EQ(f.cast({-5, 1.5f, 1}, {1, 0, 0}, 0, 100), kInf);   // passes beside it
  EXPECT_EQ(f.cast({-5, 0, 1}, {-1, 0, 0}, 0, 100), kInf);     // points away
  EXPECT_EQ(f.cast({-5, 0, 1}, {1, 0, 0}, 0, 3.9f), kInf);     // beyond tfar
  EXPECT_EQ(f.cast({-5, 0, 1}, {1, 0, 0}, 4.1f, 100), 6.0f);   // tnear past the near face: the far one
  EXPECT_NEAR(f.cast({0, 0, 1}, {1, 0, 0}, 0, 100), 1.0f, 1e-6);  // from inside: where it leaves
}

TEST(PrismField, TwelveGonFaceAndCorner) {
  const double r = 0.3;
  const PrismField f({prism(10, 0, -0.5, r, 8, 12)});
  // Corner 0 points along +x; the faces next to it are centred at +-15 deg.
  EXPECT_NEAR(f.cast({20, 0, 1}, {-1, 0, 0}, 0, 100), 10 - r, 1e-5);
  const double a15 = M_PI / 12;
  const Eigen::Vector3f to_face(-std::cos(a15), -std::sin(a15), 0);
  const Eigen::Vector3f start = Eigen::Vector3f(10, 0, 1) - 5.0f * to_face;
  EXPECT_NEAR(f.cast(start, to_face, 0, 100), 5 - r * std::cos(M_PI / 12), 1e-5);
}

TEST(PrismField, RejectsBadPrisms) {
  EXPECT_THROW(PrismField({prism(0, 0, 0, 1, 1, 2)}), std::invalid_argument);
  EXPECT_THROW(PrismField({prism(0, 0, 0, -1, 1, 8)}), std::invalid_argument);
  EXPECT_THROW(PrismField({prism(0, 0, 0, 1, 0, 8)}), std::invalid_argument);
}

// Random prisms (3 to 40 sides, any yaw) and random rays: the same distances as Embree on
// the prisms' triangles.
TEST(PrismField, EqualsEmbreeOnTheTriangles) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<UprightPrism> ps;
  TriangleMesh mesh;
  for (int i = 0; i < 60; ++i) {
    ps.push_back(prism(-20 + 40 * u(rng), -20 + 40 * u(rng), -1 + 2 * u(rng), 0.1 + 1.5 * u(rng),
                       0.3 + 12 * u(rng), 3 + static_cast<int>(38 * u(rng)), 2 * M_PI * u(rng)));
    mesh.append(tessellated(ps.back()));
  }
  const PrismField field(ps);
  const RayScene embree(mesh);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3f o(-25 + 50 * u(rng), -25 + 50 * u(rng), -2 + 16 * u(rng));
    const Eigen::Vector3f d = Eigen::Vector3f(u(rng) - 0.5, u(rng) - 0.5, 0.6 * (u(rng) - 0.5)).normalized();
    const float ref = embree.cast(o, d, 0.05f, 60.0f);
    const float got = field.cast(o, d, 0.05f, 60.0f);
    ASSERT_TRUE(sameDistance(got, ref)) << "ray " << i;
    hits += !std::isinf(ref);
  }
  EXPECT_GT(hits, 3000);  // the case is not vacuous
  // Rays aimed just inside the corners (a ray that only touches a corner may go either
  // way): there the face a ray enters by is the hardest to tell.
  for (const UprightPrism& p : ps)
    for (int k = 0; k < p.segments; ++k) {
      const double a = p.yaw + 2 * M_PI * k / p.segments, r = 0.995 * p.radius;
      const Eigen::Vector3f corner =
          (p.base + Eigen::Vector3d(r * std::cos(a), r * std::sin(a), p.height * u(rng))).cast<float>();
      const Eigen::Vector3f o = corner + Eigen::Vector3f(10 * (u(rng) - 0.5), 10 * (u(rng) - 0.5), u(rng) - 0.5);
      const Eigen::Vector3f d = (corner - o).normalized();
      ASSERT_TRUE(sameDistance(field.cast(o, d, 0.05f, 60.0f), embree.cast(o, d, 0.05f, 60.0f)))
          << "corner " << k << " of a " << p.segments << "-gon";
    }
}

// A fan from one origin: binned by azimuth, the same answers as testing every prism - from
// between the trunks, next to one, and with distances already lowered by other geometry.
TEST(PrismField, FanEqualsTestingEveryPrism) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<UprightPrism> ps;
  for (int i = 0; i < 400; ++i)
    ps.push_back(prism(-40 + 80 * u(rng), -40 + 80 * u(rng), -0.5, 0.1 + 0.4 * u(rng), 2 + 12 * u(rng),
                       u(rng) < 0.5 ? 12 : 7, u(rng)));
  ps.push_back(prism(10.1, 0.25, -0.5, 0.3, 5, 12));  // straddles azimuth 0 (pseudo-angle 0 = 4) of the first origin
  PrismField field(ps);
  std::vector<Eigen::Vector3f> origins = {{0.1f, 0.2f, 1}, {-30, 12, 0.75f}};
  origins.push_back(Eigen::Vector3f(ps[0].base.x() + ps[0].radius * 1.2, ps[0].base.y(), 1));  // touching distance
  // A drive: consecutive fans 0.4 m apart (the sort then starts from the last fan's order).
  for (int k = 0; k < 6; ++k) origins.push_back(Eigen::Vector3f(5 + 0.4f * k, -3 + 0.1f * k, 0.75f));
  int hits = 0;
  for (const Eigen::Vector3f& o : origins) {
    std::vector<Eigen::Vector3f> dirs;
    for (int i = 0; i < 6000; ++i) {
      // Mostly near the horizon, as a tilted VLP-16's rays; a few steep and one straight up.
      const double az = 2 * M_PI * u(rng), el = (i % 50 == 0 ? 1.4 : 0.3) * (u(rng) - 0.5);
      dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    dirs.emplace_back(0, 0, 1);
    for (int i = 0; i < 2000; ++i) {  // a fine sweep across azimuth 0
      const double az = 0.06 * (i / 1999.0 - 0.5), el = 0.02 * (u(rng) - 0.5);
      dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    std::vector<float> dist(dirs.size(), kInf);
    for (std::size_t i = 0; i < dist.size(); i += 3) dist[i] = 4.0f + 30.0f * static_cast<float>(u(rng));
    std::vector<float> fan = dist;
    field.castFan(o, dirs.data(), static_cast<int>(dirs.size()), 0.1f, 50.0f, fan.data());
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const float all = field.cast(o, dirs[i], 0.1f, std::min(dist[i], 50.0f));
      const float want = all < kInf ? all : dist[i];
      ASSERT_EQ(fan[i], want) << "origin " << o.transpose() << " ray " << i;
      hits += all < kInf;
    }
  }
  EXPECT_GT(hits, 2000);
}

// The LiDAR in the forest: the scene built from the world (trees as prisms) reads what the
// scene of the world's triangles reads.
TEST(PrismField, ForestScansEqualTheTriangleScene) {
  const World w = loadWorld("forest");
  int upright = 0;
  for (const WorldItem& it : w.items) upright += it.upright_prism;
  EXPECT_EQ(upright, 900);  // the 700 trees and 200 bushes
  const RayScene prisms(w), triangles(w.mesh);
  LidarParams lp;
  lp.noise_sigma = 0;
  Lidar a(prisms, lp, 1), b(triangles, lp, 1);
  int hits = 0;
  for (int k = 0; k < 12; ++k) {
    Pose p;
    p.position = {-40.0 + 7 * k, 25.0 - 4 * k, 0};
    p.position.z() = 30 - triangles.cast(p.position.cast<float>() + Eigen::Vector3f(0, 0, 30),
                                         Eigen::Vector3f(0, 0, -1), 0, 100) + 0.75;
    p.yaw = 0.5 * k;
    p.pitch = 0.1 * std::sin(k);  // on a slope
    p.roll = 0.1 * std::cos(k);
    const Scan sa = a.scan(p, 0), sb = b.scan(p, 0);
    for (std::size_t i = 0; i < sa.rays.size(); ++i) {
      ASSERT_EQ(sa.rays[i].hit, sb.rays[i].hit) << "pose " << k << " ray " << i;
      ASSERT_NEAR(sa.rays[i].range, sb.rays[i].range, kTol) << "pose " << k << " ray " << i;
      hits += sa.rays[i].hit;
    }
  }
  EXPECT_GT(hits, 12 * 5600 / 2);
}

TEST(PrismField, OnlyUprightCylindersArePrisms) {
  const std::string path = testing::TempDir() + "explore_prisms.yaml";
  std::ofstream(path) << "name: t\n"
                         "bounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                         "start: {x: 0, y: 0, yaw_deg: 0}\n"
                         "items:\n"
                         "  - {type: box, position: [0, 0, -0.2], size: [20, 20, 0.2]}\n"
                         "  - {type: cylinder, position: [3, 0, 0], radius: 0.4, height: 2, segments: 9, "
                         "yaw_deg: 10}\n"
                         "  - {type: cylinder, position: [-3, 0, 0], radius: 0.4, height: 2, pitch_deg: 20}\n";
  const World w = loadWorld(path);
  ASSERT_EQ(w.items.size(), 3u);
  EXPECT_FALSE(w.items[0].upright_prism);
  ASSERT_TRUE(w.items[1].upright_prism);
  EXPECT_EQ(w.items[1].prism.segments, 9);
  EXPECT_NEAR(w.items[1].prism.yaw, 10 * M_PI / 180, 1e-12);
  EXPECT_EQ(w.items[1].prism.base, Eigen::Vector3d(3, 0, 0));
  EXPECT_FALSE(w.items[2].upright_prism);  // tilted: stays triangles
  // Both kinds seen alike through the scene.
  const RayScene prisms(w), triangles(w.mesh);
  for (int i = 0; i < 360; ++i) {
    const float a = static_cast<float>(i * M_PI / 180);
    const Eigen::Vector3f d(std::cos(a), std::sin(a), 0.05f);
    EXPECT_TRUE(sameDistance(prisms.cast({0, 0, 0.5f}, d, 0.1f, 30), triangles.cast({0, 0, 0.5f}, d, 0.1f, 30)))
        << "azimuth " << i << " deg";
  }
}

}  // namespace
}  // namespace explore
