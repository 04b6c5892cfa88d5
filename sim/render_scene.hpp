#pragma once
// Backend-independent part of the snapshot renderer: cameras, colours, the GL
// 1.x drawing of one snapshot into whatever context is current (OSMesa today,
// EGL surfaceless tomorrow), and the CPU-drawn header (title, time, legend).
#include "sim/config.hpp"
#include "sim/render.hpp"
#include "sim/world.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace explore::render {

using Rgb = std::array<std::uint8_t, 3>;

// Fixed colours, so that tests and readers can rely on them.
namespace colors {
constexpr Rgb kBackground{255, 255, 255};
constexpr Rgb kHeader{255, 255, 255};
constexpr Rgb kWallLine{55, 55, 55};        // top-down outline of steep geometry
constexpr Rgb kRobot{230, 0, 0};
constexpr Rgb kRobotOutline{0, 0, 0};
constexpr Rgb kTrajectory{20, 20, 20};
constexpr Rgb kTree{225, 85, 0};          // dark orange: readable on viridis yellow too
constexpr Rgb kFrontier{255, 0, 220};
constexpr Rgb kWindow{0, 90, 255};
constexpr Rgb kGoal{0, 255, 255};         // cyan: in neither the greys nor viridis
constexpr Rgb kText{0, 0, 0};
}  // namespace colors

// Grey of a world triangle with unit normal n (two-sided Lambert + ambient).
Rgb surfaceGrey(const Eigen::Vector3f& n);
// Colour of an explored voxel, t in [0, 1] (viridis, without its darkest part).
Rgb explorationColor(double t);

// The explored voxels' quads as GL_QUADS arrays (4 vertices of xyz floats and rgb bytes
// each): the top face, and for the oblique view also the -y and -x faces, of each voxel
// (render.voxel_m cubes around data.explored). Faces shared with another explored voxel
// are left out (they lie inside the set, behind that voxel's faces), unless
// `hidden_faces`; with `cut_z` (the view cut under a ceiling), a neighbour reaching
// above it hides nothing.
struct VoxelQuads {
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;
};
VoxelQuads voxelQuads(const SnapshotData& data, ViewKind view, double voxel,
                      std::optional<double> cut_z, bool hidden_faces);
// The same into `out` (cleared first), whose capacity is reused.
void voxelQuads(const SnapshotData& data, ViewKind view, double voxel, std::optional<double> cut_z,
                bool hidden_faces, VoxelQuads& out);

// Height of the header band (title, time, legend) for an image of this size.
int headerHeight(int width, int height);

// A camera: GL projection and view matrices and the viewport inside the image.
struct Camera {
  Eigen::Matrix4d projection = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
  int vp_x = 0, vp_y = 0, vp_w = 0, vp_h = 0;  // GL viewport (origin bottom-left)
  int image_w = 0, image_h = 0;
  bool orthographic = true;
  double fovy_rad = 0.0;

  // Image pixel (column, row; row 0 = top) of a world point; nullopt behind the camera.
  std::optional<Eigen::Vector2d> toPixel(const Eigen::Vector3d& p) const;
  // Metres covered by one pixel at world point p (for markers of a minimum pixel size).
  double metresPerPixel(const Eigen::Vector3d& p) const;
};

// The box a snapshot frames: the world's exploration bounds, else its mesh bounds.
Eigen::AlignedBox3d frameBox(const World& world);
Eigen::AlignedBox3d meshBounds(const TriangleMesh& mesh);

// Top-down orthographic over the box, or an oblique perspective from the south-west.
Camera makeCamera(const Eigen::AlignedBox3d& box, ViewKind view, int width, int height);

// GL drawing of a world's snapshots. Needs a current GL context while it is
// constructed, used and destroyed; the world's mesh is compiled once into
// display lists.
class GlScene {
 public:
  GlScene(const World& world, const RenderParams& params);
  ~GlScene();
  GlScene(const GlScene&) = delete;
  GlScene& operator=(const GlScene&) = delete;

  // Clears and draws the viewport of `camera`; the caller reads the pixels.
  void draw(const SnapshotData& data, ViewKind view, const Camera& camera) const;
  const Eigen::AlignedBox3d& box() const { return box_; }

 private:
  RenderParams params_;
  Eigen::AlignedBox3d box_;
  double mesh_top_z_ = 0.0;
  // Downward-facing triangles (ceilings, the undersides of upper floors): z and area.
  std::vector<std::pair<float, float>> ceilings_;
  // True when enough ceiling lies above the robot that the view must be cut (indoor, garage),
  // false under open sky (forest: trees and hills stay whole).
  bool overhead(double robot_z) const;
  unsigned surfaces_ = 0;  // display list: shaded triangles
  unsigned outlines_ = 0;  // display list: top edges of steep triangles (top-down walls)
  mutable VoxelQuads quads_;  // the explored voxels' vertex arrays, reused frame to frame
};

// CPU drawing on an Image (after the GL pixels were read back).
void fillRect(Image& img, int x0, int y0, int x1, int y1, const Rgb& c);
// Text with stb_easy_font, scaled; returns the x just after the text.
int drawText(Image& img, int x, int y, const std::string& text, const Rgb& c, int scale);
int textWidth(const std::string& text, int scale);
// The header band: title, sim time, explored volume, legend and the time colour bar,
// all within the image's width (items wrap, a line too long is cut with "...").
void drawHeader(Image& img, const SnapshotData& data, ViewKind view);
// Top-down views: a scale bar of a round length in the view's bottom-left corner.
void drawScaleBar(Image& img, const Camera& camera);
// The longest prefix of `text` (with "..." when cut) at most `max_width` pixels wide.
std::string fitText(const std::string& text, int scale, int max_width);

}  // namespace explore::render
