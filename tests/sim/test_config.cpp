#include "sim/config.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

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

}  // namespace
}  // namespace explore
