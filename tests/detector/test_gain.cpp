// Gain: the supercover ray, the reference gain on analytic maps, and the fast
// GainEvaluator against the reference on random maps.
#include "detector/gain.hpp"

#include "synthetic_world.hpp"

#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <random>
#include <set>
#include <tuple>

namespace explore {
namespace {

using testing::setVoxel;

// Oracle: voxels whose closed unit cube around integer centre v meets the segment 0 -> d.
bool segmentTouchesVoxel(const Eigen::Vector3i& d, const Eigen::Vector3i& v) {
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double lo = v[i] - 0.5, hi = v[i] + 0.5;
    if (d[i] == 0) {
      if (0.0 < lo - 1e-12 || 0.0 > hi + 1e-12) return false;
      continue;
    }
    double a = lo / d[i], b = hi / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return t0 <= t1 + 1e-12;
}

TEST(Supercover, EqualsTheVoxelsTheSegmentTouches) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> u(-9, 9);
  for (int trial = 0; trial < 400; ++trial) {
    Eigen::Vector3i d(u(rng), u(rng), trial % 4 == 0 ? 0 : u(rng) / 3);
    if (trial < 20) d = Eigen::Vector3i(trial % 5, trial % 5, trial % 3);  // exact diagonals (ties)
    const auto ray = supercoverRay(d);
    std::set<std::tuple<int, int, int>> got;
    Eigen::Vector3i prev(0, 0, 0);
    for (const auto& v : ray) {
      got.insert({v.x(), v.y(), v.z()});
      EXPECT_LE((v - prev).cwiseAbs().maxCoeff(), 1);  // a connected chain
      prev = v;
    }
    EXPECT_EQ(got.size(), ray.size()) << "no voxel twice";
    std::set<std::tuple<int, int, int>> want;
    const Eigen::Vector3i lo = d.cwiseMin(Eigen::Vector3i::Zero()), hi = d.cwiseMax(Eigen::Vector3i::Zero());
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i v(x, y, z);
          if (v == Eigen::Vector3i::Zero() || v == d) continue;
          if (segmentTouchesVoxel(d, v)) want.insert({x, y, z});
        }
    EXPECT_EQ(got, want) << "d = " << d.transpose();
  }
}

TEST(Supercover, DiagonalTouchesBothSideVoxels) {
  const auto ray = supercoverRay(Eigen::Vector3i(2, 2, 0));
  // (1,0), (0,1), (1,1), (2,1), (1,2): the 45-degree line passes through corners.
  EXPECT_EQ(ray.size(), 5u);
}

GainParams params(double min_gain = 0) {
  GainParams p;
  p.radius = 2.0;
  p.z_minus = p.z_plus = 0.4;
  p.min_effective_gain = min_gain;
  p.fov_rule = "off";  // the analytic counts below are of the whole cylinder
  return p;
}

MapParams mapParams(double res = 0.3) {
  MapParams m;
  m.resolution = res;
  return m;
}

// Targets in voxel units: |d| * res <= r and |dz| * res <= band.
long analyticTargets(double res, double r, double band) {
  long n = 0;
  const int k = int(std::ceil(r / res)) + 1;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx)
        if ((dx * dx + dy * dy + dz * dz) * res * res <= r * r + 1e-9 && std::abs(dz) * res <= band + 1e-9) ++n;
  return n;
}

TEST(ReferenceGain, EmptyMapCountsTheWholeCylinder) {
  OccupancyMap map(mapParams());
  const auto p = params();
  const Eigen::Vector3d node(0.1, 0.2, 0.75);
  EXPECT_EQ(referenceCount(map, node, p), analyticTargets(0.3, 2.0, 0.4));
  GainEvaluator fast(p);
  EXPECT_EQ(fast.countVisibleUnknown(map, node), analyticTargets(0.3, 2.0, 0.4));
  EXPECT_EQ(long(fast.targetCount(0.3)), analyticTargets(0.3, 2.0, 0.4));
}

