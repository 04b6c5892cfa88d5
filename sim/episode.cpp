#include "sim/episode.hpp"

#include "detector/map.hpp"
#include "sim/background_worker.hpp"
#include "sim/checked_file.hpp"
#include "sim/lidar.hpp"
#include "sim/metrics.hpp"
#include "sim/run_recorder.hpp"
#include "sim/vehicle.hpp"

#include <octomap/OcTree.h>
#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <memory>
#include <thread>
#include <vector>

namespace explore {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string fixed(double v, int precision) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

std::string hms(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", s / 60, s % 60);
  return buf;
}

// The ground the vehicle starts on, put into its map where the map knows nothing
// (see EpisodeParams::start_ground_radius): per column of the disk, the voxel
// just below the vehicle's ground plane occupied and the one above free, which is
// what LocalView reads as a surface. LiDAR data already there wins.
void seedStartGround(OccupancyMap& map, const Pose& start, double radius, double air_radius, double air_height) {
  if (radius <= 0 && air_radius <= 0) return;
  octomap::OcTree& tree = map.tree();
  const double res = tree.getResolution();
  const Eigen::Vector3d up = start.rotation() * Eigen::Vector3d::UnitZ();
  if (up.z() < 0.5) return;  // not standing on anything like a floor
  const Eigen::Vector3d& p0 = start.position;
  const int n = int(std::ceil(radius / res));
  for (int iy = -n; iy <= n; ++iy)
    for (int ix = -n; ix <= n; ++ix) {
      const double x = p0.x() + ix * res, y = p0.y() + iy * res;
      const double r = std::hypot(x - p0.x(), y - p0.y());
      if (r > std::max(radius, air_radius)) continue;
      const double z = p0.z() - (up.x() * (x - p0.x()) + up.y() * (y - p0.y())) / up.z();
      // The air the vehicle's box sweeps (rrt.edge_check "box") next to the sensor is
      // below the lowest laser within ~0.6 m of it: free where unknown, as DSVP's map
      // has it after the initialisation motion it drives before its first plan.
      if (r <= air_radius)
        for (double h = 1.5 * res; h < air_height; h += res) {
          const octomap::OcTreeKey k = tree.coordToKey(x, y, z + h);
          if (!tree.search(k)) tree.updateNode(k, false);
        }
      if (r > radius) continue;
      const octomap::OcTreeKey below = tree.coordToKey(x, y, z - 0.5 * res);
      const octomap::OcTreeKey above = tree.coordToKey(x, y, z + 0.5 * res);
      if (tree.search(below) || tree.search(above)) continue;
      // Two hits: with hit 0.65 and threshold 0.7 one is not enough to be occupied.
      tree.updateNode(below, true);
      tree.updateNode(below, true);
      tree.updateNode(above, false);
    }
}

// Sim time between checkpoints of summary.json (status `running`), so that a run
// killed by SIGKILL is recognisable; at the measured RTF of 20-45 that is about
// once per wall second, a few hundred bytes each.
constexpr double kCheckpointEvery_s = 30.0;

// Explored 0.5 m voxels with the sim time each was first seen (snapshot colouring):
// the voxels Scoring::addScan reports new, kept only when snapshots are on.
class SeenVoxels {
 public:
  void add(const std::vector<Eigen::Vector3f>& centres, double t) {
    centres_.insert(centres_.end(), centres.begin(), centres.end());
    first_seen_.resize(centres_.size(), static_cast<float>(t));
  }
  const std::vector<Eigen::Vector3f>& centres() const { return centres_; }
  const std::vector<float>& firstSeen() const { return first_seen_; }

 private:
  std::vector<Eigen::Vector3f> centres_;
  std::vector<float> first_seen_;
};

// The CMU metrics of a run: explored volume (every hit, any range; split by whether
// the voxel's centre lies inside the world's bounds), coverage of the ground truth
// (SurfaceCoverage) and distance.
class Scoring {
 public:
  // A hit observes a ground-truth voxel within 1 mm + 4 sigma of the range noise of it.
  static double tolerance(const Config& config) { return 0.001 + 4.0 * config.lidar.noise_sigma; }

  // Dense over the mesh's extent (every hit lies on the mesh), same counts as a hash set.
  Scoring(const World& world, const Config& config)
      : bounds_(world.bounds),
        explored_(kVoxel, world.mesh.bounds()),
        levels_(world.levels, kVoxel),
        coverage_(groundTruthVoxels(world, kVoxel), kVoxel, tolerance(config), levels_),
        level_explored_(levels_.size(), 0) {}

