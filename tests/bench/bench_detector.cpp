// Detector windows on recorded maps of each world.
//
// Recording (once per world, untimed): the Embree VLP-16 scans the world from
// its start pose; a driver (the Ada-Detector) picks the best frontier each
// window and the robot is moved 1 m along the tree path towards it (2 m/s at
// the 0.5 s planning period), 2 scans per window. The poses are recorded.
// Replay (per detector): the same scans build the same map window by window;
// only detect() is timed (manual time), so both detectors see identical maps.
// Each benchmark iteration is one window; the time reported is the mean window,
// the counter median_ms the median window.
//
// EXPLORE_BENCH_SET="ada.tau=90;ada.attempt_cap=5000" overrides detector
// parameters for the replay only (the recorded trajectory stays the same), for
// parameter sweeps.
//
// Setup note: the LiDAR at 0.75 m never sees the ground within ~2.8 m, so at
// the start the robot's own footprint is unknown and no edge leaves it. The
// recording seeds the ground under the start pose (a 3 m disk at its height,
// with free air above), as a robot that knows it stands on the floor.
#include "detector/ada_detector.hpp"
#include "detector/dsvp_detector.hpp"
#include "detector/kdtree.hpp"
#include "sim/config.hpp"
#include "sim/lidar.hpp"
#include "sim/world.hpp"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <map>
#include <memory>
#include <random>