// z_minus and z_plus bound the band on either side of the node on their own (DSVP's
// kRangeZMinus and kRangeZPlus): 0.75 m below reaches three voxel layers at 0.3 m, 0.4 m
// above one. In voxel units: -z_minus <= dz * res <= z_plus.
TEST(ReferenceGain, TheBandBelowAndAboveTheNodeAreSetApart) {
  OccupancyMap map(mapParams());
  GainParams p = params();
  p.z_minus = 0.75;
  p.z_plus = 0.4;
  const Eigen::Vector3d node(0.1, 0.2, 0.75);
  long expected = 0;
  const int k = int(std::ceil(2.0 / 0.3)) + 1;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx)
        if ((dx * dx + dy * dy + dz * dz) * 0.09 <= 4.0 + 1e-9 && dz >= -2 && dz <= 1) ++expected;
  EXPECT_EQ(referenceCount(map, node, p), expected);
  EXPECT_EQ(GainEvaluator(p).countVisibleUnknown(map, node), expected);
  // Three layers of the cylinder against the symmetric band's one on either side.
  EXPECT_GT(expected, analyticTargets(0.3, 2.0, 0.4));
  // An occupied floor one layer below the node's voxel hides the layer under it.
  const auto& t = map.tree();
  const octomap::OcTreeKey c = t.coordToKey(node.x(), node.y(), node.z());
  for (int dy = -8; dy <= 8; ++dy)
    for (int dx = -8; dx <= 8; ++dx)
      map.tree().updateNode(octomap::OcTreeKey(c[0] + dx, c[1] + dy, c[2] - 1), true);
  const long with_floor = referenceCount(map, node, p);
  EXPECT_EQ(GainEvaluator(p).countVisibleUnknown(map, node), with_floor);
  EXPECT_LT(with_floor, analyticTargets(0.3, 2.0, 0.4));
}

// Targets with the field-of-view test written out (tan 15 deg = 0.2679...).
long analyticFovTargets(double res, double r, double band, bool symmetric) {
  long n = 0;
  const int k = int(std::ceil(r / res)) + 1;
  const double t = std::tan(15.0 * M_PI / 180.0);
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = -k; dx <= k; ++dx) {
        if ((dx * dx + dy * dy + dz * dz) * res * res > r * r + 1e-9 || std::abs(dz) * res > band + 1e-9) continue;
        const double h = std::hypot(dx, dy) * res * t, z = dz * res;
        if (symmetric ? std::abs(z) < h : z < h) ++n;
      }
  return n;
}

TEST(ReferenceGain, FieldOfViewRules) {
  OccupancyMap map(mapParams());
  const Eigen::Vector3d node(0.1, 0.2, 0.75);
  GainParams code = params();
  code.fov_rule = "code";
  GainParams sym = params();
  sym.fov_rule = "symmetric";
  const long n_code = analyticFovTargets(0.3, 2.0, 0.4, false);
  const long n_sym = analyticFovTargets(0.3, 2.0, 0.4, true);
  EXPECT_EQ(referenceCount(map, node, code), n_code);
  EXPECT_EQ(referenceCount(map, node, sym), n_sym);
  EXPECT_EQ(GainEvaluator(code).countVisibleUnknown(map, node), n_code);
  EXPECT_EQ(GainEvaluator(sym).countVisibleUnknown(map, node), n_sym);
  // DSVP's code drops only voxels above the node close to it; the evident intent
  // drops those below too; no rule keeps all.
  EXPECT_LT(n_sym, n_code);
  EXPECT_LT(n_code, analyticTargets(0.3, 2.0, 0.4));
}

TEST(ReferenceGain, WindowClipsTheCountedVoxels) {
  OccupancyMap map(mapParams());
  const Eigen::Vector3d node(0.1, 0.2, 0.75);
  const auto& t = map.tree();
  const octomap::OcTreeKey c = t.coordToKey(node.x(), node.y(), node.z());
  const double cx = t.keyToCoord(c[0]);
  GainWindow w;
  w.lo = Eigen::Vector3d(cx - 1e-6, -100, -100);  // the node's column and everything at larger x
  const GainParams p = params();
  long expected = 0;
  const int k = int(std::ceil(2.0 / 0.3)) + 1;
  for (int dz = -k; dz <= k; ++dz)
    for (int dy = -k; dy <= k; ++dy)
      for (int dx = 0; dx <= k; ++dx)
        if ((dx * dx + dy * dy + dz * dz) * 0.09 <= 4.0 + 1e-9 && std::abs(dz) * 0.3 <= 0.4 + 1e-9) ++expected;
  EXPECT_EQ(referenceCount(map, node, p, &w), expected);
  GainEvaluator fast(p);
  fast.setWindow(w);
  EXPECT_EQ(fast.countVisibleUnknown(map, node), expected);
  fast.prepare(map, {-3, -3, 0}, {3, 3, 2});
  EXPECT_EQ(fast.countVisibleUnknown(map, node), expected);
  GainParams no_clip = p;
  no_clip.clip_to_window = false;
  EXPECT_EQ(referenceCount(map, node, no_clip, &w), analyticTargets(0.3, 2.0, 0.4));
  fast.clearWindow();
  EXPECT_EQ(fast.countVisibleUnknown(map, node), analyticTargets(0.3, 2.0, 0.4));
}