  // `fresh` (if given) is set to the centres of the voxels this scan explored first.
  void addScan(const Scan& scan, std::vector<Eigen::Vector3f>* fresh = nullptr) {
    if (fresh) fresh->clear();
    for (const ScanRay& r : scan.rays) {
      if (!r.hit) continue;
      if (explored_.addPoint(r.p_world)) {
        const Eigen::Vector3d centre =
            ((r.p_world.cast<double>() / kVoxel).array().floor() + 0.5).matrix() * kVoxel;
        ++(bounds_.contains(centre) ? in_bounds_ : out_of_bounds_);
        if (levels_.size() > 0) ++level_explored_[levels_.of(centre.z())];
        if (fresh) fresh->push_back(centre.cast<float>());
      }
      coverage_.addPoint(r.p_world);
    }
  }
  void addPosition(const Eigen::Vector3d& p) { travel_.update(p); }

  double groundTruth() const { return volume(coverage_.groundTruthVoxels()); }
  double explored() const { return explored_.volume(); }
  double inBounds() const { return volume(in_bounds_); }
  double outOfBounds() const { return volume(out_of_bounds_); }
  double observedGroundTruth() const { return volume(coverage_.observedVoxels()); }
  double coverage() const { return coverage_.coverage(); }
  double traveled() const { return travel_.distance(); }
  // Per level (World::levels): explored, ground-truth and observed volumes, coverage.
  void levels(std::vector<LevelSummary>& out) const {
    for (std::size_t k = 0; k < out.size() && k < levels_.size(); ++k) {
      LevelSummary& l = out[k];
      l.explored_m3 = volume(level_explored_[k]);
      l.ground_truth_m3 = volume(coverage_.groundTruthVoxels(k));
      l.observed_ground_truth_m3 = volume(coverage_.observedVoxels(k));
      l.coverage = coverage_.groundTruthVoxels(k) > 0
                       ? double(coverage_.observedVoxels(k)) / double(coverage_.groundTruthVoxels(k))
                       : 0.0;
    }
  }

 private:
  static constexpr double kVoxel = 0.5;  // m, the CMU metric's voxel
  static double volume(std::size_t voxels) { return double(voxels) * kVoxel * kVoxel * kVoxel; }
  Eigen::AlignedBox3d bounds_;
  ExploredVolume explored_;
  std::size_t in_bounds_ = 0, out_of_bounds_ = 0;  // explored voxels by where their centre lies
  LevelBands levels_;
  SurfaceCoverage coverage_;
  std::vector<std::size_t> level_explored_;
  TravelDistance travel_;
};

// One closed-loop run: each physics tick senses (at the LiDAR's rate), maps, scores
// and records, checks the vehicle, plans (at the planning period) and acts. The
// stages are the member functions below; the run files are the recorder's.
class Episode {
 public:
  Episode(const World& world, const Config& config, const EpisodeOptions& options, Autonomy& autonomy,
          Renderer* renderer)
      : world_(world),
        config_(config),
        options_(options),
        autonomy_(autonomy),
        renderer_(renderer),
        recorder_(options.out_dir),
        background_(runThreads(options.threads) > 1),
        scene_(world, config.lidar.embree_isa),  // upright cylinders as exact prisms: the fast path for forests
        lidar_(scene_, config.lidar, deriveSeed(options.seed, kLidarSeedStream)),
        vehicle_(world.mesh, world.start, config.vehicle),
        map_([&config] {
          MapParams m = config.map;
          m.record_hits = config.gain.hits_occlude || config.terrain.hit_surfaces;
          return m;
        }()),
        scoring_(world, config),
        mapper_(runThreads(options.threads) > 1) {
    sum_.world = world.name;
    sum_.detector = options.detector;
    sum_.lidar_isa = scene_.isa();
    sum_.seed = options.seed;
    for (double z : world.levels) sum_.levels.push_back(LevelSummary{z});
    sum_.duration_s = config.episode.duration_s;
    sum_.config_layers = options.config_layers;
    sum_.ground_truth_volume_m3 = scoring_.groundTruth();
    // Fell off the geometry (or through it): beyond the mesh's extent by 2 m.
    outer_ = world.mesh.bounds();
    outer_.min() -= Eigen::Vector3d(2, 2, 2);
    outer_.max() += Eigen::Vector3d(2, 2, 2);
    // The physics step is the tick; the LiDAR, planning, snapshots and checkpoints fire
    // every fixed number of ticks (integer counts: no drift).
    const double hz = 1.0 / vehicle_.dt();
    scan_every_ = std::max(1L, std::lround(hz / config.lidar.rate_hz));
    plan_every_ = std::max(1L, std::lround(config.episode.planning_period_s * hz));
    end_tick_ = std::lround(config.episode.duration_s * hz);
    // With a renderer the final snapshot is always written; snapshot_every_s > 0 adds the
    // periodic ones.
    snapshots_ = renderer != nullptr;
    snapshot_every_ = snapshots_ && config.episode.snapshot_every_s > 0
                          ? std::max(1L, std::lround(config.episode.snapshot_every_s * hz))
                          : 0;
    checkpoint_every_ = std::max(1L, std::lround(kCheckpointEvery_s * hz));
    // The map's split ray traversal (OccupancyMap::setThreads) stays off: bench_map
    // measured it no faster than one thread (ratio 1.00-1.03 per world, quiet machine).
    // With 2+ threads the insertion of a scan runs instead beside the loop's scoring,
    // physics and next LiDAR scan (mapper_), joined before anything reads the map.
  }

