#pragma once
// A world: YAML file of primitives and meshes, tessellated into one triangle
// set that feeds both Embree (the LiDAR) and Bullet (the vehicle).
#include "detector/types.hpp"
#include "sim/limits.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace explore {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices, counter-clockwise = outward

  void append(const TriangleMesh& other);
  double area() const;
  Eigen::AlignedBox3d bounds() const;
};

// A cylinder item standing upright (no pitch, no roll): a prism with a vertical axis whose
// cross-section is the regular polygon it is tessellated into. The LiDAR intersects these
// analytically (sim/prism_field.hpp) instead of through their triangles.
struct UprightPrism {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  // centre of the bottom face
  double radius = 0;   // circumradius: the distance of the polygon's corners from the axis
  double height = 0;
  int segments = 0;    // corners of the polygon
  double yaw = 0;      // rad: corner 0 is at this angle from +x
};

// One geometry item of the world file, as placed (for tools, tests and reports).
struct WorldItem {
  int index = 0;                   // position in the file's `items` list (0-based)
  std::string type;                // box, cylinder, ramp, slab, heightfield, mesh
  std::string tag;                 // the item's optional `tag` (e.g. "tree", "room", "floor2")
  std::size_t first_triangle = 0;  // its triangles in World::mesh
  std::size_t triangle_count = 0;
  Eigen::AlignedBox3d bounds;
  bool upright_prism = false;      // an upright cylinder: `prism` describes its triangles exactly
  UprightPrism prism;
};

struct World {
  std::string name;
  std::string description;
  // The config profile the file names (`profile: forest` -> config/worlds/forest.yaml
  // layered over config/base.yaml); "" = none, the run gets base.yaml's settings.
  std::string profile;
  std::string source_path;          // the YAML file it came from
  Eigen::AlignedBox3d bounds;       // exploration bounds
  Pose start;                       // ground contact of the vehicle at the start (z on the ground)
  // Floor heights (m, rising) of a multi-level world's drivable levels (`levels:`), for
  // the summary's per-level figures; empty: not split by level.
  std::vector<double> levels;
  TriangleMesh mesh;
  std::vector<WorldItem> items;     // in file order
  // Set by loadWorldForInfo only: why the start pose is invalid ("" = it is valid).
  std::string start_error;
};

// Thrown for every bad world input; what() is one line naming file, item and key.
class WorldError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Loads a world file. `name_or_path` is a path to a YAML file, or a name looked
// up as worlds/<name>.yaml under the source tree.
// Sizes are checked against `limits` before the geometry is built (WorldError
// naming the item, the key and the limit).
World loadWorld(const std::string& name_or_path, const Limits& limits = Limits());
// The same for explore world-info: an invalid start pose is no error but start_error
// (start then holds the given x, y, yaw and z or 0), so the geometry can be inspected.
World loadWorldForInfo(const std::string& name_or_path, const Limits& limits = Limits());
// The same from the file's text; `path` names it in errors and anchors relative mesh files.
World parseWorld(const std::string& text, const std::string& path, const Limits& limits = Limits());
std::string resolveWorldPath(const std::string& name_or_path);

// The shipped worlds: the names of worlds/*.yaml under the source tree, sorted.
std::vector<std::string> shippedWorlds();
// A world file's name, description and profile, without building its geometry
// (explore worlds); WorldError as loadWorld for a file that is not a world.
struct WorldHeader {
  std::string name, description, profile;
};
WorldHeader readWorldHeader(const std::string& name_or_path);

// Voxel indices (ix, iy, iz): voxel k covers [k v, (k+1) v) on each axis, floor(p / v).
using VoxelIndex = Eigen::Matrix<long, 3, 1>;

// The ground-truth surface voxels: the `voxel`-sized voxels whose centres lie inside
// the bounds and that the world's surfaces touch (each once, sorted by x, then y, then z). A
// surface lying exactly on a voxel boundary counts in the voxel above it only.
std::vector<VoxelIndex> groundTruthVoxels(const World& world, double voxel = 0.5);
// Ground-truth surface volume: voxel^3 x groundTruthVoxels - the denominator of coverage.
double groundTruthSurfaceVolume(const World& world, double voxel = 0.5);

}  // namespace explore