TEST(ReferenceGain, OccupiedShellHidesEverything) {
  OccupancyMap map(mapParams());
  const auto& t = map.tree();
  const octomap::OcTreeKey c = t.coordToKey(0.1, 0.1, 0.75);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if (!dx && !dy && !dz) continue;
        octomap::OcTreeKey k(c[0] + dx, c[1] + dy, c[2] + dz);
        map.tree().setNodeValue(k, t.getClampingThresMaxLog(), true);
      }
  map.tree().updateInnerOccupancy();
  // Only the node's own voxel (unknown, nothing in between) remains.
  EXPECT_EQ(referenceCount(map, {0.1, 0.1, 0.75}, params()), 1);
  GainEvaluator fast(params());
  EXPECT_EQ(fast.countVisibleUnknown(map, {0.1, 0.1, 0.75}), 1);
}

TEST(ReferenceGain, WallHidesTheFarSide) {
  OccupancyMap map(mapParams(0.25));  // binary-exact resolution: analytic counts
  // Wall: the voxel plane x in [0.5, 0.75) (centres x = 0.625), all y and z.
  for (double y = -3; y < 3; y += 0.25)
    for (double z = -1; z < 2; z += 0.25) setVoxel(map, {0.6, y + 0.1, z + 0.1}, true);
  map.tree().updateInnerOccupancy();
  const Eigen::Vector3d node(0.1, 0.1, 0.6);  // voxel centre (0.125, 0.125, 0.625)
  long n_near = 0;
  const double r = 2.0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -9; dy <= 9; ++dy)
      for (int dx = -9; dx <= 1; ++dx)  // dx = 2 is the wall; beyond it is hidden
        if ((dx * dx + dy * dy + dz * dz) * 0.0625 <= r * r + 1e-9 && dx <= 1) ++n_near;
  EXPECT_EQ(referenceCount(map, node, params()), n_near);
  GainEvaluator fast(params());
  EXPECT_EQ(fast.countVisibleUnknown(map, node), n_near);
}

TEST(ReferenceGain, ThresholdAndVolume) {
  OccupancyMap map(mapParams());
  const long n = analyticTargets(0.3, 2.0, 0.4);
  EXPECT_DOUBLE_EQ(referenceGain(map, {0, 0, 1}, params(double(n))), n * 0.027);
  EXPECT_DOUBLE_EQ(referenceGain(map, {0, 0, 1}, params(double(n + 1))), 0.0);
  GainEvaluator fast(params(double(n)));
  EXPECT_DOUBLE_EQ(fast.gain(map, {0, 0, 1}), n * 0.027);
}

// Random map: a block of random occupied / free / unknown voxels plus large free
// cubes that the octree prunes into big leaves.
void randomMap(OccupancyMap& map, std::mt19937& rng, double p_occ, double p_free) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double res = map.resolution();
  for (double z = -0.6; z < 2.4; z += res)
    for (double y = -6; y < 6; y += res)
      for (double x = -6; x < 6; x += res) {
        const double r = u(rng);
        if (r < p_occ)
          setVoxel(map, {x + 0.01, y + 0.01, z + 0.01}, true);
        else if (r < p_occ + p_free)
          setVoxel(map, {x + 0.01, y + 0.01, z + 0.01}, false);
      }
  // An aligned 16^3 free cube (prunes into one leaf of depth 12).
  const double s = 16 * res;
  for (double z = 0; z < s; z += res)
    for (double y = 0; y < s; y += res)
      for (double x = 0; x < s; x += res) setVoxel(map, {x + 0.01, y + 0.01, z + 0.01}, false);
  map.tree().updateInnerOccupancy();
  map.tree().prune();
}

