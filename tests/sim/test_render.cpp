// Snapshots of tiny inline worlds whose pixels are known: where the wall, the
// robot, the explored voxels and the background must appear.
#include "sim/render.hpp"
#include "sim/render_scene.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <tuple>
#include <stdexcept>

namespace explore {
namespace {

using render::Rgb;
namespace colors = render::colors;

void addQuad(TriangleMesh& m, const Eigen::Vector3f& a, const Eigen::Vector3f& b,
             const Eigen::Vector3f& c, const Eigen::Vector3f& d) {
  const int i = static_cast<int>(m.vertices.size());
  m.vertices.insert(m.vertices.end(), {a, b, c, d});
  m.triangles.emplace_back(i, i + 1, i + 2);
  m.triangles.emplace_back(i, i + 2, i + 3);
}

void addBox(TriangleMesh& m, const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const float x0 = lo.x(), y0 = lo.y(), z0 = lo.z(), x1 = hi.x(), y1 = hi.y(), z1 = hi.z();
  addQuad(m, {x0, y0, z1}, {x1, y0, z1}, {x1, y1, z1}, {x0, y1, z1});  // top
  addQuad(m, {x0, y0, z0}, {x0, y1, z0}, {x1, y1, z0}, {x1, y0, z0});  // bottom
  addQuad(m, {x0, y0, z0}, {x1, y0, z0}, {x1, y0, z1}, {x0, y0, z1});  // -y
  addQuad(m, {x0, y1, z0}, {x0, y1, z1}, {x1, y1, z1}, {x1, y1, z0});  // +y
  addQuad(m, {x0, y0, z0}, {x0, y0, z1}, {x0, y1, z1}, {x0, y1, z0});  // -x
  addQuad(m, {x1, y0, z0}, {x1, y1, z0}, {x1, y1, z1}, {x1, y0, z1});  // +x
}

// A 20 x 20 m floor and a 0.4 m thick, 3 m high wall at x = 3..3.4, y = -5..5.
World floorAndWall() {
  World w;
  w.name = "tiny";
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-12, -12, -1), Eigen::Vector3d(12, 12, 4));
  addQuad(w.mesh, {-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0});
  addBox(w.mesh, {3.0f, -5.0f, 0.0f}, {3.4f, 5.0f, 3.0f});
  return w;
}

RenderParams smallParams() {
  RenderParams p;
  p.width = 320;
  p.height = 320;
  return p;
}

Rgb pixel(const Image& img, const Eigen::Vector2d& px) {
  const int x = static_cast<int>(px.x()), y = static_cast<int>(px.y());
  EXPECT_TRUE(x >= 0 && x < img.width && y >= 0 && y < img.height) << x << "," << y;
  const std::uint8_t* p = &img.rgb[3 * (static_cast<std::size_t>(y) * img.width + x)];
  return {p[0], p[1], p[2]};
}

bool near(const Rgb& a, const Rgb& b) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(a[k]) - int(b[k])) > 4) return false;
  return true;
}

std::string str(const Rgb& c) {
  return "(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + ")";
}

#define EXPECT_COLOR(img, px, expected) \
  EXPECT_PRED2(near, pixel(img, px), expected) << "got " << str(pixel(img, px)) << " want " << str(expected)

render::Camera cameraFor(const World& w, const RenderParams& p, ViewKind v) {
  return render::makeCamera(render::frameBox(w), v, p.width, p.height);
}

