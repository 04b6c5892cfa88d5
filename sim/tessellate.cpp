#include "sim/tessellate.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <stdexcept>

namespace explore::tess {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kMaxPiecesPerEdge = 100000;  // 1000 km at 10 m: far beyond any world limit

int addVertex(TriangleMesh& m, double x, double y, double z) {
  m.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  return static_cast<int>(m.vertices.size()) - 1;
}

Eigen::Vector3d at(const TriangleMesh& m, int i) { return m.vertices[static_cast<std::size_t>(i)].cast<double>(); }

// Triangle (a, b, c), flipped if needed so that its normal points along `outward`.
void addTri(TriangleMesh& m, int a, int b, int c, const Eigen::Vector3d& outward) {
  const Eigen::Vector3d n = (at(m, b) - at(m, a)).cross(at(m, c) - at(m, a));
  if (n.dot(outward) < 0) std::swap(b, c);
  m.triangles.emplace_back(a, b, c);
}

// Planar quad a-b-c-d (in cyclic order), oriented along `outward`.
void addQuad(TriangleMesh& m, int a, int b, int c, int d, const Eigen::Vector3d& outward) {
  addTri(m, a, b, c, outward);
  addTri(m, a, c, d, outward);
}

// splitmix64: tiny, portable, fully specified.
struct SplitMix {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
};

// Break values lo..hi, evenly spaced, no gap longer than max_edge (0: no split).
// Sizes are limited by the loader (limits.max_world_extent_m); this refuses the rest
// before the count is converted to an int.
std::vector<double> breaks(double lo, double hi, double max_edge) {
  const double pieces = max_edge > 0 ? std::ceil((hi - lo) / max_edge - 1e-9) : 1.0;
  if (!(pieces <= kMaxPiecesPerEdge))
    throw std::length_error("tessellation: an edge of " + std::to_string(hi - lo) + " m would be more than " +
                            std::to_string(int(kMaxPiecesPerEdge)) + " pieces");
  const int n = std::max(1, static_cast<int>(pieces));
  std::vector<double> out;
  for (int k = 0; k < n; ++k) out.push_back(lo + (hi - lo) * k / n);
  out.push_back(hi);
  return out;
}

// Merges vertices at identical positions (the faces of a primitive are built separately).
TriangleMesh weld(const TriangleMesh& m) {
  std::map<std::tuple<float, float, float>, int> index;
  std::vector<int> remap(m.vertices.size());
  TriangleMesh out;
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const auto& p = m.vertices[i];
    const auto [it, fresh] = index.emplace(std::make_tuple(p.x(), p.y(), p.z()), static_cast<int>(out.vertices.size()));
    if (fresh) out.vertices.push_back(p);
    remap[i] = it->second;
  }
  for (const auto& t : m.triangles) {
    const Eigen::Vector3i r(remap[static_cast<std::size_t>(t[0])], remap[static_cast<std::size_t>(t[1])],
                            remap[static_cast<std::size_t>(t[2])]);
    if (r[0] != r[1] && r[1] != r[2] && r[0] != r[2]) out.triangles.push_back(r);
  }
  return out;
}

// A planar grid face: point(u, v) for the break values, oriented along `outward`.
template <class Point>
void addGrid(TriangleMesh& m, const std::vector<double>& us, const std::vector<double>& vs, Point point,
             const Eigen::Vector3d& outward) {
  const int base = static_cast<int>(m.vertices.size());
  const int nu = static_cast<int>(us.size());
  for (double v : vs)
    for (double u : us) {
      const Eigen::Vector3d p = point(u, v);
      addVertex(m, p.x(), p.y(), p.z());
    }
  for (int j = 0; j + 1 < static_cast<int>(vs.size()); ++j)
    for (int i = 0; i + 1 < nu; ++i)
      addQuad(m, base + j * nu + i, base + j * nu + i + 1, base + (j + 1) * nu + i + 1, base + (j + 1) * nu + i,
              outward);
}

}  // namespace

