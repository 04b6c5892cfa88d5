#pragma once
// Coverage snapshots. Rendering stays behind this small interface so that an
// EGL surfaceless backend can replace OSMesa (gone from Mesa 25.1) without
// touching callers.
#include "detector/frontier_detector.hpp"
#include "detector/types.hpp"
#include "sim/config.hpp"
#include "sim/world.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace explore {

// Everything a snapshot shows at one instant of a run.
struct SnapshotData {
  double time_s = 0.0;
  std::string title;                           // e.g. "corridor / ada / seed 1"
  Pose robot;                                  // ground contact
  std::vector<Eigen::Vector3d> trajectory;     // robot positions so far
  std::vector<Eigen::Vector3f> explored;       // centres of explored 0.5 m voxels
  std::vector<float> explored_first_seen_s;    // per explored voxel: sim time first seen
  const WindowResult* window = nullptr;        // current RRT tree, frontiers, sliding window
  double explored_volume_m3 = 0.0;
  std::optional<Eigen::Vector3d> goal;         // the planner's current goal, if it has one
  // End of the "first seen" colour scale: the run's duration, so that every frame of a
  // time-lapse uses the same colours. 0: this snapshot's own time.
  double first_seen_max_s = 0.0;
};

enum class ViewKind { TopDown, Oblique };

struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;  // row 0 is the top row
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  virtual Image render(const SnapshotData& data, ViewKind view) = 0;
};

// OSMesa offscreen renderer of `world` (its geometry is uploaded once).
// Throws std::runtime_error when no OSMesa context can be created.
// The drawing itself (sim/render_scene.cpp) only needs a current GL 1.x/2.x
// context, so an EGL surfaceless backend is one more small file like
// sim/render_osmesa.cpp with its own make...Renderer().
std::unique_ptr<Renderer> makeOsmesaRenderer(const World& world, const RenderParams& params);

// PNG file IO (stb). Both throw std::runtime_error naming the path on failure.
void writePng(const Image& image, const std::string& path);
Image readPng(const std::string& path);

}  // namespace explore