std::string outPath(const std::string& name) {
  const std::string dir = std::string(EXPLORE_BINARY_DIR) + "/tests/render_out";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

TEST(Render, TopDownShowsWallRobotFloorAndBackground) {
  const World w = floorAndWall();
  const RenderParams p = smallParams();
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.title = "tiny";
  d.robot.position = {-5.0, 0.0, 0.0};
  const Image img = r->render(d, ViewKind::TopDown);
  ASSERT_EQ(img.width, p.width);
  ASSERT_EQ(img.height, p.height);
  ASSERT_EQ(img.rgb.size(), std::size_t(p.width * p.height * 3));
  writePng(img, outPath("topdown_tiny.png"));
  const auto cam = cameraFor(w, p, ViewKind::TopDown);

  // The wall (3 m high, cut at robot z + 2 m) is drawn as its outline at x = 3 and x = 3.4.
  EXPECT_COLOR(img, *cam.toPixel({3.0, 0.0, 0.0}), colors::kWallLine);
  EXPECT_COLOR(img, *cam.toPixel({3.4, 2.0, 0.0}), colors::kWallLine);
  // The floor is lit grey, away from the wall.
  EXPECT_COLOR(img, *cam.toPixel({-2.0, 6.0, 0.0}), render::surfaceGrey({0, 0, 1}));
  // Outside the floor (bounds are 24 m, the floor is 20 m): background.
  EXPECT_COLOR(img, *cam.toPixel({-11.5, -11.5, 0.0}), colors::kBackground);
  // The robot: red, just behind its centre (the heading tick runs forward from the centre).
  const Eigen::Vector2d rp = *cam.toPixel(d.robot.position);
  EXPECT_COLOR(img, rp + Eigen::Vector2d(-3, 3), colors::kRobot);
  // Two metres from the robot there is no robot any more.
  EXPECT_FALSE(near(pixel(img, *cam.toPixel({-3.0, 0.0, 0.0})), colors::kRobot));
  // The header carries text (black pixels in the band above the view).
  int dark = 0;
  for (int y = 0; y < render::headerHeight(p.width, p.height); ++y)
    for (int x = 0; x < img.width; ++x) dark += pixel(img, Eigen::Vector2d(x, y))[0] < 40;
  EXPECT_GT(dark, 50);
}

TEST(Render, ObliqueShowsWallFaceAndRobot) {
  const World w = floorAndWall();
  RenderParams p = smallParams();
  p.cut_above_m = 10.0;  // nothing cut: the whole wall stands
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.robot.position = {-5.0, -3.0, 0.0};
  const Image img = r->render(d, ViewKind::Oblique);
  writePng(img, outPath("oblique_tiny.png"));
  const auto cam = cameraFor(w, p, ViewKind::Oblique);
  // The camera looks from the south-west: the wall's -x face is seen, flat shaded.
  EXPECT_COLOR(img, *cam.toPixel({3.0, 0.0, 1.5}), render::surfaceGrey({-1, 0, 0}));
  EXPECT_COLOR(img, *cam.toPixel({3.2, 0.0, 3.0}), render::surfaceGrey({0, 0, 1}));  // its top
  EXPECT_COLOR(img, *cam.toPixel({-6.0, 5.0, 0.0}), render::surfaceGrey({0, 0, 1}));  // floor
  // The robot box's top face is red.
  const double s = std::max(0.6, 14 * cam.metresPerPixel(d.robot.position));
  EXPECT_COLOR(img, *cam.toPixel(d.robot.position + Eigen::Vector3d(-0.2 * s, 0.2 * s, 0.6 * s)),
               colors::kRobot);
}

TEST(Render, ExploredTreeFrontiersAndWindowAreDrawn) {
  const World w = floorAndWall();
  const RenderParams p = smallParams();
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.title = "tiny / ada / seed 1";
  d.time_s = 100.0;
  d.robot.position = {-5.0, 0.0, 0.0};
  d.trajectory = {{-9, -9, 0}, {-9, 0, 0}, {-5, 0, 0}};
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      d.explored.emplace_back(-8.75f + 0.5f * i, 3.25f + 0.5f * j, -0.25f);
      d.explored_first_seen_s.push_back(10.0f * i);
    }
  d.explored_volume_m3 = 12.5;
  WindowResult win;
  win.window.min = {-9, -6};
  win.window.max = {1, 2};
  win.nodes = {{-5, 0, 0.75}, {-5, -3, 0.75}, {-2, -3, 0.75}};
  win.parents = {-1, 0, 1};
  win.gains = {0, 0, 3};
  win.frontiers.push_back({{-2, -3, 0.75}, 3.0, 2});
  d.window = &win;
  const Image img = r->render(d, ViewKind::TopDown);
  writePng(img, outPath("topdown_tiny_explored.png"));
  const auto cam = cameraFor(w, p, ViewKind::TopDown);

  // Explored voxels are coloured by the time they were first seen (column i seen at 10 i s).
  EXPECT_COLOR(img, *cam.toPixel({-8.75, 5.0, 0.0}), render::explorationColor(0.0));
  EXPECT_COLOR(img, *cam.toPixel({-4.25, 5.0, 0.0}), render::explorationColor(0.9));
  EXPECT_COLOR(img, *cam.toPixel({-2.0, -3.0, 0.0}), colors::kFrontier);
  EXPECT_COLOR(img, *cam.toPixel({-5.0, -1.5, 0.0}), colors::kTree);     // edge node 0 -> 1
  EXPECT_COLOR(img, *cam.toPixel({-9.0, -3.0, 0.0}), colors::kTrajectory);
  EXPECT_COLOR(img, *cam.toPixel({1.0, -2.0, 0.0}), colors::kWindow);    // window's east side

  // Never blank: many colours, non-zero variance.
  std::set<int> distinct;
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3) {
    distinct.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
    const double g = img.rgb[i] + img.rgb[i + 1] + img.rgb[i + 2];
    sum += g;
    sum2 += g * g;
  }
  const double n = img.rgb.size() / 3.0;
  EXPECT_GT(sum2 / n - (sum / n) * (sum / n), 100.0);
  EXPECT_GE(distinct.size(), 8u);

  const Image obl = r->render(d, ViewKind::Oblique);
  writePng(obl, outPath("oblique_tiny_explored.png"));
  std::set<int> obl_colors;
  for (std::size_t i = 0; i + 2 < obl.rgb.size(); i += 3)
    obl_colors.insert(obl.rgb[i] << 16 | obl.rgb[i + 1] << 8 | obl.rgb[i + 2]);
  EXPECT_GE(obl_colors.size(), 8u);
}

