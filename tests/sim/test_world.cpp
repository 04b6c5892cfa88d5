// World loader: the schema, every bad input, the start pose, the ground-truth volume.
#include "sim/config.hpp"
#include "sim/world.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace explore {
namespace {

const std::string kData = EXPLORE_SOURCE_DIR "/tests/data/worlds/";

// Writes `yaml` to a file in the test's temp dir (next to copies of the mesh fixtures' paths).
std::string writeWorld(const std::string& name, const std::string& yaml) {
  const std::string path = testing::TempDir() + "explore_world_" + name + ".yaml";
  std::ofstream(path) << yaml;
  return path;
}

const char* kHeader =
    "name: t\n"
    "bounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
    "start: {x: 0, y: 0, yaw_deg: 0}\n";
const char* kFloor = "  - {type: box, position: [0, 0, -0.2], size: [20, 20, 0.2]}\n";

std::string withItems(const std::string& items) { return std::string(kHeader) + "items:\n" + kFloor + items; }

// Loads and returns the error message ("" if it loaded).
std::string errorOf(const std::string& path) {
  try {
    loadWorld(path);
  } catch (const WorldError& e) {
    return e.what();
  }
  return "";
}

TEST(World, LoadsTheTinyFixture) {
  const World w = loadWorld(kData + "tiny.yaml");
  EXPECT_EQ(w.name, "tiny");
  EXPECT_EQ(w.description, "a floor, a box, a wall with a ramp");
  EXPECT_EQ(w.items.size(), 3u);
  EXPECT_EQ(w.mesh.triangles.size(), 32u + 12u + 8u);  // the 20 m floor is split into 10 m pieces
  EXPECT_EQ(w.items[0].tag, "floor");
  EXPECT_EQ(w.items[2].type, "ramp");
  EXPECT_EQ(w.items[2].first_triangle, 44u);
  EXPECT_TRUE(w.bounds.min().isApprox(Eigen::Vector3d(-10, -10, -1)));
  EXPECT_NEAR(w.start.position.z(), 0.0, 1e-6);  // on the floor's top
  EXPECT_NEAR(w.start.yaw, M_PI / 2, 1e-12);
  // The ramp: angle_deg 10 over 4 m.
  EXPECT_NEAR(w.items[2].bounds.max().z(), 4 * std::tan(10 * M_PI / 180), 1e-5);
}

TEST(World, LevelsAreTheFloorHeightsGiven) {
  EXPECT_TRUE(loadWorld(writeWorld("no_levels", withItems(""))).levels.empty());
  const World w = loadWorld(writeWorld("levels", withItems("") + "levels: [0, 1.5, 3]\n"));
  EXPECT_EQ(w.levels, (std::vector<double>{0, 1.5, 3}));
}

TEST(World, PositionYawAndBoxConvention) {
  const World w = loadWorld(writeWorld("yaw", withItems(
      "  - {type: box, position: [5, 2, 0.5], size: [4, 1, 2], yaw_deg: 90}\n")));
  const Eigen::AlignedBox3d b = w.items[1].bounds;  // bottom-centre convention, turned 90 deg
  EXPECT_TRUE(b.min().isApprox(Eigen::Vector3d(4.5, 0, 0.5), 1e-5)) << b.min().transpose();
  EXPECT_TRUE(b.max().isApprox(Eigen::Vector3d(5.5, 4, 2.5), 1e-5)) << b.max().transpose();
}

TEST(World, MeshItemsAreScaledAndPlacedRelativeToTheWorldFile) {
  const World w = loadWorld(kData + "mesh_world.yaml");
  ASSERT_EQ(w.items.size(), 3u);
  EXPECT_EQ(w.items[1].triangle_count, 12u);
  EXPECT_TRUE(w.items[1].bounds.min().isApprox(Eigen::Vector3d(2, 2, 0), 1e-6));
  EXPECT_TRUE(w.items[1].bounds.max().isApprox(Eigen::Vector3d(4, 3, 0.5), 1e-6));
  EXPECT_EQ(w.items[2].triangle_count, 4u);
  EXPECT_TRUE(w.items[2].bounds.max().isApprox(Eigen::Vector3d(-1, -1, 2), 1e-6));
}

// What Assimp (with our importer flags) does about units and the up axis, as the
// README says: a COLLADA file's <unit> is applied (inches to metres), its <up_axis> is
// not (coordinates as stored, z up); formats without units (OBJ) are taken as stored.
TEST(World, ColladaUnitsAreAppliedAndItsUpAxisIsNot) {
  for (const char* up : {"Z_UP", "Y_UP"}) {
    const std::string dae = testing::TempDir() + "explore_world_tri_" + up + ".dae";
    std::ofstream(dae) << R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="inch" meter="0.0254"/><up_axis>)" << up << R"(</up_axis></asset>
  <library_geometries><geometry id="g"><mesh>
    <source id="p"><float_array id="pa" count="9">0 0 0 100 0 0 0 50 10</float_array>
      <technique_common><accessor source="#pa" count="3" stride="3"><param name="X" type="float"/>
      <param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
    <triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene>
  </library_visual_scenes><scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
    const World w = loadWorld(writeWorld(std::string("dae_") + up,
                                         withItems("  - {type: mesh, file: " + dae + ", position: [5, 5, 0]}\n")));
    ASSERT_EQ(w.items.size(), 2u);
    EXPECT_TRUE(w.items[1].bounds.min().isApprox(Eigen::Vector3d(5, 5, 0), 1e-5)) << up;
    EXPECT_TRUE(w.items[1].bounds.max().isApprox(Eigen::Vector3d(5 + 2.54, 5 + 1.27, 0.254), 1e-5))
        << up << ": " << w.items[1].bounds.max().transpose();
  }
  const std::string obj = testing::TempDir() + "explore_world_tri.obj";
  std::ofstream(obj) << "v 0 0 0\nv 1 0 0\nv 0 0.5 0.1\nf 1 2 3\n";
  const World w = loadWorld(writeWorld("obj_units", withItems("  - {type: mesh, file: " + obj + ", position: [5, 5, 0]}\n")));
  EXPECT_TRUE(w.items[1].bounds.max().isApprox(Eigen::Vector3d(6, 5.5, 0.1), 1e-6));
}

TEST(World, AStartTouchingATriangleNamesItsItem) {
  const std::string path = writeWorld("start_touch", withItems("  - {type: box, tag: crate, position: [0.4, 0, 0], "
                                                               "size: [0.4, 0.4, 0.5]}\n"));
  const std::string e = errorOf(path);
  EXPECT_NE(e.find("touches triangle"), std::string::npos) << e;
  EXPECT_NE(e.find("of item 1 (box, tag 'crate')"), std::string::npos) << e;
  // world-info's loader gives the geometry all the same, and says why the start is bad.
  const World w = loadWorldForInfo(path);
  EXPECT_EQ(w.start_error, e);
  ASSERT_EQ(w.items.size(), 2u);
  EXPECT_TRUE(w.items[1].bounds.min().isApprox(Eigen::Vector3d(0.2, -0.2, 0), 1e-6));
  const World outside = loadWorldForInfo(writeWorld("start_out", std::string(kHeader).replace(
      std::string(kHeader).find("x: 0"), 4, "x: 50") + "items:\n" + kFloor));
  EXPECT_NE(outside.start_error.find("key 'start': start pose lies outside the bounds"), std::string::npos);
  EXPECT_TRUE(loadWorldForInfo(writeWorld("start_ok", withItems(""))).start_error.empty());
}

TEST(World, AnUnknownNameSuggestsTheClosestShippedWorld) {
  try {
    loadWorld("corridr");
    ADD_FAILURE() << "loaded";
  } catch (const WorldError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("unknown world 'corridr' (did you mean 'corridor'?)"), std::string::npos) << m;
    EXPECT_NE(m.find("the shipped worlds are corridor, decks, forest, garage, hillside, office"), std::string::npos)
        << m;
  }
  const std::vector<std::string> names = shippedWorlds();
  EXPECT_EQ(names, (std::vector<std::string>{"corridor", "decks", "forest", "garage", "hillside", "office"}));
  for (const auto& n : names) {
    const WorldHeader h = readWorldHeader(n);
    EXPECT_EQ(h.name, n);
    EXPECT_EQ(h.profile, n);  // each shipped world names its own config profile
    EXPECT_FALSE(h.description.empty());
  }
}

