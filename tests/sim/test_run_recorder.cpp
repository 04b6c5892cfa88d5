// The run recorder: every run file's format in one place, written through checked files.
#include "sim/run_recorder.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace explore {
namespace {

namespace fs = std::filesystem;

std::string scratch(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("explore_recorder_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RunRecorder, CsvHeadersAndRowsInTheDocumentedColumns) {
  const std::string d = scratch("csv");
  {
    RunRecorder r(d);
    r.metricsRow(0.2, 1.5, 2.25, 0.125, 3, 4.5);
    Pose p;
    p.position = Eigen::Vector3d(1, 2, 3);
    p.yaw = 0.5;
    r.trajectoryRow(0.2, p);
    WindowRecord w;
    w.stats.attempts = 7;
    w.stats.cpu_ms = 1.25;
    w.stats.stop = "attempts";
    w.has_goal = true;
    r.windowRow(0, 0.5, w);
    r.closeCsvs();
  }
  EXPECT_EQ(readFile(d + "/metrics.csv"),
            "time_s,explored_volume_m3,known_volume_m3,coverage,traveled_m,runtime_ms\n"
            "0.200,1.500,2.250,0.12500,3.000,4.500\n");
  EXPECT_EQ(readFile(d + "/trajectory.csv"),
            "time_s,x,y,z,roll,pitch,yaw\n0.200,1.0000,2.0000,3.0000,0.0000,0.0000,0.5000\n");
  const std::string win = readFile(d + "/windows.csv");
  EXPECT_EQ(win.rfind("index,time_s,attempts,successes,nodes_kept,area_m2,eta_n,frontiers,duration_ms,"
                      "detector_ms,view_ms,planner_ms,roadmap_nodes,local_frontiers,remembered_frontiers,"
                      "has_goal,relocating,cpu_ms,stop\n0,0.500,7,",
                      0),
            0u)
      << win;
  EXPECT_NE(win.find(",1.250,attempts\n"), std::string::npos) << win;
}

TEST(RunRecorder, MapIsTheSameBytesAsTheMapsOwnWriter) {
  const std::string d = scratch("map");
  OccupancyMap map{MapParams()};
  map.tree().updateNode(octomap::point3d(1, 2, 0.5), true);
  map.tree().updateNode(octomap::point3d(-1, 0, 0.2), false);
  RunRecorder r(d);
  r.writeMap(map);
  map.writeBinary(d + "/reference.bt");
  EXPECT_EQ(readFile(d + "/map.bt"), readFile(d + "/reference.bt"));
  EXPECT_FALSE(fs::exists(d + "/map.bt.tmp"));
}

TEST(RunRecorder, SummaryAndConfigAreWrittenWhole) {
  const std::string d = scratch("summary");
  RunRecorder r(d);
  EpisodeSummary s;
  s.status = "running";
  r.writeSummary(s);
  EXPECT_EQ(readFile(d + "/summary.json"), summaryToJson(s));
  r.writeConfig(Config(), {"config/base.yaml", "--set a.b=1"});
  const std::string yaml = configToYaml(Config());
  const std::string written = readFile(d + "/config.yaml");
  ASSERT_GT(written.size(), yaml.size());
  EXPECT_EQ(written.substr(written.size() - yaml.size()), yaml);  // the layers as comments, then the settings
  EXPECT_NE(written.find("#   config/base.yaml\n#   --set a.b=1\n"), std::string::npos) << written;
  EXPECT_FALSE(fs::exists(d + "/summary.json.tmp"));
}

TEST(RunRecorder, SnapshotWriteFailureIsAnError) {
  const std::string d = scratch("snap");
  RunRecorder r(d);
  fs::create_directories(d + "/snapshots/topdown_000001s.png");  // a directory where the PNG goes
  Image img;
  img.width = img.height = 16;
  img.rgb.assign(16 * 16 * 3, 0);
  EXPECT_THROW(r.writeSnapshot(img, ViewKind::TopDown, 1.0), FileWriteError);
  EXPECT_NO_THROW(r.writeSnapshot(img, ViewKind::TopDown, 2.0));
  EXPECT_TRUE(fs::exists(d + "/snapshots/topdown_000002s.png"));
}

}  // namespace
}  // namespace explore