// "First seen" colours are on the run's scale (0 to its duration), not the frame's:
// a voxel keeps its colour from one time-lapse frame to the next.
TEST(Render, FirstSeenColoursAreFixedOverTheRun) {
  const World w = floorAndWall();
  const RenderParams p = smallParams();
  auto r = makeOsmesaRenderer(w, p);
  const auto cam = cameraFor(w, p, ViewKind::TopDown);
  SnapshotData d;
  d.robot.position = {-5.0, -5.0, 0.0};
  d.explored = {{-7.25f, 5.25f, -0.25f}};
  d.explored_first_seen_s = {25.0f};
  d.first_seen_max_s = 100.0;
  for (const double t : {30.0, 90.0}) {
    d.time_s = t;
    const Image img = r->render(d, ViewKind::TopDown);
    writePng(img, outPath("topdown_first_seen_" + std::to_string(static_cast<int>(t)) + ".png"));
    EXPECT_COLOR(img, *cam.toPixel({-7.25, 5.25, 0.0}), render::explorationColor(0.25)) << "t " << t;
  }
}

TEST(Render, GoalIsDrawnAndTopDownHasAScaleBar) {
  const World w = floorAndWall();
  RenderParams p = smallParams();
  p.width = p.height = 512;
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.robot.position = {-5.0, 0.0, 0.0};
  d.goal = Eigen::Vector3d(-2.0, 6.0, 0.0);
  const Image img = r->render(d, ViewKind::TopDown);
  writePng(img, outPath("topdown_goal.png"));
  const auto cam = cameraFor(w, p, ViewKind::TopDown);
  EXPECT_COLOR(img, *cam.toPixel(*d.goal), colors::kGoal);
  EXPECT_FALSE(near(pixel(img, *cam.toPixel({-2.0, 2.0, 0.0})), colors::kGoal));
  // The legend names it: a cyan swatch in the header.
  int cyan = 0;
  for (int y = 0; y < render::headerHeight(p.width, p.height); ++y)
    for (int x = 0; x < img.width; ++x) cyan += near(pixel(img, Eigen::Vector2d(x, y)), colors::kGoal);
  EXPECT_GT(cyan, 10);
  // Scale bar: the 24 m wide frame gets a 2 or 5 m bar (a fifth of the width at most),
  // black, in the bottom-left corner below the floor.
  const double mpp = cam.metresPerPixel({0, 0, 0});
  int longest = 0;
  for (int y = img.height - 40; y < img.height; ++y) {
    int run = 0;
    for (int x = 0; x < img.width / 2; ++x) {
      run = pixel(img, Eigen::Vector2d(x, y))[0] < 40 ? run + 1 : 0;
      longest = std::max(longest, run);
    }
  }
  EXPECT_NEAR(longest * mpp, 5.0, 0.2);
  const Image obl = r->render(d, ViewKind::Oblique);  // no scale under perspective
  int obl_longest = 0;
  for (int y = obl.height - 40; y < obl.height; ++y) {
    int run = 0;
    for (int x = 0; x < obl.width / 2; ++x) {
      run = pixel(obl, Eigen::Vector2d(x, y))[0] < 40 ? run + 1 : 0;
      obl_longest = std::max(obl_longest, run);
    }
  }
  EXPECT_LT(obl_longest, 10);
}