TEST(World, AnUnknownProfileIsAnErrorNamingFileAndKey) {
  const std::string path = writeWorld("bad_profile", "name: t\nprofile: forset\n" +
                                      withItems("").substr(std::string("name: t\n").size()));
  const std::string e = errorOf(path);
  EXPECT_NE(e.find(path + ": key 'profile': unknown config profile 'forset'"), std::string::npos) << e;
  EXPECT_EQ(loadWorld(writeWorld("good_profile", "name: t\nprofile: forest\n" +
                                 withItems("").substr(std::string("name: t\n").size()))).profile, "forest");
}

TEST(World, StartZIsOnTheGroundOfSlopesAndStackedFloors) {
  // A 10 deg slope under the start: z is the surface height there.
  const World slope = loadWorld(writeWorld("slope", std::string(kHeader) +
      "items:\n  - {type: ramp, position: [0, 0, 0], length: 20, width: 20, angle_deg: 10}\n"));
  EXPECT_NEAR(slope.start.position.z(), 10 * std::tan(10 * M_PI / 180), 1e-4);
  // Two floors: without z the lowest, with z the one below it.
  const std::string floors =
      "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 8]}\n%START%\nitems:\n" + std::string(kFloor) +
      "  - {type: slab, position: [0, 0, 3.5], size: [20, 20], thickness: 0.3}\n";
  auto with = [&](const std::string& start) {
    std::string s = floors;
    s.replace(s.find("%START%"), 7, start);
    return s;
  };
  EXPECT_NEAR(loadWorld(writeWorld("f0", with("start: {x: 1, y: 1}"))).start.position.z(), 0.0, 1e-6);
  EXPECT_NEAR(loadWorld(writeWorld("f1", with("start: {x: 1, y: 1, z: 3.6}"))).start.position.z(), 3.5, 1e-6);
  EXPECT_NEAR(loadWorld(writeWorld("f2", with("start: {x: 1, y: 1, z: 3.2}"))).start.position.z(), 3.5, 1e-6);
  EXPECT_NE(errorOf(writeWorld("f3", with("start: {x: 1, y: 1, z: 6.0}"))).find("in the air"), std::string::npos);
}

