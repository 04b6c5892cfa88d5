// Backend-independent snapshot drawing: legacy fixed-function GL (1.x) into
// the current context, plus the header drawn on the CPU after read-back so
// that text never depends on GL fonts.
#include "sim/render_scene.hpp"

#include <GL/gl.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <stb_easy_font.h>

namespace explore::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kObliqueFovy = 40.0 * kPi / 180.0;
constexpr double kObliqueAzimuth = -135.0 * kPi / 180.0;  // eye to the south-west
constexpr double kObliqueElevation = 50.0 * kPi / 180.0;
constexpr double kRobotFootprint = 0.6;   // m (CMU vehicle 0.6 x 0.6)
constexpr double kRobotMinPixels = 14.0;  // markers stay visible in a 100 m world

void color(const Rgb& c) { glColor3ub(c[0], c[1], c[2]); }

Eigen::Matrix4d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& center,
                       const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = (center - eye).normalized();
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

Eigen::Matrix4d ortho(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2.0 / (r - l);
  m(1, 1) = 2.0 / (t - b);
  m(2, 2) = -2.0 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  m(3, 3) = 1.0;
  return m;
}

Eigen::Matrix4d perspective(double fovy, double aspect, double n, double f) {
  const double c = 1.0 / std::tan(fovy / 2.0);
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = c / aspect;
  m(1, 1) = c;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2.0 * f * n / (n - f);
  m(3, 2) = -1.0;
  return m;
}

int textScale(int width, int height) { return std::max(1, std::min(width, height) / 450); }

// Keeps z <= z_max (plane 0) and, when `lower` is set, z >= z_min (plane 1), in world coordinates.
// Must be called while the modelview holds the camera's view matrix.
void setClip(double z_max, std::optional<double> z_min) {
  const GLdouble upper[4] = {0.0, 0.0, -1.0, z_max};
  glClipPlane(GL_CLIP_PLANE0, upper);
  glEnable(GL_CLIP_PLANE0);
  if (z_min) {
    const GLdouble lower[4] = {0.0, 0.0, 1.0, -*z_min};
    glClipPlane(GL_CLIP_PLANE1, lower);
    glEnable(GL_CLIP_PLANE1);
  } else {
    glDisable(GL_CLIP_PLANE1);
  }
}

void noClip() {
  glDisable(GL_CLIP_PLANE0);
  glDisable(GL_CLIP_PLANE1);
}

Rgb scaled(const Rgb& c, double k) {
  auto f = [k](std::uint8_t v) {
    return static_cast<std::uint8_t>(std::clamp(std::lround(v * k), 0L, 255L));
  };
  return {f(c[0]), f(c[1]), f(c[2])};
}

// The voxels that hide their neighbours' shared faces, as bits over the voxels'
// bounding box (a few 100 kB for the shipped worlds; a box beyond kMaxBits culls nothing).
class VoxelGrid {
 public:
  static constexpr std::uint64_t kMaxBits = std::uint64_t(1) << 28;  // 32 MiB
  bool init(const Eigen::Array3i& lo, const Eigen::Array3i& hi) {
    lo_ = lo - 1;  // a margin of one, so that neighbour look-ups need no bounds check
    n_ = hi - lo + 3;
    const std::uint64_t bits = std::uint64_t(n_.x()) * std::uint64_t(n_.y()) * std::uint64_t(n_.z());
    if (bits > kMaxBits) return false;
    words_.assign((bits + 63) / 64, 0);
    return true;
  }
  std::uint64_t index(const Eigen::Array3i& k) const {
    const Eigen::Array3i r = k - lo_;
    return (std::uint64_t(r.z()) * std::uint64_t(n_.y()) + std::uint64_t(r.y())) * std::uint64_t(n_.x()) +
           std::uint64_t(r.x());
  }
  void set(std::uint64_t i) { words_[i >> 6] |= std::uint64_t(1) << (i & 63); }
  bool test(std::uint64_t i) const { return (words_[i >> 6] >> (i & 63)) & 1; }
  std::uint64_t strideY() const { return std::uint64_t(n_.x()); }
  std::uint64_t strideZ() const { return std::uint64_t(n_.x()) * std::uint64_t(n_.y()); }

