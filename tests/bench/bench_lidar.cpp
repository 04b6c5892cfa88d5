// LiDAR throughput: a full VLP-16 scan (16 x 350 rays) in each world, one core.
// items_per_second = rays per second. BM_SingleRays traces the same scan with
// one rtcIntersect1 per ray, for the packet speed-up (compare within one run).
#include "sim/lidar.hpp"

#include "sensing_scenes.hpp"

#include <benchmark/benchmark.h>

#include <map>
#include <memory>
#include <string>

namespace explore {
namespace {

struct Fixture {
  TriangleMesh mesh;
  std::unique_ptr<RayScene> scene;
  std::vector<Pose> poses;  // sensor poses along a path through the world
};

Fixture& synthetic(int which) {
  static std::unique_ptr<Fixture> cache[3];
  if (!cache[which]) {
    auto f = std::make_unique<Fixture>();
    f->mesh = which == 0 ? bench::syntheticCorridor() : which == 1 ? bench::syntheticForest() : bench::syntheticGarage();
    f->scene = std::make_unique<RayScene>(f->mesh);
    for (int i = 0; i < 64; ++i) {
      Pose p;
      p.position = {-30.0 + i, 3.7 + 0.05 * i, (which == 1 ? bench::terrain(-30.0f + i, 3.7f) : 0.0) + 0.75};
      p.yaw = 0.1 * i;
      p.pitch = 0.03 * std::sin(0.5 * i);
      p.roll = 0.03 * std::cos(0.3 * i);
      f->poses.push_back(p);
    }
    cache[which] = std::move(f);
  }
  return *cache[which];
}

void BM_Scan(benchmark::State& state) {
  Fixture& f = synthetic(static_cast<int>(state.range(0)));
  Lidar lidar(*f.scene, LidarParams{}, 1);
  std::size_t i = 0, rays = 0, hits = 0;
  Scan s;  // reused, as the episode does
  for (auto _ : state) {
    lidar.scan(f.poses[i++ % f.poses.size()], 0.0, s);
    rays += s.rays.size();
    hits += s.rays[i % s.rays.size()].hit;
    benchmark::DoNotOptimize(s.rays.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(rays));
  state.counters["triangles"] = static_cast<double>(f.mesh.triangles.size());
}

void BM_SingleRays(benchmark::State& state) {
  Fixture& f = synthetic(static_cast<int>(state.range(0)));
  Lidar lidar(*f.scene, LidarParams{}, 1);
  // Directions of one scan, traced one by one.
  const Pose& p = f.poses[0];
  const Scan s = lidar.scan(p, 0.0);
  std::vector<Eigen::Vector3f> dirs;
  const Eigen::Matrix3f R = p.rotation().cast<float>();
  for (const ScanRay& r : s.rays) dirs.push_back(R * r.p_sensor.normalized());
  const Eigen::Vector3f o = p.position.cast<float>();
  std::size_t rays = 0;
  for (auto _ : state) {
    float sum = 0;
    for (const auto& d : dirs) sum += f.scene->cast(o, d, 0.1f, 130.0f);
    benchmark::DoNotOptimize(sum);
    rays += dirs.size();
  }
  state.SetItemsProcessed(static_cast<int64_t>(rays));
}

void BM_BuildScene(benchmark::State& state) {
  Fixture& f = synthetic(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    RayScene scene(f.mesh);
    benchmark::DoNotOptimize(&scene);
  }
}

// The real worlds: sensor poses every 0.2 s (the LiDAR's 5 Hz) along a 60 s drive
// of the reactive walker from the world's start. The scene is the episode's (upright
// cylinders as prisms), or with `triangles` every item through Embree's triangles.
Fixture& world(const std::string& name, bool triangles = false) {
  static std::map<std::pair<std::string, bool>, std::unique_ptr<Fixture>> cache;
  auto& f = cache[{name, triangles}];
  if (!f) {
    f = std::make_unique<Fixture>();
    const World w = bench::loadBenchWorld(name);
    f->mesh = w.mesh;
    f->scene = triangles ? std::make_unique<RayScene>(f->mesh) : std::make_unique<RayScene>(w);
    Vehicle v(w.mesh, w.start, VehicleParams{});
    bench::Walker walker;
    for (int s = 0; s < 60; ++s) {
      walker.command(v, w.bounds);
      for (int i = 0; i < 200; ++i) {
        v.step();
        if (i % 40 == 0) f->poses.push_back(v.sensorPose());
      }
    }
  }
  return *f;
}

void BM_WorldScan(benchmark::State& state, const std::string& name, double sigma = LidarParams{}.noise_sigma,
                  bool triangles = false) {
  Fixture& f = world(name, triangles);
  LidarParams params;
  params.noise_sigma = sigma;
  Lidar lidar(*f.scene, params, 1);
  std::size_t i = 0, rays = 0, hits = 0;
  Scan s;  // reused, as the episode does
  for (auto _ : state) {
    lidar.scan(f.poses[i++ % f.poses.size()], 0.0, s);
    rays += s.rays.size();
    for (const ScanRay& r : s.rays) hits += r.hit;
    benchmark::DoNotOptimize(s.rays.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(rays));
  state.counters["triangles"] = static_cast<double>(f.mesh.triangles.size());
  state.counters["hit_fraction"] = rays ? static_cast<double>(hits) / rays : 0.0;
}

BENCHMARK_CAPTURE(BM_WorldScan, corridor, std::string("corridor"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldScan, forest, std::string("forest"))->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WorldScan, garage, std::string("garage"))->Unit(benchmark::kMicrosecond);
// Without range noise: the cost of the Gaussian draws.
BENCHMARK_CAPTURE(BM_WorldScan, forest_noiseless, std::string("forest"), 0.0)->Unit(benchmark::kMicrosecond);
// The trees' triangles through Embree instead of the prism field: the prisms' speed-up.
BENCHMARK_CAPTURE(BM_WorldScan, forest_triangles, std::string("forest"), LidarParams{}.noise_sigma, true)
    ->Unit(benchmark::kMicrosecond);

// 0 = corridor, 1 = forest, 2 = garage (procedural stand-ins).
BENCHMARK(BM_Scan)->ArgName("synthetic_corridor0_forest1_garage2")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SingleRays)->ArgName("synthetic_corridor0_forest1_garage2")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_BuildScene)->ArgName("synthetic_corridor0_forest1_garage2")->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace explore
namespace explore {
namespace {
// Tracing alone (no noise, no points): the share of scan() spent in Embree.
void BM_TraceOnly(benchmark::State& state) {
  Fixture& f = synthetic(static_cast<int>(state.range(0)));
  Lidar lidar(*f.scene, LidarParams{}, 1);
  const Pose& p = f.poses[0];
  const Scan s = lidar.scan(p, 0.0);
  std::vector<Eigen::Vector3f> dirs;
  const Eigen::Matrix3f R = p.rotation().cast<float>();
  for (const ScanRay& r : s.rays) dirs.push_back(R * r.p_sensor.normalized());
  std::vector<float> out(dirs.size());
  const Eigen::Vector3f o = p.position.cast<float>();
  for (auto _ : state) {
    f.scene->castMany(o, dirs.data(), static_cast<int>(dirs.size()), 0.1f, 130.0f, out.data());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * dirs.size()));
}
BENCHMARK(BM_TraceOnly)->ArgName("synthetic_corridor0_forest1_garage2")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);
}  // namespace
}  // namespace explore