TEST(GainEvaluator, EqualsReferenceOnRandomMaps) {
  std::mt19937 rng(42);
  const double resolutions[] = {0.3, 0.35, 0.25};
  int checked = 0, nonzero = 0;
  for (int m = 0; m < 6; ++m) {
    OccupancyMap map(mapParams(resolutions[m % 3]));
    randomMap(map, rng, 0.02 + 0.03 * (m % 3), 0.3 + 0.1 * m);
    GainParams p;
    p.radius = m % 2 ? 5.0 : 3.0;
    p.z_plus = 0.4;
    p.z_minus = m % 2 ? 0.75 : 0.4;  // the multi-level file's band down to the ground too
    p.min_effective_gain = 10;
    p.fov_rule = m % 3 == 0 ? "code" : (m % 3 == 1 ? "symmetric" : "off");
    GainEvaluator fast(p);
    // Half of the maps with a window that cuts through the nodes' neighbourhoods.
    GainWindow w;
    w.lo = Eigen::Vector3d(-3.3, -5.1, -0.3);
    w.hi = Eigen::Vector3d(4.05, 2.2, 2.0);
    const bool clip = m >= 3;
    if (clip) fast.setWindow(w);
    // The prepared box covers part of the nodes: both the dense and the octree path run.
    fast.prepare(map, {-4, -4, -0.5}, {3, 3, 2.0});
    std::uniform_real_distribution<double> ux(-7, 7), uz(-0.8, 2.6);
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d node(ux(rng), ux(rng), uz(rng));
      const long ref = referenceCount(map, node, p, clip ? &w : nullptr);
      ASSERT_EQ(fast.countVisibleUnknown(map, node), ref) << "map " << m << " node " << node.transpose();
      ASSERT_DOUBLE_EQ(fast.gain(map, node), referenceGain(map, node, p, clip ? &w : nullptr));
      ++checked;
      nonzero += ref > 0;
    }
    EXPECT_GT(fast.chunksFilled(), 0);
    // Without a prepared box (octree path only) the result is the same.
    GainEvaluator plain(p);
    if (clip) plain.setWindow(w);
    const Eigen::Vector3d node(0.5, 0.5, 0.9);
    EXPECT_EQ(plain.countVisibleUnknown(map, node), referenceCount(map, node, p, clip ? &w : nullptr));
  }
  EXPECT_EQ(checked, 240);
  EXPECT_GT(nonzero, 100);  // the comparison is not trivially 0 == 0
}

// Records a hit in each voxel of `points` (a scan whose rays start in the voxel they end
// in: nothing else is touched) and then sets those voxels free, as the rays passing
// beside a thin wall vote its voxels free after they held its hits.
void hitThenFree(OccupancyMap& map, const std::vector<Eigen::Vector3d>& points) {
  for (const Eigen::Vector3d& p : points) {
    Scan s;
    s.sensor_pose.position = p + Eigen::Vector3d(0.001, 0.001, 0.001);
    ScanRay r;
    r.hit = true;
    r.p_world = p.cast<float>();
    r.range = 0.002f;
    s.rays.push_back(r);
    map.insertScan(s);
    setVoxel(map, p, false);
  }
  map.tree().updateInnerOccupancy();
}

MapParams recording(double res) {
  MapParams m = mapParams(res);
  m.record_hits = true;
  return m;
}

// gain.hits_occlude: a free voxel that held a hit hides what lies behind it, like an
// occupied one; off, the gain sees through it (as DSVP). Every other query reads it free.
TEST(ReferenceGain, AWallThatHeldHitsHidesTheFarSideWhenHitsOcclude) {
  OccupancyMap map(recording(0.25));
  std::vector<Eigen::Vector3d> wall;  // the voxel plane x in [0.5, 0.75), as WallHidesTheFarSide
  for (double y = -3; y < 3; y += 0.25)
    for (double z = -1; z < 2; z += 0.25) wall.emplace_back(0.6, y + 0.1, z + 0.1);
  hitThenFree(map, wall);
  ASSERT_NE(map.hits(), nullptr);
  const Eigen::Vector3d node(0.1, 0.1, 0.6);
  long n_near = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -9; dy <= 9; ++dy)
      for (int dx = -9; dx <= 1; ++dx)
        if ((dx * dx + dy * dy + dz * dz) * 0.0625 <= 4.0 + 1e-9) ++n_near;
  GainParams p = params();
  EXPECT_GT(referenceCount(map, node, p), n_near);  // seen through the free wall
  p.hits_occlude = true;
  EXPECT_EQ(referenceCount(map, node, p), n_near);
  GainEvaluator fast(p), plain(p);
  fast.prepare(map, {-2, -2, 0}, {2, 2, 1});
  EXPECT_EQ(fast.countVisibleUnknown(map, node), n_near);
  EXPECT_EQ(plain.countVisibleUnknown(map, node), n_near);  // octree path
  // The wall's voxels are free for the state, line-of-sight and line-free queries.
  for (const Eigen::Vector3d& w : {wall[0], wall[100]}) {
    EXPECT_EQ(fast.state(map, w), CellState::Free);
    EXPECT_EQ(fast.state(map, w), map.state(w));
  }
  // A line through the wall, its other voxels free: line of sight and free (the box
  // sweep of the edge check reads the map as DSVP's does).
  const Eigen::Vector3d a(0.375, 0.125, 0.625), b(0.875, 0.125, 0.625);
  setVoxel(map, a, false);
  setVoxel(map, b, false);
  setVoxel(map, {1.125, 0.125, 0.625}, false);
  fast.prepare(map, {-2, -2, 0}, {2, 2, 1});
  EXPECT_TRUE(map.lineOfSight(a, b));
  EXPECT_TRUE(fast.lineOfSight(map, a, b));
  EXPECT_TRUE(fast.lineFree(map, a, b));
  EXPECT_TRUE(plain.lineFree(map, a, b));
}

