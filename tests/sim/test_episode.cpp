#include "sim/episode.hpp"

#include "sim/config.hpp"
#include "sim/world.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace explore {
namespace {

namespace fs = std::filesystem;

// A walled room of 10 x 10 m with a floor, 2.5 m walls, one box obstacle and a
// partition with a 3 m opening: the far half is hidden from the start, so the
// robot has to drive to explore it.
const char* kRoomYaml = R"(name: room
description: walled 10 x 10 m room for episode tests
bounds: {min: [-5.5, -5.5, -0.5], max: [5.5, 5.5, 3.0]}
start: {x: -2.5, y: -2.5, yaw_deg: 90}
items:
  - {type: box, position: [0, 0, -0.2], size: [11, 11, 0.2]}
  - {type: box, position: [0, 5.1, 0], size: [10.4, 0.2, 2.5]}
  - {type: box, position: [0, -5.1, 0], size: [10.4, 0.2, 2.5]}
  - {type: box, position: [5.1, 0, 0], size: [0.2, 10.4, 2.5]}
  - {type: box, position: [-5.1, 0, 0], size: [0.2, 10.4, 2.5]}
  - {type: box, position: [0, -1.5, 0], size: [0.2, 7.0, 2.5]}
  - {type: box, position: [3, -3, 0], size: [1.0, 1.0, 1.0]}
)";

std::string tempDir(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("episode_" + name);
  fs::remove_all(p);
  return p.string();
}

const World& room() {
  static const World w = [] {
    // Per process: parallel CTest processes must not write one file while another reads it.
    const std::string path =
        (fs::path(::testing::TempDir()) / ("episode_room_" + std::to_string(::getpid()) + ".yaml")).string();
    std::ofstream(path) << kRoomYaml;
    return loadWorld(path);
  }();
  return w;
}

