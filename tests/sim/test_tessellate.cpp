// Tessellation of every primitive against analytic answers.
#include "sim/tessellate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace explore {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kData = EXPLORE_SOURCE_DIR "/tests/data/worlds/";

Eigen::Vector3d v(const TriangleMesh& m, int i) { return m.vertices[static_cast<std::size_t>(i)].cast<double>(); }
Eigen::Vector3d normal(const TriangleMesh& m, const Eigen::Vector3i& t) {
  return (v(m, t[1]) - v(m, t[0])).cross(v(m, t[2]) - v(m, t[0])).normalized();
}

// Closed and consistently oriented: every directed edge appears once and its reverse once.
// (Positions, not indices: the slab shares vertices, a box per face does not.)
bool closedAndOriented(const TriangleMesh& m) {
  std::map<std::pair<std::tuple<float, float, float>, std::tuple<float, float, float>>, int> edges;
  auto key = [&](int i) {
    const auto& p = m.vertices[static_cast<std::size_t>(i)];
    return std::make_tuple(p.x(), p.y(), p.z());
  };
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++edges[{key(t[k]), key(t[(k + 1) % 3])}];
  for (const auto& [e, n] : edges) {
    if (n != 1) return false;
    auto it = edges.find({e.second, e.first});
    if (it == edges.end() || it->second != 1) return false;
  }
  return true;
}

TEST(Tessellate, BoxHasTwelveTrianglesOfTheRightAreaAndVolume) {
  const double a = 2.0, b = 3.0, c = 0.5;
  const TriangleMesh m = tess::box({a, b, c});
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_NEAR(m.area(), 2 * (a * b + b * c + c * a), 1e-5);
  EXPECT_NEAR(tess::signedVolume(m), a * b * c, 1e-5);  // positive: outward
  EXPECT_TRUE(closedAndOriented(m));
  const Eigen::AlignedBox3d bb = m.bounds();
  EXPECT_TRUE(bb.min().isApprox(Eigen::Vector3d(-1, -1.5, 0)));
  EXPECT_TRUE(bb.max().isApprox(Eigen::Vector3d(1, 1.5, 0.5)));
  // Each face points away from the centre.
  const Eigen::Vector3d centre(0, 0, c / 2);
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d f = (v(m, t[0]) + v(m, t[1]) + v(m, t[2])) / 3.0;
    EXPECT_GT(normal(m, t).dot(f - centre), 0.0);
  }
}

TEST(Tessellate, CylinderAreaAndVolumeMatchThePrismAndApproachTheCircle) {
  const double r = 0.4, h = 3.0;
  for (int n : {3, 12, 16, 64}) {
    const TriangleMesh m = tess::cylinder(r, h, n);
    EXPECT_EQ(m.triangles.size(), static_cast<std::size_t>(4 * n));
    const double side = n * 2 * r * std::sin(kPi / n) * h;
    const double cap = 0.5 * n * r * r * std::sin(2 * kPi / n);
    EXPECT_NEAR(m.area(), side + 2 * cap, 1e-4);
    EXPECT_NEAR(tess::signedVolume(m), cap * h, 1e-4);
    EXPECT_TRUE(closedAndOriented(m));
  }
  const TriangleMesh m16 = tess::cylinder(r, h, 16);
  EXPECT_NEAR(m16.area(), 2 * kPi * r * (r + h), 0.02 * 2 * kPi * r * (r + h));
}

TEST(Tessellate, RampSlopeIsWhatWasAsked) {
  const double length = 20.0, width = 4.0, rise = 3.5;
  for (double max_edge : {0.0, tess::kMaxEdge, 3.0}) {
    const TriangleMesh m = tess::ramp(length, width, rise, max_edge);
    if (max_edge == 0.0) {
      EXPECT_EQ(m.triangles.size(), 8u);
    }
    EXPECT_NEAR(tess::signedVolume(m), length * width * rise / 2, 1e-4);
    EXPECT_NEAR(m.area(), length * width + width * rise + length * rise + width * std::hypot(length, rise), 1e-3);
    EXPECT_TRUE(closedAndOriented(m)) << "max_edge " << max_edge;
    // The top face: normal (-rise, 0, length)/|.|, i.e. a slope of atan(rise/length).
    double top_area = 0;
    for (const auto& t : m.triangles) {
      const Eigen::Vector3d n = normal(m, t);
      if (n.z() > 0.1) {
        EXPECT_NEAR(std::acos(n.z()), std::atan2(rise, length), 1e-6);
        EXPECT_LT(n.x(), 0.0);  // rises along +x
        top_area += 0.5 * (v(m, t[1]) - v(m, t[0])).cross(v(m, t[2]) - v(m, t[0])).norm();
      }
    }
    EXPECT_NEAR(top_area, width * std::hypot(length, rise), 1e-3);
    EXPECT_NEAR(tess::maxSlopeDeg(m), 90.0, 1e-6);  // the vertical high end
    EXPECT_NEAR(m.bounds().max().z(), rise, 1e-6);
    EXPECT_NEAR(m.bounds().min().x(), -length / 2, 1e-6);
  }
}