TEST(World, GroundRelativeItemsStandOnTheTerrain) {
  const World w = loadWorld(writeWorld("rel", std::string(kHeader) +
      "items:\n"
      "  - {type: ramp, position: [0, 0, 0], length: 20, width: 20, rise: 2}\n"
      "  - {type: cylinder, position: [5, 3, -0.25], radius: 0.2, height: 3, ground_relative: true}\n"
      "  - {type: cylinder, position: [5, 3, 0], radius: 0.2, height: 1, ground_relative: true}\n"));
  const double ground = 2.0 * (5 + 10) / 20;  // ramp height at x = 5
  EXPECT_NEAR(w.items[1].bounds.min().z(), ground - 0.25, 1e-4);
  // Relative items stand on the terrain, not on each other.
  EXPECT_NEAR(w.items[2].bounds.min().z(), ground, 1e-4);
}

TEST(World, GroundRelativeOnTerrainGridLinesAndVertices) {
  const World w = loadWorld(writeWorld("grid", std::string(kHeader) +
      "items:\n"
      "  - {type: heightfield, size: [20, 20], cell: 1, procedural: {seed: 3, amplitude: 1, wavelength: 10}}\n"
      "  - {type: box, position: [3, 4, 0], size: [0.1, 0.1, 0.1], ground_relative: true}\n"
      "  - {type: box, position: [3, 4.5, 0], size: [0.1, 0.1, 0.1], ground_relative: true}\n"
      "  - {type: box, position: [3.5, 4, 0], size: [0.1, 0.1, 0.1], ground_relative: true}\n"
      "  - {type: box, position: [3.5, 4.5, 0], size: [0.1, 0.1, 0.1], ground_relative: true}\n"));
  ASSERT_EQ(w.items.size(), 5u);
  // On a grid vertex the base sits exactly at that vertex's height.
  const auto& hv = w.mesh.vertices;
  const Eigen::Vector3f vertex = hv[static_cast<std::size_t>((4 + 10) * 21 + (3 + 10))];
  ASSERT_NEAR(vertex.x(), 3.0, 1e-6);
  EXPECT_NEAR(w.items[1].bounds.min().z(), vertex.z(), 1e-5);
}