Config roomConfig(double duration_s) {
  Config c = loadRunConfig("", "ada", {}, {});
  c.episode.duration_s = duration_s;
  c.episode.snapshot_every_s = 0;
  return c;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

// Column `col` of every data row of a CSV text.
std::vector<std::string> column(const std::string& csv, int col) {
  std::vector<std::string> out;
  auto ls = lines(csv);
  for (size_t i = 1; i < ls.size(); ++i) {
    std::stringstream s(ls[i]);
    std::string cell;
    for (int c = 0; c <= col; ++c) std::getline(s, cell, ',');
    out.push_back(cell);
  }
  return out;
}

// Scripted driver: a slow circle of 1 m radius, no planning at all. Tests the
// loop (clock, sensing, files) independently of the detector and planner.
class CircleDriver : public Autonomy {
 public:
  std::optional<WindowRecord> plan(const PlanningInput& in) override {
    ++plans;
    last_plan_time = in.time_s;
    return std::nullopt;
  }
  VelocityCommand command(const Pose&, double, double) override { return {0.5, 0.5}; }
  bool complete() const override { return false; }
  int plans = 0;
  double last_plan_time = -1;
};

TEST(Episode, SeedsAreDerivedDeterministicallyAndDistinct) {
  EXPECT_EQ(deriveSeed(1, kLidarSeedStream), deriveSeed(1, kLidarSeedStream));
  EXPECT_NE(deriveSeed(1, kLidarSeedStream), deriveSeed(1, kDetectorSeedStream));
  EXPECT_NE(deriveSeed(1, kLidarSeedStream), deriveSeed(2, kLidarSeedStream));
}

TEST(Episode, ScriptedDriverLoopWritesEveryFileAtTheClockRates) {
  const Config c = roomConfig(10.0);
  CircleDriver driver;
  EpisodeOptions o;
  o.detector = "scripted";
  o.out_dir = tempDir("scripted");
  const EpisodeSummary s = runEpisode(room(), c, o, driver);

  EXPECT_EQ(s.status, "timeout");
  EXPECT_DOUBLE_EQ(s.sim_time_s, 10.0);
  EXPECT_EQ(s.collisions, 0);
  EXPECT_GT(s.explored_volume_m3, 10.0);  // the room's floor and walls are in view
  EXPECT_GT(s.known_volume_m3, 0.0);
  EXPECT_GT(s.traveled_m, 3.0);            // 0.5 m/s for 10 s, after accelerating
  EXPECT_LT(s.traveled_m, 5.5);
  EXPECT_LE(s.coverage, 1.0);
  EXPECT_GT(s.coverage, 0.1);
  // LiDAR at 5 Hz from t = 0 to t = 10 inclusive; planning at 2 Hz before the end.
  EXPECT_EQ(s.scans, 51);
  EXPECT_EQ(driver.plans, 20);
  EXPECT_DOUBLE_EQ(driver.last_plan_time, 9.5);
  EXPECT_EQ(s.windows, 0);

  const std::string m = readFile(o.out_dir + "/metrics.csv");
  EXPECT_EQ(lines(m).at(0), "time_s,explored_volume_m3,known_volume_m3,coverage,traveled_m,runtime_ms");
  EXPECT_EQ(lines(m).size(), 52u);
  EXPECT_EQ(lines(m).at(2).substr(0, 6), "0.200,");
  const std::string t = readFile(o.out_dir + "/trajectory.csv");
  EXPECT_EQ(lines(t).at(0), "time_s,x,y,z,roll,pitch,yaw");
  EXPECT_EQ(lines(t).size(), 52u);
  EXPECT_EQ(lines(readFile(o.out_dir + "/windows.csv")).size(), 1u);  // header only
  EXPECT_TRUE(fs::file_size(o.out_dir + "/map.bt") > 100);
  EXPECT_NE(readFile(o.out_dir + "/config.yaml").find("episode:"), std::string::npos);

  // Explored volume never decreases and the last row matches the summary.
  auto vol = column(m, 1);
  for (size_t i = 1; i < vol.size(); ++i) EXPECT_GE(std::stod(vol[i]), std::stod(vol[i - 1]));
  EXPECT_NEAR(std::stod(vol.back()), s.explored_volume_m3, 1e-3);
}

// A 6.6 x 6.6 m room whose floor (z = 0) and wall faces (x, y = +-3) lie exactly on
// the 0.5 m lattice: hits on them fall on either side of each face (range noise,
// rounding), while the ground truth counts each face in one voxel.
const char* kLatticeRoomYaml = R"(name: lattice
description: a room with every surface on the 0.5 m voxel lattice
bounds: {min: [-3.3, -3.3, -0.2], max: [3.3, 3.3, 1.5]}
start: {x: 0, y: -1, yaw_deg: 0}
items:
  - {type: box, position: [0, 0, -0.5], size: [8, 8, 0.5]}
  - {type: box, position: [3.05, 0, 0], size: [0.1, 6.2, 1.5]}
  - {type: box, position: [-3.05, 0, 0], size: [0.1, 6.2, 1.5]}
  - {type: box, position: [0, 3.05, 0], size: [6.2, 0.1, 1.5]}
  - {type: box, position: [0, -3.05, 0], size: [6.2, 0.1, 1.5]}
)";

TEST(Episode, CoverageOfARoomOnTheVoxelLatticeStaysAtMostOne) {
  const std::string path = (fs::path(::testing::TempDir()) / ("lattice_" + std::to_string(::getpid()) + ".yaml")).string();
  std::ofstream(path) << kLatticeRoomYaml;
  const World w = loadWorld(path);
  const Config c = roomConfig(20.0);
  CircleDriver driver;
  EpisodeOptions o;
  o.detector = "scripted";
  o.out_dir = tempDir("lattice");
  const EpisodeSummary s = runEpisode(w, c, o, driver);
  ASSERT_EQ(s.status, "timeout") << s.reason;
  // The formula before: explored volume inside the bounds over the ground truth (here above 1).
  std::printf("lattice room: coverage %.4f, explored in bounds / ground truth %.4f\n", s.coverage,
              s.explored_in_bounds_m3 / s.ground_truth_volume_m3);
  EXPECT_LE(s.coverage, 1.0);
  EXPECT_GT(s.coverage, 0.5);  // the walls and the floor beyond the LiDAR's blind disc are seen
  EXPECT_NEAR(s.coverage, s.observed_ground_truth_m3 / s.ground_truth_volume_m3, 1e-12);
  EXPECT_LE(s.observed_ground_truth_m3, s.explored_in_bounds_m3);
  EXPECT_DOUBLE_EQ(s.explored_in_bounds_m3 + s.explored_out_of_bounds_m3, s.explored_volume_m3);
  for (const std::string& cov : column(readFile(o.out_dir + "/metrics.csv"), 3)) EXPECT_LE(std::stod(cov), 1.0);
  const std::string j = readFile(o.out_dir + "/summary.json");
  for (const char* key : {"explored_in_bounds_m3", "explored_out_of_bounds_m3", "observed_ground_truth_m3"})
    EXPECT_NE(j.find(std::string("\"") + key + "\":"), std::string::npos) << key;
}