// Every header text stays inside the image, however long the title and however
// narrow the image: the right margin is left white.
TEST(Render, HeaderTextStaysInsideTheFrame) {
  const World w = floorAndWall();
  for (const int width : {320, 200}) {
    RenderParams p = smallParams();
    p.width = width;
    auto r = makeOsmesaRenderer(w, p);
    SnapshotData d;
    d.title = "a very long world name / a detector with a long name / seed 123456789";
    d.time_s = 1234.5;
    d.explored_volume_m3 = 123456.7;
    d.robot.position = {-5.0, 0.0, 0.0};
    d.explored = {{-7.25f, 5.25f, -0.25f}};
    d.explored_first_seen_s = {25.0f};
    WindowResult win;
    win.nodes = {{-5, 0, 0.75}};
    win.parents = {-1};
    win.stats.attempts = 123456789;
    d.window = &win;
    const Image img = r->render(d, ViewKind::TopDown);
    writePng(img, outPath("topdown_long_header_" + std::to_string(width) + ".png"));
    int dark = 0, edge = 0;
    for (int y = 0; y < render::headerHeight(p.width, p.height) - 2; ++y)
      for (int x = 0; x < img.width; ++x) {
        const bool ink = pixel(img, Eigen::Vector2d(x, y))[0] < 40;
        dark += ink;
        edge += ink && x >= img.width - 3;
      }
    EXPECT_GT(dark, 100) << width;
    EXPECT_EQ(edge, 0) << width;
  }
  EXPECT_EQ(render::fitText("abcdef", 1, render::textWidth("abcdef", 1)), "abcdef");
  const std::string cut = render::fitText("abcdefghij", 1, render::textWidth("abc...", 1));
  EXPECT_EQ(cut, "abc...");
}

// Two floors 3 m apart: from the lower floor the slab above is cut away; from the
// upper floor the lower floor's explored voxel is hidden under the slab.
TEST(Render, MultiFloorIsCutAtTheRobotsLevel) {
  World w;
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-10, -10, -1), Eigen::Vector3d(10, 10, 5));
  addQuad(w.mesh, {-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0});
  addBox(w.mesh, {-10.0f, -10.0f, 3.0f}, {10.0f, 10.0f, 3.2f});
  const RenderParams p = smallParams();
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.time_s = 10.0;
  d.explored = {{2.25f, 2.25f, 0.25f}};
  d.explored_first_seen_s = {10.0f};
  const auto cam = cameraFor(w, p, ViewKind::TopDown);
  const auto voxel_px = *cam.toPixel({2.25, 2.25, 0.25});

  d.robot.position = {-5.0, -5.0, 0.0};
  const Image lower = r->render(d, ViewKind::TopDown);
  EXPECT_COLOR(lower, voxel_px, render::explorationColor(1.0));

  d.robot.position = {-5.0, -5.0, 3.2};
  const Image upper = r->render(d, ViewKind::TopDown);
  EXPECT_COLOR(upper, voxel_px, render::surfaceGrey({0, 0, 1}));
}

// Under open sky (no ceiling) nothing is cut: the 3 m wall stands whole at the default 2 m cut.
TEST(Render, OpenSkyIsNotCut) {
  const World w = floorAndWall();
  const RenderParams p = smallParams();
  auto r = makeOsmesaRenderer(w, p);
  SnapshotData d;
  d.robot.position = {-5.0, -3.0, 0.0};
  const Image img = r->render(d, ViewKind::Oblique);
  const auto cam = cameraFor(w, p, ViewKind::Oblique);
  EXPECT_COLOR(img, *cam.toPixel({3.0, 0.0, 2.7}), render::surfaceGrey({-1, 0, 0}));
}