TEST(World, ProceduralAndInlineHeightfields) {
  const World w = loadWorld(writeWorld("hf", std::string(kHeader) +
      "items:\n"
      "  - {type: heightfield, size: [20, 20], cell: 1, procedural: {seed: 3, amplitude: 1, wavelength: 10}}\n"
      "  - {type: heightfield, position: [5, 5, -1], size: [2, 1], cell: 1, heights: [[0, 1, 2], [0, 1, 2]]}\n"));
  EXPECT_EQ(w.items[0].triangle_count, 800u);
  EXPECT_EQ(w.items[1].triangle_count, 4u);
  EXPECT_NEAR(w.items[1].bounds.max().z(), 1.0, 1e-6);
}

TEST(World, TwoLoadsGiveTheSameMesh) {
  const World a = loadWorld(kData + "tiny.yaml"), b = loadWorld(kData + "tiny.yaml");
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
}

TEST(World, NamesResolveUnderTheSourceTree) {
  EXPECT_EQ(resolveWorldPath("corridor"), sourceRoot() + "/worlds/corridor.yaml");
  EXPECT_EQ(resolveWorldPath("some/dir/w.yaml"), "some/dir/w.yaml");
  EXPECT_EQ(resolveWorldPath("w.yaml"), "w.yaml");
}

TEST(World, GroundTruthVolumeOfAWallIsItsVoxelCount) {
  // A 10 x 3 m wall in the plane x = 0.25 (mid-voxel), from y = 0.1 to 10.1, z = 0.1 to 3.1:
  // y voxels 0..20 (21), z voxels 0..6 (7), one x layer: 147 voxels. A second, thin wall face
  // at x = 0.35 lies in the same voxels and adds nothing.
  const World w = loadWorld(writeWorld("wall", std::string(
      "name: wall\nbounds: {min: [-1, -1, -2], max: [20, 20, 10]}\nstart: {x: 5, y: 15}\nitems:\n"
      "  - {type: box, position: [5, 15, -0.2], size: [1, 1, 0.2]}\n"
      "  - {type: box, position: [0.3, 5.1, 0.1], size: [0.1, 10, 3]}\n")));
  World wall = w;
  wall.mesh = TriangleMesh{};
  for (std::size_t i = w.items[1].first_triangle; i < w.items[1].first_triangle + w.items[1].triangle_count; ++i)
    wall.mesh.triangles.push_back(w.mesh.triangles[i]);
  wall.mesh.vertices = w.mesh.vertices;
  EXPECT_DOUBLE_EQ(groundTruthSurfaceVolume(wall, 0.5), 147 * 0.125);
  // Smaller voxels: 0.25 m -> x 1 layer (0.25..0.35 spans voxel 1 only), y 0..40 (41), z 0..12 (13).
  EXPECT_DOUBLE_EQ(groundTruthSurfaceVolume(wall, 0.25), 41 * 13 * std::pow(0.25, 3));
  // The bounds clip: voxels whose centres lie outside are not counted.
  wall.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -2), Eigen::Vector3d(20, 5.0, 1.0));
  // y voxel centres <= 5.0: 0..9 (10); z centres <= 1.0: 0..1 (2)
  EXPECT_DOUBLE_EQ(groundTruthSurfaceVolume(wall, 0.5), 10 * 2 * 0.125);
}

TEST(World, GroundTruthCountsAFloorOnAVoxelBoundaryOnce) {
  const World w = loadWorld(writeWorld("floor", std::string(
      "name: floor\nbounds: {min: [0, 0, -2], max: [4, 4, 2]}\nstart: {x: 2, y: 2}\nitems:\n"
      "  - {type: heightfield, size: [4, 4], cell: 2, position: [2, 2, 0], "
      "heights: [[0, 0, 0], [0, 0, 0], [0, 0, 0]]}\n")));
  EXPECT_DOUBLE_EQ(groundTruthSurfaceVolume(w, 0.5), 64 * 0.125);  // z = 0 is voxel layer 0 only
}

// ------------------------------------------------------------------ bad inputs