TEST(Episode, ALevelledWorldsSummaryIsSplitByLevelAndSaysWhichWereReached) {
  // The room with `levels: [0, 1.5]` and a platform whose floor is at 1.5 m, which the
  // circling robot never drives onto: level 0 reached at the start, level 1 never; the
  // per-level volumes add up to the run's totals.
  std::string yaml = kRoomYaml;
  yaml.replace(yaml.find("items:"), 6, "levels: [0, 1.5]\nitems:");
  yaml += "  - {type: box, position: [3, 2, 1.3], size: [3, 3, 0.2]}\n";
  const std::string path = (fs::path(::testing::TempDir()) / ("levels_" + std::to_string(::getpid()) + ".yaml")).string();
  std::ofstream(path) << yaml;
  const World w = loadWorld(path);
  CircleDriver driver;
  EpisodeOptions o;
  o.detector = "scripted";
  o.out_dir = tempDir("levels");
  const EpisodeSummary s = runEpisode(w, roomConfig(10.0), o, driver);
  ASSERT_EQ(s.status, "timeout") << s.reason;
  ASSERT_EQ(s.levels.size(), 2u);
  EXPECT_EQ(s.levels[0].floor_z, 0.0);
  EXPECT_EQ(s.levels[1].floor_z, 1.5);
  EXPECT_EQ(s.levels[0].first_reached_s, 0.0);
  EXPECT_TRUE(std::isnan(s.levels[1].first_reached_s));
  double explored = 0, gt = 0, observed = 0;
  for (const LevelSummary& l : s.levels) {
    explored += l.explored_m3;
    gt += l.ground_truth_m3;
    observed += l.observed_ground_truth_m3;
    EXPECT_GT(l.ground_truth_m3, 0.0);
    EXPECT_GT(l.coverage, 0.0);  // the upper walls and the platform are seen from the floor
    EXPECT_LE(l.coverage, 1.0);
    EXPECT_NEAR(l.coverage, l.observed_ground_truth_m3 / l.ground_truth_m3, 1e-12);
  }
  EXPECT_DOUBLE_EQ(explored, s.explored_volume_m3);
  EXPECT_DOUBLE_EQ(gt, s.ground_truth_volume_m3);
  EXPECT_DOUBLE_EQ(observed, s.observed_ground_truth_m3);
  const std::string j = readFile(o.out_dir + "/summary.json");
  EXPECT_NE(j.find("\"first_reached_s\": null"), std::string::npos) << j;
  EXPECT_NE(j.find("\"floor_z\": 1.5"), std::string::npos) << j;
  // A world without levels: an empty list.
  EXPECT_NE(summaryToJson(EpisodeSummary{}).find("\"levels\": []"), std::string::npos);
}

TEST(Episode, SummaryJsonHasTheContractKeys) {
  EpisodeSummary s;
  s.world = "w\"x";
  s.status = "timeout";
  const std::string j = summaryToJson(s);
  for (const char* key :
       {"world", "detector", "seed", "sim_time_s", "wall_time_s", "real_time_factor", "explored_volume_m3",
        "known_volume_m3", "coverage", "traveled_m", "efficiency_m3_per_s", "windows",
        "mean_attempts_per_window", "mean_successes_per_window", "mean_window_ms", "collisions",
        "goals_abandoned", "frontiers_left", "frontiers_left_xyz", "abandoned_goals", "abandoned_goals_xyz",
        "status", "reason", "stage_wall_s"})
    EXPECT_NE(j.find(std::string("\"") + key + "\":"), std::string::npos) << key;
  EXPECT_NE(j.find("\"w\\\"x\""), std::string::npos);  // escaped
}