// Brute-force oracle of the culling: a face is drawn exactly when no voxel lies across it
// (one reaching above the cut counting as none); quads compared as sets of
// (corner, colour) tuples.
using QuadKey = std::tuple<float, float, float, float, float, float, std::uint8_t>;
std::multiset<QuadKey> quadSet(const render::VoxelQuads& q) {
  std::multiset<QuadKey> s;
  for (std::size_t i = 0; i + 12 <= q.xyz.size(); i += 12) {
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min({q.xyz[i + a], q.xyz[i + 3 + a], q.xyz[i + 6 + a], q.xyz[i + 9 + a]});
      hi[a] = std::max({q.xyz[i + a], q.xyz[i + 3 + a], q.xyz[i + 6 + a], q.xyz[i + 9 + a]});
    }
    s.emplace(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2], q.rgb[i]);
  }
  return s;
}

TEST(Render, VoxelFacesInsideTheExploredSetAreLeftOut) {
  std::uint64_t state = 7;
  auto next = [&] { state = state * 6364136223846793005ULL + 1442695040888963407ULL; return state >> 33; };
  for (int trial = 0; trial < 20; ++trial) {
    SnapshotData d;
    d.time_s = 100.0;
    std::set<std::tuple<int, int, int>> cells;
    const int count = 50 + int(next() % 400);
    while (int(cells.size()) < count) cells.emplace(int(next() % 9) - 4, int(next() % 9) - 4, int(next() % 6) - 1);
    for (const auto& [x, y, z] : cells) {
      d.explored.emplace_back(0.5f * x + 0.25f, 0.5f * y + 0.25f, 0.5f * z + 0.25f);
      d.explored_first_seen_s.push_back(float(next() % 100));
    }
    const std::optional<double> cut = trial % 2 ? std::optional<double>(0.7 + 0.5 * double(next() % 4)) : std::nullopt;
    for (ViewKind view : {ViewKind::TopDown, ViewKind::Oblique}) {
      const render::VoxelQuads all = render::voxelQuads(d, view, 0.5, cut, true);
      const render::VoxelQuads culled = render::voxelQuads(d, view, 0.5, cut, false);
      // The oracle: every face of `all` whose neighbour across it is absent (or clipped).
      auto occludes = [&](int x, int y, int z) {
        return cells.count({x, y, z}) && (!cut || 0.5 * z + 0.5 <= *cut);
      };
      render::VoxelQuads want;
      const std::size_t per = view == ViewKind::TopDown ? 1 : 3;
      ASSERT_EQ(all.xyz.size(), cells.size() * per * 12);
      std::size_t v = 0;
      for (const Eigen::Vector3f& c : d.explored) {
        const int x = int(std::floor(c.x() / 0.5f)), y = int(std::floor(c.y() / 0.5f)), z = int(std::floor(c.z() / 0.5f));
        const bool keep[3] = {!occludes(x, y, z + 1), !occludes(x, y - 1, z), !occludes(x - 1, y, z)};
        for (std::size_t f = 0; f < per; ++f, ++v)
          if (keep[f]) {
            want.xyz.insert(want.xyz.end(), all.xyz.begin() + 12 * v, all.xyz.begin() + 12 * v + 12);
            want.rgb.insert(want.rgb.end(), all.rgb.begin() + 12 * v, all.rgb.begin() + 12 * v + 12);
          }
      }
      EXPECT_LT(culled.xyz.size(), all.xyz.size()) << "trial " << trial;
      EXPECT_EQ(quadSet(culled), quadSet(want)) << "trial " << trial;
    }
  }
}

// Centres off the voxel grid (render.voxel_m other than the grid's 0.5 m): every face.
TEST(Render, VoxelsOffTheirGridKeepEveryFace) {
  SnapshotData d;
  d.explored = {{0.25f, 0.25f, 0.25f}, {0.75f, 0.25f, 0.25f}, {0.25f, 0.25f, 0.75f}};
  EXPECT_EQ(render::voxelQuads(d, ViewKind::Oblique, 0.5, std::nullopt, false).xyz.size(), 3u * 3 * 12 - 2 * 12);
  EXPECT_EQ(render::voxelQuads(d, ViewKind::Oblique, 0.4, std::nullopt, false).xyz.size(), 3u * 3 * 12);
}

