// World files: YAML -> one tessellated TriangleMesh (shared by Embree and Bullet).
//
// Schema (every key below is checked; any other key is an error):
//   name: corridor                      # required, string
//   description: "..."                  # optional, string
//   bounds: {min: [x, y, z], max: [x, y, z]}   # required: exploration bounds, m
//   start: {x: 2, y: 3, yaw_deg: 90}    # required; optional z (see below)
//   items:                              # required, non-empty list; item i is "item i" (0-based)
//     - type: box | cylinder | ramp | slab | heightfield | mesh
//       tag: tree                       # optional label (reports/tests count tags)
//       position: [x, y, z]             # optional, default [0, 0, 0]: where the local origin goes
//       yaw_deg: 0                      # optional rotation about z, then pitch_deg (y), roll_deg (x)
//       pitch_deg: 0
//       roll_deg: 0
//       ground_relative: false          # optional: position z is added to the height of the highest
//                                       #   surface under (x, y) among the earlier items that are not
//                                       #   ground_relative themselves (trees and rocks on terrain)
//     per type (local frames; all sizes > 0):
//       box:         size: [sx, sy, sz]            # origin = centre of the bottom face
//       cylinder:    radius, height, segments (3..256, default 16)   # origin = bottom centre, axis z
//       ramp:        length, width, and rise or angle_deg (0 < angle < 90)
//                                                  # closed wedge, origin = centre of its footprint;
//                                                  # rises along +x from 0 at -length/2 to rise at +length/2
//       slab:        size: [sx, sy], thickness, holes: [{min: [x, y], max: [x, y]}, ...] (optional)
//                                                  # origin = centre of the TOP face; holes in local x, y
//       heightfield: size: [sx, sy], cell (sx, sy multiples of cell), and exactly one of
//                      heights: [[...], ...]       # sy/cell + 1 rows of sx/cell + 1 values, row j at
//                                                  #   y = -sy/2 + j*cell (row-major from -x to +x)
//                      procedural: {seed, amplitude, wavelength, octaves, max_slope_deg}
//                                                  # origin = grid centre at height 0
//       mesh:        file (relative to this world file), scale: s or [sx, sy, sz] (default 1)
//                                                  # OBJ, PLY, STL, DAE... through Assimp, node
//                                                  # transforms applied, coordinates as stored
//                                                  # (z up: a y-up model needs roll_deg: 90)
// Flat faces of boxes, ramps, slabs and cylinder sides are split into pieces of at most 10 m
// (tess::kMaxEdge) on shared break lines, without T-junctions (Bullet wants small triangles).
// Start pose: without z, the ground is the lowest upward-facing surface under (x, y) (the ground
// floor of stacked floors); with z, the highest upward-facing surface at or below z + 0.5 m, and
// it must lie within 1 m below z. The start is rejected when there is no ground, when the
// vehicle's 0.6 x 0.6 m footprint box from 0.05 m to 0.7 m above the ground (tilted with the
// ground) touches any triangle, or when its centre is inside a closed solid.
// Unknown and duplicate keys are errors. Every error is a WorldError, one line:
//   "<file>: item 3 (box): key 'size': <reason>".
#include "sim/world.hpp"

#include "sim/config.hpp"
#include "sim/suggest.hpp"
#include "sim/tessellate.hpp"
#include "sim/world_geometry.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <sys/stat.h>
#include <unordered_set>