TEST(Episode, RunDirectoryIsRefusedUnlessEmptyOrForced) {
  const std::string d = tempDir("outdir");
  fs::create_directories(d);
  std::ofstream(d + "/metrics.csv") << "old";
  std::ofstream(d + "/notes.txt") << "user file";
  // What explore timelapse, report and bench add to a run directory goes too.
  for (const char* f : {"timelapse.mp4", "timelapse_oblique.mp4", "report.html", "run_key.txt"})
    std::ofstream(d + "/" + f) << "stale";
  fs::create_directories(d + "/snapshots");
  std::ofstream(d + "/snapshots/topdown_000030s.png") << "stale";
  EXPECT_THROW(prepareRunDirectory(d, false), EpisodeError);
  EXPECT_NO_THROW(prepareRunDirectory(d, true));
  for (const char* f : {"timelapse.mp4", "timelapse_oblique.mp4", "report.html", "run_key.txt",
                        "snapshots/topdown_000030s.png"})
    EXPECT_FALSE(fs::exists(d + "/" + f)) << f;
  EXPECT_FALSE(fs::exists(d + "/metrics.csv"));  // our stale file removed
  EXPECT_TRUE(fs::exists(d + "/notes.txt"));     // the user's kept

  const std::string f = tempDir("a_file");
  std::ofstream(f) << "x";
  EXPECT_THROW(prepareRunDirectory(f, true), EpisodeError);
  EXPECT_THROW(prepareRunDirectory("", false), EpisodeError);
  EXPECT_NO_THROW(prepareRunDirectory(tempDir("new") + "/nested/dir", false));
}

TEST(Episode, InterruptStopsCleanlyWithCompleteFiles) {
  const Config c = roomConfig(10.0);
  CircleDriver driver;
  std::atomic<bool> stop{true};
  EpisodeOptions o;
  o.out_dir = tempDir("interrupt");
  o.interrupt = &stop;
  const EpisodeSummary s = runEpisode(room(), c, o, driver);
  EXPECT_EQ(s.status, "interrupted");
  EXPECT_EQ(s.scans, 1);
  for (const char* f : {"metrics.csv", "trajectory.csv", "windows.csv", "summary.json", "config.yaml", "map.bt"})
    EXPECT_TRUE(fs::exists(o.out_dir + "/" + f)) << f;
  EXPECT_NE(readFile(o.out_dir + "/summary.json").find("\"status\": \"interrupted\""), std::string::npos);
}

// Scripted driver that stands still and reports itself stuck from its second plan on,
// with frontiers and an abandoned goal left.
class StuckDriver : public Autonomy {
 public:
  std::optional<WindowRecord> plan(const PlanningInput&) override {
    ++plans;
    return std::nullopt;
  }
  VelocityCommand command(const Pose&, double, double) override { return {}; }
  bool complete() const override { return false; }
  bool stuck() const override { return plans >= 2; }
  std::string endReason() const override { return "no progress for 60 s: 2 frontier node(s) left"; }
  std::vector<Eigen::Vector3d> frontiersLeft() const override { return {{1, 2, 0.75}, {-3, 4.5, 0.75}}; }
  std::vector<Eigen::Vector3d> abandonedGoals() const override { return {{2, 2, 0.75}}; }
  int plans = 0;
};