// The picture is the same without the hidden faces, but for pixels on the voxels' edges.
TEST(Render, HiddenVoxelFacesDoNotChangeThePicture) {
  const World w = floorAndWall();
  for (ViewKind view : {ViewKind::TopDown, ViewKind::Oblique}) {
    RenderParams p = smallParams();
    SnapshotData d;
    d.time_s = 50.0;
    d.robot.position = {-5.0, -3.0, 0.0};
    for (int x = -6; x < 6; ++x)
      for (int y = -6; y < 6; ++y)
        for (int z = 0; z < 4; ++z)
          if ((x + y + z) % 5 != 0) {
            d.explored.emplace_back(0.5f * x + 0.25f, 0.5f * y + 0.25f, 0.5f * z + 0.25f);
            d.explored_first_seen_s.push_back(float((x * 7 + y * 3 + z) & 31));
          }
    const Image culled = makeOsmesaRenderer(w, p)->render(d, view);
    p.hidden_faces = true;
    const Image all = makeOsmesaRenderer(w, p)->render(d, view);
    ASSERT_EQ(culled.rgb.size(), all.rgb.size());
    std::size_t differ = 0, voxel_px = 0;
    for (std::size_t i = 0; i < culled.rgb.size(); i += 3) {
      differ += !std::equal(&culled.rgb[i], &culled.rgb[i] + 3, &all.rgb[i]);
      voxel_px += !std::equal(&all.rgb[i], &all.rgb[i] + 3, colors::kBackground.begin());
    }
    EXPECT_GT(voxel_px, 5000u);
    EXPECT_LT(differ, voxel_px / 50) << "view " << int(view);
  }
}

TEST(Render, PngWritesAndReadsBack) {
  Image img;
  img.width = 7;
  img.height = 5;
  for (int i = 0; i < img.width * img.height * 3; ++i) img.rgb.push_back(static_cast<std::uint8_t>(i * 7));
  const std::string path = outPath("roundtrip.png");
  writePng(img, path);
  const Image back = readPng(path);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.rgb, img.rgb);

  // A real snapshot, too.
  auto r = makeOsmesaRenderer(floorAndWall(), smallParams());
  SnapshotData d;
  const Image snap = r->render(d, ViewKind::Oblique);
  writePng(snap, path);
  const Image snap_back = readPng(path);
  EXPECT_EQ(snap_back.width, 320);
  EXPECT_EQ(snap_back.height, 320);
  EXPECT_EQ(snap_back.rgb, snap.rgb);
}

TEST(Render, TextOutsidePrintableAsciiIsDrawnAsQuestionMarks) {
  Image img;
  img.width = 200;
  img.height = 20;
  img.rgb.assign(200 * 20 * 3, 255);
  const int end = render::drawText(img, 0, 0, "f\xc3\xa9" "e\t\n", colors::kText, 1);
  EXPECT_EQ(end, render::textWidth("f??e??", 1));
  int dark = 0;
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) dark += img.rgb[i] == 0;
  EXPECT_GT(dark, 10);
}

TEST(Render, BadInputThrowsClearErrors) {
  Image img;
  EXPECT_THROW(writePng(img, outPath("empty.png")), std::runtime_error);
  img.width = 2;
  img.height = 2;
  img.rgb.assign(12, 0);
  EXPECT_THROW(writePng(img, "/nonexistent-dir/x.png"), std::runtime_error);
  EXPECT_THROW(readPng("/nonexistent-dir/x.png"), std::runtime_error);
  RenderParams p;
  p.width = 0;
  EXPECT_THROW(makeOsmesaRenderer(floorAndWall(), p), std::runtime_error);
}

TEST(Render, SizeIsCheckedBeforeTheBufferIsAllocated) {
  // Issue 17: 100000 x 100000 allocated 40 GB before the 16..8192 check.
  RenderParams p;
  p.width = p.height = 100000;
  try {
    makeOsmesaRenderer(floorAndWall(), p);
    FAIL() << "a 100000 px image was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("16..8192"), std::string::npos) << e.what();
  }
}

TEST(Render, PngWriteFailureIsReported) {
  // A full device: stb's own writer ignored write and close errors.
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP();
  Image img;
  img.width = img.height = 16;
  img.rgb.assign(16 * 16 * 3, 0);
  const std::string dir = outPath("full_dir");
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir + "/x.png.tmp");
  std::filesystem::create_symlink("/dev/full", dir + "/x.png.tmp");
  try {
    writePng(img, dir + "/x.png");
    FAIL() << "a PNG write to a full device passed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
  std::filesystem::remove(dir + "/x.png.tmp");
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.png"));
}

