#pragma once
// Size limits, checked before anything is allocated for a world or a run, so
// that bad input ends with one line naming the key and the limit instead of
// hours of work or std::bad_alloc. Defaults fit a 2-core, 24 GiB machine
// shared by a few runs (measured here where said; the shipped worlds and the
// default config use a small fraction of each). Set under `limits:` in a config
// file or with --set limits.KEY=VALUE.

#include <cstdint>

namespace explore {

struct Limits {
  // World geometry.
  // m, per axis, of the bounds and of the placed mesh; the largest shipped world is
  // 160 m across. 2000 m keeps the derived grids below (2 m vertical-index bins, 0.5 m
  // voxels) small for any world of ordinary height.
  double max_world_extent_m = 2000.0;
  // m, |x|, |y|, |z| of any bound or vertex: float vertices keep 8 mm steps (the
  // LiDAR's noise) up to 1.3e5 m.
  double max_abs_coordinate_m = 1.0e5;
  // Triangles of one item and of the whole world. Measured here: a world of one
  // 3.9 M-triangle heightfield takes 23 s and 0.48 GB to load (world-info), and a 5 s
  // run of it 66 s and 2.65 GB, about 0.7 KB per triangle (mesh, Embree, Bullet,
  // ground truth). The shipped worlds have 5.7 k (corridor) to 111 k (forest).
  long max_item_triangles = 2000000;
  long max_total_triangles = 4000000;
  // bytes of one mesh file, checked before Assimp reads it (Assimp holds several
  // times the file in memory; the shipped fixtures are a few KB).
  std::int64_t max_mesh_file_bytes = std::int64_t(256) << 20;
  // 2 m x-y bins of the loader's vertical index over the mesh: 24 B each when empty,
  // so 4 M bins are 96 MB (a 2000 x 2000 m world needs 1 M).
  long max_index_cells = 4000000;
  // (triangle, 0.5 m voxel) pairs the ground-truth volume tests. The 3.9 M-triangle
  // world above needs 3.8e7 and its whole load took 23 s (at most 0.6 us a test), so
  // 1e8 is at most about a minute; the forest needs 1.1e6.
  long max_ground_truth_cells = 100000000;
  // 0.5 m voxels of the explored-volume bitset over the mesh's box: one bit each, two
  // bitsets per run, so 2^32 cells are 1 GB.
  long max_explored_cells = 4294967296L;

  // Run settings.
  // rays of one LiDAR scan (channels x azimuth_samples): VLP-16 at 350 azimuths is
  // 5,600, a 128-channel sensor at 2048 is 262,144; 1 M leaves room above both.
  long max_rays_per_scan = 1000000;
  // OctoMap cells one scan's rays traverse at most (rays x map.max_range / resolution):
  // the default config needs 0.28 M and its map insertion was measured here at
  // 2.5-4 ms per scan, so 3e7 is about a third of a second per scan (5 per sim second).
  long max_ray_cells_per_scan = 30000000;
  // px per side of a snapshot (an 8192^2 RGBA buffer is 256 MB).
  int max_render_px = 8192;
  // s of sim time: 1e6 s at the measured RTF of 20-45 is 6-14 hours of wall time.
  double max_duration_s = 1.0e6;

  template <class V>
  void visit(V& v) {
    v("max_world_extent_m", max_world_extent_m);
    v("max_abs_coordinate_m", max_abs_coordinate_m);
    v("max_item_triangles", max_item_triangles);
    v("max_total_triangles", max_total_triangles);
    v("max_mesh_file_bytes", max_mesh_file_bytes);
    v("max_index_cells", max_index_cells);
    v("max_ground_truth_cells", max_ground_truth_cells);
    v("max_explored_cells", max_explored_cells);
    v("max_rays_per_scan", max_rays_per_scan);
    v("max_ray_cells_per_scan", max_ray_cells_per_scan);
    v("max_render_px", max_render_px);
    v("max_duration_s", max_duration_s);
  }
};

// OctoMap addresses 2^15 cells on either side of the origin per axis (16-level keys).
inline constexpr double kOctomapHalfCells = 32768.0;

}  // namespace explore