namespace explore {

// ---------------------------------------------------------------- TriangleMesh

void TriangleMesh::append(const TriangleMesh& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
}

double TriangleMesh::area() const {
  double a = 0;
  for (const auto& t : triangles) {
    const Eigen::Vector3d p = vertices[static_cast<std::size_t>(t[0])].cast<double>();
    const Eigen::Vector3d q = vertices[static_cast<std::size_t>(t[1])].cast<double>();
    const Eigen::Vector3d r = vertices[static_cast<std::size_t>(t[2])].cast<double>();
    a += 0.5 * (q - p).cross(r - p).norm();
  }
  return a;
}

Eigen::AlignedBox3d TriangleMesh::bounds() const {
  Eigen::AlignedBox3d box;  // empty
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) box.extend(vertices[static_cast<std::size_t>(t[k])].cast<double>());
  return box;
}

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Vehicle envelope used by the start check (the CMU environment's 0.6 x 0.6 m vehicle).
constexpr double kFootprint = 0.6;       // m, square footprint
constexpr double kClearanceLow = 0.05;   // m above ground: below this, the ground itself
constexpr double kClearanceHigh = 0.7;   // m above ground: body + sensor mount
constexpr double kGivenZSlack = 0.5;     // m: a given start z may be this much below the ground
constexpr double kGivenZDrop = 1.0;      // m: ... and at most this far above it

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

// Reads YAML values with errors naming the file, the current item and the key.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  void enterItem(int index, std::string type) {
    item_ = index;
    type_ = std::move(type);
  }
  void leaveItem() { item_ = -1; }

  [[noreturn]] void fail(const std::string& key, const std::string& msg) const {
    std::ostringstream s;
    s << file_ << ": ";
    if (item_ >= 0) s << "item " << item_ << " (" << type_ << "): ";
    if (!key.empty()) s << "key '" << key << "': ";
    s << msg;
    std::string line = s.str();
    std::replace(line.begin(), line.end(), '\n', ' ');
    throw WorldError(line);
  }

  void checkKeys(const YAML::Node& map, const std::set<std::string>& allowed, const std::string& where) const {
    if (!map.IsMap()) fail(where, "expected a mapping, got " + describe(map));
    std::set<std::string> seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) fail(where, "a key must be a plain name, got " + describe(kv.first));
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second) fail(join(where, k), "duplicate key");
      if (!allowed.count(k)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(join(where, k), "unknown key (allowed: " + list + ")");
      }
    }
  }

  YAML::Node require(const YAML::Node& map, const std::string& key, const std::string& where) const {
    const YAML::Node n = map[key];
    if (!n) fail(join(where, key), "missing required key");
    return n;
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a number, got " + describe(n));
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "expected a number, got " + describe(n));
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got " + n.Scalar());
    return v;
  }
  double positive(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (!(v > 0)) fail(key, "must be positive, got " + n.Scalar());
    return v;
  }
  int integer(const YAML::Node& n, const std::string& key, int lo, int hi) const {
    const double v = number(n, key);
    if (v != std::floor(v) || v < lo || v > hi)
      fail(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + n.Scalar());
    return static_cast<int>(v);
  }
  std::string string(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a string, got " + describe(n));
    return n.Scalar();
  }
  bool boolean(const YAML::Node& n, const std::string& key) const {
    try {
      if (n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(key, "expected true or false, got " + describe(n));
  }
  Eigen::VectorXd vector(const YAML::Node& n, const std::string& key, int size, bool positive_entries) const {
    if (!n.IsSequence() || static_cast<int>(n.size()) != size)
      fail(key, "expected a list of " + std::to_string(size) + " numbers, got " + describe(n));
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i)
      v[i] = positive_entries ? positive(n[static_cast<std::size_t>(i)], key)
                              : number(n[static_cast<std::size_t>(i)], key);
    return v;
  }

  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  int item_ = -1;
  std::string type_;
};

constexpr int kDefaultCylinderSegments = 16;

const std::set<std::string> kCommonItemKeys = {"type", "tag", "position", "yaw_deg", "pitch_deg", "roll_deg",
                                               "ground_relative"};
const std::set<std::string> kTypes = {"box", "cylinder", "ramp", "slab", "heightfield", "mesh"};

std::set<std::string> itemKeys(const std::string& type) {
  std::set<std::string> keys = kCommonItemKeys;
  std::set<std::string> extra;
  if (type == "box") extra = {"size"};
  if (type == "cylinder") extra = {"radius", "height", "segments"};
  if (type == "ramp") extra = {"length", "width", "rise", "angle_deg"};
  if (type == "slab") extra = {"size", "thickness", "holes"};
  if (type == "heightfield") extra = {"size", "cell", "heights", "procedural"};
  if (type == "mesh") extra = {"file", "scale"};
  keys.insert(extra.begin(), extra.end());
  return keys;
}