 private:
  Eigen::Array3i lo_ = Eigen::Array3i::Zero(), n_ = Eigen::Array3i::Zero();
  std::vector<std::uint64_t> words_;
};

}  // namespace

void voxelQuads(const SnapshotData& data, ViewKind view, double voxel, std::optional<double> cut_z,
                bool hidden_faces, VoxelQuads& out) {
  out.xyz.clear();
  out.rgb.clear();
  if (data.explored.empty()) return;
  const bool by_time = data.explored_first_seen_s.size() == data.explored.size();
  float zlo = data.explored.front().z(), zhi = zlo;
  for (const auto& v : data.explored) {
    zlo = std::min(zlo, v.z());
    zhi = std::max(zhi, v.z());
  }
  const double t_span = data.first_seen_max_s > 0 ? data.first_seen_max_s : std::max(data.time_s, 1e-6);
  const float h = static_cast<float>(voxel / 2.0);
  const bool top_only = view == ViewKind::TopDown;
  // The voxels' grid indices; culling only when every centre lies on the voxel grid
  // (a render.voxel_m other than the 0.5 m the centres come on draws every face).
  const std::size_t n = data.explored.size();
  const auto key = [&](const Eigen::Vector3f& c) {
    return (c.cast<double>().array() / voxel - 0.5).round().cast<int>();
  };
  bool cull = !hidden_faces;
  Eigen::Array3i lo = key(data.explored.front()), hi = lo;
  for (std::size_t i = 0; cull && i < n; ++i) {
    const Eigen::Array3i k = key(data.explored[i]);
    const Eigen::Array3d off = data.explored[i].cast<double>().array() / voxel - 0.5 - k.cast<double>();
    if (off.abs().maxCoeff() > 1e-3) cull = false;
    lo = lo.min(k);
    hi = hi.max(k);
  }
  // A neighbour hides the face it shares with a voxel: that face lies inside the
  // explored set, behind the neighbour's own faces, which the camera (from above, or
  // from the south-west and above, seeing +z, -y and -x faces) sees first. A neighbour
  // reaching above the cut is clipped open and hides nothing.
  VoxelGrid occluders;
  cull = cull && occluders.init(lo, hi);
  if (cull)
    for (const auto& c : data.explored)
      if (!cut_z || double(c.z()) + h <= *cut_z) occluders.set(occluders.index(key(c)));
  const std::size_t faces = top_only ? 1 : 3;
  out.xyz.reserve(n * faces * 12);
  out.rgb.reserve(n * faces * 12);
  auto quad = [&](const Eigen::Vector3f (&q)[4], const Rgb& c) {
    for (const auto& p : q) {
      out.xyz.insert(out.xyz.end(), {p.x(), p.y(), p.z()});
      out.rgb.insert(out.rgb.end(), {c[0], c[1], c[2]});
    }
  };
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f& v = data.explored[i];
    bool top = true, south = !top_only, west = !top_only;
    if (cull) {
      const std::uint64_t at = occluders.index(key(v));
      top = !occluders.test(at + occluders.strideZ());
      south = south && !occluders.test(at - occluders.strideY());
      west = west && !occluders.test(at - 1);
      if (!top && !south && !west) continue;
    }
    const double t = by_time ? data.explored_first_seen_s[i] / t_span
                             : (zhi > zlo ? (v.z() - zlo) / (zhi - zlo) : 0.5);
    const Rgb c = explorationColor(std::clamp(t, 0.0, 1.0));
    const float x0 = v.x() - h, x1 = v.x() + h, y0 = v.y() - h, y1 = v.y() + h;
    const float z0 = v.z() - h, z1 = v.z() + h;
    if (top) quad({{x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1}}, c);
    if (south) quad({{x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1}}, scaled(c, 0.62));  // -y face
    if (west) quad({{x0, y0, z0}, {x0, y1, z0}, {x0, y1, z1}, {x0, y0, z1}}, scaled(c, 0.78));   // -x face
  }
}

VoxelQuads voxelQuads(const SnapshotData& data, ViewKind view, double voxel,
                      std::optional<double> cut_z, bool hidden_faces) {
  VoxelQuads out;
  voxelQuads(data, view, voxel, cut_z, hidden_faces, out);
  return out;
}