TEST(Render, ExplorationColormapRunsFromBlueToYellow) {
  const Rgb lo = render::explorationColor(0.0), hi = render::explorationColor(1.0);
  EXPECT_GT(lo[2], lo[0]);  // blue-ish
  EXPECT_GT(hi[0], 200);    // yellow
  EXPECT_GT(hi[1], 200);
  EXPECT_EQ(render::explorationColor(-1.0), lo);
  EXPECT_EQ(render::explorationColor(2.0), hi);
}

}  // namespace
}  // namespace explore

namespace explore {
namespace {

// Points of the world's surfaces within `radius` of `c`, voxelised at 0.5 m: a stand-in
// for what a LiDAR at c would have seen (first seen ~ distance).
void fakeExplored(const World& w, const Eigen::Vector3d& c, double radius, double t, SnapshotData& d) {
  std::set<std::tuple<int, int, int>> keys;
  const auto& V = w.mesh.vertices;
  for (const auto& tri : w.mesh.triangles) {
    const Eigen::Vector3d a = V[tri[0]].cast<double>(), b = V[tri[1]].cast<double>(),
                          e = V[tri[2]].cast<double>();
    Eigen::AlignedBox3d box(a);
    box.extend(b);
    box.extend(e);
    if (box.exteriorDistance(c) > radius) continue;
    const int n = static_cast<int>(std::ceil(std::max({(b - a).norm(), (e - a).norm(), (e - b).norm()}) / 0.25));
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d p = a + (b - a) * (double(i) / n) + (e - a) * (double(j) / n);
        if ((p - c).norm() > radius) continue;
        keys.insert({int(std::floor(p.x() / 0.5)), int(std::floor(p.y() / 0.5)), int(std::floor(p.z() / 0.5))});
      }
  }
  for (const auto& [i, j, k] : keys) {
    const Eigen::Vector3f centre(0.5f * i + 0.25f, 0.5f * j + 0.25f, 0.5f * k + 0.25f);
    d.explored.push_back(centre);
    d.explored_first_seen_s.push_back(static_cast<float>(t * (centre.cast<double>() - c).norm() / radius));
  }
  d.explored_volume_m3 = 0.125 * keys.size();
}

// The generated worlds render in both views: never blank, the robot where it starts.
TEST(Render, ShippedWorldsShowTheRobotAtTheStart) {
  for (const char* name : {"corridor", "forest", "garage"}) {
    SCOPED_TRACE(name);
    const World w = loadWorld(name);
    RenderParams p;
    p.width = 900;
    p.height = 900;
    auto r = makeOsmesaRenderer(w, p);
    SnapshotData d;
    d.title = std::string(name) + " / synthetic coverage";
    d.time_s = 60.0;
    d.robot = w.start;
    const Eigen::Vector3d c = w.start.position;
    d.trajectory = {c - Eigen::Vector3d(6, 0, 0), c - Eigen::Vector3d(3, 1, 0), c};
    fakeExplored(w, c + Eigen::Vector3d(0, 0, 0.75), 15.0, d.time_s, d);
    WindowResult win;
    win.window.min = c.head<2>() - Eigen::Vector2d(15, 15);
    win.window.max = c.head<2>() + Eigen::Vector2d(15, 15);
    d.window = &win;
    for (const ViewKind v : {ViewKind::TopDown, ViewKind::Oblique}) {
      const Image img = r->render(d, v);
      writePng(img, outPath(std::string(v == ViewKind::TopDown ? "topdown_" : "oblique_") + name + ".png"));
      std::set<int> distinct;
      for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3)
        distinct.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
      EXPECT_GE(distinct.size(), 10u);
      const auto cam = cameraFor(w, p, v);
      const double s = std::max(0.6, 14 * cam.metresPerPixel(c));
      const Eigen::Matrix3d R = w.start.rotation();
      const Eigen::Vector3d probe =
          c + R * Eigen::Vector3d(-0.2 * s, 0.2 * s, v == ViewKind::TopDown ? 0.0 : 0.6 * s);
      EXPECT_COLOR(img, *cam.toPixel(probe), colors::kRobot);
    }
  }
}

}  // namespace
}  // namespace explore