struct BadCase {
  const char* name;
  std::string yaml;
  std::vector<std::string> expect;  // substrings of the message
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class WorldBadInput : public testing::TestWithParam<BadCase> {};

TEST_P(WorldBadInput, FailsWithOneLineNamingFileItemAndKey) {
  const BadCase& c = GetParam();
  const std::string path = writeWorld(std::string("bad_") + c.name, c.yaml);
  const std::string msg = errorOf(path);
  ASSERT_FALSE(msg.empty()) << "loaded without error";
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_EQ(msg.rfind(path, 0), 0u) << "does not start with the file: " << msg;
  for (const auto& s : c.expect) EXPECT_NE(msg.find(s), std::string::npos) << "'" << s << "' not in: " << msg;
}

const std::string kItem1 = "item 1 (box): ";

INSTANTIATE_TEST_SUITE_P(
    All, WorldBadInput,
    testing::Values(
        BadCase{"malformed", std::string(kHeader) + "items: [ {type: box\n", {"malformed YAML", "line"}},
        BadCase{"not_a_map", "- 1\n- 2\n", {"expected a mapping"}},
        BadCase{"unknown_top_key", withItems("") + "gravity: 9.8\n", {"key 'gravity'", "unknown key"}},
        BadCase{"levels_not_a_list", withItems("") + "levels: 0.45\n", {"key 'levels'", "expected a list"}},
        BadCase{"levels_not_rising", withItems("") + "levels: [0, 2.5, 2.9]\n",
                {"key 'levels[2]'", "must rise by more than 1 m"}},
        BadCase{"levels_outside_bounds", withItems("") + "levels: [0, 5]\n",
                {"key 'levels[1]'", "outside the bounds"}},
        BadCase{"levels_not_numbers", withItems("") + "levels: [0, high]\n",
                {"key 'levels[1]'", "expected a number"}},
        BadCase{"unknown_item_key", withItems("  - {type: box, size: [1, 1, 1], colour: red}\n"),
                {kItem1, "key 'colour'", "unknown key"}},
        BadCase{"duplicate_key", withItems("  - {type: box, size: [1, 1, 1], size: [2, 2, 2]}\n"),
                {kItem1, "key 'size'", "duplicate key"}},
        BadCase{"duplicate_start_key", "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                                       "start: {x: 0, y: 0, x: 1}\nitems:\n" + std::string(kFloor),
                {"key 'start.x'", "duplicate key"}},
        BadCase{"unknown_type", withItems("  - {type: sphere, radius: 1}\n"),
                {"item 1 (sphere)", "key 'type'", "unknown primitive type"}},
        BadCase{"missing_type", withItems("  - {size: [1, 1, 1]}\n"), {"item 1", "key 'type'", "missing"}},
        BadCase{"missing_size", withItems("  - {type: box, position: [3, 3, 0]}\n"),
                {kItem1, "key 'size'", "missing required key"}},
        BadCase{"negative_size", withItems("  - {type: box, position: [3, 3, 0], size: [1, -2, 1]}\n"),
                {kItem1, "key 'size'", "must be positive"}},
        BadCase{"zero_radius", withItems("  - {type: cylinder, radius: 0, height: 1}\n"),
                {"item 1 (cylinder)", "key 'radius'", "must be positive"}},
        BadCase{"nan", withItems("  - {type: box, position: [3, .nan, 0], size: [1, 1, 1]}\n"),
                {kItem1, "key 'position'", "finite"}},
        BadCase{"inf", withItems("  - {type: box, position: [3, 3, 0], size: [1, .inf, 1]}\n"),
                {kItem1, "key 'size'", "finite"}},
        BadCase{"not_a_number", withItems("  - {type: ramp, length: ten, width: 1, rise: 1}\n"),
                {"item 1 (ramp)", "key 'length'", "expected a number"}},
        BadCase{"wrong_arity", withItems("  - {type: box, size: [1, 1]}\n"), {kItem1, "key 'size'", "3 numbers"}},
        BadCase{"ramp_both", withItems("  - {type: ramp, length: 2, width: 1, rise: 1, angle_deg: 10}\n"),
                {"item 1 (ramp)", "key 'angle_deg'"}},
        BadCase{"ramp_steep", withItems("  - {type: ramp, length: 2, width: 1, angle_deg: 90}\n"),
                {"item 1 (ramp)", "key 'angle_deg'"}},
        BadCase{"segments", withItems("  - {type: cylinder, radius: 1, height: 1, segments: 2.5}\n"),
                {"item 1 (cylinder)", "key 'segments'"}},
        BadCase{"hf_multiple", withItems("  - {type: heightfield, size: [3, 2], cell: 2, procedural: {seed: 1, "
                                         "amplitude: 1, wavelength: 5}}\n"),
                {"item 1 (heightfield)", "key 'size'", "multiple of cell"}},
        BadCase{"hf_rows", withItems("  - {type: heightfield, size: [2, 2], cell: 1, heights: [[0, 0, 0]]}\n"),
                {"item 1 (heightfield)", "key 'heights'", "3 rows"}},
        BadCase{"hf_recipe_key", withItems("  - {type: heightfield, size: [2, 2], cell: 1, procedural: {seed: 1, "
                                           "amplitude: 1, wavelength: 5, roughness: 2}}\n"),
                {"item 1 (heightfield)", "key 'procedural.roughness'"}},
        BadCase{"hf_none", withItems("  - {type: heightfield, size: [2, 2], cell: 1}\n"),
                {"item 1 (heightfield)", "key 'heights'", "missing"}},
        BadCase{"slab_hole_key", withItems("  - {type: slab, size: [2, 2], thickness: 1, holes: [{min: [0, 0], "
                                           "max: [1, 1], depth: 2}]}\n"),
                {"item 1 (slab)", "key 'holes[0].depth'"}},
        BadCase{"slab_hole_order", withItems("  - {type: slab, size: [2, 2], thickness: 1, holes: [{min: [0, 0], "
                                             "max: [-1, 1]}]}\n"),
                {"item 1 (slab)", "key 'holes[0]'", "min must be below max"}},
        BadCase{"mesh_missing", withItems("  - {type: mesh, file: no_such_mesh.obj}\n"),
                {"item 1 (mesh)", "key 'file'", "cannot open mesh file", "no_such_mesh.obj"}},
        BadCase{"mesh_empty", withItems("  - {type: mesh, file: " + kData + "empty.obj, position: [3, 3, 0]}\n"),
                {"item 1 (mesh)", "key 'file'", "empty.obj"}},
        BadCase{"mesh_garbage", withItems("  - {type: mesh, file: " + kData + "garbage.stl, position: [3, 3, 0]}\n"),
                {"item 1 (mesh)", "key 'file'", "garbage.stl"}},
        BadCase{"mesh_scale", withItems("  - {type: mesh, file: " + kData + "cube.obj, scale: -1}\n"),
                {"item 1 (mesh)", "key 'scale'", "must be positive"}},
        BadCase{"relative_no_ground", withItems("  - {type: box, position: [50, 50, 0], size: [1, 1, 1], "
                                                "ground_relative: true}\n"),
                {kItem1, "key 'ground_relative'", "no earlier surface"}},
        BadCase{"relative_not_bool", withItems("  - {type: box, size: [1, 1, 1], ground_relative: maybe}\n"),
                {kItem1, "key 'ground_relative'", "true or false"}},
        BadCase{"missing_items", std::string(kHeader), {"key 'items'", "missing"}},
        BadCase{"empty_items", std::string(kHeader) + "items: []\n", {"key 'items'", "non-empty"}},
        BadCase{"missing_bounds", "name: t\nstart: {x: 0, y: 0}\nitems:\n" + std::string(kFloor),
                {"key 'bounds'", "missing"}},
        BadCase{"bounds_order", "name: t\nbounds: {min: [0, 0, 0], max: [10, -10, 3]}\nstart: {x: 0, y: 0}\n"
                                "items:\n" + std::string(kFloor),
                {"key 'bounds'", "min must be below max"}},
        BadCase{"bounds_key", "name: t\nbounds: {min: [0, 0, 0], max: [1, 1, 1], centre: [0, 0, 0]}\n"
                              "start: {x: 0, y: 0}\nitems:\n" + std::string(kFloor),
                {"key 'bounds.centre'"}},
        BadCase{"start_key", "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                             "start: {x: 0, y: 0, heading: 3}\nitems:\n" + std::string(kFloor),
                {"key 'start.heading'"}},
        BadCase{"start_missing_y", "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                                   "start: {x: 0}\nitems:\n" + std::string(kFloor),
                {"key 'start.y'", "missing"}},
        BadCase{"start_outside", "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                                 "start: {x: 30, y: 0}\nitems:\n" + std::string(kFloor),
                {"key 'start'", "outside the bounds"}},
        BadCase{"start_in_air", "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                                "start: {x: 0, y: 0}\nitems:\n  - {type: box, position: [5, 5, 0], size: [1, 1, 1]}\n",
                {"key 'start'", "in the air"}},
        BadCase{"start_in_obstacle", withItems("  - {type: box, position: [0.2, 0, 0], size: [0.2, 3, 2]}\n"),
                {"key 'start'", "inside an obstacle"}},
        BadCase{"start_under_low_beam", withItems("  - {type: box, position: [0, 0, 0.6], size: [0.1, 3, 0.1]}\n"),
                {"key 'start'", "inside an obstacle"}},
        BadCase{"start_in_solid", withItems("  - {type: box, position: [0, 0, -0.5], size: [6, 6, 6]}\n"),
                {"key 'start'", "inside a closed solid"}},
        BadCase{"start_z_in_air", "name: t\nbounds: {min: [-10, -10, -1], max: [10, 10, 9]}\n"
                                  "start: {x: 0, y: 0, z: 5}\nitems:\n" + std::string(kFloor),
                {"key 'start.z'", "in the air"}},
        BadCase{"name_type", "name: [a, b]\nbounds: {min: [-10, -10, -1], max: [10, 10, 4]}\n"
                             "start: {x: 0, y: 0}\nitems:\n" + std::string(kFloor),
                {"key 'name'", "expected a string"}}),
    [](const testing::TestParamInfo<BadCase>& info) { return std::string(info.param.name); });

TEST(World, MissingWorldFile) {
  const std::string msg = errorOf("/nonexistent/dir/world.yaml");
  EXPECT_NE(msg.find("/nonexistent/dir/world.yaml"), std::string::npos);
  EXPECT_NE(msg.find("cannot open"), std::string::npos);
}

TEST(World, CommittedBadFixture) {
  const std::string msg = errorOf(kData + "bad_box_size.yaml");
  EXPECT_NE(msg.find("bad_box_size.yaml: item 3 (box): key 'size': must be positive"), std::string::npos) << msg;
}


// Issue 17's reproducers: refused before any large allocation, in well under a second,
// naming the item, the key and the limit.
struct LimitCase {
  const char* name;
  std::string yaml;
  std::vector<std::string> expect;
  friend void PrintTo(const LimitCase& c, std::ostream* os) { *os << c.name; }
};

class WorldLimits : public testing::TestWithParam<LimitCase> {};

TEST_P(WorldLimits, RefusedQuicklyNamingKeyAndLimit) {
  const LimitCase& c = GetParam();
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = errorOf(writeWorld(std::string("limit_") + c.name, c.yaml));
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& e : c.expect) EXPECT_NE(msg.find(e), std::string::npos) << "'" << e << "' not in: " << msg;
  EXPECT_LT(s, 2.0) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Issue17, WorldLimits,
    testing::Values(
        LimitCase{"box_3e10", withItems("  - {type: box, size: [3e10, 20, 1]}\n"),
                  {"item 1 (box): key 'size'", "limits.max_world_extent_m"}},
        LimitCase{"box_1e6", withItems("  - {type: box, size: [1e6, 1, 1], position: [0, 5, 0]}\n"),
                  {"item 1 (box): key 'size'", "limits.max_world_extent_m"}},
        LimitCase{"box_2e4", withItems("  - {type: box, size: [2e4, 1, 1], position: [0, 5, 0]}\n"),
                  {"item 1 (box): key 'size'", "limits.max_world_extent_m"}},
        LimitCase{"cylinder_1e7", withItems("  - {type: cylinder, radius: 1, height: 1e7, position: [5, 5, 0]}\n"),
                  {"item 1 (cylinder): key 'height'", "limits.max_world_extent_m"}},
        LimitCase{"ramp_steep", withItems("  - {type: ramp, length: 2, width: 2, angle_deg: 89.99999999999}\n"),
                  {"item 1 (ramp): key 'angle_deg'", "limits.max_world_extent_m"}},
        LimitCase{"ramp_89_9999999", withItems("  - {type: ramp, length: 2, width: 2, angle_deg: 89.9999999}\n"),
                  {"item 1 (ramp): key 'angle_deg'", "limits.max_world_extent_m"}},
        LimitCase{"slab_3e10", withItems("  - {type: slab, size: [3e10, 2], thickness: 1, position: [0, 0, 3]}\n"),
                  {"item 1 (slab): key 'size'", "limits.max_world_extent_m"}},
        LimitCase{"boxes_1e5_apart", withItems("  - {type: box, size: [1, 1, 1], position: [5, 5, 0]}\n"
                                               "  - {type: box, size: [1, 1, 1], position: [100005, 5, 0]}\n"),
                  {"item 2 (box): key 'position'", "limits.max_abs_coordinate_m"}},
        LimitCase{"boxes_2e4_apart", withItems("  - {type: box, size: [1, 1, 1], position: [5, 5, 0]}\n"
                                               "  - {type: box, size: [1, 1, 1], position: [20005, 5, 0]}\n"),
                  {"item 2 (box): key 'position'", "limits.max_world_extent_m"}},
        LimitCase{"bounds_1e300", "name: t\nbounds: {min: [-1e300, -10, -1], max: [10, 10, 4]}\n"
                                  "start: {x: 0, y: 0}\nitems:\n" + std::string(kFloor),
                  {"key 'bounds'", "limits.max_abs_coordinate_m"}},
        LimitCase{"heightfield_big", withItems("  - {type: heightfield, size: [4000, 4000], cell: 1, "
                                               "procedural: {seed: 1, amplitude: 1, wavelength: 10}}\n"),
                  {"item 1 (heightfield): key 'size'", "limits.max_world_extent_m"}},
        LimitCase{"heightfield_cells", withItems("  - {type: heightfield, size: [1500, 1500], cell: 0.5, "
                                                 "procedural: {seed: 1, amplitude: 1, wavelength: 10}}\n"),
                  {"item 1 (heightfield)", "limits.max_item_triangles"}},
        LimitCase{"non_scalar_key", std::string(kHeader) + "? [a]\n: 1\nitems:\n" + kFloor,
                  {"a key must be a plain name"}},
        LimitCase{"non_scalar_item_key", withItems("  - {type: box, size: [1, 1, 1], [a]: 1}\n"),
                  {"item 1 (box)", "a key must be a plain name"}}),
    [](const testing::TestParamInfo<LimitCase>& info) { return std::string(info.param.name); });