std::string directoryOf(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

// Number of cells of `cell` in `length`, which must be a whole multiple.
int cellCount(const Reader& r, double length, double cell, const std::string& key) {
  const double n = length / cell;
  const double rounded = std::round(n);
  if (std::abs(n - rounded) > 1e-6 * std::max(1.0, n) || rounded < 1)
    r.fail(key, "size must be a whole multiple of cell");
  if (rounded > 4096) r.fail(key, "grid larger than 4096 cells a side");
  return static_cast<int>(rounded);
}

// A length of an item, at most the world's extent limit: checked before tessellating,
// so the number of 10 m pieces (and triangles) of any primitive is bounded.
double checkLength(const Reader& r, const Limits& L, double v, const std::string& key, const char* what = "") {
  if (!(v <= L.max_world_extent_m)) {
    std::ostringstream s;
    s << what << v << " m exceeds the limit " << L.max_world_extent_m << " m ('limits.max_world_extent_m')";
    r.fail(key, s.str());
  }
  return v;
}

void checkTriangles(const Reader& r, const Limits& L, double count, const std::string& key) {
  if (!(count <= double(L.max_item_triangles))) {
    std::ostringstream s;
    s << "the item would have " << count << " triangles, above the limit " << L.max_item_triangles
      << " ('limits.max_item_triangles')";
    r.fail(key, s.str());
  }
}

// Tessellates one item in its local frame.
TriangleMesh tessellateItem(const Reader& r, const Limits& L, const YAML::Node& it, const std::string& type,
                            const std::string& dir, Eigen::Vector3d& scale) {
  scale = Eigen::Vector3d::Ones();
  if (type == "box") {
    const Eigen::Vector3d size = r.vector(r.require(it, "size", ""), "size", 3, true);
    for (int a = 0; a < 3; ++a) checkLength(r, L, size[a], "size");
    return tess::box(size);
  }
  if (type == "cylinder") {
    const double radius = checkLength(r, L, r.positive(r.require(it, "radius", ""), "radius"), "radius");
    const double height = checkLength(r, L, r.positive(r.require(it, "height", ""), "height"), "height");
    const int segments = it["segments"] ? r.integer(it["segments"], "segments", 3, 256) : kDefaultCylinderSegments;
    return tess::cylinder(radius, height, segments);
  }
  if (type == "ramp") {
    const double length = checkLength(r, L, r.positive(r.require(it, "length", ""), "length"), "length");
    const double width = checkLength(r, L, r.positive(r.require(it, "width", ""), "width"), "width");
    if (it["rise"] && it["angle_deg"]) r.fail("angle_deg", "give either rise or angle_deg, not both");
    double rise = 0;
    if (it["rise"]) {
      rise = r.positive(it["rise"], "rise");
    } else if (it["angle_deg"]) {
      const double a = r.positive(it["angle_deg"], "angle_deg");
      if (a >= 90) r.fail("angle_deg", "must be below 90, got " + it["angle_deg"].Scalar());
      rise = checkLength(r, L, length * std::tan(a * kDeg), "angle_deg", "the rise it gives, ");  // the rise it gives
    } else {
      r.fail("rise", "missing required key (or give angle_deg)");
    }
    checkLength(r, L, rise, "rise");
    return tess::ramp(length, width, rise);
  }
  if (type == "slab") {
    const Eigen::Vector2d size = r.vector(r.require(it, "size", ""), "size", 2, true);
    for (int a = 0; a < 2; ++a) checkLength(r, L, size[a], "size");
    const double thickness = checkLength(r, L, r.positive(r.require(it, "thickness", ""), "thickness"), "thickness");
    std::vector<tess::Hole> holes;
    if (const YAML::Node hs = it["holes"]) {
      if (!hs.IsSequence()) r.fail("holes", "expected a list, got " + describe(hs));
      for (std::size_t i = 0; i < hs.size(); ++i) {
        const std::string where = "holes[" + std::to_string(i) + "]";
        r.checkKeys(hs[i], {"min", "max"}, where);
        tess::Hole h;
        h.min = r.vector(r.require(hs[i], "min", where), where + ".min", 2, false);
        h.max = r.vector(r.require(hs[i], "max", where), where + ".max", 2, false);
        if (!(h.min.array() < h.max.array()).all()) r.fail(where, "min must be below max on both axes");
        holes.push_back(h);
      }
    }
    // The slab's lattice has at most the pieces of its size plus two breaks per hole on
    // each axis; each lattice cell is up to 8 triangles (top, bottom, 4 sides).
    const double hx = std::ceil(size.x() / tess::kMaxEdge) + 2.0 * double(holes.size()) + 1;
    const double hy = std::ceil(size.y() / tess::kMaxEdge) + 2.0 * double(holes.size()) + 1;
    checkTriangles(r, L, 8 * hx * hy, "holes");
    TriangleMesh m = tess::slab(size, thickness, holes);
    if (m.triangles.empty()) r.fail("holes", "the holes remove the whole slab");
    return m;
  }
  if (type == "heightfield") {
    const Eigen::Vector2d size = r.vector(r.require(it, "size", ""), "size", 2, true);
    const double cell = r.positive(r.require(it, "cell", ""), "cell");
    for (int a = 0; a < 2; ++a) checkLength(r, L, size[a], "size");
    const int nx = cellCount(r, size.x(), cell, "size"), ny = cellCount(r, size.y(), cell, "size");
    checkTriangles(r, L, 2.0 * nx * ny, "size");
    if (it["heights"] && it["procedural"]) r.fail("procedural", "give either heights or procedural, not both");
    std::vector<double> h;
    if (const YAML::Node hs = it["heights"]) {
      if (!hs.IsSequence() || static_cast<int>(hs.size()) != ny + 1)
        r.fail("heights", "expected " + std::to_string(ny + 1) + " rows (size.y / cell + 1), got " + describe(hs) +
                              (hs.IsSequence() ? " of " + std::to_string(hs.size()) : ""));
      for (int j = 0; j <= ny; ++j) {
        const Eigen::VectorXd row = r.vector(hs[static_cast<std::size_t>(j)], "heights[" + std::to_string(j) + "]",
                                             nx + 1, false);
        h.insert(h.end(), row.data(), row.data() + row.size());
      }
    } else if (const YAML::Node p = it["procedural"]) {
      r.checkKeys(p, {"seed", "amplitude", "wavelength", "octaves", "max_slope_deg"}, "procedural");
      tess::TerrainRecipe recipe;
      recipe.seed = static_cast<std::uint64_t>(r.integer(r.require(p, "seed", "procedural"), "procedural.seed", 0,
                                                         2147483647));
      recipe.amplitude = r.positive(r.require(p, "amplitude", "procedural"), "procedural.amplitude");
      recipe.wavelength = r.positive(r.require(p, "wavelength", "procedural"), "procedural.wavelength");
      if (p["octaves"]) recipe.octaves = r.integer(p["octaves"], "procedural.octaves", 1, 8);
      if (p["max_slope_deg"]) {
        recipe.max_slope_deg = r.positive(p["max_slope_deg"], "procedural.max_slope_deg");
        if (recipe.max_slope_deg >= 90) r.fail("procedural.max_slope_deg", "must be below 90");
      }
      h = tess::proceduralHeights(nx, ny, cell, recipe);
    } else {
      r.fail("heights", "missing required key (or give procedural)");
    }
    return tess::heightfield(nx, ny, cell, h);
  }
  // mesh
  const std::string file = r.string(r.require(it, "file", ""), "file");
  const std::string path = !file.empty() && file[0] == '/' ? file : dir + "/" + file;
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) r.fail("file", "cannot open mesh file '" + path + "'");
  if (!S_ISREG(st.st_mode)) r.fail("file", "mesh file '" + path + "' is not a regular file");
  if (!std::ifstream(path).good()) r.fail("file", "cannot open mesh file '" + path + "'");
  if (st.st_size > L.max_mesh_file_bytes)
    r.fail("file", "mesh file '" + path + "' has " + std::to_string(st.st_size) + " bytes, above the limit " +
                       std::to_string(L.max_mesh_file_bytes) + " ('limits.max_mesh_file_bytes')");
  if (const YAML::Node s = it["scale"]) {
    scale = s.IsSequence() ? Eigen::Vector3d(r.vector(s, "scale", 3, true))
                           : Eigen::Vector3d::Constant(r.positive(s, "scale"));
  }
  TriangleMesh m;
  try {
    m = tess::loadMeshFile(path);
  } catch (const std::runtime_error& e) {
    r.fail("file", std::string(e.what()) + " ('" + path + "')");
  }
  checkTriangles(r, L, double(m.triangles.size()), "file");
  return m;
}

