#include "sim/episode.hpp"

#include "detector/map.hpp"
#include "sim/lidar.hpp"
#include "sim/metrics.hpp"
#include "sim/vehicle.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unordered_set>
#include <vector>

namespace explore {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Fixed-precision formatting keeps the CSV files byte-identical across runs.
std::string num(double v, int precision = 4) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

std::string jsonNum(double v, int precision = 4) { return std::isfinite(v) ? num(v, precision) : "null"; }

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

void writeTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.flush();
  if (!out) throw EpisodeError("cannot write " + path);
}

const char* kRunFiles[] = {"metrics.csv", "trajectory.csv", "windows.csv", "summary.json",
                           "config.yaml", "map.bt"};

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
void seedStartGround(OccupancyMap& map, const Pose& start, double radius) {
  if (radius <= 0) return;
  octomap::OcTree& tree = map.tree();
  const double res = tree.getResolution();
  const Eigen::Vector3d up = start.rotation() * Eigen::Vector3d::UnitZ();
  if (up.z() < 0.5) return;  // not standing on anything like a floor
  const Eigen::Vector3d& p0 = start.position;
  const int n = int(std::ceil(radius / res));
  for (int iy = -n; iy <= n; ++iy)
    for (int ix = -n; ix <= n; ++ix) {
      const double x = p0.x() + ix * res, y = p0.y() + iy * res;
      if (std::hypot(x - p0.x(), y - p0.y()) > radius) continue;
      const double z = p0.z() - (up.x() * (x - p0.x()) + up.y() * (y - p0.y())) / up.z();
      const octomap::OcTreeKey below = tree.coordToKey(x, y, z - 0.5 * res);
      const octomap::OcTreeKey above = tree.coordToKey(x, y, z + 0.5 * res);
      if (tree.search(below) || tree.search(above)) continue;
      // Two hits: with hit 0.65 and threshold 0.7 one is not enough to be occupied.
      tree.updateNode(below, true);
      tree.updateNode(below, true);
      tree.updateNode(above, false);
    }
}

}  // namespace

std::uint64_t deriveSeed(std::uint64_t run_seed, std::uint64_t stream) {
  // splitmix64 of (seed, stream): independent, well-mixed streams from one seed.
  std::uint64_t z = run_seed * 0x9E3779B97F4A7C15ull + stream * 0xD1B54A32D192ED03ull + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void prepareRunDirectory(const std::string& dir, bool force) {
  if (dir.empty()) throw EpisodeError("--out: empty run directory name");
  std::error_code ec;
  const fs::path p(dir);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw EpisodeError("--out " + dir + ": exists and is not a directory");
    if (!fs::is_empty(p, ec)) {
      if (!force) throw EpisodeError("--out " + dir + ": directory is not empty (use --force to overwrite)");
      // Remove only what a run writes, so that nothing else of the user's is lost.
      for (const char* f : kRunFiles) fs::remove(p / f, ec);
      if (fs::is_directory(p / "snapshots", ec))
        for (const auto& e : fs::directory_iterator(p / "snapshots", ec))
          if (e.path().extension() == ".png") fs::remove(e.path(), ec);
    }
  } else {
    fs::create_directories(p, ec);
    if (ec) throw EpisodeError("--out " + dir + ": cannot create directory: " + ec.message());
  }
  // Writable?
  const fs::path probe = p / ".explore_write_test";
  {
    std::ofstream t(probe);
    if (!t) throw EpisodeError("--out " + dir + ": directory is not writable");
  }
  fs::remove(probe, ec);
}

std::string snapshotName(ViewKind view, double time_s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06lds.png", view == ViewKind::TopDown ? "topdown" : "oblique",
                std::lround(time_s));
  return buf;
}

namespace {

// Explored 0.5 m voxels with the sim time each was first seen (snapshot colouring).
// Kept apart from ExploredVolume, and only when snapshots are on.
class SeenVoxels {
 public:
  void addScan(const Scan& scan, double t) {
    for (const ScanRay& r : scan.rays) {
      if (!r.hit) continue;
      const Eigen::Vector3i k = (r.p_world / kVoxel).array().floor().cast<int>();
      const std::uint64_t key = (std::uint64_t(std::uint32_t(k.x() + (1 << 20))) << 42) |
                                (std::uint64_t(std::uint32_t(k.y() + (1 << 20))) << 21) |
                                std::uint64_t(std::uint32_t(k.z() + (1 << 20)));
      if (seen_.insert(key).second) {
        centres_.push_back((k.cast<float>().array() + 0.5f) * kVoxel);
        first_seen_.push_back(static_cast<float>(t));
      }
    }
  }
  const std::vector<Eigen::Vector3f>& centres() const { return centres_; }
  const std::vector<float>& firstSeen() const { return first_seen_; }