namespace {

// Explored voxels: top faces only (top-down) or the three faces the oblique camera sees,
// of those on the explored set's surface (voxelQuads).
// `q`: the scene's buffers, kept from one snapshot to the next (a few MB: fresh ones
// cost page faults on every frame).
void drawVoxels(const SnapshotData& data, ViewKind view, const RenderParams& params,
                std::optional<double> cut_z, VoxelQuads& q) {
  voxelQuads(data, view, params.voxel_m, cut_z, params.hidden_faces, q);
  if (q.xyz.empty()) return;
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  glVertexPointer(3, GL_FLOAT, 0, q.xyz.data());
  glColorPointer(3, GL_UNSIGNED_BYTE, 0, q.rgb.data());
  glDrawArrays(GL_QUADS, 0, static_cast<GLsizei>(q.xyz.size() / 3));
  glDisableClientState(GL_COLOR_ARRAY);
  glDisableClientState(GL_VERTEX_ARRAY);
}

void drawTree(const WindowResult& w) {
  color(colors::kTree);
  glLineWidth(1.0f);
  glBegin(GL_LINES);
  for (std::size_t i = 0; i < w.nodes.size() && i < w.parents.size(); ++i) {
    const int p = w.parents[i];
    if (p < 0 || static_cast<std::size_t>(p) >= w.nodes.size()) continue;
    glVertex3d(w.nodes[p].x(), w.nodes[p].y(), w.nodes[p].z());
    glVertex3d(w.nodes[i].x(), w.nodes[i].y(), w.nodes[i].z());
  }
  glEnd();
  glPointSize(3.0f);
  glBegin(GL_POINTS);
  for (const auto& n : w.nodes) glVertex3d(n.x(), n.y(), n.z());
  glEnd();
}

// Frontiers: small squares; the best one (frontiers are sorted best first) larger.
void drawFrontiers(const WindowResult& w, int image_w) {
  const float k = std::max(1.0f, image_w / 512.0f);
  for (std::size_t i = w.frontiers.size(); i-- > 0;) {  // best last, so it is on top
    const auto& p = w.frontiers[i].position;
    const bool best = i == 0;
    for (int pass = 0; pass < 2; ++pass) {
      color(pass == 0 ? colors::kRobotOutline : colors::kFrontier);
      glPointSize(k * (best ? (pass == 0 ? 7.0f : 5.0f) : (pass == 0 ? 3.0f : 2.0f)));
      glBegin(GL_POINTS);
      glVertex3d(p.x(), p.y(), p.z());
      glEnd();
    }
  }
}

// The goal: a cyan diamond with a black outline, larger than the best frontier's square.
void drawGoal(const Eigen::Vector3d& g, const Camera& cam) {
  const double m = cam.metresPerPixel(g);
  for (int pass = 0; pass < 2; ++pass) {
    const double r = (pass == 0 ? 11.0 : 8.0) * m * std::max(1.0, cam.image_w / 512.0);
    color(pass == 0 ? colors::kRobotOutline : colors::kGoal);
    glBegin(GL_QUADS);
    glVertex3d(g.x() + r, g.y(), g.z() + 0.1);
    glVertex3d(g.x(), g.y() + r, g.z() + 0.1);
    glVertex3d(g.x() - r, g.y(), g.z() + 0.1);
    glVertex3d(g.x(), g.y() - r, g.z() + 0.1);
    glEnd();
  }
}

void drawWindow(const Rect& r, double z) {
  if (r.empty()) return;
  color(colors::kWindow);
  glLineWidth(2.5f);
  glBegin(GL_LINE_LOOP);
  glVertex3d(r.min.x(), r.min.y(), z);
  glVertex3d(r.max.x(), r.min.y(), z);
  glVertex3d(r.max.x(), r.max.y(), z);
  glVertex3d(r.min.x(), r.max.y(), z);
  glEnd();
}

void drawTrajectory(const std::vector<Eigen::Vector3d>& traj) {
  if (traj.size() < 2) return;
  color(colors::kTrajectory);
  glLineWidth(2.0f);
  glBegin(GL_LINE_STRIP);
  for (const auto& p : traj) glVertex3d(p.x(), p.y(), p.z() + 0.1);
  glEnd();
}

// The robot: an oriented box (footprint at least kRobotMinPixels wide) with a heading tick.
void drawRobot(const Pose& robot, const Camera& cam, ViewKind view) {
  const double s = std::max(kRobotFootprint, kRobotMinPixels * cam.metresPerPixel(robot.position));
  const Eigen::Matrix3d R = robot.rotation();
  const Eigen::Vector3d o = robot.position;
  auto corner = [&](double x, double y, double z) {
    const Eigen::Vector3d p = o + R * Eigen::Vector3d(x, y, z);
    glVertex3d(p.x(), p.y(), p.z());
  };
  const double hz = view == ViewKind::TopDown ? 0.0 : 0.6 * s;
  for (int pass = 0; pass < 2; ++pass) {
    const double h = pass == 0 ? 0.5 * s + 2.0 * cam.metresPerPixel(o) : 0.5 * s;
    const Rgb base = pass == 0 ? colors::kRobotOutline : colors::kRobot;
    glBegin(GL_QUADS);
    if (view == ViewKind::Oblique) {  // sides first: depth test is off, the top must win
      color(pass == 0 ? base : scaled(base, 0.7));
      corner(-h, -h, 0); corner(h, -h, 0); corner(h, -h, hz); corner(-h, -h, hz);
      corner(-h, h, 0); corner(h, h, 0); corner(h, h, hz); corner(-h, h, hz);
      color(pass == 0 ? base : scaled(base, 0.85));
      corner(-h, -h, 0); corner(-h, h, 0); corner(-h, h, hz); corner(-h, -h, hz);
      corner(h, -h, 0); corner(h, h, 0); corner(h, h, hz); corner(h, -h, hz);
    }
    color(base);
    corner(-h, -h, hz); corner(h, -h, hz); corner(h, h, hz); corner(-h, h, hz);  // top
    glEnd();
  }
  // Heading: a black tick from the centre to the front edge.
  color(colors::kRobotOutline);
  glLineWidth(3.0f);
  glBegin(GL_LINES);
  corner(0, 0, hz);
  corner(0.5 * s, 0, hz);
  glEnd();
}

}  // namespace