TEST(Episode, AStuckAutonomyEndsTheRunStuckWithWhatIsLeft) {
  const Config c = roomConfig(10.0);
  StuckDriver driver;
  EpisodeOptions o;
  o.out_dir = tempDir("stuck");
  const EpisodeSummary s = runEpisode(room(), c, o, driver);
  EXPECT_EQ(s.status, "stuck");
  EXPECT_EQ(s.reason, "no progress for 60 s: 2 frontier node(s) left");
  EXPECT_LT(s.sim_time_s, 2 * c.episode.planning_period_s + 1e-9);  // ended at the second plan
  ASSERT_EQ(s.frontiers_left.size(), 2u);
  const std::string j = readFile(o.out_dir + "/summary.json");
  EXPECT_NE(j.find("\"status\": \"stuck\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"frontiers_left\": 2,"), std::string::npos) << j;
  EXPECT_EQ(nlohmann::json::parse(j)["frontiers_left_xyz"], nlohmann::json::parse("[[1, 2, 0.75], [-3, 4.5, 0.75]]"))
      << j;
  EXPECT_NE(j.find("\"abandoned_goals\": 1,"), std::string::npos) << j;
}

// The closed loop: detector + planner explore the room.
EpisodeSummary explore(const std::string& detector, std::uint64_t seed, const std::string& dir,
                       double duration = 25.0) {
  Config c = loadRunConfig("", detector, {}, {});
  c.episode.duration_s = duration;
  c.episode.snapshot_every_s = 0;
  EpisodeOptions o;
  o.detector = detector;
  o.seed = seed;
  o.out_dir = dir;
  return runExploration(room(), c, o);
}

TEST(Episode, ClosedLoopExploresTheRoomWithEachDetector) {
  for (const std::string det : {"ada", "dsvp", "ada-window", "ada-sampling"}) {
    const std::string d = tempDir("loop_" + det);
    const EpisodeSummary s = explore(det, 1, d);
    EXPECT_TRUE(s.status == "timeout" || s.status == "complete") << det << ": " << s.status << " " << s.reason;
    EXPECT_EQ(s.collisions, 0) << det;
    EXPECT_GT(s.explored_volume_m3, 20.0) << det;
    EXPECT_GT(s.windows, 5) << det;
    EXPECT_GT(s.traveled_m, 1.0) << det;
    EXPECT_GT(s.mean_attempts_per_window, 0.0) << det;
    const auto w = lines(readFile(d + "/windows.csv"));
    EXPECT_EQ(w.at(0),
              "index,time_s,attempts,successes,nodes_kept,area_m2,eta_n,frontiers,duration_ms,detector_ms,"
              "view_ms,planner_ms,roadmap_nodes,local_frontiers,remembered_frontiers,has_goal,relocating,cpu_ms,stop");
    EXPECT_EQ(static_cast<long>(w.size()), s.windows + 1);
  }
}

// episode.window_cadence: "period" runs a window every planning period, "goal"
// (DSVP's) only once the goal is reached or abandoned, at least goal_min_interval_s apart.
TEST(Episode, WindowCadenceGoalToGoalOrEveryPeriod) {
  std::vector<double> times[2];
  for (int k = 0; k < 2; ++k) {
    Config c = loadRunConfig("", "dsvp", {}, {});
    c.episode.duration_s = 30.0;
    c.episode.snapshot_every_s = 0;
    c.episode.window_cadence = k == 0 ? "period" : "goal";
    c.episode.goal_min_interval_s = 1.5;
    EpisodeOptions o;
    o.detector = "dsvp";
    o.seed = 3;
    o.out_dir = tempDir(std::string("cadence_") + c.episode.window_cadence);
    runExploration(room(), c, o);
    for (const std::string& t : column(readFile(o.out_dir + "/windows.csv"), 1)) times[k].push_back(std::stod(t));
    ASSERT_GT(times[k].size(), 1u);
  }
  // Every period (0.5 s) while the episode runs: consecutive windows 0.5 s apart.
  for (std::size_t i = 1; i < times[0].size(); ++i) EXPECT_NEAR(times[0][i] - times[0][i - 1], 0.5, 1e-9);
  // Goal to goal: fewer windows, never closer than the minimum interval.
  EXPECT_LT(times[1].size(), times[0].size());
  for (std::size_t i = 1; i < times[1].size(); ++i) EXPECT_GE(times[1][i] - times[1][i - 1], 1.5 - 1e-9);
}