// Lifts a start position onto the ground and checks that the vehicle fits there.
Pose placeStart(const Reader& r, const TriangleMesh& mesh, const geom::VerticalIndex& index, double x, double y,
                double yaw, std::optional<double> given_z, const std::vector<WorldItem>& items) {
  std::optional<geom::VerticalIndex::Crossing> ground =
      given_z ? index.groundBelow(x, y, *given_z + kGivenZSlack) : index.lowestGround(x, y);
  std::ostringstream where;
  where << "(" << x << ", " << y << ")";
  if (!ground) r.fail("start", "start pose is in the air: no ground below " + where.str());
  if (given_z && *given_z - ground->z > kGivenZDrop) {
    std::ostringstream s;
    s << "start pose is in the air: z " << *given_z << " is " << (*given_z - ground->z) << " m above the ground at "
      << where.str();
    r.fail("start.z", s.str());
  }
  // Vehicle box, tilted with the ground.
  const Eigen::Vector3d up = ground->normal;
  Eigen::Vector3d fwd(std::cos(yaw), std::sin(yaw), 0.0);
  fwd = (fwd - up * up.dot(fwd)).normalized();
  Eigen::Matrix3d frame;
  frame << fwd, up.cross(fwd), up;
  const Eigen::Vector3d contact(x, y, ground->z);
  const Eigen::Vector3d centre = contact + up * (kClearanceLow + kClearanceHigh) / 2;
  const Eigen::Vector3d half(kFootprint / 2, kFootprint / 2, (kClearanceHigh - kClearanceLow) / 2);
  const double reach = half.norm();
  for (const int i : index.trianglesNear(centre.x() - reach, centre.y() - reach, centre.x() + reach,
                                         centre.y() + reach)) {
    const auto& tri = mesh.triangles[static_cast<std::size_t>(i)];
    Eigen::Vector3d v[3];
    for (int k = 0; k < 3; ++k) v[k] = mesh.vertices[static_cast<std::size_t>(tri[k])].cast<double>();
    for (auto& p : v) p = frame.transpose() * (p - centre);
    if (geom::triangleBoxOverlap(Eigen::Vector3d::Zero(), half, v[0], v[1], v[2])) {
      std::ostringstream s;
      s << "start pose is inside an obstacle: the vehicle's footprint at " << where.str() << " on the ground at z "
        << ground->z << " touches triangle " << i;
      for (const WorldItem& it : items)
        if (std::size_t(i) >= it.first_triangle && std::size_t(i) < it.first_triangle + it.triangle_count) {
          s << " of item " << it.index << " (" << it.type << (it.tag.empty() ? "" : ", tag '" + it.tag + "'")
            << ")";
          break;
        }
      r.fail("start", s.str());
    }
  }
  // Inside a closed solid larger than the vehicle: most directions first meet a back face.
  int back = 0;
  for (int k = 0; k < 3; ++k)
    for (double sgn : {-1.0, 1.0}) {
      const Eigen::Vector3d dir = Eigen::Vector3d::Unit(k) * sgn;
      if (auto hit = geom::firstHit(mesh, centre, dir); hit && hit->normal.dot(dir) > 0) ++back;
    }
  if (back >= 4) r.fail("start", "start pose is inside a closed solid at " + where.str());
  Pose pose;
  pose.position = contact;
  pose.yaw = yaw;
  return pose;
}

}  // namespace