namespace explore {
namespace {

constexpr int kWindows = 40;
constexpr int kScansPerWindow = 2;
constexpr double kStepPerWindow = 1.0;  // m
constexpr std::uint64_t kSeed = 1;

struct Recording {
  World world;
  Config config;
  std::vector<Pose> robot;  // robot pose (ground contact) at each window
};

void seedStartGround(OccupancyMap& map, const Pose& start) {
  // The voxel that holds the ground point (as LiDAR hits on the floor would
  // mark it) and known free air above it: what LocalView takes for a surface.
  // Iterates voxel keys (not metric steps, which alias with voxel borders).
  octomap::OcTree& t = map.tree();
  const double res = map.resolution();
  const octomap::OcTreeKey c = t.coordToKey(start.position.x(), start.position.y(), start.position.z() - 0.01);
  const int r = int(std::ceil(3.0 / res)), up = int(std::ceil(1.8 / res));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if ((dx * dx + dy * dy) * res * res > 9.0) continue;
      const octomap::OcTreeKey k(octomap::key_type(c[0] + dx), octomap::key_type(c[1] + dy), c[2]);
      t.setNodeValue(k, t.getClampingThresMaxLog(), true);
      for (int dz = 1; dz <= up; ++dz)
        t.setNodeValue(octomap::OcTreeKey(k[0], k[1], octomap::key_type(k[2] + dz)), t.getClampingThresMinLog(), true);
    }
  t.updateInnerOccupancy();
}

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

Pose sensorPose(const Pose& robot, double sensor_height) {
  Pose s = robot;
  s.position.z() += sensor_height;
  return s;
}

Rect viewArea(const Pose& robot, const Config& c) {
  const double r = std::max(c.dsvp.half_extent, c.rrt.mapping_range) + c.terrain.window_margin;
  Rect a;
  a.min = robot.position.head<2>().array() - r;
  a.max = robot.position.head<2>().array() + r;
  return a;
}

// Moves the robot up to `step` metres along the tree path root -> best frontier.
Pose advance(const Pose& robot, const WindowResult& r, double sensor_height, double step) {
  if (r.frontiers.empty()) return robot;
  std::vector<int> path;
  for (int i = r.frontiers.front().node; i >= 0; i = r.parents[std::size_t(i)]) path.push_back(i);
  std::reverse(path.begin(), path.end());
  Eigen::Vector3d at = r.nodes[0];
  double left = step;
  for (std::size_t k = 1; k < path.size() && left > 0; ++k) {
    const Eigen::Vector3d next = r.nodes[std::size_t(path[k])];
    const double d = (next - at).head<2>().norm();
    if (d <= left) {
      at = next;
      left -= d;
    } else {
      at += (next - at) * (left / d);
      left = 0;
    }
  }
  Pose p = robot;
  const Eigen::Vector2d dir = at.head<2>() - robot.position.head<2>();
  if (dir.norm() > 1e-6) p.yaw = std::atan2(dir.y(), dir.x());
  p.position = Eigen::Vector3d(at.x(), at.y(), at.z() - sensor_height);
  return p;
}

const Recording& recording(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Recording>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  slot = std::make_unique<Recording>();
  Recording& rec = *slot;
  rec.world = loadWorld(name);
  rec.config = loadRunConfig(rec.world.profile, "ada", {}, {});
  const Config& c = rec.config;
  RayScene scene(rec.world);  // as the episode traces it
  Lidar lidar(scene, c.lidar, kSeed);
  OccupancyMap map(c.map);
  seedStartGround(map, rec.world.start);
  LocalView view(c.terrain);
  auto driver = makeAdaDetector(c.ada, c.rrt, c.gain, kSeed);
  Pose robot = rec.world.start;
  double t = 0;
  for (int w = 0; w < kWindows; ++w) {
    rec.robot.push_back(robot);
    Scan scan;
    for (int s = 0; s < kScansPerWindow; ++s) {
      scan = lidar.scan(sensorPose(robot, c.terrain.sensor_height), t);
      t += 1.0 / c.lidar.rate_hz;
      map.insertScan(scan);
    }
    view.build(map, viewArea(robot, c), robot.position.z());
    const WindowResult r = driver->detect({map, view, scan, robot});
    robot = advance(robot, r, c.terrain.sensor_height, kStepPerWindow);
  }
  return rec;
}

void BM_DetectorWindow(benchmark::State& state, const std::string& world, const std::string& detector) {
  const Recording& rec = recording(world);
  Config c = rec.config;
  if (const char* env = std::getenv("EXPLORE_BENCH_SET")) {
    std::string all(env);
    for (std::size_t b = 0; b < all.size();) {
      std::size_t e = all.find(';', b);
      if (e == std::string::npos) e = all.size();
      if (e > b) applyConfigSet(c, all.substr(b, e - b));
      b = e + 1;
    }
  }
  RayScene scene(rec.world);  // as the episode traces it
  Lidar lidar(scene, c.lidar, kSeed);
  OccupancyMap map(c.map);
  seedStartGround(map, rec.world.start);
  LocalView view(c.terrain);
  auto det = detector == "ada" ? makeAdaDetector(c.ada, c.rrt, c.gain, kSeed)
                               : makeDsvpDetector(c.dsvp, c.rrt, c.gain, kSeed);
  std::vector<double> ms, cpu_ms;
  double attempts = 0, successes = 0, nodes = 0, frontiers = 0, area = 0, kept = 0;
  double t = 0;
  std::size_t w = 0;
  for (auto _ : state) {
    const Pose& robot = rec.robot[w % rec.robot.size()];
    Scan scan;
    for (int s = 0; s < kScansPerWindow; ++s) {
      scan = lidar.scan(sensorPose(robot, c.terrain.sensor_height), t);
      t += 1.0 / c.lidar.rate_hz;
      map.insertScan(scan);
    }
    view.build(map, viewArea(robot, c), robot.position.z());
    const double c0 = threadCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    const WindowResult r = det->detect({map, view, scan, robot});
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    cpu_ms.push_back((threadCpuSeconds() - c0) * 1e3);
    state.SetIterationTime(dt);
    benchmark::DoNotOptimize(r.nodes.data());
    ms.push_back(dt * 1e3);
    attempts += double(r.stats.attempts);
    successes += double(r.stats.successes);
    nodes += double(r.nodes.size());
    kept += double(r.stats.nodes_kept);
    frontiers += double(r.stats.frontiers);
    area += r.stats.area_m2;
    ++w;
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  const double n = double(ms.size());
  // Thread CPU time: less sensitive than wall time to other processes on the machine.
  std::sort(cpu_ms.begin(), cpu_ms.end());
  double cpu_sum = 0;
  for (double v : cpu_ms) cpu_sum += v;
  state.counters["cpu_mean_ms"] = cpu_sum / n;
  state.counters["cpu_median_ms"] = cpu_ms[cpu_ms.size() / 2];
  state.counters["median_ms"] = sorted[sorted.size() / 2];
  state.counters["p90_ms"] = sorted[std::size_t(0.9 * double(sorted.size() - 1))];
  state.counters["max_ms"] = sorted.back();
  state.counters["attempts"] = attempts / n;
  state.counters["successes"] = successes / n;
  state.counters["kept"] = kept / n;
  state.counters["nodes"] = nodes / n;
  state.counters["frontiers"] = frontiers / n;
  state.counters["area_m2"] = area / n;
}

// The map at the end of a recording, the view there and the nodes of one Ada window.
struct FinalState {
  std::unique_ptr<OccupancyMap> map;
  std::vector<Eigen::Vector3d> nodes;
  Rect window;
  double root_z = 0;
};

const FinalState& finalState(const std::string& name) {
  static std::map<std::string, std::unique_ptr<FinalState>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  const Recording& rec = recording(name);
  const Config& c = rec.config;
  slot = std::make_unique<FinalState>();
  FinalState& fs = *slot;
  RayScene scene(rec.world);  // as the episode traces it
  Lidar lidar(scene, c.lidar, kSeed);
  fs.map = std::make_unique<OccupancyMap>(c.map);
  seedStartGround(*fs.map, rec.world.start);
  LocalView view(c.terrain);
  auto det = makeAdaDetector(c.ada, c.rrt, c.gain, kSeed);
  double t = 0;
  WindowResult r;
  for (const Pose& robot : rec.robot) {
    Scan scan;
    for (int s = 0; s < kScansPerWindow; ++s) {
      scan = lidar.scan(sensorPose(robot, c.terrain.sensor_height), t);
      t += 1.0 / c.lidar.rate_hz;
      fs.map->insertScan(scan);
    }
    view.build(*fs.map, viewArea(robot, c), robot.position.z());
    r = det->detect({*fs.map, view, scan, robot});
  }
  fs.nodes = r.nodes;
  fs.window = r.window;
  fs.root_z = r.nodes.front().z();
  return fs;
}

// Gain of every node of one window: the per-window prepared fast path ...
void BM_GainFast(benchmark::State& state, const std::string& world) {
  const FinalState& fs = finalState(world);
  const Config& c = recording(world).config;
  GainEvaluator g(c.gain);
  long count = 0;
  for (auto _ : state) {
    g.prepare(*fs.map, {fs.window.min.x(), fs.window.min.y(), fs.root_z - c.rrt.window_z},
              {fs.window.max.x(), fs.window.max.y(), fs.root_z + c.rrt.window_z});
    for (const auto& n : fs.nodes) count += g.countVisibleUnknown(*fs.map, n);
  }
  benchmark::DoNotOptimize(count);
  state.counters["nodes"] = double(fs.nodes.size());
  state.counters["chunks"] = double(g.chunksFilled());
}

// ... and the plain reference implementation (octree search per voxel and per ray step).
void BM_GainReference(benchmark::State& state, const std::string& world) {
  const FinalState& fs = finalState(world);
  const Config& c = recording(world).config;
  long count = 0;
  for (auto _ : state)
    for (const auto& n : fs.nodes) count += referenceCount(*fs.map, n, c.gain);
  benchmark::DoNotOptimize(count);
  state.counters["nodes"] = double(fs.nodes.size());
}

// Nearest-node queries of the RRT core: the nodes of one window, samples uniform in
// DSVP's box around the root (its 75% uniform draws, most of the queries): the x,y
// bucket grid against the nanoflann kd-tree.
template <class Make>
void BM_Nearest(benchmark::State& state, const std::string& world, Make make) {
  auto index = make();
  const FinalState& fs = finalState(world);
  const double h = recording(world).config.dsvp.half_extent;
  for (const auto& n : fs.nodes) index.add(n);
  std::mt19937_64 rng(kSeed);
  const Eigen::Vector3d& root = fs.nodes.front();
  std::uniform_real_distribution<double> ux(root.x() - h, root.x() + h), uy(root.y() - h, root.y() + h);
  std::vector<Eigen::Vector3d> q(4096);
  for (auto& v : q) v = Eigen::Vector3d(ux(rng), uy(rng), fs.root_z);
  long sum = 0;
  std::size_t i = 0;
  for (auto _ : state) {
    sum += index.nearest(q[i]);
    i = (i + 1) & 4095;
  }
  benchmark::DoNotOptimize(sum);
  state.counters["nodes"] = double(fs.nodes.size());
}

void registerAll() {
  for (const char* world : {"corridor", "forest", "garage"}) {
    for (double cell : {1.0, 1.2, 2.0})
      benchmark::RegisterBenchmark((std::string("BM_NearestGrid/") + world + "/cell:" + std::to_string(cell).substr(0, 4)).c_str(),
                                   [world = std::string(world), cell](benchmark::State& s) {
                                     BM_Nearest(s, world, [cell] { return NearestGrid3(cell); });
                                   });
    benchmark::RegisterBenchmark((std::string("BM_NearestKdTree/") + world).c_str(),
                                 [world = std::string(world)](benchmark::State& s) { BM_Nearest(s, world, [] { return KdTree3(); }); });
  }
  for (const char* world : {"corridor", "forest", "garage"}) {
    benchmark::RegisterBenchmark((std::string("BM_GainFast/") + world).c_str(),
                                 [world = std::string(world)](benchmark::State& s) { BM_GainFast(s, world); })
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark((std::string("BM_GainReference/") + world).c_str(),
                                 [world = std::string(world)](benchmark::State& s) { BM_GainReference(s, world); })
        ->Unit(benchmark::kMillisecond);
  }
  for (const char* world : {"corridor", "forest", "garage"})
    for (const char* det : {"ada", "dsvp"})
      benchmark::RegisterBenchmark((std::string("BM_DetectorWindow/") + world + "/" + det).c_str(),
                                   [world = std::string(world), det = std::string(det)](benchmark::State& s) {
                                     BM_DetectorWindow(s, world, det);
                                   })
          ->Iterations(kWindows)
          ->UseManualTime()
          ->Unit(benchmark::kMillisecond);
}

const int registered = (registerAll(), 0);

}  // namespace
}  // namespace explore