  EpisodeSummary run() {
    recorder_.writeConfig(config_, options_.config_layers);
    checkpoint();  // status `running` from the start
    sum_.status = "timeout";
    sum_.reason = "duration reached";
    try {
      loop();
    } catch (const FileWriteError& e) {
      end("error", std::string(e.what()) + " (at t=" + fixed(tick_ * vehicle_.dt(), 3) + " s)");
    } catch (const std::exception& e) {
      end("error", std::string("exception at t=") + fixed(tick_ * vehicle_.dt(), 3) + " s: " + e.what());
    }
    finish();
    return sum_;
  }

 private:
  void loop() {
    for (;; ++tick_) {
      const double t = tick_ * vehicle_.dt();
      if (tick_ % scan_every_ == 0) {
        sense(t);
        record(t);
      }
      if (snapshot_every_ > 0 && tick_ > 0 && tick_ % snapshot_every_ == 0) snapshot(t);
      if (tick_ > 0 && tick_ % checkpoint_every_ == 0) checkpoint();
      if (tick_ >= end_tick_) return;
      if (stopRequested()) return;
      const Pose pose = vehicle_.pose();
      if (vehicleFault(pose, t)) return;
      if (tick_ % plan_every_ == 0 && have_scan_ && plan(pose, t)) return;
      act(pose, t);
      progress(t, false);
    }
  }

  // Sense and map: one LiDAR scan into the robot's map (and the autonomy's perception).
  // The scans alternate between two buffers: the mapper may still read the last one
  // while the LiDAR writes this one.
  void sense(double t) {
    auto t0 = Clock::now();
    cur_ ^= 1;
    lidar_.scan(vehicle_.sensorPose(), t, scans_[cur_]);
    have_scan_ = true;
    sum_.stages.lidar += secondsSince(t0);
    joinMap();  // the last scan's insertion (the map is updated in scan order)
    t0 = Clock::now();
    const Pose start = vehicle_.pose();
    const bool first = tick_ == 0;
    mapper_.submit([this, k = cur_, first, start] {
      map_.insertScan(scans_[k]);
      if (first)
        seedStartGround(map_, start, config_.episode.start_ground_radius, config_.episode.start_air_radius,
                        config_.episode.start_air_height);
    });
    mapping_ = true;
    sum_.stages.map_insert += secondsSince(t0);
  }

  // Waits for the scan in the mapper, then writes its metrics row (the known volume
  // is the map's after that scan). Every reader of map_ calls this first.
  void joinMap() {
    if (!mapping_) return;
    const auto t0 = Clock::now();
    mapping_ = false;
    mapper_.wait();
    const auto t1 = Clock::now();
    sum_.stages.map_insert += std::chrono::duration<double>(t1 - t0).count();
    const PendingRow& r = pending_row_;
    recorder_.metricsRow(r.t, r.explored, map_.knownVolume(), r.coverage, r.traveled, r.runtime_ms);
    sum_.stages.metrics += secondsSince(t1);
  }

