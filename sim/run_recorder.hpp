#pragma once
// Every file of a run directory, in one place: metrics.csv, trajectory.csv,
// windows.csv, summary.json, config.yaml, map.bt and the snapshots' PNGs. Each
// format is written here and nowhere else; every write is checked (FileWriteError
// names the file and the OS's reason). CSV rows go straight to the OS, so a killed
// run leaves files valid up to the last whole row; summary.json, config.yaml,
// map.bt and PNGs are written to a temporary name and renamed: whole or absent.
#include "detector/map.hpp"
#include "detector/types.hpp"
#include "sim/config.hpp"
#include "sim/episode.hpp"
#include "sim/metrics.hpp"
#include "sim/render.hpp"

#include <string>

namespace explore {

// The run files a run directory may hold (removed by prepareRunDirectory --force).
extern const char* const kRunFiles[6];

class RunRecorder {
 public:
  // Creates the CSVs (with their headers) in `dir`, which must exist.
  explicit RunRecorder(const std::string& dir);

  // config.yaml: a comment naming the layers it was made from, then configToYaml.
  void writeConfig(const Config& config, const std::vector<std::string>& layers = {});
  // One row per scan.
  void metricsRow(double time_s, double explored_m3, double known_m3, double coverage, double traveled_m,
                  double runtime_ms);
  void trajectoryRow(double time_s, const Pose& pose);
  // One row per detector window; `index` counts windows from 0.
  void windowRow(long index, double time_s, const WindowRecord& w);
  void writeSummary(const EpisodeSummary& s);
  void writeMap(const OccupancyMap& map);
  // snapshots/<view>_<time>s.png (the directory is created on the first one).
  void writeSnapshot(const Image& image, ViewKind view, double time_s);
  // Closes the CSVs; a close error throws like a write error.
  void closeCsvs();

  std::string path(const char* name) const;

 private:
  std::string dir_;
  CsvWriter metrics_;
  CsvWriter trajectory_;
  CsvWriter windows_;
  bool snapshot_dir_ = false;
};

}  // namespace explore