// Longest triangle edge of a mesh.
double maxEdge(const TriangleMesh& m) {
  double e = 0;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) e = std::max(e, (v(m, t[k]) - v(m, t[(k + 1) % 3])).norm());
  return e;
}

TEST(Tessellate, LargeFacesAreSplitWithoutCracks) {
  // Pieces at most 10 m (the diagonal of a 10 x 10 piece is longer: check the pieces' sides
  // through the axis-aligned boxes' bounding extents instead).
  const TriangleMesh b = tess::box({25, 3, 12});
  EXPECT_TRUE(closedAndOriented(b));
  EXPECT_NEAR(b.area(), 2 * (25 * 3 + 3 * 12 + 12 * 25), 1e-3);
  EXPECT_NEAR(tess::signedVolume(b), 25 * 3 * 12, 1e-2);
  EXPECT_EQ(b.triangles.size(), 2u * (2 * 3 * 1 + 2 * 3 * 2 + 2 * 1 * 2));  // 3 x 1 x 2 pieces per axis
  EXPECT_LE(maxEdge(b), std::hypot(25.0 / 3, 12.0 / 2) + 1e-4);
  const TriangleMesh c = tess::cylinder(0.3, 15, 12);
  EXPECT_TRUE(closedAndOriented(c));
  EXPECT_EQ(c.triangles.size(), 12u * (2 * 2 + 2));  // two rings of side quads and the caps
  const TriangleMesh s = tess::slab({130, 120}, 0.3, {tess::Hole{{30, 50}, {50, 54}}});
  EXPECT_TRUE(closedAndOriented(s));
  EXPECT_NEAR(s.area(), 2 * (130 * 120 - 80) + 0.3 * (500 + 48), 1e-1);
  EXPECT_LE(maxEdge(s), std::hypot(10.0, 10.0) + 1e-3);
}

TEST(Tessellate, SlabWithoutHolesIsABoxHangingBelowZero) {
  const TriangleMesh m = tess::slab({10, 6}, 0.3, {});
  EXPECT_EQ(m.triangles.size(), 12u);
  EXPECT_NEAR(m.area(), 2 * 60 + 0.3 * 32, 1e-4);
  EXPECT_NEAR(m.bounds().max().z(), 0.0, 1e-7);
  EXPECT_NEAR(m.bounds().min().z(), -0.3, 1e-6);
}

TEST(Tessellate, SlabHolesRemoveAreaAndAddInnerWalls) {
  // 10 x 6 slab, two holes: one inside (2 x 1), one cut into the edge (1 x 2, clipped to 1 x 1).
  tess::Hole inner{{-3, -1}, {-1, 0}}, edge{{3, 2}, {4, 4}};
  const double t = 0.3;
  const TriangleMesh m = tess::slab({10, 6}, t, {inner, edge});
  const double top = 60 - 2 - 1;
  // Side walls: outer perimeter 32 (the edge notch replaces 1 m of edge by 1 + 1 + 1 m: +2 m),
  // inner hole perimeter 6.
  const double walls = (32 + 2 + 6) * t;
  EXPECT_NEAR(m.area(), 2 * top + walls, 1e-4);
  EXPECT_NEAR(tess::signedVolume(m), top * t, 1e-4);
  EXPECT_TRUE(closedAndOriented(m));
}

TEST(Tessellate, HeightfieldCountsAndHeights) {
  const int nx = 4, ny = 3;
  const double cell = 0.5;
  std::vector<double> h;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) h.push_back(0.1 * i + 0.2 * j);  // a plane
  const TriangleMesh m = tess::heightfield(nx, ny, cell, h);
  EXPECT_EQ(m.triangles.size(), static_cast<std::size_t>(2 * nx * ny));
  EXPECT_EQ(m.vertices.size(), static_cast<std::size_t>((nx + 1) * (ny + 1)));
  // Vertex (i, j) sits at x = -nx*cell/2 + i*cell, y likewise, z = h.
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const Eigen::Vector3d p = v(m, j * (nx + 1) + i);
      EXPECT_NEAR(p.x(), -1.0 + i * cell, 1e-6);
      EXPECT_NEAR(p.y(), -0.75 + j * cell, 1e-6);
      EXPECT_NEAR(p.z(), h[static_cast<std::size_t>(j * (nx + 1) + i)], 1e-6);
    }
  // Plane z = 0.2 x' + 0.4 y' (per metre): area = planar area * |(-0.2, -0.4, 1)|.
  EXPECT_NEAR(m.area(), nx * ny * cell * cell * std::sqrt(1 + 0.04 + 0.16), 1e-4);
  for (const auto& t : m.triangles) EXPECT_GT(normal(m, t).z(), 0.0);
  EXPECT_NEAR(tess::maxSlopeDeg(m), std::atan(std::sqrt(0.2)) * 180 / kPi, 1e-3);
}