TEST(Episode, SameSeedIsByteIdenticalAnotherSeedDiffers) {
  const double T = 20.0;
  const std::string a = tempDir("det_a"), b = tempDir("det_b"), c = tempDir("det_c");
  explore("ada", 7, a, T);
  explore("ada", 7, b, T);
  explore("ada", 8, c, T);
  const std::string ta = readFile(a + "/trajectory.csv"), tb = readFile(b + "/trajectory.csv"),
                    tc = readFile(c + "/trajectory.csv");
  ASSERT_GT(lines(ta).size(), 30u);  // the room may be explored ("complete") before T
  EXPECT_EQ(ta, tb);
  EXPECT_NE(ta, tc);
  const std::string ma = readFile(a + "/metrics.csv"), mb = readFile(b + "/metrics.csv");
  for (int col : {0, 1, 2, 3, 4}) EXPECT_EQ(column(ma, col), column(mb, col)) << "metrics column " << col;
  // Counters of every window too (everything but the wall-clock durations).
  const std::string wa = readFile(a + "/windows.csv"), wb = readFile(b + "/windows.csv");
  for (int col : {0, 1, 2, 3, 4, 5, 6, 7, 18}) EXPECT_EQ(column(wa, col), column(wb, col)) << "windows column " << col;
}

// The run's files do not depend on the threads it may use: snapshots are rendered
// and written beside the loop from a copy of what they show (issue 15).
TEST(Episode, ThreadCountDoesNotChangeTheRunsFiles) {
  std::vector<std::string> dirs;
  for (int threads : {1, 2, 8}) {
    Config c = loadRunConfig("", "dsvp", {}, {});
    c.episode.duration_s = 20.0;
    c.episode.snapshot_every_s = 5.0;
    EpisodeOptions o;
    o.detector = "dsvp";
    o.seed = 5;
    o.threads = threads;
    o.out_dir = tempDir("threads_" + std::to_string(threads));
    const EpisodeSummary s = runExploration(room(), c, o);
    ASSERT_NE(s.status, "error") << s.reason;
    dirs.push_back(o.out_dir);
  }
  for (std::size_t k = 1; k < dirs.size(); ++k) {
    const std::string& a = dirs[0];
    const std::string& b = dirs[k];
    EXPECT_EQ(readFile(a + "/trajectory.csv"), readFile(b + "/trajectory.csv")) << b;
    EXPECT_EQ(readFile(a + "/map.bt"), readFile(b + "/map.bt")) << b;
    const std::string wa = readFile(a + "/windows.csv"), wb = readFile(b + "/windows.csv");
    for (int col : {0, 1, 2, 3, 4, 5, 6, 7, 18}) EXPECT_EQ(column(wa, col), column(wb, col)) << "windows column " << col;
    // metrics.csv but its last column (the planning cycles' wall time): the known
    // volume is written after the scan's insertion, which 2+ threads run beside the loop.
    const std::string ma = readFile(a + "/metrics.csv"), mb = readFile(b + "/metrics.csv");
    for (int col : {0, 1, 2, 3, 4}) EXPECT_EQ(column(ma, col), column(mb, col)) << "metrics column " << col;
    const std::string ta = readFile(a + "/trajectory.csv");  // a row per scan in both
    EXPECT_EQ(std::count(ma.begin(), ma.end(), '\n'), std::count(ta.begin(), ta.end(), '\n')) << a;
    EXPECT_GT(std::count(ma.begin(), ma.end(), '\n'), 20) << a;
    int pictures = 0;
    for (const auto& e : std::filesystem::directory_iterator(a + "/snapshots")) {
      const std::string name = e.path().filename().string();
      EXPECT_EQ(readFile(e.path().string()), readFile(b + "/snapshots/" + name)) << b << " " << name;
      ++pictures;
    }
    EXPECT_GE(pictures, 4) << a;  // every 5 s of 20 s, and the oblique views if on
  }
}