TriangleMesh box(const Eigen::Vector3d& size, double max_edge) {
  TriangleMesh m;
  const double hx = size.x() / 2, hy = size.y() / 2, h = size.z();
  const auto xs = breaks(-hx, hx, max_edge), ys = breaks(-hy, hy, max_edge), zs = breaks(0, h, max_edge);
  using V = Eigen::Vector3d;
  for (double s : {-1.0, 1.0}) {
    addGrid(m, ys, zs, [&](double y, double z) { return V(s * hx, y, z); }, V(s, 0, 0));
    addGrid(m, xs, zs, [&](double x, double z) { return V(x, s * hy, z); }, V(0, s, 0));
    addGrid(m, xs, ys, [&](double x, double y) { return V(x, y, s > 0 ? h : 0.0); }, V(0, 0, s));
  }
  return weld(m);
}

TriangleMesh cylinder(double radius, double height, int segments, double max_edge) {
  TriangleMesh m;
  const auto zs = breaks(0, height, max_edge);
  std::vector<std::vector<int>> rings;
  for (double z : zs) {
    rings.emplace_back();
    for (int i = 0; i < segments; ++i) {
      const double a = 2.0 * kPi * i / segments;
      rings.back().push_back(addVertex(m, radius * std::cos(a), radius * std::sin(a), z));
    }
  }
  const int cb = addVertex(m, 0, 0, 0), ct = addVertex(m, 0, 0, height);
  for (int i = 0; i < segments; ++i) {
    const int j = (i + 1) % segments;
    const double a = 2.0 * kPi * (i + 0.5) / segments;
    const Eigen::Vector3d out(std::cos(a), std::sin(a), 0);
    for (std::size_t r = 0; r + 1 < rings.size(); ++r)
      addQuad(m, rings[r][i], rings[r][j], rings[r + 1][j], rings[r + 1][i], out);
    addTri(m, cb, rings.front()[i], rings.front()[j], -Eigen::Vector3d::UnitZ());
    addTri(m, ct, rings.back()[i], rings.back()[j], Eigen::Vector3d::UnitZ());
  }
  return m;
}

TriangleMesh ramp(double length, double width, double rise, double max_edge) {
  TriangleMesh m;
  const double hl = length / 2, hw = width / 2;
  const auto xs = breaks(-hl, hl, max_edge), ys = breaks(-hw, hw, max_edge), zs = breaks(0, rise, max_edge);
  auto top = [&](double x) { return rise * (x + hl) / length; };
  using V = Eigen::Vector3d;
  addGrid(m, xs, ys, [&](double x, double y) { return V(x, y, 0); }, -V::UnitZ());        // bottom
  addGrid(m, xs, ys, [&](double x, double y) { return V(x, y, top(x)); }, V(-rise, 0, length));  // slope
  addGrid(m, ys, zs, [&](double y, double z) { return V(hl, y, z); }, V::UnitX());        // high end
  // Sides: strips between the x breaks; the last one fans to the high end's z breaks.
  for (double s : {-1.0, 1.0}) {
    const V out(0, s, 0);
    const double y = s * hw;
    for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
      const int b0 = addVertex(m, xs[k], y, 0), t0 = addVertex(m, xs[k], y, top(xs[k]));
      const bool last = k + 2 == xs.size();
      if (!last) {
        const int b1 = addVertex(m, xs[k + 1], y, 0), t1 = addVertex(m, xs[k + 1], y, top(xs[k + 1]));
        addTri(m, b0, b1, t1, out);
        if (k > 0) addTri(m, b0, t1, t0, out);  // the first strip is a triangle (t0 = b0)
        continue;
      }
      std::vector<int> right;
      for (double z : zs) right.push_back(addVertex(m, hl, y, z));
      for (std::size_t i = 0; i + 1 < right.size(); ++i) addTri(m, b0, right[i], right[i + 1], out);
      if (k > 0) addTri(m, b0, right.back(), t0, out);
    }
  }
  return weld(m);
}