 private:
  static constexpr float kVoxel = 0.5f;
  std::unordered_set<std::uint64_t> seen_;
  std::vector<Eigen::Vector3f> centres_;
  std::vector<float> first_seen_;
};

}  // namespace

std::string summaryToJson(const EpisodeSummary& s) {
  std::ostringstream o;
  o << "{\n";
  o << "  \"world\": " << jsonString(s.world) << ",\n";
  o << "  \"detector\": " << jsonString(s.detector) << ",\n";
  o << "  \"seed\": " << s.seed << ",\n";
  o << "  \"duration_s\": " << jsonNum(s.duration_s, 3) << ",\n";
  o << "  \"sim_time_s\": " << jsonNum(s.sim_time_s, 3) << ",\n";
  o << "  \"wall_time_s\": " << jsonNum(s.wall_time_s, 3) << ",\n";
  o << "  \"real_time_factor\": " << jsonNum(s.real_time_factor, 2) << ",\n";
  o << "  \"explored_volume_m3\": " << jsonNum(s.explored_volume_m3, 3) << ",\n";
  o << "  \"known_volume_m3\": " << jsonNum(s.known_volume_m3, 3) << ",\n";
  o << "  \"ground_truth_volume_m3\": " << jsonNum(s.ground_truth_volume_m3, 3) << ",\n";
  o << "  \"explored_in_bounds_m3\": " << jsonNum(s.explored_in_bounds_m3, 3) << ",\n";
  o << "  \"coverage\": " << jsonNum(s.coverage, 5) << ",\n";
  o << "  \"traveled_m\": " << jsonNum(s.traveled_m, 3) << ",\n";
  o << "  \"efficiency_m3_per_s\": " << jsonNum(s.efficiency_m3_per_s, 4) << ",\n";
  o << "  \"scans\": " << s.scans << ",\n";
  o << "  \"windows\": " << s.windows << ",\n";
  o << "  \"mean_attempts_per_window\": " << jsonNum(s.mean_attempts_per_window, 2) << ",\n";
  o << "  \"mean_successes_per_window\": " << jsonNum(s.mean_successes_per_window, 2) << ",\n";
  o << "  \"mean_window_ms\": " << jsonNum(s.mean_window_ms, 3) << ",\n";
  o << "  \"mean_planner_ms\": " << jsonNum(s.mean_planner_ms, 3) << ",\n";
  o << "  \"collisions\": " << s.collisions << ",\n";
  o << "  \"collision_times_s\": [";
  for (size_t i = 0; i < s.collision_times_s.size(); ++i) o << (i ? ", " : "") << num(s.collision_times_s[i], 3);
  o << "],\n";
  o << "  \"goals_abandoned\": " << s.goals_abandoned << ",\n";
  const auto points = [&](const char* key, const std::vector<Eigen::Vector3d>& v) {  // [[x, y, z], ...]
    o << "  \"" << key << "\": " << v.size() << ",\n  \"" << key << "_xyz\": [";
    for (size_t i = 0; i < v.size(); ++i)
      o << (i ? ", " : "") << "[" << num(v[i].x(), 2) << ", " << num(v[i].y(), 2) << ", " << num(v[i].z(), 2) << "]";
    o << "],\n";
  };
  points("frontiers_left", s.frontiers_left);
  points("abandoned_goals", s.abandoned_goals);
  o << "  \"safety_vetoes\": " << s.safety_vetoes << ",\n";
  o << "  \"status\": " << jsonString(s.status) << ",\n";
  o << "  \"reason\": " << jsonString(s.reason) << ",\n";
  const StageTimes& t = s.stages;
  o << "  \"stage_wall_s\": {\"physics\": " << jsonNum(t.physics, 3) << ", \"lidar\": " << jsonNum(t.lidar, 3)
    << ", \"map_insert\": " << jsonNum(t.map_insert, 3) << ", \"metrics\": " << jsonNum(t.metrics, 3)
    << ", \"view\": " << jsonNum(t.view, 3) << ", \"detector\": " << jsonNum(t.detector, 3)
    << ", \"planner\": " << jsonNum(t.planner, 3) << ", \"snapshot\": " << jsonNum(t.snapshot, 3) << "}\n";
  o << "}\n";
  return o.str();
}