std::string resolveWorldPath(const std::string& name_or_path) {
  const bool is_name = !name_or_path.empty() && name_or_path.find('/') == std::string::npos &&
                       name_or_path.find('.') == std::string::npos;
  return is_name ? sourceRoot() + "/worlds/" + name_or_path + ".yaml" : name_or_path;
}

std::vector<std::string> shippedWorlds() {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(sourceRoot() + "/worlds", ec))
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

// A name that is not a shipped world: the error says which are, and the closest one.
void checkWorldName(const std::string& name_or_path) {
  const std::string path = resolveWorldPath(name_or_path);
  if (path == name_or_path) return;  // a path
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) return;
  const std::vector<std::string> names = shippedWorlds();
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw WorldError("unknown world '" + name_or_path + "'" + didYouMean(name_or_path, names) +
                   "; the shipped worlds are " + list + " (explore worlds lists them), or give the path of a "
                   "world YAML file");
}

}  // namespace

namespace {

// The limit checks on placed geometry: coordinates and extent (before the grids over them).
void checkPlacement(const Reader& r, const Limits& L, const Eigen::AlignedBox3d& box, const std::string& key,
                    const std::string& what) {
  const double reach = std::max(box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff());
  if (!(reach <= L.max_abs_coordinate_m)) {
    std::ostringstream s;
    s << what << " reaches " << reach << " m from the origin, above the limit " << L.max_abs_coordinate_m
      << " m ('limits.max_abs_coordinate_m')";
    r.fail(key, s.str());
  }
  const double extent = box.sizes().maxCoeff();
  if (!(extent <= L.max_world_extent_m)) {
    std::ostringstream s;
    s << what << " spans " << extent << " m, above the limit " << L.max_world_extent_m
      << " m ('limits.max_world_extent_m')";
    r.fail(key, s.str());
  }
}

// The grids a run builds over the whole world, sized before they are allocated.
void checkDerivedGrids(const Reader& r, const Limits& L, const World& w) {
  const Eigen::AlignedBox3d box = w.mesh.bounds();
  auto over = [&](double n, long limit, const char* limit_key, const char* what) {
    if (!(n <= double(limit))) {
      std::ostringstream s;
      s << what << " would have " << n << " cells, above the limit " << limit << " ('" << limit_key << "')";
      r.fail("", s.str());
    }
  };
  // geom::VerticalIndex: 2 m x-y bins over the mesh.
  over((std::ceil(box.sizes().x() / 2.0) + 1) * (std::ceil(box.sizes().y() / 2.0) + 1), L.max_index_cells,
       "limits.max_index_cells", "the vertical index (2 m bins over the mesh)");
  // ExploredVolume's dense bitsets: 0.5 m voxels over the mesh's box.
  double cells = 1;
  for (int a = 0; a < 3; ++a) cells *= std::floor(box.max()[a] / 0.5) - std::floor(box.min()[a] / 0.5) + 1;
  over(cells, L.max_explored_cells, "limits.max_explored_cells", "the explored-volume grid (0.5 m voxels)");
  // groundTruthSurfaceVolume: one overlap test per voxel of each triangle's box.
  double tests = 0;
  for (const auto& t : w.mesh.triangles) {
    Eigen::AlignedBox3d tb;
    for (int k = 0; k < 3; ++k) tb.extend(w.mesh.vertices[static_cast<std::size_t>(t[k])].cast<double>());
    tb = tb.intersection(w.bounds);
    if (tb.isEmpty()) continue;
    double n = 1;
    for (int a = 0; a < 3; ++a) n *= std::floor(tb.max()[a] / 0.5) - std::floor(tb.min()[a] / 0.5) + 1;
    tests += n;
  }
  over(tests, L.max_ground_truth_cells, "limits.max_ground_truth_cells",
       "the ground-truth volume (0.5 m voxel tests per triangle)");
}

World parseWorldNodes(Reader& r, const std::string& text, const std::string& path, const Limits& L,
                      bool lenient_start);

}  // namespace