Rgb surfaceGrey(const Eigen::Vector3f& n) {
  static const Eigen::Vector3f light = Eigen::Vector3f(-0.45f, -0.35f, 0.82f).normalized();
  const float k = std::abs(n.normalized().dot(light));
  const auto g = static_cast<std::uint8_t>(std::lround(95.0f + 120.0f * k));
  return {g, g, g};
}

Rgb explorationColor(double t) {
  // Viridis from 0.2 to 1.0 (the darkest purples would hide the trajectory).
  static const double stops[][3] = {{0.253, 0.265, 0.530}, {0.191, 0.407, 0.556},
                                    {0.147, 0.526, 0.556}, {0.122, 0.633, 0.531},
                                    {0.288, 0.742, 0.435}, {0.525, 0.833, 0.288},
                                    {0.762, 0.876, 0.137}, {0.993, 0.906, 0.144}};
  constexpr int n = 8;
  const double x = std::clamp(t, 0.0, 1.0) * (n - 1);
  const int i = std::min(static_cast<int>(x), n - 2);
  const double f = x - i;
  Rgb c;
  for (int k = 0; k < 3; ++k)
    c[k] = static_cast<std::uint8_t>(std::lround(255.0 * (stops[i][k] * (1 - f) + stops[i + 1][k] * f)));
  return c;
}

namespace {

// The legend's swatch labels, in order, and the colour bar's widest text; the header's
// layout and its height both come from them, so that the text always fits the band.
const char* const kLegend[] = {"robot", "trajectory", "RRT tree", "frontier", "goal", "window"};
constexpr const char* kBarLabel = "explored, first seen: 0 s";
constexpr const char* kBarWidestEnd = "99999 s";

// Lines the legend and the colour bar take at this width (items wrap at `right`).
int legendLines(int width, int s) {
  const int pad = 4 * s, right = width - pad, sw = 8 * s;
  int x = pad, lines = 1;
  auto room = [&](int w) {
    if (x > pad && x + w > right) {
      x = pad;
      ++lines;
    }
    x += w;
  };
  for (const char* label : kLegend) room(sw + 2 * s + textWidth(label, s) + 6 * s);
  room(textWidth(kBarLabel, s) + 6 * s + 60 * s + textWidth(kBarWidestEnd, s));
  return lines;
}

}  // namespace