TEST(GainEvaluator, EqualsReferenceOnRandomMapsWhenHitsOcclude) {
  std::mt19937 rng(7);
  int checked = 0, differs = 0;
  for (int m = 0; m < 3; ++m) {
    const double res = m == 1 ? 0.35 : 0.3;
    OccupancyMap map(recording(res));
    randomMap(map, rng, 0.02, 0.4);
    // Hits in a random tenth of the voxels, then voted free.
    std::vector<Eigen::Vector3d> hit;
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (double z = -0.6; z < 2.4; z += res)
      for (double y = -6; y < 6; y += res)
        for (double x = -6; x < 6; x += res)
          if (u(rng) < 0.1) hit.emplace_back(x + 0.01, y + 0.01, z + 0.01);
    hitThenFree(map, hit);
    GainParams p;
    p.radius = 3.0;
    p.hits_occlude = true;
    GainParams off = p;
    off.hits_occlude = false;
    GainEvaluator fast(p);
    fast.prepare(map, {-4, -4, -0.5}, {3, 3, 2.0});
    std::uniform_real_distribution<double> ux(-6, 6), uz(-0.5, 2.3);
    for (int i = 0; i < 30; ++i) {
      const Eigen::Vector3d node(ux(rng), ux(rng), uz(rng));
      const long ref = referenceCount(map, node, p);
      ASSERT_EQ(fast.countVisibleUnknown(map, node), ref) << "map " << m << " node " << node.transpose();
      differs += ref != referenceCount(map, node, off);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 90);
  EXPECT_GT(differs, 30);  // the hits change most counts: the comparison is not of equal maps
}

TEST(GainEvaluator, RePrepareSeesMapChanges) {
  OccupancyMap map(mapParams());
  GainParams p = params();
  GainEvaluator fast(p);
  const Eigen::Vector3d node(0.1, 0.1, 0.75);
  fast.prepare(map, {-3, -3, 0}, {3, 3, 2});
  const long before = fast.countVisibleUnknown(map, node);
  for (double y = -3; y < 3; y += 0.3)
    for (double z = 0; z < 2; z += 0.3) setVoxel(map, {0.5, y + 0.01, z + 0.01}, true);
  map.tree().updateInnerOccupancy();
  fast.prepare(map, {-3, -3, 0}, {3, 3, 2});
  const long after = fast.countVisibleUnknown(map, node);
  EXPECT_LT(after, before);
  EXPECT_EQ(after, referenceCount(map, node, p));
}

}  // namespace
}  // namespace explore