namespace {

std::string readWorldText(const std::string& path) {
  Reader r(path);
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) r.fail("", "cannot open world file");
  if (!S_ISREG(st.st_mode)) r.fail("", "not a regular file (a world is a YAML file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) r.fail("", "cannot open world file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) r.fail("", "cannot read world file");
  return text.str();
}

}  // namespace

World loadWorld(const std::string& name_or_path, const Limits& limits) {
  checkWorldName(name_or_path);
  const std::string path = resolveWorldPath(name_or_path);
  return parseWorld(readWorldText(path), path, limits);
}

WorldHeader readWorldHeader(const std::string& name_or_path) {
  checkWorldName(name_or_path);
  const std::string path = resolveWorldPath(name_or_path);
  Reader r(path);
  WorldHeader h;
  try {
    const YAML::Node root = YAML::Load(readWorldText(path));
    if (!root.IsMap()) r.fail("", "expected a mapping of name, description, bounds, start, items");
    h.name = r.string(r.require(root, "name", ""), "name");
    if (root["description"]) h.description = r.string(root["description"], "description");
    if (root["profile"]) h.profile = r.string(root["profile"], "profile");
  } catch (const YAML::Exception& e) {
    r.fail("", "malformed YAML: " + e.msg);
  }
  return h;
}

World loadWorldForInfo(const std::string& name_or_path, const Limits& limits) {
  checkWorldName(name_or_path);
  const std::string path = resolveWorldPath(name_or_path);
  Reader r(path);
  try {
    return parseWorldNodes(r, readWorldText(path), path, limits, true);
  } catch (const YAML::Exception& e) {
    r.leaveItem();
    r.fail("", "malformed YAML: " + e.msg);
  }
}

World parseWorld(const std::string& text, const std::string& path, const Limits& L) {
  Reader r(path);
  try {
    return parseWorldNodes(r, text, path, L, false);
  } catch (const YAML::Exception& e) {
    // A conversion the checks above did not foresee: still one line naming the file.
    r.leaveItem();
    r.fail("", "malformed YAML: " + e.msg);
  }
}

namespace {

World parseWorldNodes(Reader& r, const std::string& text, const std::string& path, const Limits& L,
                      bool lenient_start) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.fail("", "malformed YAML at line " + std::to_string(e.mark.line + 1) + ", column " +
                   std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) r.fail("", "expected a mapping of name, description, bounds, start, items");
  r.checkKeys(root, {"name", "description", "profile", "bounds", "start", "levels", "items"}, "");

  World w;
  w.source_path = path;
  w.name = r.string(r.require(root, "name", ""), "name");
  if (w.name.empty()) r.fail("name", "must not be empty");
  if (root["description"]) w.description = r.string(root["description"], "description");
  if (root["profile"]) {
    w.profile = r.string(root["profile"], "profile");
    const std::vector<std::string> known = configProfiles();
    if (std::find(known.begin(), known.end(), w.profile) == known.end()) {
      std::string list;
      for (const auto& p : known) list += (list.empty() ? "" : ", ") + p;
      r.fail("profile", "unknown config profile '" + w.profile + "' (no config/worlds/" + w.profile +
                            ".yaml; there are: " + list + ")");
    }
  }

  const YAML::Node b = r.require(root, "bounds", "");
  r.checkKeys(b, {"min", "max"}, "bounds");
  const Eigen::Vector3d bmin = r.vector(r.require(b, "min", "bounds"), "bounds.min", 3, false);
  const Eigen::Vector3d bmax = r.vector(r.require(b, "max", "bounds"), "bounds.max", 3, false);
  if (!(bmin.array() < bmax.array()).all()) r.fail("bounds", "min must be below max on every axis");
  w.bounds = Eigen::AlignedBox3d(bmin, bmax);
  checkPlacement(r, L, w.bounds, "bounds", "the bounds box");

  const YAML::Node s = r.require(root, "start", "");
  r.checkKeys(s, {"x", "y", "z", "yaw_deg"}, "start");
  const double sx = r.number(r.require(s, "x", "start"), "start.x");
  const double sy = r.number(r.require(s, "y", "start"), "start.y");
  const double syaw = s["yaw_deg"] ? r.number(s["yaw_deg"], "start.yaw_deg") * kDeg : 0.0;
  std::optional<double> sz;
  if (s["z"]) sz = r.number(s["z"], "start.z");
  std::string start_error;
  if (sx < bmin.x() || sx > bmax.x() || sy < bmin.y() || sy > bmax.y()) {
    if (!lenient_start) r.fail("start", "start pose lies outside the bounds");
    start_error = path + ": key 'start': start pose lies outside the bounds";
  }

