// Snapshot cost: one 1024 x 1024 OSMesa render of a shipped world with a large
// explored set (every surface voxel within R metres of the start), per view.
#include "sim/render.hpp"
#include "sim/render_scene.hpp"
#include "sim/world.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <unordered_set>

namespace {

using namespace explore;

// Surface voxels (0.5 m) of the world within `radius` of `c`: what a long run would have seen.
void coverage(const World& w, const Eigen::Vector3d& c, double radius, SnapshotData& d) {
  std::unordered_set<long long> keys;
  const auto& V = w.mesh.vertices;
  for (const auto& t : w.mesh.triangles) {
    const Eigen::Vector3d a = V[t[0]].cast<double>(), b = V[t[1]].cast<double>(), e = V[t[2]].cast<double>();
    Eigen::AlignedBox3d box(a);
    box.extend(b);
    box.extend(e);
    if (box.exteriorDistance(c) > radius) continue;
    const int n = static_cast<int>(std::ceil(std::max({(b - a).norm(), (e - a).norm(), (e - b).norm()}) / 0.25));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (e - a) * (double(j) / n);
        if ((p - c).norm() > radius) continue;
        const long long x = std::lround(std::floor(p.x() / 0.5)) + 100000, y = std::lround(std::floor(p.y() / 0.5)) + 100000,
                        z = std::lround(std::floor(p.z() / 0.5)) + 1000;
        if (keys.insert((x << 40) | (y << 16) | z).second) {
          d.explored.emplace_back(0.5f * (x - 100000) + 0.25f, 0.5f * (y - 100000) + 0.25f, 0.5f * (z - 1000) + 0.25f);
          d.explored_first_seen_s.push_back(static_cast<float>((p - c).norm()));
        }
      }
  }
  d.time_s = radius;
}

// hidden_faces: also draw the voxel faces inside the explored set.
void BM_Render(benchmark::State& state, const char* world, double radius, ViewKind view,
               bool hidden_faces) {
  const World w = loadWorld(world);
  RenderParams p;  // 1024 x 1024
  p.hidden_faces = hidden_faces;
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.robot = w.start;
  coverage(w, w.start.position, radius, d);
  for (auto _ : state) benchmark::DoNotOptimize(r->render(d, view).rgb.data());
  state.counters["quads"] =
      static_cast<double>(render::voxelQuads(d, view, p.voxel_m, std::nullopt, hidden_faces).xyz.size() / 12);
  state.counters["voxels"] = static_cast<double>(d.explored.size());
  state.counters["triangles"] = static_cast<double>(w.mesh.triangles.size());
}

BENCHMARK_CAPTURE(BM_Render, corridor_topdown, "corridor", 60.0, ViewKind::TopDown, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, corridor_topdown_hidden_faces, "corridor", 60.0, ViewKind::TopDown, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, corridor_oblique, "corridor", 60.0, ViewKind::Oblique, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, corridor_oblique_hidden_faces, "corridor", 60.0, ViewKind::Oblique, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, garage_topdown, "garage", 60.0, ViewKind::TopDown, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, garage_topdown_hidden_faces, "garage", 60.0, ViewKind::TopDown, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, garage_oblique, "garage", 60.0, ViewKind::Oblique, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, garage_oblique_hidden_faces, "garage", 60.0, ViewKind::Oblique, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, forest_oblique, "forest", 60.0, ViewKind::Oblique, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Render, forest_oblique_hidden_faces, "forest", 60.0, ViewKind::Oblique, true)->Unit(benchmark::kMillisecond);

void BM_WritePng(benchmark::State& state) {
  const World w = loadWorld("corridor");
  RenderParams p;
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.robot = w.start;
  coverage(w, w.start.position, 30.0, d);
  const Image img = r->render(d, ViewKind::TopDown);
  for (auto _ : state) writePng(img, "/tmp/explore_bench_render.png");
}
BENCHMARK(BM_WritePng)->Unit(benchmark::kMillisecond);

}  // namespace

// The quads alone (no GL): the culling's own cost.
void BM_VoxelQuads(benchmark::State& state, const char* world, ViewKind view, bool hidden_faces) {
  const World w = loadWorld(world);
  SnapshotData d;
  d.robot = w.start;
  coverage(w, w.start.position, 60.0, d);
  for (auto _ : state)
    benchmark::DoNotOptimize(render::voxelQuads(d, view, 0.5, std::nullopt, hidden_faces).xyz.data());
}
BENCHMARK_CAPTURE(BM_VoxelQuads, corridor_topdown, "corridor", ViewKind::TopDown, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VoxelQuads, corridor_topdown_hidden_faces, "corridor", ViewKind::TopDown, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VoxelQuads, corridor_oblique, "corridor", ViewKind::Oblique, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_VoxelQuads, corridor_oblique_hidden_faces, "corridor", ViewKind::Oblique, true)->Unit(benchmark::kMillisecond);