TEST(Tessellate, ProceduralTerrainIsDeterministicAndWithinItsSlope) {
  tess::TerrainRecipe r;
  r.seed = 7;
  r.amplitude = 4.0;
  r.wavelength = 30.0;
  r.max_slope_deg = 10.0;
  const auto a = tess::proceduralHeights(60, 50, 1.0, r);
  const auto b = tess::proceduralHeights(60, 50, 1.0, r);
  EXPECT_EQ(a, b);
  EXPECT_LE(tess::maxSlopeDeg(tess::heightfield(60, 50, 1.0, a)), 10.0 + 1e-6);
  r.seed = 8;
  EXPECT_NE(tess::proceduralHeights(60, 50, 1.0, r), a);
  // Not flat: some relief is left.
  const auto [lo, hi] = std::minmax_element(a.begin(), a.end());
  EXPECT_GT(*hi - *lo, 1.0);
}

TEST(Tessellate, MeshFilesThroughAssimp) {
  const TriangleMesh cube = tess::loadMeshFile(kData + "cube.obj");
  EXPECT_EQ(cube.triangles.size(), 12u);
  EXPECT_EQ(cube.vertices.size(), 8u);  // JoinIdenticalVertices
  EXPECT_NEAR(cube.area(), 6.0, 1e-6);
  EXPECT_NEAR(tess::signedVolume(cube), 1.0, 1e-6);
  const TriangleMesh tetra = tess::loadMeshFile(kData + "tetra.stl");
  EXPECT_EQ(tetra.triangles.size(), 4u);
  EXPECT_NEAR(tess::signedVolume(tetra), 1.0 / 6.0, 1e-6);
  const TriangleMesh square = tess::loadMeshFile(kData + "square.ply");
  EXPECT_EQ(square.triangles.size(), 2u);  // a quad, triangulated
  EXPECT_NEAR(square.area(), 6.0, 1e-6);
  // COLLADA, with its node transform applied (translate 10 0 1).
  const TriangleMesh dae = tess::loadMeshFile(kData + "square.dae");
  EXPECT_EQ(dae.triangles.size(), 2u);
  EXPECT_NEAR(dae.area(), 6.0, 1e-6);
  EXPECT_TRUE(dae.bounds().min().isApprox(Eigen::Vector3d(10, 0, 1), 1e-6)) << dae.bounds().min().transpose();
  EXPECT_THROW(tess::loadMeshFile(kData + "empty.obj"), std::runtime_error);
  EXPECT_THROW(tess::loadMeshFile(kData + "garbage.stl"), std::runtime_error);
  EXPECT_THROW(tess::loadMeshFile(kData + "no_such_file.obj"), std::runtime_error);
}

TEST(Tessellate, PlaceMeshScalesRotatesTranslates) {
  TriangleMesh m = tess::box({1, 1, 1});
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  tess::placeMesh(m, rz, {10, 0, 1}, {4, 2, 1});
  const Eigen::AlignedBox3d bb = m.bounds();  // 4 x 2 box turned 90 deg: 2 along x, 4 along y
  EXPECT_TRUE(bb.min().isApprox(Eigen::Vector3d(9, -2, 1), 1e-6));
  EXPECT_TRUE(bb.max().isApprox(Eigen::Vector3d(11, 2, 2), 1e-6));
  EXPECT_NEAR(tess::signedVolume(m), 8.0, 1e-5);
}

TEST(Tessellate, AppendOffsetsIndices) {
  TriangleMesh a = tess::box({1, 1, 1});
  const TriangleMesh b = tess::cylinder(1, 1, 8);
  const double area = a.area() + b.area();
  a.append(b);
  EXPECT_EQ(a.triangles.size(), 12u + 32u);
  EXPECT_EQ(a.vertices.size(), 8u + 18u);
  EXPECT_NEAR(a.area(), area, 1e-5);
  for (const auto& t : a.triangles) EXPECT_LT(t.maxCoeff(), static_cast<int>(a.vertices.size()));
  EXPECT_TRUE(TriangleMesh{}.bounds().isEmpty());
}

}  // namespace

TEST(Tessellate, HugeSizesAreRefusedNotOverflowed) {
  // Issue 17: (hi - lo) / max_edge beyond an int was undefined behaviour in breaks().
  EXPECT_THROW(tess::box(Eigen::Vector3d(3e10, 20, 1)), std::length_error);
  EXPECT_THROW(tess::cylinder(1, 1e13, 16), std::length_error);
  EXPECT_THROW(tess::ramp(2, 2, 1.1e13), std::length_error);
  EXPECT_THROW(tess::slab(Eigen::Vector2d(3e10, 2), 1, {}), std::length_error);
  EXPECT_NO_THROW(tess::box(Eigen::Vector3d(2000, 20, 1)));
}

}  // namespace explore