int headerHeight(int width, int height) {
  const int s = textScale(width, height);
  return std::min(height / 3, 8 * s + 12 * s * (2 + legendLines(width, s)));
}


std::optional<Eigen::Vector2d> Camera::toPixel(const Eigen::Vector3d& p) const {
  const Eigen::Vector4d clip = projection * view * p.homogeneous();
  if (clip.w() <= 0.0) return std::nullopt;
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  const double gx = vp_x + (ndc.x() + 1.0) / 2.0 * vp_w;
  const double gy = vp_y + (ndc.y() + 1.0) / 2.0 * vp_h;
  return Eigen::Vector2d(gx, image_h - gy);
}

double Camera::metresPerPixel(const Eigen::Vector3d& p) const {
  if (orthographic) return 2.0 / projection(1, 1) / vp_h;
  const double depth = std::max(1e-3, -(view * p.homogeneous()).z());
  return 2.0 * depth * std::tan(fovy_rad / 2.0) / vp_h;
}

Eigen::AlignedBox3d meshBounds(const TriangleMesh& mesh) {
  Eigen::AlignedBox3d b;
  for (const auto& v : mesh.vertices) b.extend(v.cast<double>());
  return b;
}

Eigen::AlignedBox3d frameBox(const World& world) {
  Eigen::AlignedBox3d b = world.bounds;
  const Eigen::AlignedBox3d m = meshBounds(world.mesh);
  if (b.isEmpty()) b = m;
  if (b.isEmpty()) b = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, 0), Eigen::Vector3d(10, 10, 3));
  return b;
}

Camera makeCamera(const Eigen::AlignedBox3d& box, ViewKind view, int width, int height) {
  Camera cam;
  cam.image_w = width;
  cam.image_h = height;
  cam.vp_x = 0;
  cam.vp_y = 0;
  cam.vp_w = width;
  cam.vp_h = std::max(1, height - headerHeight(width, height));
  const double aspect = static_cast<double>(cam.vp_w) / cam.vp_h;
  const Eigen::Vector3d c = box.center();
  const Eigen::Vector3d size = box.sizes();
  if (view == ViewKind::TopDown) {
    cam.orthographic = true;
    const double margin = 0.03 * std::max(size.x(), size.y()) + 0.5;
    double hw = size.x() / 2.0 + margin, hh = size.y() / 2.0 + margin;
    if (hw / hh > aspect) hh = hw / aspect; else hw = hh * aspect;
    const double eye_z = box.max().z() + 10.0;
    cam.view = lookAt({c.x(), c.y(), eye_z}, {c.x(), c.y(), box.min().z()}, {0, 1, 0});
    cam.projection = ortho(-hw, hw, -hh, hh, 1.0, eye_z - box.min().z() + 10.0);
  } else {
    cam.orthographic = false;
    cam.fovy_rad = kObliqueFovy;
    const Eigen::Vector3d target(c.x(), c.y(), box.min().z() + 0.25 * size.z());
    const double r = 0.5 * size.norm() + 1.0;
    const double fit = std::min(kObliqueFovy, 2.0 * std::atan(std::tan(kObliqueFovy / 2) * aspect));
    const double d = 0.92 * r / std::sin(fit / 2.0);
    const Eigen::Vector3d dir(std::cos(kObliqueElevation) * std::cos(kObliqueAzimuth),
                              std::cos(kObliqueElevation) * std::sin(kObliqueAzimuth),
                              std::sin(kObliqueElevation));
    cam.view = lookAt(target + d * dir, target, {0, 0, 1});
    cam.projection = perspective(kObliqueFovy, aspect, std::max(0.1, d - 2.0 * r), d + 2.0 * r);
  }
  return cam;
}