namespace explore {
namespace {

// The cached state / line of sight (DSVP's biased sampling) against OccupancyMap's.
TEST(GainEvaluator, StateAndLineOfSightEqualTheMap) {
  std::mt19937 rng(5);
  int blocked = 0, clear = 0, states[3] = {0, 0, 0};
  for (int m = 0; m < 3; ++m) {
    OccupancyMap map(mapParams(m == 1 ? 0.35 : 0.3));
    randomMap(map, rng, 0.01 + 0.01 * m, 0.5);
    GainEvaluator fast(params());
    // Box over part of the map: segments run inside, across and outside it.
    fast.prepare(map, {-3, -3, 0}, {2, 2, 1.5});
    std::uniform_real_distribution<double> ux(-7, 7), uz(-0.8, 2.6);
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3d a(ux(rng), ux(rng), uz(rng));
      Eigen::Vector3d b(ux(rng), ux(rng), uz(rng));
      if (i % 2) b = a + 0.5 * (b - a);  // shorter segments too
      const CellState s = map.state(a);
      ASSERT_EQ(fast.state(map, a), s) << a.transpose();
      ++states[int(s)];
      const bool los = map.lineOfSight(a, b);
      ASSERT_EQ(fast.lineOfSight(map, a, b), los) << a.transpose() << " -> " << b.transpose();
      (los ? clear : blocked) += 1;
    }
    // Without a prepared box: the octree path.
    GainEvaluator plain(params());
    const Eigen::Vector3d a(0.5, 0.5, 0.9), b(-4, 3, 1.2);
    EXPECT_EQ(plain.lineOfSight(map, a, b), map.lineOfSight(a, b));
    EXPECT_EQ(plain.state(map, a), map.state(a));
  }
  EXPECT_GT(blocked, 100);
  EXPECT_GT(clear, 100);
  EXPECT_GT(states[0], 50);
  EXPECT_GT(states[1], 50);
  EXPECT_GT(states[2], 5);
}

// lineFree against octomap's own key list (computeRayKeys: start included, end
// excluded), every key known free; and the box sweep on a hand-built corridor.
TEST(GainEvaluator, LineFreeEqualsComputeRayKeys) {
  std::mt19937 rng(9);
  int free_lines = 0, not_free = 0;
  for (int m = 0; m < 2; ++m) {
    OccupancyMap map(mapParams(0.3));
    randomMap(map, rng, 0.01, 0.9 - 0.3 * m);
    GainEvaluator fast(params());
    fast.prepare(map, {-3, -3, 0}, {2, 2, 1.5});
    std::uniform_real_distribution<double> ux(-5, 5), uz(-0.5, 2.3);
    for (int i = 0; i < 400; ++i) {
      const Eigen::Vector3d a(ux(rng), ux(rng), uz(rng));
      const Eigen::Vector3d b = a + Eigen::Vector3d(ux(rng), ux(rng), uz(rng) - 1.0) * 0.3;
      octomap::KeyRay ray;
      const auto& t = map.tree();
      ASSERT_TRUE(t.computeRayKeys(octomap::point3d(float(a.x()), float(a.y()), float(a.z())),
                                   octomap::point3d(float(b.x()), float(b.y()), float(b.z())), ray));
      bool expect = true;
      for (const octomap::OcTreeKey& k : ray) {
        const octomap::OcTreeNode* n = t.search(k);
        if (n == nullptr || t.isNodeOccupied(n)) expect = false;
      }
      ASSERT_EQ(fast.lineFree(map, a, b), expect) << a.transpose() << " -> " << b.transpose();
      (expect ? free_lines : not_free) += 1;
    }
  }
  EXPECT_GT(free_lines, 50);
  EXPECT_GT(not_free, 50);
}

TEST(GainEvaluator, BoxSweepNeedsKnownFreeAirAroundTheEdge) {
  OccupancyMap map(mapParams(0.3));
  // Known free air 0.3..1.5 m over x in [-1, 4], |y| < 1.
  for (double x = -1; x < 4; x += 0.3)
    for (double y = -1; y < 1; y += 0.3)
      for (double z = 0.3; z < 1.5; z += 0.3) setVoxel(map, {x + 0.01, y + 0.01, z + 0.01}, false);
  map.tree().updateInnerOccupancy();
  GainEvaluator g(params());
  const Eigen::Vector3d box(0.5, 0.5, 0.4), a(0.0, -0.15, 0.75), b(2.0, -0.15, 0.75);
  EXPECT_TRUE(g.boxSweepFree(map, a, b, box));
  // The line alone stays free when a voxel beside it becomes unknown; the box does not.
  map.tree().deleteNode(map.tree().coordToKey(1.0, 0.25, 0.75));
  EXPECT_TRUE(g.lineFree(map, a, b));
  EXPECT_FALSE(g.boxSweepFree(map, a, b, box));
  // An occupied voxel in the box blocks it too; a narrower box passes beside it.
  setVoxel(map, {1.0, 0.25, 0.75}, true);
  map.tree().updateInnerOccupancy();
  EXPECT_FALSE(g.boxSweepFree(map, a, b, box));
  EXPECT_TRUE(g.boxSweepFree(map, a, b, Eigen::Vector3d(0.1, 0.1, 0.1)));
}

}  // namespace
}  // namespace explore