// The local view built from the last build's unchanged columns (terrain.incremental, the
// default) drives the very run a full rebuild every cycle drives.
TEST(Episode, IncrementalViewDoesNotChangeTheRunsFiles) {
  std::vector<std::string> dirs;
  for (bool incremental : {true, false}) {
    Config c = loadRunConfig("", "dsvp", {}, {});
    c.episode.duration_s = 20.0;
    c.episode.snapshot_every_s = 0.0;
    c.terrain.incremental = incremental;
    EpisodeOptions o;
    o.detector = "dsvp";
    o.seed = 5;
    o.threads = 1;
    o.out_dir = tempDir(std::string("view_") + (incremental ? "incremental" : "rebuild"));
    const EpisodeSummary s = runExploration(room(), c, o);
    ASSERT_NE(s.status, "error") << s.reason;
    EXPECT_GT(s.stages.view_rebuilds + s.stages.view_incremental, 20);
    if (incremental) {
      EXPECT_GT(s.stages.view_incremental, s.stages.view_rebuilds);
    } else {
      EXPECT_EQ(s.stages.view_incremental, 0);
    }
    dirs.push_back(o.out_dir);
  }
  EXPECT_EQ(readFile(dirs[0] + "/trajectory.csv"), readFile(dirs[1] + "/trajectory.csv"));
  EXPECT_EQ(readFile(dirs[0] + "/map.bt"), readFile(dirs[1] + "/map.bt"));
  const std::string wa = readFile(dirs[0] + "/windows.csv"), wb = readFile(dirs[1] + "/windows.csv");
  for (int col : {0, 1, 2, 3, 4, 5, 6, 7, 18}) EXPECT_EQ(column(wa, col), column(wb, col)) << "windows column " << col;
}

// Issue 17: a running run is recognisable by its summary.json (status `running`,
// rewritten every 30 s of sim time), and SIGTERM ends it as `terminated`.
class SummaryWatcher : public CircleDriver {
 public:
  explicit SummaryWatcher(std::string dir) : dir_(std::move(dir)) {}
  std::optional<WindowRecord> plan(const PlanningInput& in) override {
    if (in.time_s < 1e-9 || std::abs(in.time_s - 31.0) < 1e-6) seen.push_back(readFile(dir_ + "/summary.json"));
    return CircleDriver::plan(in);
  }
  std::vector<std::string> seen;

 private:
  std::string dir_;
};

TEST(EpisodeHardening, SummaryIsRunningWhileTheRunGoes) {
  const Config c = roomConfig(40.0);
  EpisodeOptions o;
  o.out_dir = tempDir("running");
  SummaryWatcher driver(o.out_dir);
  const EpisodeSummary s = runEpisode(room(), c, o, driver);
  EXPECT_EQ(s.status, "timeout");
  ASSERT_EQ(driver.seen.size(), 2u);
  EXPECT_NE(driver.seen[0].find("\"status\": \"running\""), std::string::npos) << driver.seen[0];
  EXPECT_NE(driver.seen[1].find("\"status\": \"running\""), std::string::npos) << driver.seen[1];
  EXPECT_NE(driver.seen[1].find("\"sim_time_s\": 30.0,"), std::string::npos) << driver.seen[1];
  EXPECT_NE(readFile(o.out_dir + "/summary.json").find("\"status\": \"timeout\""), std::string::npos);
  for (const auto& e : fs::directory_iterator(o.out_dir))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
}

TEST(EpisodeHardening, SigtermEndsTerminated) {
  const Config c = roomConfig(10.0);
  CircleDriver driver;
  std::atomic<bool> stop{true};
  std::atomic<int> sig{SIGTERM};
  EpisodeOptions o;
  o.out_dir = tempDir("terminated");
  o.interrupt = &stop;
  o.stop_signal = &sig;
  const EpisodeSummary s = runEpisode(room(), c, o, driver);
  EXPECT_EQ(s.status, "terminated");
  EXPECT_NE(s.reason.find("SIGTERM"), std::string::npos) << s.reason;
  EXPECT_NE(readFile(o.out_dir + "/summary.json").find("\"status\": \"terminated\""), std::string::npos);
}

}  // namespace
}  // namespace explore