  // Score and record the scan: metrics.csv and trajectory.csv rows.
  void record(double t) {
    const auto t0 = Clock::now();
    autonomy_.observe(scan(), vehicle_.pose());
    scoring_.addScan(scan(), snapshots_ ? &fresh_ : nullptr);
    const Pose pose = vehicle_.pose();
    // The metrics row is written once the map has this scan (joinMap): its known
    // volume is kept incrementally by the insertion, no walk over the tree.
    pending_row_ = {t, scoring_.explored(), scoring_.coverage(), scoring_.traveled(), pending_runtime_ms_};
    recorder_.trajectoryRow(t, pose);
    if (reach_bands_.size() > 0) {
      LevelSummary& l = sum_.levels[reach_bands_.of(pose.position.z())];
      if (std::isnan(l.first_reached_s)) l.first_reached_s = t;
    }
    pending_runtime_ms_ = 0;
    ++sum_.scans;
    sum_.stages.metrics += secondsSince(t0);
    if (snapshots_) {
      seen_.add(fresh_, t);
      trail_.push_back(pose.position);
    }
  }

  bool stopRequested() {
    if (!options_.interrupt || !options_.interrupt->load(std::memory_order_relaxed)) return false;
    if (options_.stop_signal && options_.stop_signal->load() == SIGTERM)
      end("terminated", "terminated by SIGTERM");
    else
      end("interrupted", "interrupted by the user");
    return true;
  }

  bool vehicleFault(const Pose& pose, double t) {
    if (!pose.position.allFinite() || !std::isfinite(pose.roll) || !std::isfinite(pose.pitch))
      return end("error", "vehicle pose is not finite at t=" + fixed(t, 3) + " s");
    if (std::cos(pose.roll) * std::cos(pose.pitch) < std::cos(60.0 * M_PI / 180.0))
      return end("error", "vehicle flipped at t=" + fixed(t, 3) + " s (roll " + fixed(pose.roll * 180 / M_PI, 1) +
                              " deg, pitch " + fixed(pose.pitch * 180 / M_PI, 1) + " deg)");
    // The exploration bounds may be smaller than the ground, and driving there is no fault.
    if (!outer_.contains(pose.position))
      return end("error", "vehicle left the world at t=" + fixed(t, 3) + " s (" + fixed(pose.position.x(), 2) +
                              ", " + fixed(pose.position.y(), 2) + ", " + fixed(pose.position.z(), 2) + ")");
    return false;
  }

  // Plan: one detector window and planner update; true when no frontier is left.
  bool plan(const Pose& pose, double t) {
    joinMap();
    const PlanningInput in{map_, scan(), pose, t};
    if (auto rec = autonomy_.plan(in)) {
      recorder_.windowRow(sum_.windows, t, *rec);
      ++sum_.windows;
      attempts_sum_ += rec->stats.attempts;
      successes_sum_ += rec->stats.successes;
      window_ms_sum_ += rec->stats.duration_ms;
      window_cpu_ms_sum_ += rec->stats.cpu_ms;
      planner_ms_sum_ += rec->planner_ms;
      pending_runtime_ms_ += rec->detector_ms + rec->view_ms + rec->planner_ms;
      sum_.stages.detector += rec->detector_ms / 1000.0;
      sum_.stages.planner += rec->planner_ms / 1000.0;
    }
    if (autonomy_.complete() || autonomy_.stuck())
      return end(autonomy_.complete() ? "complete" : "stuck",
                 autonomy_.endReason().empty() ? "no frontier left" : autonomy_.endReason());
    return false;
  }

  // Act: this step's command through the physics.
  void act(const Pose& pose, double t) {
    const double dt = vehicle_.dt();
    const VelocityCommand cmd = autonomy_.command(pose, t, dt);
    vehicle_.setCommand(cmd.forward, cmd.yaw_rate);
    const auto t0 = Clock::now();
    vehicle_.step();
    sum_.stages.physics += secondsSince(t0);
    if (vehicle_.collisions() > long(sum_.collision_times_s.size()) && sum_.collision_times_s.size() < 100)
      sum_.collision_times_s.push_back((tick_ + 1) * dt);
    scoring_.addPosition(vehicle_.pose().position);
  }