TriangleMesh slab(const Eigen::Vector2d& size, double thickness, const std::vector<Hole>& holes, double max_edge) {
  const Eigen::Vector2d lo = -size / 2, hi = size / 2;
  std::vector<double> xs{lo.x(), hi.x()}, ys{lo.y(), hi.y()};
  for (const Hole& h : holes) {
    for (double x : {h.min.x(), h.max.x()}) xs.push_back(std::clamp(x, lo.x(), hi.x()));
    for (double y : {h.min.y(), h.max.y()}) ys.push_back(std::clamp(y, lo.y(), hi.y()));
  }
  for (auto* v : {&xs, &ys}) {
    std::sort(v->begin(), v->end());
    v->erase(std::unique(v->begin(), v->end()), v->end());
    std::vector<double> fine;  // no cell longer than max_edge
    for (std::size_t i = 0; i + 1 < v->size(); ++i) {
      const auto b = breaks((*v)[i], (*v)[i + 1], max_edge);
      fine.insert(fine.end(), b.begin(), b.end() - 1);
    }
    fine.push_back(v->back());
    *v = fine;
  }
  const int nx = static_cast<int>(xs.size()) - 1, ny = static_cast<int>(ys.size()) - 1;
  auto filled = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= nx || j >= ny) return false;
    const double cx = (xs[i] + xs[i + 1]) / 2, cy = (ys[j] + ys[j + 1]) / 2;
    for (const Hole& h : holes)
      if (cx > h.min.x() && cx < h.max.x() && cy > h.min.y() && cy < h.max.y()) return false;
    return true;
  };
  // Shared vertex lattice (top z = 0, bottom z = -thickness): no T-junctions.
  TriangleMesh m;
  auto vid = [&](int i, int j, int k) { return (k * (ny + 1) + j) * (nx + 1) + i; };
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) addVertex(m, xs[i], ys[j], k ? -thickness : 0.0);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (!filled(i, j)) continue;
      addQuad(m, vid(i, j, 0), vid(i + 1, j, 0), vid(i + 1, j + 1, 0), vid(i, j + 1, 0), up);
      addQuad(m, vid(i, j, 1), vid(i + 1, j, 1), vid(i + 1, j + 1, 1), vid(i, j + 1, 1), -up);
      if (!filled(i - 1, j))
        addQuad(m, vid(i, j, 0), vid(i, j + 1, 0), vid(i, j + 1, 1), vid(i, j, 1), -Eigen::Vector3d::UnitX());
      if (!filled(i + 1, j))
        addQuad(m, vid(i + 1, j, 0), vid(i + 1, j + 1, 0), vid(i + 1, j + 1, 1), vid(i + 1, j, 1),
                Eigen::Vector3d::UnitX());
      if (!filled(i, j - 1))
        addQuad(m, vid(i, j, 0), vid(i + 1, j, 0), vid(i + 1, j, 1), vid(i, j, 1), -Eigen::Vector3d::UnitY());
      if (!filled(i, j + 1))
        addQuad(m, vid(i, j + 1, 0), vid(i + 1, j + 1, 0), vid(i + 1, j + 1, 1), vid(i, j + 1, 1),
                Eigen::Vector3d::UnitY());
    }
  }
  // Drop lattice vertices no triangle uses (keeps the vertex list tidy).
  std::vector<int> remap(m.vertices.size(), -1);
  TriangleMesh out;
  for (auto& t : m.triangles) {
    for (int k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t>(t[k])];
      if (r < 0) {
        out.vertices.push_back(m.vertices[static_cast<std::size_t>(t[k])]);
        r = static_cast<int>(out.vertices.size()) - 1;
      }
      t[k] = r;
    }
    out.triangles.push_back(t);
  }
  return out;
}