GlScene::GlScene(const World& world, const RenderParams& params)
    : params_(params), box_(frameBox(world)) {
  const Eigen::AlignedBox3d mb = meshBounds(world.mesh);
  mesh_top_z_ = mb.isEmpty() ? box_.max().z() : mb.max().z();
  for (const auto& t : world.mesh.triangles) {
    const Eigen::Vector3f n = (world.mesh.vertices[t[1]] - world.mesh.vertices[t[0]])
                                  .cross(world.mesh.vertices[t[2]] - world.mesh.vertices[t[0]]);
    const float area2 = n.norm();
    if (area2 <= 0.0f || n.z() / area2 > -0.9f) continue;
    const float z = std::max({world.mesh.vertices[t[0]].z(), world.mesh.vertices[t[1]].z(),
                              world.mesh.vertices[t[2]].z()});
    ceilings_.emplace_back(z, 0.5f * area2);
  }
  surfaces_ = glGenLists(2);
  if (surfaces_ == 0) throw std::runtime_error("render: cannot allocate GL display lists");
  outlines_ = surfaces_ + 1;
  const auto& V = world.mesh.vertices;
  glNewList(surfaces_, GL_COMPILE);
  glBegin(GL_TRIANGLES);
  for (const auto& t : world.mesh.triangles) {
    const Eigen::Vector3f n = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
    if (n.squaredNorm() <= 0.0f) continue;
    color(surfaceGrey(n));
    for (int k = 0; k < 3; ++k) glVertex3f(V[t[k]].x(), V[t[k]].y(), V[t[k]].z());
  }
  glEnd();
  glEndList();
  // Steep triangles seen from above are edge-on; their non-vertical edges draw the walls.
  glNewList(outlines_, GL_COMPILE);
  glBegin(GL_LINES);
  for (const auto& t : world.mesh.triangles) {
    const Eigen::Vector3f n = (V[t[1]] - V[t[0]]).cross(V[t[2]] - V[t[0]]);
    if (n.squaredNorm() <= 0.0f || std::abs(n.normalized().z()) > 0.5f) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& a = V[t[k]];
      const Eigen::Vector3f& b = V[t[(k + 1) % 3]];
      const Eigen::Vector3f d = b - a;
      if (d.head<2>().norm() < 0.3f * d.norm()) continue;  // (near) vertical edge: a point from above
      glVertex3f(a.x(), a.y(), a.z());
      glVertex3f(b.x(), b.y(), b.z());
    }
  }
  glEnd();
  glEndList();
}

GlScene::~GlScene() {
  if (surfaces_ != 0) glDeleteLists(surfaces_, 2);
}

bool GlScene::overhead(double robot_z) const {
  double area = 0.0;
  for (const auto& [z, a] : ceilings_)
    if (z > robot_z + 1.0) area += a;
  const Eigen::Vector3d size = box_.sizes();
  return area > 0.05 * size.x() * size.y();
}

void GlScene::draw(const SnapshotData& data, ViewKind view, const Camera& cam) const {
  glViewport(cam.vp_x, cam.vp_y, cam.vp_w, cam.vp_h);
  glDisable(GL_LIGHTING);
  glDisable(GL_CULL_FACE);
  glShadeModel(GL_FLAT);
  glClearColor(colors::kBackground[0] / 255.0f, colors::kBackground[1] / 255.0f,
               colors::kBackground[2] / 255.0f, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(cam.projection.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(cam.view.data());

  const double robot_z = data.robot.position.z();
  const double cut = robot_z + params_.cut_above_m;
  const bool cutting = cut < mesh_top_z_ && overhead(robot_z);

  // World surfaces, pushed back a little so that explored voxels on them win the depth test.
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  if (cutting) setClip(cut, std::nullopt); else noClip();
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 2.0f);
  glCallList(surfaces_);
  glDisable(GL_POLYGON_OFFSET_FILL);
  drawVoxels(data, view, params_, cutting ? std::optional<double>(cut) : std::nullopt, quads_);

  if (view == ViewKind::TopDown) {
    // Wall outlines of the robot's level only (the floor below would show through otherwise).
    glDisable(GL_DEPTH_TEST);
    if (cutting) setClip(cut, robot_z - 1.0); else noClip();
    color(colors::kWallLine);
    glLineWidth(2.0f);
    glCallList(outlines_);
  }
  if (cutting) setClip(cut, std::nullopt); else noClip();
  if (data.window) {
    if (view == ViewKind::TopDown) glDisable(GL_DEPTH_TEST); else glEnable(GL_DEPTH_TEST);
    drawTree(*data.window);
  }
  noClip();
  // Markers always on top: they are what the picture is about.
  glDisable(GL_DEPTH_TEST);
  if (data.window) drawWindow(data.window->window, robot_z + 0.05);
  drawTrajectory(data.trajectory);
  if (data.window) drawFrontiers(*data.window, cam.image_w);
  if (data.goal) drawGoal(*data.goal, cam);
  drawRobot(data.robot, cam, view);
}

void fillRect(Image& img, int x0, int y0, int x1, int y1, const Rgb& c) {
  x0 = std::max(0, x0);
  y0 = std::max(0, y0);
  x1 = std::min(img.width, x1);
  y1 = std::min(img.height, y1);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      std::uint8_t* p = &img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)];
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
}