  if (const YAML::Node lv = root["levels"]) {
    if (!lv.IsSequence() || lv.size() == 0 || lv.size() > 64)
      r.fail("levels", "expected a list of 1 to 64 floor heights (m), got " + describe(lv));
    for (std::size_t i = 0; i < lv.size(); ++i) {
      const std::string key = "levels[" + std::to_string(i) + "]";
      const double z = r.number(lv[i], key);
      if (z < bmin.z() || z > bmax.z()) r.fail(key, "floor height " + lv[i].Scalar() + " lies outside the bounds' z range");
      if (!w.levels.empty() && !(z > w.levels.back() + 1.0))
        r.fail(key, "floor heights must rise by more than 1 m from one level to the next");
      w.levels.push_back(z);
    }
  }

  const YAML::Node items = r.require(root, "items", "");
  if (!items.IsSequence() || items.size() == 0) r.fail("items", "expected a non-empty list of items");
  const std::string dir = directoryOf(path);

  TriangleMesh base;  // the items that ground_relative items stand on
  std::unique_ptr<geom::VerticalIndex> base_index;
  std::size_t base_indexed = 0;
  // The world's box so far, kept per item (a walk over the whole mesh per item made the
  // forest's 900 items quadratic: 9% of a 60 s run).
  Eigen::AlignedBox3d world_box = w.mesh.bounds();
  for (std::size_t i = 0; i < items.size(); ++i) {
    const YAML::Node it = items[i];
    r.enterItem(static_cast<int>(i), "?");
    if (!it.IsMap()) r.fail("", "expected a mapping, got " + describe(it));
    const std::string type = r.string(r.require(it, "type", ""), "type");
    r.enterItem(static_cast<int>(i), type);
    if (!kTypes.count(type))
      r.fail("type", "unknown primitive type (expected box, cylinder, ramp, slab, heightfield or mesh)");
    r.checkKeys(it, itemKeys(type), "");

    WorldItem info;
    info.index = static_cast<int>(i);
    info.type = type;
    if (it["tag"]) info.tag = r.string(it["tag"], "tag");
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    if (it["position"]) position = r.vector(it["position"], "position", 3, false);
    Pose place;
    place.yaw = it["yaw_deg"] ? r.number(it["yaw_deg"], "yaw_deg") * kDeg : 0.0;
    place.pitch = it["pitch_deg"] ? r.number(it["pitch_deg"], "pitch_deg") * kDeg : 0.0;
    place.roll = it["roll_deg"] ? r.number(it["roll_deg"], "roll_deg") * kDeg : 0.0;
    const bool relative = it["ground_relative"] && r.boolean(it["ground_relative"], "ground_relative");

    Eigen::Vector3d scale;
    TriangleMesh m = tessellateItem(r, L, it, type, dir, scale);
    {
      // Where the item can reach once placed, in double (the float vertices must not overflow).
      const Eigen::AlignedBox3d local = m.bounds();
      const double radius = std::max(local.min().cwiseAbs().maxCoeff(), local.max().cwiseAbs().maxCoeff()) *
                            scale.cwiseAbs().maxCoeff() * std::sqrt(3.0);
      if (!(position.cwiseAbs().maxCoeff() + radius <= L.max_abs_coordinate_m)) {
        std::ostringstream msg;
        msg << "the item would reach " << position.cwiseAbs().maxCoeff() + radius
            << " m from the origin, above the limit " << L.max_abs_coordinate_m << " m ('limits.max_abs_coordinate_m')";
        r.fail(it["scale"] && radius > L.max_abs_coordinate_m ? "scale" : "position", msg.str());
      }
    }
    if (relative) {
      if (!base_index || base_indexed != base.triangles.size()) {
        base_index = std::make_unique<geom::VerticalIndex>(base, 2.0);
        base_indexed = base.triangles.size();
      }
      const auto g = base_index->groundBelow(position.x(), position.y(), 1e30);
      if (!g) r.fail("ground_relative", "no earlier surface below the item's position");
      position.z() += g->z;
    }
    tess::placeMesh(m, place.rotation(), position, scale);
    if (type == "cylinder" && place.pitch == 0.0 && place.roll == 0.0) {
      // The same numbers tessellateItem used (already validated there).
      info.upright_prism = true;
      info.prism.base = position;
      info.prism.radius = it["radius"].as<double>();
      info.prism.height = it["height"].as<double>();
      info.prism.segments = it["segments"] ? static_cast<int>(it["segments"].as<double>()) : kDefaultCylinderSegments;
      info.prism.yaw = place.yaw;
    }
    for (const auto& v : m.vertices)
      if (!v.allFinite()) r.fail(type == "mesh" ? "file" : "position", "geometry has non-finite vertices");
    if (double(w.mesh.triangles.size()) + double(m.triangles.size()) > double(L.max_total_triangles))
      r.fail("", "the world would have more than " + std::to_string(L.max_total_triangles) +
                     " triangles ('limits.max_total_triangles')");
    info.bounds = m.bounds();
    {
      Eigen::AlignedBox3d all = world_box;
      all.extend(info.bounds);
      checkPlacement(r, L, all, "position", "the world's geometry with this item");
    }
    world_box.extend(info.bounds);
    info.first_triangle = w.mesh.triangles.size();
    info.triangle_count = m.triangles.size();
    if (!relative) base.append(m);
    w.mesh.append(m);
    w.items.push_back(info);
  }
  r.leaveItem();