  // Record, snapshots: a copy of what the picture shows goes to the background
  // worker, which renders and writes it while the loop goes on.
  void snapshot(double t) {
    const auto t0 = Clock::now();
    struct Job {
      SnapshotData data;
      WindowResult window;  // the copy data.window points at
    };
    auto job = std::make_shared<Job>();
    SnapshotData& d = job->data;
    d.time_s = t;
    d.title = world_.name + " / " + options_.detector + " / seed " + std::to_string(options_.seed);
    d.robot = vehicle_.pose();
    d.trajectory = trail_;
    d.explored = seen_.centres();
    d.explored_first_seen_s = seen_.firstSeen();
    if (const WindowResult* w = autonomy_.lastWindow()) {
      job->window = *w;
      d.window = &job->window;
    }
    d.explored_volume_m3 = scoring_.explored();
    d.goal = autonomy_.goal();
    // The run's duration ends the first-seen colour scale: every frame of a time-lapse
    // uses the same colours.
    d.first_seen_max_s = std::max(config_.episode.duration_s, t);
    last_snapshot_t_ = t;  // also when a write fails: it is not retried at the end
    const bool oblique = config_.render.oblique;
    background_.submit([this, job, oblique] {
      recorder_.writeSnapshot(renderer_->render(job->data, ViewKind::TopDown), ViewKind::TopDown, job->data.time_s);
      if (oblique)
        recorder_.writeSnapshot(renderer_->render(job->data, ViewKind::Oblique), ViewKind::Oblique, job->data.time_s);
    });
    sum_.stages.snapshot += secondsSince(t0);
  }

  // summary.json as it stands, with status `running`.
  void checkpoint() {
    joinMap();
    EpisodeSummary s = sum_;
    fill(s, tick_ * vehicle_.dt());
    s.status = "running";
    s.reason = "running (checkpoint at t=" + fixed(s.sim_time_s, 3) + " s)";
    recorder_.writeSummary(s);
  }

