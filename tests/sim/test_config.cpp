#include "sim/config.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace explore {
namespace {

// In a directory of this process's own: CTest runs each test as a process of its own, in
// parallel, and tests that wrote the same file read each other's (a flaky CI failure).
std::string writeTemp(const std::string& name, const std::string& text) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("explore_config_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::string& yaml) {
  Config c;
  const std::string path = writeTemp("cfg_err.yaml", yaml);
  try {
    applyConfigFile(c, path);
    validateConfig(c, path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsFollowReferenceSetup) {
  Config c;
  EXPECT_DOUBLE_EQ(c.map.prob_hit, 0.65);
  EXPECT_DOUBLE_EQ(c.map.max_range, 15.0);
  EXPECT_EQ(c.lidar.channels, 16);
  EXPECT_EQ(c.lidar.azimuth_samples, 350);
  EXPECT_DOUBLE_EQ(c.vehicle.max_speed, 2.0);
}

TEST(Config, FileOverridesAndRoundTrips) {
  Config c;
  applyConfigFile(c, writeTemp("cfg_ok.yaml", "map:\n  resolution: 0.35\nlidar:\n  vertical_angles_deg: [-1, 0, 1]\n"));
  EXPECT_DOUBLE_EQ(c.map.resolution, 0.35);
  ASSERT_EQ(c.lidar.vertical_angles_deg.size(), 3u);
  Config d;
  applyConfigFile(d, writeTemp("cfg_rt.yaml", configToYaml(c)));
  EXPECT_EQ(configToYaml(c), configToYaml(d));
}

TEST(Config, NumbersAreWrittenAsTheShortestTextThatReadsBackExactly) {
  Config c;
  c.planner.merge_radius = 0.3;
  c.gain.radius = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  c.episode.duration_s = 1e-7;
  c.lidar.vertical_angles_deg = {-0.1, 1.0 / 3.0};
  c.run.world = "my worlds/yes: a \"quoted\" name";
  c.run.detector = "yes";  // would read back as a boolean unquoted
  c.run.seed = 18446744073709551615ull;
  const std::string y = configToYaml(c);
  EXPECT_NE(y.find("  merge_radius: 0.3\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  radius: 0.30000000000000004\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  seed: 18446744073709551615\n"), std::string::npos) << y;
  Config d;
  applyConfigFile(d, writeTemp("cfg_short.yaml", y));
  EXPECT_EQ(d.planner.merge_radius, 0.3);
  EXPECT_EQ(d.gain.radius, 0.1 + 0.2);
  EXPECT_EQ(d.episode.duration_s, 1e-7);
  EXPECT_EQ(d.lidar.vertical_angles_deg, c.lidar.vertical_angles_deg);
  EXPECT_EQ(d.run.world, c.run.world);
  EXPECT_EQ(d.run.detector, "yes");
  EXPECT_EQ(d.run.seed, c.run.seed);
  EXPECT_EQ(configToYaml(d), y);
  // A seed that is not a plain unsigned integer names the key.
  Config e;
  try {
    applyConfigText(e, "run:\n  seed: -1\n", "x.yaml");
    ADD_FAILURE() << "seed -1 accepted";
  } catch (const ConfigError& err) {
    EXPECT_NE(std::string(err.what()).find("x.yaml: key 'run.seed'"), std::string::npos) << err.what();
  }
}

TEST(Config, AProfileWithoutItsFileIsAnError) {
  std::vector<std::string> layers;
  const Config c = loadRunConfig("forest", "ada", {}, {"rrt.steer_max=1.4"}, &layers);
  EXPECT_EQ(layers, (std::vector<std::string>{"config/base.yaml", "config/worlds/forest.yaml",
                                               "--set rrt.steer_max=1.4"}));
  loadRunConfig("", "ada", {}, {}, &layers);
  EXPECT_EQ(layers, std::vector<std::string>{"config/base.yaml"});
  EXPECT_THROW(loadRunConfig("room", "ada", {}, {}), ConfigError);
  const std::vector<std::string> profiles = configProfiles();
  EXPECT_NE(std::find(profiles.begin(), profiles.end(), "forest"), profiles.end());
}

TEST(Config, UnknownKeyNamesFileAndKey) {
  const std::string e = errorOf("map:\n  resolutoin: 0.3\n");
  EXPECT_NE(e.find("cfg_err.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("map.resolutoin"), std::string::npos) << e;
}

TEST(Config, UnknownSection) {
  EXPECT_NE(errorOf("mapp:\n  resolution: 0.3\n").find("unknown section 'mapp'"), std::string::npos);
}

TEST(Config, MalformedYaml) {
  EXPECT_NE(errorOf("map: [\n").find("malformed YAML"), std::string::npos);
}

TEST(Config, WrongTypeAndNonFinite) {
  EXPECT_NE(errorOf("map:\n  resolution: abc\n").find("map.resolution"), std::string::npos);
  EXPECT_NE(errorOf("map:\n  resolution: .nan\n").find("finite"), std::string::npos);
}

TEST(Config, NegativeResolutionRejected) {
  const std::string e = errorOf("map:\n  resolution: -0.3\n");
  EXPECT_NE(e.find("map.resolution"), std::string::npos) << e;
  EXPECT_NE(e.find("> 0"), std::string::npos) << e;
}

TEST(Config, PlannerAndSafetyChoicesRangeChecked) {
  std::string e = errorOf("planner:\n  frontier_check: circle\n");
  EXPECT_NE(e.find("planner.frontier_check"), std::string::npos) << e;
  EXPECT_NE(e.find("turn, body"), std::string::npos) << e;
  e = errorOf("safety:\n  view_cell_extent: 1.5\n");
  EXPECT_NE(e.find("safety.view_cell_extent"), std::string::npos) << e;
  EXPECT_EQ(errorOf("planner:\n  frontier_check: body\nsafety:\n  view_cell_extent: 0.5\n"), "");
  e = errorOf("obstacle_grid:\n  walls: faces\n");
  EXPECT_NE(e.find("obstacle_grid.walls"), std::string::npos) << e;
  EXPECT_NE(e.find("cell, points"), std::string::npos) << e;
  EXPECT_EQ(errorOf("obstacle_grid:\n  walls: points\n"), "");
}

// The option sets of config/options load, and set what their comments say.
TEST(Config, OptionFilesLoad) {
  Config c;
  applyConfigFile(c, std::string(EXPLORE_SOURCE_DIR) + "/config/options/multi-level.yaml");
  EXPECT_EQ(c.obstacle_grid.levels, 1.5);
  EXPECT_TRUE(c.terrain.hit_surfaces);
  EXPECT_EQ(c.terrain.follow_ground, 4.0);
  EXPECT_TRUE(c.terrain.follow_unseen);
  EXPECT_EQ(c.terrain.follow_unseen_cars, "none");
  EXPECT_EQ(Config{}.terrain.follow_unseen_cars, "ground");
  EXPECT_EQ(c.gain.z_minus, 0.75);
  EXPECT_EQ(c.gain.z_plus, 0.4);
  EXPECT_FALSE(c.gain.hits_occlude);
  Config n;
  applyConfigFile(n, std::string(EXPLORE_SOURCE_DIR) + "/config/options/narrow-doors.yaml");
  for (const Config& f : {c, n}) {  // both files: the two recovery options
    EXPECT_TRUE(f.planner.recovery_flip);
    EXPECT_TRUE(f.planner.retry_when_unreachable);
  }
  EXPECT_FALSE(Config{}.planner.recovery_flip);
  EXPECT_FALSE(Config{}.planner.retry_when_unreachable);
  EXPECT_EQ(n.obstacle_grid.walls, "points");
  EXPECT_EQ(n.obstacle_grid.levels, 0.0);
  EXPECT_EQ(n.obstacle_grid.raised, 0.0);
  EXPECT_EQ(Config{}.obstacle_grid.raised, 0.0);
  EXPECT_FALSE(Config{}.safety.lean);
  EXPECT_FALSE(Config{}.safety.gentle_turns);
  EXPECT_EQ(Config{}.planner.climb_first, 0.0);
  // buildings.yaml: the two files' keys, and the two checks of their union.
  Config b;
  applyConfigFile(b, std::string(EXPLORE_SOURCE_DIR) + "/config/options/buildings.yaml");
  Config both;
  applyConfigFile(both, std::string(EXPLORE_SOURCE_DIR) + "/config/options/narrow-doors.yaml");
  applyConfigFile(both, std::string(EXPLORE_SOURCE_DIR) + "/config/options/multi-level.yaml");
  EXPECT_EQ(b.obstacle_grid.raised, 0.2);
  EXPECT_TRUE(b.safety.lean);
  both.obstacle_grid.raised = 0.2;
  both.safety.lean = true;
  both.safety.gentle_turns = true;
  both.planner.climb_first = 0.6;
  EXPECT_EQ(configToYaml(b), configToYaml(both));
  EXPECT_TRUE(n.terrain.fine_steps);
  EXPECT_TRUE(n.planner.door_runs);
  EXPECT_FALSE(Config{}.terrain.fine_steps);
  EXPECT_FALSE(Config{}.planner.door_runs);
  // Bad values of the files' keys name them.
  const std::pair<const char*, const char*> bad[] = {
      {"obstacle_grid:\n  levels: -1\n", "obstacle_grid.levels"},
      {"terrain:\n  follow_ground: -4\n", "terrain.follow_ground"},
      {"terrain:\n  hit_surfaces: maybe\n", "terrain.hit_surfaces"},
      {"planner:\n  door_runs: 2\n", "planner.door_runs"},
      {"safety:\n  lean: 0.4\n", "safety.lean"},
      {"obstacle_grid:\n  raised: -0.2\n", "obstacle_grid.raised"},
      {"terrain:\n  fine_steps: yes please\n", "terrain.fine_steps"},
      {"terrain:\n  follow_unseen: maybe\n", "terrain.follow_unseen"},
      {"terrain:\n  follow_unseen_cars: perhaps\n", "terrain.follow_unseen_cars"},
      {"gain:\n  z_minus: -0.75\n", "gain.z_minus"},
      {"gain:\n  z_plus: 0\n", "gain.z_plus"},
      {"planner:\n  recovery_flip: sometimes\n", "planner.recovery_flip"},
      {"planner:\n  retry_when_unreachable: 1.5\n", "planner.retry_when_unreachable"},
      {"planner:\n  climb_first: -0.6\n", "planner.climb_first"},
      {"planner:\n  climb_from: lowest\n", "planner.climb_from"},
  };
  for (const auto& [yaml, key] : bad) {
    const std::string e = errorOf(yaml);
    EXPECT_NE(e.find(key), std::string::npos) << key << ": " << e;
  }
}

TEST(Config, EmbreeIsaChecked) {
  const std::string e = errorOf("lidar:\n  embree_isa: avx3\n");
  EXPECT_NE(e.find("lidar.embree_isa"), std::string::npos) << e;
  EXPECT_NE(e.find("auto, sse2, sse4.2, avx, avx2, avx512"), std::string::npos) << e;
  EXPECT_EQ(errorOf("lidar:\n  embree_isa: sse2\n"), "");
  EXPECT_EQ(Config{}.lidar.embree_isa, "avx2");
}

TEST(Config, SetAssignment) {
  Config c;
  applyConfigSet(c, "ada.tau=80");
  EXPECT_DOUBLE_EQ(c.ada.tau, 80);
  EXPECT_THROW(applyConfigSet(c, "ada.nope=1"), ConfigError);
  EXPECT_THROW(applyConfigSet(c, "tau=1"), ConfigError);
}

TEST(Config, RunConfigLayersWorldFile) {
  const Config c = loadRunConfig("forest", "ada", {}, {"rrt.steer_max=1.4"});
  EXPECT_DOUBLE_EQ(c.map.resolution, 0.35);
  EXPECT_DOUBLE_EQ(c.gain.min_effective_gain, 5);
  EXPECT_DOUBLE_EQ(c.rrt.steer_max, 1.4);
}


// Issue 17: inputs that escaped the loader or passed when they should not.
std::string setError(const std::vector<std::string>& sets) {
  Config c;
  try {
    for (const auto& s : sets) applyConfigSet(c, s);
    validateConfig(c, "config");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ConfigHardening, NonScalarKeyNamesTheFile) {
  const std::string e = errorOf("? [a]\n: 1\n");
  EXPECT_NE(e.find("cfg_err.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("plain name"), std::string::npos) << e;
  const std::string e2 = errorOf("map:\n  ? [a]\n  : 1\n");
  EXPECT_NE(e2.find("key 'map'"), std::string::npos) << e2;
}

TEST(ConfigHardening, DuplicateKeysRefused) {
  const std::string e = errorOf("map:\n  resolution: 0.3\n  resolution: 0.4\n");
  EXPECT_NE(e.find("duplicate key 'map.resolution'"), std::string::npos) << e;
  EXPECT_NE(errorOf("map: {}\nmap: {}\n").find("duplicate key 'map'"), std::string::npos);
}

TEST(ConfigHardening, ArticleInTypeErrors) {
  const std::string e = errorOf("lidar:\n  channels: x\n");
  EXPECT_NE(e.find("expected an integer"), std::string::npos) << e;
}

TEST(ConfigHardening, SizesCheckedAgainstLimitsBeforeAllocation) {
  std::string e = setError({"lidar.channels=100000", "lidar.azimuth_samples=100000"});
  EXPECT_NE(e.find("limits.max_rays_per_scan"), std::string::npos) << e;
  e = setError({"render.width=100000"});
  EXPECT_NE(e.find("render.width"), std::string::npos) << e;
  EXPECT_NE(e.find("8192"), std::string::npos) << e;
  e = setError({"render.height=100000"});
  EXPECT_NE(e.find("render.height"), std::string::npos) << e;
  e = setError({"map.resolution=1e-6"});
  EXPECT_NE(e.find("map.resolution"), std::string::npos) << e;
  EXPECT_NE(e.find("limits.max_ray_cells_per_scan"), std::string::npos) << e;
  e = setError({"lidar.vertical_angles_deg=[1000, -1000]"});
  EXPECT_NE(e.find("lidar.vertical_angles_deg"), std::string::npos) << e;
  e = setError({"episode.duration_s=5e16"});
  EXPECT_NE(e.find("limits.max_duration_s"), std::string::npos) << e;
  e = setError({"episode.duration_s=1e300"});
  EXPECT_NE(e.find("limits.max_duration_s"), std::string::npos) << e;
  // Raised limits let the same settings through.
  EXPECT_EQ(setError({"render.width=10000", "limits.max_render_px=16384"}), "");
}

TEST(ConfigHardening, NoHugeNumbersInMessages) {
  // A range error prints the value in 6 digits, not DBL_MAX's 309.
  const std::string e = setError({"map.resolution=-1.7976931348623157e308"});
  EXPECT_NE(e.find("map.resolution"), std::string::npos);
  EXPECT_LT(e.size(), 200u) << e;
}

TEST(ConfigHardening, ResolutionAgainstWorldExtent) {
  Config c;
  World w;
  w.name = "wide";
  w.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1000, -1000, -1), Eigen::Vector3d(1000, 1000, 10));
  w.mesh.vertices = {{-1000, -1000, 0}, {1000, -1000, 0}, {0, 1000, 0}};
  w.mesh.triangles = {{0, 1, 2}};
  EXPECT_NO_THROW(validateConfigForWorld(c, w, "config"));
  c.map.resolution = 0.01;  // 1002 m / 0.01 m = 100,200 cells > OctoMap's 32768
  try {
    validateConfigForWorld(c, w, "config");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("map.resolution"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("32768"), std::string::npos) << e.what();
  }
}

TEST(ConfigHardening, TextEntryPointNamesOrigin) {
  Config c;
  try {
    applyConfigText(c, "map: [1", "fuzz-input");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("fuzz-input: malformed YAML", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace explore