// stb_easy_font indexes its tables by (c - 32): anything outside printable ASCII becomes '?'.
std::string printable(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) c = '?';
  return out;
}

int textWidth(const std::string& text, int scale) {
  std::string copy = printable(text);
  return stb_easy_font_width(copy.data()) * scale;
}

int drawText(Image& img, int x, int y, const std::string& text, const Rgb& c, int scale) {
  std::string copy = printable(text);
  std::vector<char> buffer(std::max<std::size_t>(1, copy.size()) * 300);
  const int quads = stb_easy_font_print(0.0f, 0.0f, copy.data(), nullptr, buffer.data(),
                                        static_cast<int>(buffer.size()));
  struct Vertex {
    float x, y, z;
    unsigned char c[4];
  };
  const auto* v = reinterpret_cast<const Vertex*>(buffer.data());
  for (int q = 0; q < quads; ++q) {
    const Vertex* a = v + 4 * q;
    const float qx0 = std::min(a[0].x, a[2].x), qx1 = std::max(a[0].x, a[2].x);
    const float qy0 = std::min(a[0].y, a[2].y), qy1 = std::max(a[0].y, a[2].y);
    fillRect(img, x + static_cast<int>(std::lround(qx0 * scale)),
             y + static_cast<int>(std::lround(qy0 * scale)),
             x + static_cast<int>(std::lround(qx1 * scale)),
             y + static_cast<int>(std::lround(qy1 * scale)), c);
  }
  return x + textWidth(text, scale);
}

std::string fitText(const std::string& text, int scale, int max_width) {
  if (textWidth(text, scale) <= max_width) return text;
  std::string t = text;
  while (!t.empty() && textWidth(t + "...", scale) > max_width) t.pop_back();
  return t.empty() ? "" : t + "...";
}