TEST(WorldLimits, LimitsAreParameters) {
  Limits l;
  l.max_world_extent_m = 10;
  const std::string path = writeWorld("limit_param", withItems("  - {type: box, size: [1, 1, 1], position: [5, 5, 0]}\n"));
  EXPECT_NO_THROW(loadWorld(path));
  try {
    loadWorld(path, l);
    FAIL() << "a 20 m floor passed a 10 m extent limit";
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("limits.max_world_extent_m"), std::string::npos) << e.what();
  }
  l = Limits();
  l.max_total_triangles = 20;  // the floor box alone has 24
  try {
    loadWorld(path, l);
    FAIL();
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("limits.max_total_triangles"), std::string::npos) << e.what();
  }
  l = Limits();
  l.max_ground_truth_cells = 100;
  try {
    loadWorld(path, l);
    FAIL();
  } catch (const WorldError& e) {
    EXPECT_NE(std::string(e.what()).find("limits.max_ground_truth_cells"), std::string::npos) << e.what();
  }
}

TEST(WorldLimits, DirectoryAsWorldOrMeshNamesTheFile) {
  const std::string dir = testing::TempDir() + "explore_world_dir";
  std::filesystem::create_directories(dir);
  std::string msg = errorOf(dir);
  EXPECT_NE(msg.find(dir), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
  msg = errorOf(writeWorld("mesh_dir", withItems("  - {type: mesh, file: " + dir + "}\n")));
  EXPECT_NE(msg.find("item 1 (mesh): key 'file'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a regular file"), std::string::npos) << msg;
}

TEST(WorldLimits, HugeSparseMeshFileRefusedBySize) {
  const std::string obj = testing::TempDir() + "explore_sparse.obj";
  {
    std::ofstream(obj) << "v 0 0 0\n";
  }
  std::filesystem::resize_file(obj, std::uintmax_t(20) << 30);  // 20 GB, sparse: no disk used
  const auto t0 = std::chrono::steady_clock::now();
  const std::string msg = errorOf(writeWorld("sparse", withItems("  - {type: mesh, file: " + obj + "}\n")));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  std::filesystem::remove(obj);
  EXPECT_NE(msg.find("limits.max_mesh_file_bytes"), std::string::npos) << msg;
}

TEST(WorldLimits, GroundTruthWithHugeBoundsIsDefined) {
  // Built by hand (the loader refuses such bounds): the volume clips the bounds to the mesh.
  World w;
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1e300, -1e300, -1e300), Eigen::Vector3d(1e300, 1e300, 1e300));
  w.mesh = loadWorld(writeWorld("gt_ok", withItems(""))).mesh;
  EXPECT_GT(groundTruthSurfaceVolume(w), 0.0);
}

}  // namespace
}  // namespace explore
