#include "sim/run_recorder.hpp"

#include "sim/checked_file.hpp"

#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/stat.h>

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
  o << "  \"mean_window_cpu_ms\": " << jsonNum(s.mean_window_cpu_ms, 3) << ",\n";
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
    << ", \"planner\": " << jsonNum(t.planner, 3) << ", \"snapshot\": " << jsonNum(t.snapshot, 3)
    << ", \"snapshot_render\": " << jsonNum(t.snapshot_render, 3) << "}\n";
  o << "}\n";
  return o.str();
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
      // Remove only what a run writes (and the temporary names it writes them under),
      // so that nothing else of the user's is lost.
      for (const char* f : kRunFiles) {
        fs::remove(p / f, ec);
        fs::remove(p / (std::string(f) + ".tmp"), ec);
      }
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

void RunRecorder::writeConfig(const Config& config) {
  writeFileAtomically(path("config.yaml"), configToYaml(config));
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
