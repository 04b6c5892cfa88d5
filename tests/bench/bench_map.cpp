// Map benchmarks: one scan's insertion (insertPointCloud vs the fast path) and the
// LocalView build, in garage-, corridor- and forest-like scenes built from boxes.
#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <memory>
#include <map>
#include <random>

#include "detector/local_view.hpp"
#include "detector/map.hpp"
#include "sim/background_worker.hpp"
#include "sim/config.hpp"
#include "sim/lidar.hpp"
#include "sim/world.hpp"
#include "../detector/synthetic_scan.hpp"

namespace explore {
namespace {

using testing::Box;

struct Scene {
  std::vector<Box> boxes;
  double resolution;
  std::vector<Eigen::Vector3d> path;  // sensor positions: prior scans, then the benchmarked one
};

// Garage-like: a 60 x 60 m open deck, 2.8 m ceiling, 0.6 m pillars every 8 m, a few cars.
Scene garage() {
  Scene s;
  s.resolution = 0.35;
  s.boxes.push_back({{-31, -31, -0.3}, {31, 31, 0}});
  s.boxes.push_back({{-31, -31, 2.8}, {31, 31, 3.1}});
  s.boxes.push_back({{-31, -31, 0}, {-30, 31, 2.8}});
  s.boxes.push_back({{30, -31, 0}, {31, 31, 2.8}});
  s.boxes.push_back({{-30, -31, 0}, {30, -30, 2.8}});
  s.boxes.push_back({{-30, 30, 0}, {30, 31, 2.8}});
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) s.boxes.push_back({{8 * i - 0.3, 8 * j + 3.7, 0}, {8 * i + 0.3, 8 * j + 4.3, 2.8}});
  for (int i = -3; i < 3; ++i) s.boxes.push_back({{8.0 * i + 2, -6, 0}, {8.0 * i + 4, -1.5, 1.5}});
  for (double x = -6; x <= 0.01; x += 1.5) s.path.push_back({x, 1.0, 0.75});
  return s;
}

// Corridor-like: a 2.5 m wide corridor ring with side rooms, 2.7 m ceiling.
Scene corridor() {
  Scene s;
  s.resolution = 0.3;
  s.boxes.push_back({{-30, -30, -0.3}, {30, 30, 0}});
  s.boxes.push_back({{-30, -30, 2.7}, {30, 30, 3.0}});
  s.boxes.push_back({{-30, -1.25 - 0.2, 0}, {30, -1.25, 2.7}});  // corridor walls along x
  s.boxes.push_back({{-30, 1.25, 0}, {-1, 1.45, 2.7}});            // with a door gap at x in [-1, 0]
  s.boxes.push_back({{0, 1.25, 0}, {30, 1.45, 2.7}});
  s.boxes.push_back({{-30, 6, 0}, {30, 6.2, 2.7}});                // rooms' back wall
  for (double x = -20; x <= 20; x += 5) s.boxes.push_back({{x, 1.45, 0}, {x + 0.2, 6, 2.7}});
  for (double x = -6; x <= 0.01; x += 1.5) s.path.push_back({x, 0.0, 0.75});
  return s;
}

// Forest-like: open sky, 0.3-0.6 m trunks on a 4 m jittered grid, flat ground.
Scene forest() {
  Scene s;
  s.resolution = 0.35;
  s.boxes.push_back({{-60, -60, -0.3}, {60, 60, 0}});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> j(-1.5, 1.5), r(0.15, 0.3);
  for (int i = -12; i <= 12; ++i)
    for (int k = -12; k <= 12; ++k) {
      const double cx = 4 * i + j(rng), cy = 4 * k + j(rng), rr = r(rng);
      if (std::abs(cy - 1.0) < 1.0 && std::abs(cx) < 8) continue;  // keep the path clear
      s.boxes.push_back({{cx - rr, cy - rr, 0}, {cx + rr, cy + rr, 8}});
    }
  for (double x = -6; x <= 0.01; x += 1.5) s.path.push_back({x, 1.0, 0.75});
  return s;
}

Scene scene(int i) { return i == 0 ? garage() : i == 1 ? corridor() : forest(); }
const char* kNames[] = {"garage", "corridor", "forest"};

Scan scanAt(const Scene& s, const Eigen::Vector3d& p) {
  Pose pose;
  pose.position = p;
  return testing::syntheticScan(s.boxes, pose);  // 16 x 350 rays, VLP-16 pattern
}

// One scan into a map that already holds the earlier scans of the path (steady state).
void BM_Insert(benchmark::State& state) {
  const Scene s = scene(int(state.range(0)));
  const bool fast = state.range(1) != 0;
  MapParams mp;
  mp.resolution = s.resolution;
  OccupancyMap prior(mp);
  for (std::size_t i = 0; i + 1 < s.path.size(); ++i) prior.insertScanReference(scanAt(s, s.path[i]));
  const Scan scan = scanAt(s, s.path.back());
  OccupancyMap m(mp);
  std::unique_ptr<octomap::OcTree> old;
  for (auto _ : state) {
    state.PauseTiming();
    // Fresh copy of the prior map; the replaced tree is freed here, not in the timed part.
    old = std::make_unique<octomap::OcTree>(prior.tree());
    m.tree().swapContent(*old);
    old.reset();
    state.ResumeTiming();
    if (fast)
      m.insertScanFast(scan);
    else
      m.insertScanReference(scan);
    benchmark::ClobberMemory();
  }
  state.SetLabel(std::string(kNames[state.range(0)]) + (fast ? " fast" : " insertPointCloud"));
}
// The machine is shared: report the minimum over repetitions too (least disturbed).
double minOf(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

BENCHMARK(BM_Insert)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);

// LocalView over a 40 x 40 m area around the end of the path.
void BM_LocalViewBuild(benchmark::State& state) {
  const Scene s = scene(int(state.range(0)));
  MapParams mp;
  mp.resolution = state.range(1) / 100.0;
  OccupancyMap m(mp);
  // A well explored map: scans on a 4 m grid over the whole area.
  for (double x = -18; x <= 18; x += 4)
    for (double y = -18; y <= 18; y += 4) {
      const Eigen::Vector3d p(x, y + 0.3, 0.75);
      bool inside = false;  // skip poses inside an obstacle
      for (const Box& b : s.boxes)
        inside |= (p.array() > b.lo.array()).all() && (p.array() < b.hi.array()).all();
      if (!inside) m.insertScan(scanAt(s, p));
    }
  m.tree().prune();
  LocalView v;
  const Eigen::Vector2d c(0.0, 0.0);
  Rect area;
  area.min = c - Eigen::Vector2d(20, 20);
  area.max = c + Eigen::Vector2d(20, 20);
  for (auto _ : state) {
    v.build(m, area, 0.0);
    benchmark::DoNotOptimize(v.cell(c.x(), c.y()));
  }
  state.counters["leaves"] = double(m.tree().getNumLeafNodes());
  state.SetLabel(std::string(kNames[state.range(0)]) + " 40x40 m");
}
BENCHMARK(BM_LocalViewBuild)
    ->ArgsProduct({{0, 1, 2}, {30, 35}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);

// ---- The project's worlds (worlds/*.yaml), scanned by the Embree VLP-16 -------------

struct RealWorld {
  World world;
  std::unique_ptr<RayScene> scene;
  LidarParams lidar;
  MapParams map;
  std::vector<Pose> poses;  // sensor poses near the start on the start's level, nearest first
};

const char* kWorlds[] = {"garage", "corridor", "forest"};

RealWorld& realWorld(int i) {
  static std::map<int, std::unique_ptr<RealWorld>> cache;
  auto& slot = cache[i];
  if (slot) return *slot;
  slot = std::make_unique<RealWorld>();
  RealWorld& w = *slot;
  w.world = loadWorld(kWorlds[i]);
  const Config cfg = loadRunConfig(w.world.profile, "ada", {}, {});
  w.map = cfg.map;
  w.scene = std::make_unique<RayScene>(w.world);  // as the episode traces it
  w.lidar = cfg.lidar;
  // Candidate poses on a 3 m grid within 12 m of the start: ground 0.75 m below on
  // roughly the start's level, nothing within 0.6 m around.
  const Eigen::Vector3d s = w.world.start.position + Eigen::Vector3d(0, 0, 0.75);
  std::vector<std::pair<double, Pose>> cand;
  for (double dx = -12; dx <= 12; dx += 3)
    for (double dy = -12; dy <= 12; dy += 3) {
      Pose p = w.world.start;
      p.position = s + Eigen::Vector3d(dx, dy, 0);
      const Eigen::Vector3f o = p.position.cast<float>();
      const float down = w.scene->cast(o, Eigen::Vector3f(0, 0, -1), 0.0f, 3.0f);
      if (!(down > 0.5f && down < 1.0f)) continue;
      bool clear = true;
      for (int a = 0; a < 8 && clear; ++a) {
        const Eigen::Vector3f d(std::cos(a * M_PI / 4), std::sin(a * M_PI / 4), 0);
        clear = w.scene->cast(o, d, 0.0f, 0.6f) > 0.6f && w.scene->cast(o - Eigen::Vector3f(0, 0, 0.5f), d, 0.0f, 0.6f) > 0.6f;
      }
      if (clear) cand.emplace_back(std::hypot(dx, dy), p);
    }
  std::stable_sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& c : cand) w.poses.push_back(c.second);
  return w;
}

// One default scan (16 x 350 rays) at the start, into a map holding the scans of the
// four nearest other poses (steady state: most of what the scan sees is known).
void BM_InsertWorld(benchmark::State& state) {
  RealWorld& w = realWorld(int(state.range(0)));
  const bool fast = state.range(1) != 0;
  const int threads = int(state.range(2));
  Lidar lidar(*w.scene, w.lidar, 1);  // fresh seed: every repetition sees the same scans
  OccupancyMap prior(w.map);
  for (std::size_t i = 1; i < std::min<std::size_t>(5, w.poses.size()); ++i)
    prior.insertScanReference(lidar.scan(w.poses[i], 0.0));
  const Scan scan = lidar.scan(w.poses.at(0), 0.0);
  OccupancyMap m(w.map);
  m.setThreads(threads);
  std::unique_ptr<octomap::OcTree> old;
  for (auto _ : state) {
    state.PauseTiming();
    old = std::make_unique<octomap::OcTree>(prior.tree());
    m.tree().swapContent(*old);
    old.reset();
    state.ResumeTiming();
    if (fast)
      m.insertScanFast(scan);
    else
      m.insertScanReference(scan);
    benchmark::ClobberMemory();
  }
  state.counters["rays"] = double(scan.rays.size());
  state.SetLabel(std::string(kWorlds[state.range(0)]) +
                 (fast ? " fast, " + std::to_string(threads) + " thread(s)" : " insertPointCloud"));
}

// The insertion as a run meets it: the scans of the poses near the start in turn into
// one map that has seen two laps of them (so most of what a scan clears is free at
// clamp_min), with the clamped voxels' updates dropped (arg 1: map.skip_clamped, the
// default) or applied (arg 0). Both give the same tree (OccupancyMap test
// FastInsertEqualsInsertPointCloudOnRepeatedScans); the sequence is the same for both.
void BM_InsertSteadyWorld(benchmark::State& state) {
  RealWorld& w = realWorld(int(state.range(0)));
  MapParams mp = w.map;
  mp.skip_clamped = state.range(1) != 0;
  Lidar lidar(*w.scene, w.lidar, 1);
  const std::size_t poses = std::min<std::size_t>(12, w.poses.size());
  std::vector<Scan> scans;
  for (std::size_t k = 0; k < poses; ++k) scans.push_back(lidar.scan(w.poses[k], 0.2 * double(k)));
  OccupancyMap m(mp);
  for (int lap = 0; lap < 2; ++lap)
    for (const Scan& s : scans) m.insertScan(s);
  std::size_t k = 0;
  for (auto _ : state) {
    m.insertScan(scans[k]);
    k = (k + 1) % scans.size();
    benchmark::ClobberMemory();
  }
  state.counters["leaves"] = double(m.tree().getNumLeafNodes());
  state.SetLabel(std::string(kWorlds[state.range(0)]) + (mp.skip_clamped ? " clamped skipped" : " all updates"));
}

// LocalView over 40 x 40 m around the start, from the scans of every candidate pose.
void BM_LocalViewWorld(benchmark::State& state) {
  RealWorld& w = realWorld(int(state.range(0)));
  Lidar lidar(*w.scene, w.lidar, 1);
  OccupancyMap m(w.map);
  for (const Pose& p : w.poses) m.insertScan(lidar.scan(p, 0.0));
  m.tree().prune();
  LocalView v;
  const Eigen::Vector2d c = w.world.start.position.head<2>();
  Rect area;
  area.min = c - Eigen::Vector2d(20, 20);
  area.max = c + Eigen::Vector2d(20, 20);
  for (auto _ : state) {
    v.build(m, area, w.world.start.position.z());
    benchmark::DoNotOptimize(v.cell(c.x(), c.y()));
  }
  int known = 0;
  for (int iy = 0; iy < v.ny(); ++iy)
    for (int ix = 0; ix < v.nx(); ++ix) known += v.at(ix, iy).known;
  state.counters["scans"] = double(w.poses.size());
  state.counters["known_cells"] = known;
  state.counters["leaves"] = double(m.tree().getNumLeafNodes());
  state.SetLabel(std::string(kWorlds[state.range(0)]) + " 40x40 m");
}

// The episode's sense stage over 8 scans (the poses near the start in turn): each LiDAR
// scan, then its insertion, either in line (arg 0: one thread) or on the mapper beside
// the next scan (arg 1: as runs with 2+ threads do, joined before the next insertion).
void BM_ScanAndMapWorld(benchmark::State& state) {
  RealWorld& w = realWorld(int(state.range(0)));
  const bool beside = state.range(1) != 0;
  const std::size_t poses = std::min<std::size_t>(5, w.poses.size());
  Lidar lidar(*w.scene, w.lidar, 1);
  std::unique_ptr<OccupancyMap> m;
  Scan scans[2];
  BackgroundWorker mapper(beside);  // one thread for all iterations, as in a run
  for (auto _ : state) {
    state.PauseTiming();
    m = std::make_unique<OccupancyMap>(w.map);
    state.ResumeTiming();
    for (int k = 0; k < 8; ++k) {
      lidar.scan(w.poses[std::size_t(k) % poses], 0.2 * k, scans[k % 2]);
      mapper.wait();
      mapper.submit([&m, &scans, k] { m->insertScan(scans[k % 2]); });
    }
    mapper.wait();
    benchmark::DoNotOptimize(m->knownVolume());
  }
  state.SetLabel(std::string(kWorlds[state.range(0)]) + (beside ? " insertion beside the scans" : " in line"));
}

// The view of each planning cycle as the robot moves: a scan at the next pose near the
// start goes into the map (not timed), then the view is built over 40 x 40 m around that
// pose, in full (arg 0) or from the last build's unchanged columns (arg 1,
// terrain.incremental). Both build the same view (LocalView.IncrementalBuildMatchesARebuild).
void BM_LocalViewUpdateWorld(benchmark::State& state) {
  RealWorld& w = realWorld(int(state.range(0)));
  TerrainParams tp;
  tp.incremental = state.range(1) != 0;
  Lidar lidar(*w.scene, w.lidar, 1);
  OccupancyMap m(w.map);
  const std::size_t poses = std::min<std::size_t>(12, w.poses.size());
  std::vector<Scan> scans;
  for (std::size_t k = 0; k < 3 * poses; ++k) scans.push_back(lidar.scan(w.poses[k % poses], 0.2 * double(k)));
  for (std::size_t k = 0; k < poses; ++k) m.insertScan(scans[k]);  // the first lap: what is near is known
  LocalView v(tp);
  std::size_t k = poses;
  for (auto _ : state) {
    state.PauseTiming();
    if (k == scans.size()) k = poses;
    m.insertScan(scans[k]);
    const Eigen::Vector2d c = scans[k].sensor_pose.position.head<2>();
    ++k;
    Rect area;
    area.min = c - Eigen::Vector2d(20, 20);
    area.max = c + Eigen::Vector2d(20, 20);
    state.ResumeTiming();
    v.build(m, area, w.world.start.position.z(), c);
    benchmark::DoNotOptimize(v.cell(c.x(), c.y()));
  }
  const LocalView::BuildStats& b = v.buildStats();
  state.counters["tiles_filled_share"] = b.tiles_total > 0 ? double(b.tiles_filled) / double(b.tiles_total) : 1.0;
  state.SetLabel(std::string(kWorlds[state.range(0)]) + (tp.incremental ? " incremental" : " rebuild"));
}

// Arguments: world, fast path, threads (the reference path is one thread).
BENCHMARK(BM_InsertWorld)
    ->ArgsProduct({{0, 1, 2}, {0}, {1}})
    ->ArgsProduct({{0, 1, 2}, {1}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);
BENCHMARK(BM_InsertSteadyWorld)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);
BENCHMARK(BM_LocalViewWorld)
    ->ArgsProduct({{0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);
BENCHMARK(BM_LocalViewUpdateWorld)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);
BENCHMARK(BM_ScanAndMapWorld)
    ->ArgsProduct({{0, 1, 2}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ComputeStatistics("min", minOf);

}  // namespace
}  // namespace explore
