#include "sim/run_recorder.hpp"

#include "sim/checked_file.hpp"

#include <nlohmann/json.hpp>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <vector>

namespace explore {

namespace fs = std::filesystem;

const char* const kRunFiles[6] = {"metrics.csv", "trajectory.csv", "windows.csv", "summary.json",
                                  "config.yaml", "map.bt"};

namespace {

// Fixed-precision formatting keeps the CSV files byte-identical across runs.
std::string num(double v, int precision = 4) {
  if (!std::isfinite(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

// A number rounded to `digits` decimals (JSON null when not finite); nlohmann-json
// writes it as the shortest text that reads back exactly.
nlohmann::ordered_json rounded(double v, int digits) {
  if (!std::isfinite(v)) return nullptr;
  const double scale = std::pow(10.0, digits);
  const double r = std::round(v * scale) / scale;
  return std::isfinite(r) ? r : v;
}

}  // namespace

std::string summaryToJson(const EpisodeSummary& s) {
  nlohmann::ordered_json j;
  j["world"] = s.world;
  j["detector"] = s.detector;
  j["seed"] = s.seed;
  j["lidar_isa"] = s.lidar_isa;
  j["duration_s"] = rounded(s.duration_s, 3);
  j["sim_time_s"] = rounded(s.sim_time_s, 3);
  j["wall_time_s"] = rounded(s.wall_time_s, 3);
  j["real_time_factor"] = rounded(s.real_time_factor, 2);
  j["explored_volume_m3"] = rounded(s.explored_volume_m3, 3);
  j["known_volume_m3"] = rounded(s.known_volume_m3, 3);
  j["ground_truth_volume_m3"] = rounded(s.ground_truth_volume_m3, 3);
  j["explored_in_bounds_m3"] = rounded(s.explored_in_bounds_m3, 3);
  j["explored_out_of_bounds_m3"] = rounded(s.explored_out_of_bounds_m3, 3);
  j["observed_ground_truth_m3"] = rounded(s.observed_ground_truth_m3, 3);
  j["coverage"] = rounded(s.coverage, 5);
  j["levels"] = nlohmann::ordered_json::array();
  for (const LevelSummary& l : s.levels)
    j["levels"].push_back({{"floor_z", rounded(l.floor_z, 3)},
                           {"explored_m3", rounded(l.explored_m3, 3)},
                           {"ground_truth_m3", rounded(l.ground_truth_m3, 3)},
                           {"observed_ground_truth_m3", rounded(l.observed_ground_truth_m3, 3)},
                           {"coverage", rounded(l.coverage, 5)},
                           {"first_reached_s", rounded(l.first_reached_s, 3)}});
  j["traveled_m"] = rounded(s.traveled_m, 3);
  j["efficiency_m3_per_s"] = rounded(s.efficiency_m3_per_s, 4);
  j["scans"] = s.scans;
  j["windows"] = s.windows;
  j["mean_attempts_per_window"] = rounded(s.mean_attempts_per_window, 2);
  j["mean_successes_per_window"] = rounded(s.mean_successes_per_window, 2);
  j["mean_window_ms"] = rounded(s.mean_window_ms, 3);
  j["mean_window_cpu_ms"] = rounded(s.mean_window_cpu_ms, 3);
  j["mean_planner_ms"] = rounded(s.mean_planner_ms, 3);
  j["collisions"] = s.collisions;
  j["collision_times_s"] = nlohmann::ordered_json::array();
  for (double t : s.collision_times_s) j["collision_times_s"].push_back(rounded(t, 3));
  j["goals_abandoned"] = s.goals_abandoned;
  const auto points = [&](const char* key, const std::vector<Eigen::Vector3d>& v) {  // [[x, y, z], ...]
    j[key] = v.size();
    nlohmann::ordered_json xyz = nlohmann::ordered_json::array();
    for (const Eigen::Vector3d& p : v) xyz.push_back({rounded(p.x(), 2), rounded(p.y(), 2), rounded(p.z(), 2)});
    j[std::string(key) + "_xyz"] = xyz;
  };
  points("frontiers_left", s.frontiers_left);
  points("abandoned_goals", s.abandoned_goals);
  j["safety_vetoes"] = s.safety_vetoes;
  j["config_layers"] = s.config_layers;
  j["status"] = s.status;
  j["reason"] = s.reason;
  const StageTimes& t = s.stages;
  j["stage_wall_s"] = {{"physics", rounded(t.physics, 3)},       {"lidar", rounded(t.lidar, 3)},
                       {"map_insert", rounded(t.map_insert, 3)}, {"metrics", rounded(t.metrics, 3)},
                       {"view", rounded(t.view, 3)},             {"detector", rounded(t.detector, 3)},
                       {"planner", rounded(t.planner, 3)},       {"snapshot", rounded(t.snapshot, 3)},
                       {"snapshot_render", rounded(t.snapshot_render, 3)},
                       {"map_insert_work", rounded(t.map_insert_work, 3)}};
  j["view_builds"] = {{"rebuilds", t.view_rebuilds},
                      {"incremental", t.view_incremental},
                      {"tiles_filled", t.view_tiles_filled},
                      {"tiles_total", t.view_tiles_total}};
  // Bytes that are not UTF-8 (a world's name may hold any) are replaced, not fatal.
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

std::string snapshotName(ViewKind view, double time_s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06lds.png", view == ViewKind::TopDown ? "topdown" : "oblique",
                std::lround(time_s));
  return buf;
}

void prepareRunDirectory(const std::string& dir, bool force) {
  if (dir.empty()) throw EpisodeError("--out: empty run directory name");
  std::error_code ec;
  const fs::path p(dir);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw EpisodeError("--out " + dir + ": exists and is not a directory");
    if (!fs::is_empty(p, ec)) {
      if (!force) throw EpisodeError("--out " + dir + ": directory is not empty (use --force to overwrite)");
      // Remove everything the explore tools write into a run directory (the run's files,
      // what timelapse, report and bench add to it, and their temporary names), so that
      // nothing stale of an earlier run stays; other files of the user's are kept.
      for (const char* f : kRunFiles) {
        fs::remove(p / f, ec);
        fs::remove(p / (std::string(f) + ".tmp"), ec);
      }
      std::vector<fs::path> stale;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        const std::string n = e.path().filename().string();
        const bool ours = n == "report.html" || n == "run_key.txt" || n.rfind("timelapse", 0) == 0 ||
                          n.rfind("report.html.", 0) == 0 || n == ".timelapse_frames.txt";
        if (ours && e.is_regular_file(ec)) stale.push_back(e.path());
      }
      for (const fs::path& f : stale) fs::remove(f, ec);
      if (fs::is_directory(p / "snapshots", ec))
        for (const auto& e : fs::directory_iterator(p / "snapshots", ec)) {
          const std::string n = e.path().filename().string();
          const bool tmp = n.size() > 8 && n.compare(n.size() - 8, 8, ".png.tmp") == 0;
          if (e.path().extension() == ".png" || tmp) fs::remove(e.path(), ec);
        }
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

RunRecorder::RunRecorder(const std::string& dir)
    : dir_(dir),
      metrics_(path("metrics.csv"), "time_s,explored_volume_m3,known_volume_m3,coverage,traveled_m,runtime_ms"),
      trajectory_(path("trajectory.csv"), "time_s,x,y,z,roll,pitch,yaw"),
      windows_(path("windows.csv"),
               "index,time_s,attempts,successes,nodes_kept,area_m2,eta_n,frontiers,duration_ms,"
               "detector_ms,view_ms,planner_ms,roadmap_nodes,local_frontiers,remembered_frontiers,"
               "has_goal,relocating,cpu_ms,stop") {}

std::string RunRecorder::path(const char* name) const { return (fs::path(dir_) / name).string(); }

void RunRecorder::writeConfig(const Config& config, const std::vector<std::string>& layers) {
  std::string header = "# The effective config of this run: explore run --config THIS_FILE --out DIR reruns it.\n";
  if (!layers.empty()) header += "# Made from these layers, in order:\n";
  for (const std::string& l : layers) {
    std::string line = l;
    for (char& c : line)
      if (c == '\n' || c == '\r') c = ' ';
    header += "#   " + line + "\n";
  }
  writeFileAtomically(path("config.yaml"), header + configToYaml(config));
}

void RunRecorder::metricsRow(double t, double explored_m3, double known_m3, double coverage, double traveled_m,
                             double runtime_ms) {
  metrics_.row(num(t, 3) + "," + num(explored_m3, 3) + "," + num(known_m3, 3) + "," + num(coverage, 5) + "," +
               num(traveled_m, 3) + "," + num(runtime_ms, 3));
}

void RunRecorder::trajectoryRow(double t, const Pose& pose) {
  trajectory_.row(num(t, 3) + "," + num(pose.position.x()) + "," + num(pose.position.y()) + "," +
                  num(pose.position.z()) + "," + num(pose.roll) + "," + num(pose.pitch) + "," + num(pose.yaw));
}

void RunRecorder::windowRow(long index, double t, const WindowRecord& rec) {
  const WindowStats& w = rec.stats;
  windows_.row(std::to_string(index) + "," + num(t, 3) + "," + std::to_string(w.attempts) + "," +
               std::to_string(w.successes) + "," + std::to_string(w.nodes_kept) + "," + num(w.area_m2, 2) + "," +
               num(w.eta_n, 4) + "," + std::to_string(w.frontiers) + "," + num(w.duration_ms, 3) + "," +
               num(rec.detector_ms, 3) + "," + num(rec.view_ms, 3) + "," + num(rec.planner_ms, 3) + "," +
               std::to_string(rec.roadmap_nodes) + "," + std::to_string(rec.local_frontiers) + "," +
               std::to_string(rec.remembered_frontiers) + "," + (rec.has_goal ? "1" : "0") + "," +
               (rec.relocating ? "1" : "0") + "," + num(w.cpu_ms, 3) + "," + w.stop);
}

void RunRecorder::writeSummary(const EpisodeSummary& s) { writeFileAtomically(path("summary.json"), summaryToJson(s)); }

void RunRecorder::writeMap(const OccupancyMap& map) {
  // OcTree::writeBinaryConst's bytes (without the " done." it prints on stderr): the
  // header as AbstractOccupancyOcTree writes it, then the tree.
  const octomap::OcTree& tree = map.tree();
  std::ostringstream out(std::ios_base::binary);
  out << "# Octomap OcTree binary file\n# (feel free to add / change comments, but leave the first line as it is!)\n#\n";
  out << "id " << tree.getTreeType() << "\n";
  out << "size " << tree.size() << "\n";
  out << "res " << tree.getResolution() << "\n";
  out << "data\n";
  tree.writeBinaryData(out);
  if (!out) throw FileWriteError(path("map.bt") + ": cannot serialise the map");
  writeFileAtomically(path("map.bt"), out.str());
}

void RunRecorder::writeSnapshot(const Image& image, ViewKind view, double time_s) {
  const fs::path dir = fs::path(dir_) / "snapshots";
  if (!snapshot_dir_) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw FileWriteError(dir.string() + ": cannot create directory: " + ec.message());
    snapshot_dir_ = true;
  }
  writePng(image, (dir / snapshotName(view, time_s)).string());
}

void RunRecorder::closeCsvs() {
  metrics_.close();
  trajectory_.close();
  windows_.close();
}

}  // namespace explore
