#pragma once
// The episode: one closed-loop run of the robot in a world, from the start pose
// until the exploration is complete, the duration is reached, a fault happens or
// the user interrupts. Sim time is the master clock: fixed physics steps, the
// LiDAR at its rate, planning at its period; compute time is measured, never
// added to sim time, so a run is a pure function of (world, config, seed).
#include "detector/frontier_detector.hpp"
#include "detector/map.hpp"
#include "detector/types.hpp"
#include "planner/planner.hpp"
#include "sim/config.hpp"
#include "sim/render.hpp"
#include "sim/world.hpp"

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace explore {

// Bad run set-up (output directory, detector name); what() is one line.
class EpisodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct EpisodeOptions {
  std::string detector = "ada";  // ada | dsvp | ada-window | ada-sampling (names the run)
  std::uint64_t seed = 1;
  std::string out_dir;           // run directory (created; must be empty unless force)
  bool force = false;            // allow a non-empty out_dir (our files in it are replaced)
  bool progress = false;         // progress line on stderr, rewritten with \r (terminal only)
  const std::atomic<bool>* interrupt = nullptr;  // set by a SIGINT/SIGTERM handler: stop cleanly
  // The signal that set `interrupt`: SIGTERM ends as `terminated`, anything else as
  // `interrupted` (null: interrupted).
  const std::atomic<int>* stop_signal = nullptr;
  // Threads the run may use (0: as many as the machine has). The run's files do not
  // depend on it; with 2 or more, snapshots are rendered and written beside the loop.
  int threads = 0;
  // The config layers the run's config came from (loadRunConfig's `layers`), recorded
  // in config.yaml's header and summary.json.
  std::vector<std::string> config_layers;
};
// Duration, planning period and snapshot period come from config.episode.

// Wall-clock seconds spent per stage of the loop (the profile of a run).
struct StageTimes {
  double physics = 0;     // Vehicle::step
  double lidar = 0;       // Lidar::scan (Embree)
  double map_insert = 0;  // the loop's time on OccupancyMap::insertScan (all of it with 1 thread)
  double map_insert_work = 0;  // the insertion itself (beside the loop with 2+ threads)
  double metrics = 0;     // ExploredVolume, known volume, CSV rows
  double view = 0;        // LocalView::build, every planning cycle (with or without a window)
  double detector = 0;    // FrontierDetector::detect
  double planner = 0;     // ExplorationPlanner::update + command
  double snapshot = 0;    // the loop's time on snapshots (all of it with 1 thread)
  double snapshot_render = 0;  // rendering and PNG writing (beside the loop with 2+ threads)
  // How the local view filled its columns (terrain.incremental): builds that descended the
  // whole box, builds that reused the last one's unchanged columns, and of those builds'
  // 8 x 8 column tiles how many were descended into.
  long view_rebuilds = 0, view_incremental = 0, view_tiles_filled = 0, view_tiles_total = 0;
};

// One level of a multi-level world (World::levels) at the end of a run: its voxels are
// those LevelBands gives it (0.5 m voxels of the explored volume and the ground truth).
struct LevelSummary {
  double floor_z = 0;  // m, the level's floor height (the world's `levels`)
  double explored_m3 = 0;
  double ground_truth_m3 = 0;
  double observed_ground_truth_m3 = 0;
  double coverage = 0;  // observed_ground_truth_m3 / ground_truth_m3 (0 if none)
  // Sim time the vehicle's ground contact first lay on this level (between 0.15 m below
  // its floor and 0.15 m below the next one); NaN: never.
  double first_reached_s = std::numeric_limits<double>::quiet_NaN();
};

struct EpisodeSummary {
  std::string world;
  std::string detector;
  std::uint64_t seed = 0;
  std::string lidar_isa;  // the widest Embree kernels the run's LiDAR may use (lidar.embree_isa)
  double duration_s = 0;  // requested
  double sim_time_s = 0;
  double wall_time_s = 0;
  double real_time_factor = 0;
  double explored_volume_m3 = 0;     // the CMU metric: 0.5 m voxels of every hit, anywhere
  double known_volume_m3 = 0;
  double ground_truth_volume_m3 = 0;  // groundTruthSurfaceVolume of the world
  // explored_volume_m3 split by where each voxel's centre lies: inside the world's
  // bounds or outside them (the two add up to explored_volume_m3).
  double explored_in_bounds_m3 = 0;
  double explored_out_of_bounds_m3 = 0;
  double observed_ground_truth_m3 = 0;  // the ground-truth voxels hits have observed (SurfaceCoverage)
  double coverage = 0;                  // observed_ground_truth_m3 / ground_truth_volume_m3, in [0, 1]
  std::vector<LevelSummary> levels;     // per level of a multi-level world; empty otherwise
  double traveled_m = 0;
  double efficiency_m3_per_s = 0;
  long scans = 0;
  long windows = 0;
  double mean_attempts_per_window = 0;
  double mean_successes_per_window = 0;
  double mean_window_ms = 0;      // wall time of the detector's window
  double mean_window_cpu_ms = 0;  // CPU time of the same
  double mean_planner_ms = 0;
  long collisions = 0;
  std::vector<double> collision_times_s;  // sim time of each collision event (first 100)
  long goals_abandoned = 0;
  std::vector<Eigen::Vector3d> frontiers_left;   // remembered frontier nodes not visited at the end
  std::vector<Eigen::Vector3d> abandoned_goals;  // goals given up (blacklisted) during the run
  long safety_vetoes = 0;  // physics steps whose command the safety layer replaced
  std::vector<std::string> config_layers;  // the config files and --set applied, in order (Config::layers)
  std::string status;  // running (while it runs) | complete | stuck | timeout | interrupted | terminated | error
  std::string reason;  // why the run ended, one line
  StageTimes stages;
};

// What a planning cycle sees.
struct PlanningInput {
  const OccupancyMap& map;
  const Scan& scan;  // the latest scan
  const Pose& robot;
  double time_s;
};

// The counters of one planning cycle (one row of windows.csv).
struct WindowRecord {
  WindowStats stats;
  double view_ms = 0;      // LocalView::build
  double detector_ms = 0;  // detect(), measured around the call
  double planner_ms = 0;   // planner update
  // What the planner made of the window (-1 when there is no planner).
  long roadmap_nodes = -1;
  long local_frontiers = -1;       // open frontiers of this window
  long remembered_frontiers = -1;  // open frontiers anywhere on the roadmap
  bool has_goal = false;
  bool relocating = false;
};

// The robot's decision making as the loop sees it: the detector and planner in
// a real run (makeExplorationAutonomy), a scripted driver in loop tests.
class Autonomy {
 public:
  virtual ~Autonomy() = default;
  // Each scan as it is taken, with the robot's pose then (perception outside the map).
  virtual void observe(const Scan& /*scan*/, const Pose& /*robot*/) {}
  // One planning cycle; returns the window's counters when a detector ran.
  virtual std::optional<WindowRecord> plan(const PlanningInput& in) = 0;
  // Velocity command for this physics step.
  virtual VelocityCommand command(const Pose& robot, double time_s, double dt) = 0;
  // No frontier left anywhere: the run ends with status `complete`.
  virtual bool complete() const = 0;
  // Frontiers left but no progress for a set time: the run ends with status `stuck`.
  virtual bool stuck() const { return false; }
  // Why the run ends complete or stuck, one line ("" = the loop's default reason).
  virtual std::string endReason() const { return {}; }
  // Remembered frontiers not yet visited, and abandoned goals (for summary.json).
  virtual std::vector<Eigen::Vector3d> frontiersLeft() const { return {}; }
  virtual std::vector<Eigen::Vector3d> abandonedGoals() const { return {}; }
  virtual long goalsAbandoned() const { return 0; }
  // Commands the safety layer replaced by a safer one (0 without one).
  virtual long safetyVetoes() const { return 0; }
  // The latest detector window (for snapshots), or null.
  virtual const WindowResult* lastWindow() const { return nullptr; }
  // The current goal (for snapshots), if there is one.
  virtual std::optional<Eigen::Vector3d> goal() const { return std::nullopt; }
  // Wall seconds spent in command() so far (planner stage of the profile).
  virtual double commandSeconds() const { return 0; }
  // Wall seconds spent building the local view so far, in every planning cycle (view stage).
  virtual double viewSeconds() const { return 0; }
  // Writes the local view's build counts into `t` (view_* fields).
  virtual void viewBuildStats(StageTimes& t) const { (void)t; }
};

// Ada-Detector or DSVP detector (by name) + ExplorationPlanner; seeds derived from `seed`.
// `bounds` (x,y) limits where the robot may go: the local view is clipped to
// it, so no node, frontier or goal lies outside the world's exploration bounds.
// The detector names makeExplorationAutonomy accepts; and as one line for messages.
const std::vector<std::string>& detectorList();
std::string detectorNames();

std::unique_ptr<Autonomy> makeExplorationAutonomy(const Config& config, const std::string& detector,
                                                  std::uint64_t seed, const Rect& bounds);

// The threads a run uses for EpisodeOptions::threads (0: the machine's count).
int runThreads(int requested);

// Seeds of the random parts, derived deterministically from the run seed.
std::uint64_t deriveSeed(std::uint64_t run_seed, std::uint64_t stream);
inline constexpr std::uint64_t kLidarSeedStream = 1;
inline constexpr std::uint64_t kDetectorSeedStream = 2;

// Creates/validates the run directory: refused when it is a file, or a non-empty
// directory without `force` (then our own files in it are removed first).
void prepareRunDirectory(const std::string& dir, bool force);

// Runs one episode with `autonomy`, writing the run directory as it goes
// (metrics.csv, trajectory.csv, windows.csv, config.yaml; map.bt and
// summary.json at the end). With a renderer, snapshots/<view>_<time>s.png at the end
// and, when episode.snapshot_every_s > 0, every snapshot_every_s of sim time.
// Faults during the run end it with status `error` (the summary is still
// written); set-up errors throw.
EpisodeSummary runEpisode(const World& world, const Config& config, const EpisodeOptions& options,
                          Autonomy& autonomy, Renderer* renderer = nullptr);

// Name of a snapshot file: snapshots/topdown_000030s.png.
std::string snapshotName(ViewKind view, double time_s);

// The full run: makeExplorationAutonomy(config, options.detector, options.seed),
// the OSMesa renderer when snapshots are on, and runEpisode.
EpisodeSummary runExploration(const World& world, const Config& config, const EpisodeOptions& options);

// summary.json text, written by nlohmann-json (every key documented in the README).
std::string summaryToJson(const EpisodeSummary& s);

}  // namespace explore