void drawHeader(Image& img, const SnapshotData& data, ViewKind view) {
  const int s = textScale(img.width, img.height);
  const int hh = headerHeight(img.width, img.height);
  fillRect(img, 0, 0, img.width, hh, colors::kHeader);
  fillRect(img, 0, hh - s, img.width, hh, {160, 160, 160});
  const int pad = 4 * s;
  const int right = img.width - pad;  // nothing is drawn beyond this
  const int line = 12 * s;
  char buf[256];

  std::string title = data.title.empty() ? "snapshot" : data.title;
  title += view == ViewKind::TopDown ? "   [top-down]" : "   [oblique]";
  const int title_end = drawText(img, pad, pad, fitText(title, s, right - pad), colors::kText, s);

  double traveled = 0.0;
  for (std::size_t i = 1; i < data.trajectory.size(); ++i)
    traveled += (data.trajectory[i] - data.trajectory[i - 1]).norm();
  std::snprintf(buf, sizeof buf, "t %.1f s   explored %.1f m^3   path %.1f m", data.time_s,
                data.explored_volume_m3, traveled);
  std::string l2 = buf;
  if (data.window) {
    std::snprintf(buf, sizeof buf, "tree %zu nodes, %zu frontiers, %ld attempts",
                  data.window->nodes.size(), data.window->frontiers.size(),
                  data.window->stats.attempts);
    const int w = textWidth(buf, s);
    if (title_end + 6 * s + w <= right)
      drawText(img, right - w, pad, buf, colors::kText, s);  // right of the title
    else
      l2 += std::string("   ") + buf;
  }
  drawText(img, pad, pad + line, fitText(l2, s, right - pad), colors::kText, s);

  // Legend: swatches, wrapping onto the next line when the width runs out, then the
  // first-seen colour bar.
  int x = pad;
  int y = pad + 2 * line;
  const int sw = 8 * s;
  auto room = [&](int w) {
    if (x > pad && x + w > right) {
      x = pad;
      y += line;
    }
  };
  auto item = [&](const Rgb& c, const std::string& label) {
    room(sw + 2 * s + textWidth(label, s));
    fillRect(img, x, y, x + sw, y + sw, colors::kRobotOutline);
    fillRect(img, x + s, y + s, x + sw - s, y + sw - s, c);
    x = drawText(img, x + sw + 2 * s, y, label, colors::kText, s) + 6 * s;
  };
  const Rgb swatches[] = {colors::kRobot, colors::kTrajectory, colors::kTree,
                          colors::kFrontier, colors::kGoal, colors::kWindow};
  for (std::size_t i = 0; i < std::size(kLegend); ++i) item(swatches[i], kLegend[i]);
  const bool by_time = data.explored_first_seen_s.size() == data.explored.size();
  const double span = data.first_seen_max_s > 0 ? data.first_seen_max_s : data.time_s;
  const std::string label = by_time ? kBarLabel : "explored, by height: low";
  if (by_time) std::snprintf(buf, sizeof buf, "%.0f s", span);
  else std::snprintf(buf, sizeof buf, "high");
  room(textWidth(label, s) + 6 * s + 60 * s + textWidth(kBarWidestEnd, s));
  // Narrower than one legend line: a shorter bar.
  const int bar = std::clamp(right - x - textWidth(label, s) - 6 * s - textWidth(buf, s), 10 * s, 60 * s);
  x = drawText(img, x, y, label, colors::kText, s) + 3 * s;
  for (int i = 0; i < bar; ++i) fillRect(img, x + i, y, x + i + 1, y + sw, explorationColor(i / (bar - 1.0)));
  if (by_time && data.first_seen_max_s > 0) {
    // Where this frame is on the run's scale: a black tick.
    const int at = x + static_cast<int>(std::lround(std::clamp(data.time_s / span, 0.0, 1.0) * (bar - 1)));
    fillRect(img, at - s / 2, y - 2 * s, at - s / 2 + std::max(1, s), y + sw + 2 * s, colors::kText);
  }
  x += bar + 3 * s;
  drawText(img, x, y, buf, colors::kText, s);
}

void drawScaleBar(Image& img, const Camera& cam) {
  if (!cam.orthographic || cam.vp_w <= 0) return;
  const int s = textScale(img.width, img.height);
  const double mpp = cam.metresPerPixel(Eigen::Vector3d::Zero());
  // The largest 1, 2 or 5 x 10^k metres up to a fifth of the view's width.
  const double target = 0.2 * cam.vp_w * mpp;
  double len = std::pow(10.0, std::floor(std::log10(target)));
  if (5 * len <= target) len *= 5;
  else if (2 * len <= target) len *= 2;
  const int px = static_cast<int>(std::lround(len / mpp));
  char buf[32];
  std::snprintf(buf, sizeof buf, len >= 1 ? "%.0f m" : "%.1f m", len);
  const int pad = 4 * s, th = 3 * s;
  const int x0 = pad * 2, y1 = img.height - pad * 2;  // the bar's bottom
  const int text_w = textWidth(buf, s);
  // A white box behind, so that the bar reads on any floor.
  fillRect(img, x0 - pad, y1 - th - 10 * s - pad, x0 + std::max(px, text_w) + pad, y1 + pad, colors::kHeader);
  fillRect(img, x0, y1 - th, x0 + px, y1, colors::kText);
  fillRect(img, x0, y1 - th - 3 * s, x0 + s, y1, colors::kText);            // end ticks
  fillRect(img, x0 + px - s, y1 - th - 3 * s, x0 + px, y1, colors::kText);
  drawText(img, x0 + (px - text_w) / 2, y1 - th - 10 * s, buf, colors::kText, s);
}

}  // namespace explore::render