  checkDerivedGrids(r, L, w);
  const geom::VerticalIndex index(w.mesh, 2.0);
  if (!lenient_start) {
    w.start = placeStart(r, w.mesh, index, sx, sy, syaw, sz, w.items);
    return w;
  }
  w.start.position = Eigen::Vector3d(sx, sy, sz.value_or(0.0));
  w.start.yaw = syaw;
  w.start_error = start_error;
  if (start_error.empty()) {
    try {
      w.start = placeStart(r, w.mesh, index, sx, sy, syaw, sz, w.items);
    } catch (const WorldError& e) {
      w.start_error = e.what();
    }
  }
  return w;
}

}  // namespace

std::vector<VoxelIndex> groundTruthVoxels(const World& world, double voxel) {
  // Voxel k covers [k v, (k+1) v) on each axis, like floor(p / v) in the metric: the box
  // tested is closed, shrunk by a hair on its upper sides, so a floor at z = 0 counts once.
  const double eps = 1e-7 * voxel;
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(voxel / 2 - eps / 2);
  const Eigen::Vector3d bmin = world.bounds.min(), bmax = world.bounds.max();
  std::unordered_set<std::uint64_t> keys;
  auto key = [](long x, long y, long z) {
    const auto u = [](long a) { return static_cast<std::uint64_t>(a + (1L << 20)) & ((1ULL << 21) - 1); };
    return (u(x) << 42) | (u(y) << 21) | u(z);
  };
  // Voxels whose centres lie inside the bounds.
  // Only voxels the mesh can touch matter, so the bounds are first clipped to the
  // mesh's box (in double: bounds may be huge, and a long cannot hold every double).
  const auto& mesh = world.mesh;
  if (mesh.triangles.empty()) return {};
  const Eigen::AlignedBox3d mesh_box = mesh.bounds();
  Eigen::Matrix<long, 3, 1> kmin, kmax;
  for (int a = 0; a < 3; ++a) {
    const double lo = std::max(std::ceil(bmin[a] / voxel - 0.5), std::floor(mesh_box.min()[a] / voxel) - 1);
    const double hi = std::min(std::floor(bmax[a] / voxel - 0.5), std::floor(mesh_box.max()[a] / voxel) + 1);
    if (!(lo <= hi) || !(std::abs(lo) < 1e15) || !(std::abs(hi) < 1e15)) return {};
    kmin[a] = static_cast<long>(lo);
    kmax[a] = static_cast<long>(hi);
  }
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[static_cast<std::size_t>(t[1])].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[static_cast<std::size_t>(t[2])].cast<double>();
    const Eigen::Vector3d lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    Eigen::Matrix<long, 3, 1> k0, k1;
    for (int d = 0; d < 3; ++d) {
      k0[d] = std::max(kmin[d], static_cast<long>(std::floor(lo[d] / voxel)));
      k1[d] = std::min(kmax[d], static_cast<long>(std::floor(hi[d] / voxel)));
    }
    for (long x = k0[0]; x <= k1[0]; ++x)
      for (long y = k0[1]; y <= k1[1]; ++y)
        for (long z = k0[2]; z <= k1[2]; ++z) {
          const Eigen::Vector3d centre = (Eigen::Vector3d(x, y, z) * voxel).array() + (voxel - eps) / 2;
          if (geom::triangleBoxOverlap(centre, half, a, b, c)) keys.insert(key(x, y, z));
        }
  }
  std::vector<std::uint64_t> sorted(keys.begin(), keys.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<VoxelIndex> out;
  out.reserve(sorted.size());
  const auto unpack = [](std::uint64_t k, int shift) { return long((k >> shift) & ((1ULL << 21) - 1)) - (1L << 20); };
  for (std::uint64_t k : sorted) out.emplace_back(unpack(k, 42), unpack(k, 21), unpack(k, 0));
  return out;
}

double groundTruthSurfaceVolume(const World& world, double voxel) {
  return static_cast<double>(groundTruthVoxels(world, voxel).size()) * voxel * voxel * voxel;
}

}  // namespace explore