EpisodeSummary runEpisode(const World& world, const Config& config, const EpisodeOptions& options,
                          Autonomy& autonomy, Renderer* renderer) {
  const auto wall0 = Clock::now();
  prepareRunDirectory(options.out_dir, options.force);
  const fs::path dir(options.out_dir);
  auto file = [&](const char* name) { return (dir / name).string(); };

  EpisodeSummary sum;
  sum.world = world.name;
  sum.detector = options.detector;
  sum.seed = options.seed;
  sum.duration_s = config.episode.duration_s;
  sum.ground_truth_volume_m3 = groundTruthSurfaceVolume(world);
  StageTimes& st = sum.stages;

  writeTextFile(file("config.yaml"), configToYaml(config));
  CsvWriter metrics_csv(file("metrics.csv"),
                        "time_s,explored_volume_m3,known_volume_m3,coverage,traveled_m,runtime_ms");
  CsvWriter traj_csv(file("trajectory.csv"), "time_s,x,y,z,roll,pitch,yaw");
  CsvWriter windows_csv(file("windows.csv"),
                        "index,time_s,attempts,successes,nodes_kept,area_m2,eta_n,frontiers,duration_ms,"
                        "detector_ms,view_ms,planner_ms,roadmap_nodes,local_frontiers,remembered_frontiers,"
                        "has_goal,relocating");

  // The simulated robot. The physics step is the tick; the LiDAR and the
  // planning cycle fire every fixed number of ticks (integer counts: no drift).
  RayScene scene(world);  // upright cylinders as exact prisms: the fast path for forests
  Lidar lidar(scene, config.lidar, deriveSeed(options.seed, kLidarSeedStream));
  Vehicle vehicle(world.mesh, world.start, config.vehicle);
  OccupancyMap map(config.map);
  // Dense over the mesh's extent (every hit lies on the mesh), same counts as a hash set.
  const Eigen::AlignedBox3d mesh_box = world.mesh.bounds();
  ExploredVolume explored(0.5, mesh_box);             // the CMU metric: every hit, at any range
  ExploredVolume explored_in_bounds(0.5, mesh_box);   // hits inside the world bounds, for coverage
  TravelDistance travel;

  Eigen::AlignedBox3d outer = world.mesh.bounds();
  outer.min() -= Eigen::Vector3d(2, 2, 2);
  outer.max() += Eigen::Vector3d(2, 2, 2);

  const double dt = vehicle.dt();
  const double hz = 1.0 / dt;
  const long scan_every = std::max(1L, std::lround(hz / config.lidar.rate_hz));
  const long plan_every = std::max(1L, std::lround(config.episode.planning_period_s * hz));
  const long end_tick = std::lround(config.episode.duration_s * hz);

  const bool snapshots = renderer && config.episode.snapshot_every_s > 0;
  const long snapshot_every =
      snapshots ? std::max(1L, std::lround(config.episode.snapshot_every_s * hz)) : 0;
  SeenVoxels seen;
  std::vector<Eigen::Vector3d> trail;  // robot positions at the scan rate, for snapshots
  double last_snapshot_t = -1;
  if (snapshots) fs::create_directories(dir / "snapshots");
  auto snapshot = [&](double t) {
    const auto t0 = Clock::now();
    SnapshotData d;
    d.time_s = t;
    d.title = world.name + " / " + options.detector + " / seed " + std::to_string(options.seed);
    d.robot = vehicle.pose();
    d.trajectory = trail;
    d.explored = seen.centres();
    d.explored_first_seen_s = seen.firstSeen();
    d.window = autonomy.lastWindow();
    d.explored_volume_m3 = explored.volume();
    writePng(renderer->render(d, ViewKind::TopDown), (dir / "snapshots" / snapshotName(ViewKind::TopDown, t)).string());
    if (config.render.oblique)
      writePng(renderer->render(d, ViewKind::Oblique),
               (dir / "snapshots" / snapshotName(ViewKind::Oblique, t)).string());
    last_snapshot_t = t;
    st.snapshot += secondsSince(t0);
  };

  Scan scan;
  bool have_scan = false;
  double pending_runtime_ms = 0;  // planning-cycle runtime since the last metrics row
  double window_ms_sum = 0, planner_ms_sum = 0, attempts_sum = 0, successes_sum = 0;
  auto last_progress = Clock::now();
  bool progress_shown = false;

  auto progress = [&](double t, bool final_line) {
    if (!options.progress) return;
    const double wall = secondsSince(wall0);
    const double rtf = wall > 0 ? t / wall : 0;
    const double eta = rtf > 0 ? (config.episode.duration_s - t) / rtf : NAN;
    std::fprintf(stderr, "\r  sim %7.1f / %.0f s  explored %9.1f m3  RTF %6.1f  ETA %s   ", t,
                 config.episode.duration_s, explored.volume(), rtf, final_line ? "00:00" : hms(eta).c_str());
    if (final_line) std::fprintf(stderr, "\n");
    std::fflush(stderr);
    progress_shown = true;
  };

  sum.status = "timeout";
  sum.reason = "duration reached";
  long tick = 0;
  try {
    for (;; ++tick) {
      const double t = tick * dt;
      if (tick % scan_every == 0) {
        auto t0 = Clock::now();
        lidar.scan(vehicle.sensorPose(), t, scan);
        have_scan = true;
        st.lidar += secondsSince(t0);
        t0 = Clock::now();
        map.insertScan(scan);
        if (tick == 0) seedStartGround(map, vehicle.pose(), config.episode.start_ground_radius);
        st.map_insert += secondsSince(t0);
        t0 = Clock::now();
        autonomy.observe(scan, vehicle.pose());
        explored.addScan(scan);
        for (const ScanRay& r : scan.rays)
          if (r.hit && world.bounds.contains(r.p_world.cast<double>())) explored_in_bounds.addPoint(r.p_world);
        const double ev = explored.volume();
        const double coverage =
            sum.ground_truth_volume_m3 > 0 ? explored_in_bounds.volume() / sum.ground_truth_volume_m3 : 0;
        const Pose pose = vehicle.pose();
        // Kept incrementally by the map's insertion: per scan, no walk over the tree.
        const double known_m3 = map.knownVolume();
        metrics_csv.row(num(t, 3) + "," + num(ev, 3) + "," + num(known_m3, 3) + "," +
                        num(coverage, 5) + "," +
                        num(travel.distance(), 3) + "," + num(pending_runtime_ms, 3));
        traj_csv.row(num(t, 3) + "," + num(pose.position.x()) + "," + num(pose.position.y()) + "," +
                     num(pose.position.z()) + "," + num(pose.roll) + "," + num(pose.pitch) + "," +
                     num(pose.yaw));
        pending_runtime_ms = 0;
        ++sum.scans;
        st.metrics += secondsSince(t0);
        if (snapshots) {
          seen.addScan(scan, t);
          trail.push_back(pose.position);
        }
      }
      if (snapshots && tick > 0 && tick % snapshot_every == 0) snapshot(t);
      if (tick >= end_tick) break;
      if (options.interrupt && options.interrupt->load(std::memory_order_relaxed)) {
        sum.status = "interrupted";
        sum.reason = "interrupted by the user";
        break;
      }

      const Pose pose = vehicle.pose();
      if (!pose.position.allFinite() || !std::isfinite(pose.roll) || !std::isfinite(pose.pitch)) {
        sum.status = "error";
        sum.reason = "vehicle pose is not finite at t=" + num(t, 3) + " s";
        break;
      }
      if (std::cos(pose.roll) * std::cos(pose.pitch) < std::cos(60.0 * M_PI / 180.0)) {
        sum.status = "error";
        sum.reason = "vehicle flipped at t=" + num(t, 3) + " s (roll " + num(pose.roll * 180 / M_PI, 1) +
                     " deg, pitch " + num(pose.pitch * 180 / M_PI, 1) + " deg)";
        break;
      }
      {
        // Fell off the geometry (or through it): beyond the mesh's extent by 2 m. The
        // exploration bounds may be smaller than the ground, and driving there is no fault.
        if (!outer.contains(pose.position)) {
          sum.status = "error";
          sum.reason = "vehicle left the world at t=" + num(t, 3) + " s (" + num(pose.position.x(), 2) + ", " +
                       num(pose.position.y(), 2) + ", " + num(pose.position.z(), 2) + ")";
          break;
        }
      }

      if (tick % plan_every == 0 && have_scan) {
        const PlanningInput in{map, scan, pose, t};
        if (auto rec = autonomy.plan(in)) {
          const WindowStats& w = rec->stats;
          windows_csv.row(std::to_string(sum.windows) + "," + num(t, 3) + "," + std::to_string(w.attempts) +
                          "," + std::to_string(w.successes) + "," + std::to_string(w.nodes_kept) + "," +
                          num(w.area_m2, 2) + "," + num(w.eta_n, 4) + "," + std::to_string(w.frontiers) + "," +
                          num(w.duration_ms, 3) + "," + num(rec->detector_ms, 3) + "," + num(rec->view_ms, 3) +
                          "," + num(rec->planner_ms, 3) + "," + std::to_string(rec->roadmap_nodes) + "," +
                          std::to_string(rec->local_frontiers) + "," + std::to_string(rec->remembered_frontiers) +
                          "," + (rec->has_goal ? "1" : "0") + "," + (rec->relocating ? "1" : "0"));
          ++sum.windows;
          attempts_sum += w.attempts;
          successes_sum += w.successes;
          window_ms_sum += w.duration_ms;
          planner_ms_sum += rec->planner_ms;
          pending_runtime_ms += rec->detector_ms + rec->view_ms + rec->planner_ms;
          st.view += rec->view_ms / 1000.0;
          st.detector += rec->detector_ms / 1000.0;
          st.planner += rec->planner_ms / 1000.0;
        }
        if (autonomy.complete() || autonomy.stuck()) {
          sum.status = autonomy.complete() ? "complete" : "stuck";
          sum.reason = autonomy.endReason().empty() ? "no frontier left" : autonomy.endReason();
          break;
        }
      }

      const VelocityCommand cmd = autonomy.command(pose, t, dt);
      vehicle.setCommand(cmd.forward, cmd.yaw_rate);
      const auto t0 = Clock::now();
      vehicle.step();
      st.physics += secondsSince(t0);
      if (vehicle.collisions() > long(sum.collision_times_s.size()) && sum.collision_times_s.size() < 100)
        sum.collision_times_s.push_back((tick + 1) * dt);
      travel.update(vehicle.pose().position);

      if (options.progress &&
          std::chrono::duration<double>(Clock::now() - last_progress).count() >= config.episode.progress_every_s) {
        last_progress = Clock::now();
        progress(t, false);
      }
    }
  } catch (const std::exception& e) {
    sum.status = "error";
    sum.reason = std::string("exception at t=") + num(tick * dt, 3) + " s: " + e.what();
  }

  sum.sim_time_s = tick * dt;
  if (snapshots && last_snapshot_t != sum.sim_time_s) {
    try {
      snapshot(sum.sim_time_s);
    } catch (const std::exception& e) {
      if (sum.status != "error") {
        sum.status = "error";
        sum.reason = std::string("final snapshot: ") + e.what();
      }
    }
  }
  sum.explored_volume_m3 = explored.volume();
  sum.known_volume_m3 = map.knownVolume();
  sum.explored_in_bounds_m3 = explored_in_bounds.volume();
  sum.coverage = sum.ground_truth_volume_m3 > 0 ? sum.explored_in_bounds_m3 / sum.ground_truth_volume_m3 : 0;
  sum.traveled_m = travel.distance();
  sum.efficiency_m3_per_s = sum.sim_time_s > 0 ? sum.explored_volume_m3 / sum.sim_time_s : 0;
  if (sum.windows > 0) {
    sum.mean_attempts_per_window = attempts_sum / sum.windows;
    sum.mean_successes_per_window = successes_sum / sum.windows;
    sum.mean_window_ms = window_ms_sum / sum.windows;
    sum.mean_planner_ms = planner_ms_sum / sum.windows;
  }
  sum.collisions = vehicle.collisions();
  sum.goals_abandoned = autonomy.goalsAbandoned();
  sum.frontiers_left = autonomy.frontiersLeft();
  sum.abandoned_goals = autonomy.abandonedGoals();
  sum.safety_vetoes = autonomy.safetyVetoes();
  st.planner += autonomy.commandSeconds();

  try {
    map.writeBinary(file("map.bt"));
  } catch (const std::exception& e) {
    if (sum.status != "error") {
      sum.status = "error";
      sum.reason = std::string("writing map.bt: ") + e.what();
    }
  }
  sum.wall_time_s = secondsSince(wall0);
  sum.real_time_factor = sum.wall_time_s > 0 ? sum.sim_time_s / sum.wall_time_s : 0;
  if (progress_shown || options.progress) progress(sum.sim_time_s, true);
  writeTextFile(file("summary.json"), summaryToJson(sum));
  return sum;
}

}  // namespace explore