TriangleMesh heightfield(int nx, int ny, double cell, const std::vector<double>& heights) {
  TriangleMesh m;
  const double x0 = -nx * cell / 2, y0 = -ny * cell / 2;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i)
      addVertex(m, x0 + i * cell, y0 + j * cell, heights[static_cast<std::size_t>(j * (nx + 1) + i)]);
  auto vid = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.emplace_back(vid(i, j), vid(i + 1, j), vid(i + 1, j + 1));
      m.triangles.emplace_back(vid(i, j), vid(i + 1, j + 1), vid(i, j + 1));
    }
  return m;
}

std::vector<double> proceduralHeights(int nx, int ny, double cell, const TerrainRecipe& r) {
  struct Wave {
    double kx, ky, phase, amp;
  };
  SplitMix rng{r.seed};
  std::vector<Wave> waves;
  for (int o = 0; o < r.octaves; ++o) {
    const double amp = r.amplitude / std::pow(2.0, o), lambda = r.wavelength / std::pow(2.0, o);
    for (int w = 0; w < 3; ++w) {  // three directions per octave: no visible grain
      const double dir = 2.0 * kPi * rng.uniform();
      const double k = 2.0 * kPi / (lambda * (0.8 + 0.4 * rng.uniform()));
      waves.push_back({k * std::cos(dir), k * std::sin(dir), 2.0 * kPi * rng.uniform(), amp / 3.0});
    }
  }
  std::vector<double> h(static_cast<std::size_t>((nx + 1) * (ny + 1)));
  const double x0 = -nx * cell / 2, y0 = -ny * cell / 2;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      double z = 0;
      for (const Wave& w : waves) z += w.amp * std::sin(w.kx * (x0 + i * cell) + w.ky * (y0 + j * cell) + w.phase);
      h[static_cast<std::size_t>(j * (nx + 1) + i)] = z;
    }
  const double steepest = maxSlopeDeg(heightfield(nx, ny, cell, h));
  if (steepest > r.max_slope_deg && steepest > 0) {
    const double s = std::tan(r.max_slope_deg * kPi / 180.0) / std::tan(steepest * kPi / 180.0);
    for (double& z : h) z *= s;
  }
  return h;
}

double maxSlopeDeg(const TriangleMesh& mesh) {
  double best = 0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = (at(mesh, t[1]) - at(mesh, t[0])).cross(at(mesh, t[2]) - at(mesh, t[0]));
    if (n.norm() <= 0) continue;
    best = std::max(best, std::acos(std::min(1.0, std::abs(n.z()) / n.norm())) * 180.0 / kPi);
  }
  return best;
}

TriangleMesh loadMeshFile(const std::string& path) {
  Assimp::Importer importer;
  // Points and lines are dropped: only surfaces are geometry.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Coordinates are taken as stored (the world is z-up); Assimp would otherwise turn a
  // Z_UP COLLADA file to y-up. A y-up model is stood up with roll_deg: 90 in the world file.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices |
                aiProcess_SortByPType);
  if (!scene) {
    std::string reason = importer.GetErrorString();
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    throw std::runtime_error("cannot read mesh: " + reason);
  }
  TriangleMesh m;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* am = scene->mMeshes[mi];
    const int base = static_cast<int>(m.vertices.size());
    for (unsigned v = 0; v < am->mNumVertices; ++v)
      m.vertices.emplace_back(am->mVertices[v].x, am->mVertices[v].y, am->mVertices[v].z);
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      m.triangles.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[1]),
                               base + static_cast<int>(face.mIndices[2]));
    }
  }
  if (m.triangles.empty()) throw std::runtime_error("mesh has no triangles");
  return m;
}

void placeMesh(TriangleMesh& mesh, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation,
               const Eigen::Vector3d& scale) {
  for (auto& v : mesh.vertices)
    v = (rotation * scale.cwiseProduct(v.cast<double>()) + translation).cast<float>();
}

double signedVolume(const TriangleMesh& mesh) {
  double vol = 0;
  for (const auto& t : mesh.triangles)
    vol += at(mesh, t[0]).dot(at(mesh, t[1]).cross(at(mesh, t[2]))) / 6.0;
  return vol;
}

}  // namespace explore::tess
