#pragma once
// The effective configuration of a run: every Params struct of every module.
// YAML is read and written here and nowhere else.
#include "detector/ada_detector.hpp"
#include "detector/dsvp_detector.hpp"
#include "detector/frontier_detector.hpp"
#include "detector/gain.hpp"
#include "detector/local_view.hpp"
#include "detector/map.hpp"
#include "planner/planner.hpp"
#include "planner/safety_filter.hpp"
#include "sim/lidar.hpp"
#include "sim/limits.hpp"
#include "sim/vehicle.hpp"
#include "sim/world.hpp"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace explore {

struct EpisodeParams {
  double duration_s = 1800.0;       // s of sim time (the paper's runs: 840-2640 s)
  double planning_period_s = 0.5;   // detector + planner at 2 Hz
  double snapshot_every_s = 30.0;   // s of sim time; 0: only the final snapshot
  double progress_every_s = 1.0;    // wall seconds between progress lines on a terminal
  // The LiDAR never sees the ground within sensor_height / tan(15 deg) = 2.8 m of the
  // sensor, so at the start the robot would stand in unknown ground and no RRT edge
  // could leave it. The vehicle knows the ground it starts on: the surface voxels of
  // this disk (on the vehicle's ground plane) are put into the map once, where unknown.
  // The CMU local planner likewise treats ground without data as traversable. 0 = off.
  double start_ground_radius = 3.5;  // m
  // And the air above that ground, up to start_air_height, within start_air_radius
  // (DSVP drives 4 m before its first plan, interface/initX; see seedStartGround).
  double start_air_radius = 1.0;  // m; the lowest laser reaches 0.55 m height 0.6 m out
  double start_air_height = 1.2;  // m; above the sensor's 0.75 m plus the 0.4 m box
  // When a detector window runs, the same for every detector: "goal" (DSVP's
  // exploration loop: the next window once the planner's goal is reached or
  // abandoned, at least goal_min_interval_s after the last one; interface/dtime 1 s)
  // or "period" (every planning period, the first version's cadence).
  std::string window_cadence = "goal";
  double goal_min_interval_s = 1.0;  // s; DSVP interface/dtime

  template <class V>
  void visit(V& v) {
    v("duration_s", duration_s);
    v("planning_period_s", planning_period_s);
    v("window_cadence", window_cadence);
    v("goal_min_interval_s", goal_min_interval_s);
    v("snapshot_every_s", snapshot_every_s);
    v("progress_every_s", progress_every_s);
    v("start_ground_radius", start_ground_radius);
    v("start_air_radius", start_air_radius);
    v("start_air_height", start_air_height);
  }
};

struct RenderParams {
  int width = 1024;    // px
  int height = 1024;   // px
  bool oblique = true; // also write an oblique 3D view
  double cut_above_m = 2.0;  // m; under a ceiling/upper floor, geometry above robot z + this is cut away
  double voxel_m = 0.5;      // m; explored voxels are drawn at the CMU metric's 0.5 m
  // Also draw the voxel faces hidden inside the explored set (the same picture but for
  // edge pixels, about twice the vertices: for comparison, bench_render's BM_Render).
  bool hidden_faces = false;

  template <class V>
  void visit(V& v) {
    v("width", width);
    v("height", height);
    v("oblique", oblique);
    v("cut_above_m", cut_above_m);
    v("voxel_m", voxel_m);
    v("hidden_faces", hidden_faces);
  }
};

// What the run is of. config.yaml records it, so that `explore run --config
// DIR/config.yaml --out NEW` reruns a run by itself; --world, --detector and --seed
// override it.
struct RunParams {
  std::string world;           // a shipped world's name, or the absolute path of a world file ("": none)
  std::string detector;        // ada | dsvp | ada-window | ada-sampling ("": none)
  std::uint64_t seed = 1;      // the run seed, 0..2^64-1

  template <class V>
  void visit(V& v) {
    v("world", world);
    v("detector", detector);
    v("seed", seed);
  }
};

struct Config {
  RunParams run;
  LidarParams lidar;
  VehicleParams vehicle;
  MapParams map;
  TerrainParams terrain;
  RrtParams rrt;
  GainParams gain;
  AdaParams ada;
  DsvpParams dsvp;
  PlannerParams planner;
  FollowerParams follower;
  SafetyParams safety;
  ObstacleGridParams obstacle_grid;
  EpisodeParams episode;
  RenderParams render;
  Limits limits;

  template <class V>
  void visit(V& v) {
    v.section("run", run);
    v.section("lidar", lidar);
    v.section("vehicle", vehicle);
    v.section("map", map);
    v.section("terrain", terrain);
    v.section("rrt", rrt);
    v.section("gain", gain);
    v.section("ada", ada);
    v.section("dsvp", dsvp);
    v.section("planner", planner);
    v.section("follower", follower);
    v.section("safety", safety);
    v.section("obstacle_grid", obstacle_grid);
    v.section("episode", episode);
    v.section("render", render);
    v.section("limits", limits);
  }
};

// Thrown for every bad config input; what() names the file and the key.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Apply one YAML file on top of `config`. Unknown sections/keys, wrong types,
// NaN/inf and out-of-range values are errors naming the file and key.
void applyConfigFile(Config& config, const std::string& path);
// The same for YAML text; `origin` names it in errors (the fuzz targets' entry).
void applyConfigText(Config& config, const std::string& text, const std::string& origin);
// Apply "section.key=value" (value parsed as YAML).
void applyConfigSet(Config& config, const std::string& assignment);
// Range checks (positive resolution, min <= max, ...); `origin` names where values came from.
void validateConfig(const Config& config, const std::string& origin);
// The checks that need the world too (map cells across its extent), before a run
// allocates anything for it.
void validateConfigForWorld(const Config& config, const World& world, const std::string& origin);

// The layered config of a run: config/base.yaml, config/worlds/<profile>.yaml (the
// profile a world file names with its `profile` key; "" = none, and a profile without
// its file is a ConfigError), config/detectors/<detector>.yaml (if present), then user
// files, then --set. `layers`, when given, receives what was applied, in order
// ("config/base.yaml", ..., the user files as given, "--set KEY=VALUE").
Config loadRunConfig(const std::string& profile, const std::string& detector,
                     const std::vector<std::string>& user_files,
                     const std::vector<std::string>& sets, std::vector<std::string>* layers = nullptr);

// The config profiles there are: the names of config/worlds/*.yaml, sorted.
std::vector<std::string> configProfiles();

std::string configToYaml(const Config& config);

// Root of the source tree (worlds/, config/): $EXPLORE_ROOT, else the compiled-in path.
std::string sourceRoot();

}  // namespace explore