  void progress(double t, bool final_line) {
    if (!options_.progress) return;
    if (!final_line && secondsSince(last_progress_) < config_.episode.progress_every_s) return;
    last_progress_ = Clock::now();
    const double wall = secondsSince(wall0_);
    const double rtf = wall > 0 ? t / wall : 0;
    const double eta = rtf > 0 ? (config_.episode.duration_s - t) / rtf : NAN;
    std::fprintf(stderr, "\r  sim %7.1f / %.0f s  explored %9.1f m3  RTF %6.1f  ETA %s   ", t,
                 config_.episode.duration_s, scoring_.explored(), rtf, final_line ? "00:00" : hms(eta).c_str());
    if (final_line) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

  // Ends the run (the first reason wins over later errors); true, for `return end(...)`.
  bool end(const std::string& status, const std::string& reason) {
    if (sum_.status == "error") return true;
    sum_.status = status;
    sum_.reason = reason;
    return true;
  }

  // The summary's totals at sim time `sim_time_s`.
  void fill(EpisodeSummary& s, double sim_time_s) const {
    s.sim_time_s = sim_time_s;
    s.explored_volume_m3 = scoring_.explored();
    s.known_volume_m3 = map_.knownVolume();
    s.explored_in_bounds_m3 = scoring_.inBounds();
    s.explored_out_of_bounds_m3 = scoring_.outOfBounds();
    s.observed_ground_truth_m3 = scoring_.observedGroundTruth();
    s.coverage = scoring_.coverage();
    scoring_.levels(s.levels);
    s.traveled_m = scoring_.traveled();
    s.efficiency_m3_per_s = s.sim_time_s > 0 ? s.explored_volume_m3 / s.sim_time_s : 0;
    if (s.windows > 0) {
      s.mean_attempts_per_window = attempts_sum_ / s.windows;
      s.mean_successes_per_window = successes_sum_ / s.windows;
      s.mean_window_ms = window_ms_sum_ / s.windows;
      s.mean_window_cpu_ms = window_cpu_ms_sum_ / s.windows;
      s.mean_planner_ms = planner_ms_sum_ / s.windows;
    }
    s.collisions = vehicle_.collisions();
    s.goals_abandoned = autonomy_.goalsAbandoned();
    s.frontiers_left = autonomy_.frontiersLeft();
    s.abandoned_goals = autonomy_.abandonedGoals();
    s.safety_vetoes = autonomy_.safetyVetoes();
    s.stages.planner += autonomy_.commandSeconds();
    // The view is built every planning period; between windows too (not in windows.csv).
    s.stages.view = autonomy_.viewSeconds();
    autonomy_.viewBuildStats(s.stages);
    s.wall_time_s = secondsSince(wall0_);
    s.real_time_factor = s.wall_time_s > 0 ? s.sim_time_s / s.wall_time_s : 0;
  }

  // The end of every run: CSVs closed, the last snapshot, map.bt, summary.json. A
  // write error here ends the run as an error too; only a failed summary.json throws.
  void finish() {
    const double sim_time = tick_ * vehicle_.dt();
    auto attempt = [&](auto&& write) {
      try {
        write();
      } catch (const std::exception& e) {
        end("error", e.what());
      }
    };
    attempt([&] { joinMap(); });
    attempt([&] { recorder_.closeCsvs(); });
    if (snapshots_ && last_snapshot_t_ != sim_time) attempt([&] { snapshot(sim_time); });
    attempt([&] { background_.wait(); });
    sum_.stages.snapshot_render = background_.busySeconds();
    sum_.stages.map_insert_work = mapper_.busySeconds();
    attempt([&] { recorder_.writeMap(map_); });
    fill(sum_, sim_time);
    progress(sum_.sim_time_s, true);
    try {
      recorder_.writeSummary(sum_);
    } catch (const std::exception& e) {
      // The cause comes first: a full disk fails the summary too.
      throw EpisodeError(sum_.status == "error" ? sum_.reason + "; and " + e.what() : e.what());
    }
  }

  const World& world_;
  const Config& config_;
  const EpisodeOptions& options_;
  Autonomy& autonomy_;
  Renderer* renderer_;
  const Clock::time_point wall0_ = Clock::now();
  RunRecorder recorder_;
  // Snapshots' rendering and writing; destroyed before the recorder and the renderer.
  BackgroundWorker background_;

  // The simulated robot.
  RayScene scene_;
  Lidar lidar_;
  Vehicle vehicle_;
  OccupancyMap map_;
  Scoring scoring_;
  Eigen::AlignedBox3d outer_;

  long tick_ = 0;
  long scan_every_ = 1, plan_every_ = 1, end_tick_ = 0, snapshot_every_ = 0, checkpoint_every_ = 1;
  bool snapshots_ = false;
  Scan scans_[2];  // this scan and the last (which the mapper may still be reading)
  int cur_ = 1;
  const Scan& scan() const { return scans_[cur_]; }
  bool have_scan_ = false;
  bool mapping_ = false;  // a scan is in the mapper
  struct PendingRow {     // the metrics row of the scan in the mapper, but its known volume
    double t = 0, explored = 0, coverage = 0, traveled = 0, runtime_ms = 0;
  } pending_row_;
  double pending_runtime_ms_ = 0;  // planning-cycle runtime since the last metrics row
  double window_ms_sum_ = 0, window_cpu_ms_sum_ = 0, planner_ms_sum_ = 0, attempts_sum_ = 0, successes_sum_ = 0;
  // The level the ground contact is on: from 0.15 m below a floor (a ramp's last
  // centimetres before the deck, the voxel staircase of its slab) to 0.15 m below the next.
  const LevelBands reach_bands_{world_.levels, 0.15};
  SeenVoxels seen_;                     // with snapshots only
  std::vector<Eigen::Vector3f> fresh_;  // the last scan's newly explored voxels (snapshots only)
  std::vector<Eigen::Vector3d> trail_;  // robot positions at the scan rate, for snapshots
  double last_snapshot_t_ = -1;
  Clock::time_point last_progress_ = Clock::now();
  EpisodeSummary sum_;
  // The map's insertion of the last scan (joinMap). Last: destroyed first, while the
  // map and the scan it may be reading still exist.
  BackgroundWorker mapper_;
};

}  // namespace

int runThreads(int requested) {
  if (requested > 0) return requested;
  cpu_set_t set;  // the CPUs this process may run on (a Slurm task's, a taskset's)
  if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
  return std::max(1, int(std::thread::hardware_concurrency()));
}

std::uint64_t deriveSeed(std::uint64_t run_seed, std::uint64_t stream) {
  // splitmix64 of (seed, stream): independent, well-mixed streams from one seed.
  std::uint64_t z = run_seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

EpisodeSummary runEpisode(const World& world, const Config& config, const EpisodeOptions& options,
                          Autonomy& autonomy, Renderer* renderer) {
  prepareRunDirectory(options.out_dir, options.force);
  Episode episode(world, config, options, autonomy, renderer);
  return episode.run();
}

}  // namespace explore
