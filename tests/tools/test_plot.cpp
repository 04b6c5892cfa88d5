// tools/plot on the recorded fixture runs: it must write non-blank PNG figures,
// fail with a clear error on a directory without runs, refuse runs of mixed
// durations or configs, count each seed once and keep its bands in range.
#include "sim/render.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kSource = EXPLORE_SOURCE_DIR;
const std::string kPlot = kSource + "/tools/plot";

int run(const std::string& cmd) {
  const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct Output {
  int rc;
  std::string text;  // stdout and stderr
};

Output capture(const std::string& cmd) {
  Output o{-1, ""};
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return o;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) o.text.append(buf, n);
  const int st = pclose(p);
  o.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return o;
}

bool haveMatplotlib() {
  static const bool have = run("/usr/bin/python3 -c 'import matplotlib, numpy'") == 0 ||
                           run("python3 -c 'import matplotlib, numpy'") == 0;
  return have;
}

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(EXPLORE_BINARY_DIR) / "tests" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Plot, FixtureRunsGiveNonBlankFigures) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  const fs::path out = freshDir("plot_out");
  ASSERT_EQ(run(kPlot + " " + kSource + "/tests/data/runs --svg --out " + out.string()), 0);
  for (const char* name : {"corridor_fig4.png", "corridor_fig5.png", "corridor_fig4.svg"}) {
    const fs::path p = out / name;
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_GT(fs::file_size(p), 10000u) << p;
  }
  for (const char* name : {"corridor_fig4.png", "corridor_fig5.png"}) {
    const explore::Image img = explore::readPng((out / name).string());
    EXPECT_GT(img.width, 400);
    EXPECT_GT(img.height, 400);
    std::set<int> colors;
    for (std::size_t i = 0; i + 2 < img.rgb.size(); i += 3)
      colors.insert(img.rgb[i] << 16 | img.rgb[i + 1] << 8 | img.rgb[i + 2]);
    EXPECT_GT(colors.size(), 20u) << name;  // curves of two detectors, bands, text
  }
}

TEST(Plot, OneRunDirectoryIsEnough) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  const fs::path out = freshDir("plot_one");
  ASSERT_EQ(run(kPlot + " " + kSource + "/tests/data/runs/corridor-ada-seed1 --out " + out.string()), 0);
  EXPECT_TRUE(fs::exists(out / "corridor_fig4.png"));
  EXPECT_FALSE(fs::exists(out / "corridor_fig4.svg"));
}

TEST(Plot, DirectoryWithoutRunsIsAnError) {  // checked before matplotlib is imported
  const fs::path empty = freshDir("plot_empty");
  EXPECT_NE(run(kPlot + " " + empty.string() + " --out " + (empty / "o").string()), 0);
  EXPECT_NE(run(kPlot + " /nonexistent-dir --out " + (empty / "o").string()), 0);
}

// The fixture's four runs copied into `d`/runs.
fs::path copyFixture(const fs::path& d) {
  fs::create_directories(d / "runs");
  for (const char* r : {"corridor-ada-seed1", "corridor-ada-seed2", "corridor-dsvp-seed1", "corridor-dsvp-seed2"})
    fs::copy(kSource + "/tests/data/runs/" + r, d / "runs" / r, fs::copy_options::recursive);
  return d / "runs";
}

void replaceInFile(const fs::path& p, const std::string& from, const std::string& to) {
  std::ifstream in(p);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << p;
  text.replace(at, from.size(), to);
  std::ofstream(p) << text;
}

// The rows of a figure's CSV: panel, detector, series, n, time_s, mean, lo, hi.
std::vector<std::vector<std::string>> csvRows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

TEST(Plot, MixedDurationsAreRefused) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  const fs::path d = freshDir("plot_mixed_duration");
  const fs::path runs = copyFixture(d);
  // One seed of 60 s among 120 s runs (as a 60 s run's summary.json says).
  replaceInFile(runs / "corridor-dsvp-seed2/summary.json", "\"sim_time_s\": 120.0", "\"sim_time_s\": 60.0");
  const Output o = capture(kPlot + " " + runs.string() + " --out " + (d / "out").string());
  EXPECT_EQ(o.rc, 1) << o.text;
  EXPECT_NE(o.text.find("plot: error: corridor: runs of different durations: 60 s (1 run, e.g. "), std::string::npos)
      << o.text;
  EXPECT_NE(o.text.find("120 s (3 runs"), std::string::npos) << o.text;
  EXPECT_FALSE(fs::exists(d / "out/corridor_fig4.png"));
}

TEST(Plot, MixedConfigsAreRefused) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  const fs::path d = freshDir("plot_mixed_config");
  const fs::path runs = copyFixture(d);
  // Configs that differ only in the seed are one config.
  std::ofstream(runs / "corridor-ada-seed1/config.yaml") << "run:\n  seed: 1\nada:\n  tau: 120\n";
  std::ofstream(runs / "corridor-ada-seed2/config.yaml") << "run:\n  seed: 2\nada:\n  tau: 120\n";
  const Output same = capture(kPlot + " " + runs.string() + " --out " + (d / "same").string());
  EXPECT_EQ(same.rc, 0) << same.text;
  std::ofstream(runs / "corridor-ada-seed1/config.yaml") << "ada:\n  tau: 120\nepisode:\n  duration_s: 120\n";
  std::ofstream(runs / "corridor-ada-seed2/config.yaml") << "ada:\n  tau: 60\nepisode:\n  duration_s: 120\n";
  const Output o = capture(kPlot + " " + runs.string() + " --out " + (d / "out").string());
  EXPECT_EQ(o.rc, 1) << o.text;
  EXPECT_NE(o.text.find("plot: error: corridor/ada: runs made with different configs ("), std::string::npos) << o.text;
  EXPECT_NE(o.text.find("ada.tau: 120 vs ada.tau: 60"), std::string::npos) << o.text;
}

TEST(Plot, EachSeedCountsOnce) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  const fs::path d = freshDir("plot_once");
  const fs::path runs = copyFixture(d);
  fs::create_directories(d / "copy");
  fs::copy(runs / "corridor-ada-seed1", d / "copy" / "corridor-ada-seed1", fs::copy_options::recursive);
  // The bench directory, a run inside it again, and a copy of that run elsewhere.
  const Output o = capture(kPlot + " " + runs.string() + " " + (runs / "corridor-ada-seed1").string() + " " +
                           (d / "copy").string() + " --out " + (d / "out").string());
  ASSERT_EQ(o.rc, 0) << o.text;
  EXPECT_NE(o.text.find("is corridor/ada seed 1 again"), std::string::npos) << o.text;
  std::map<std::string, std::set<std::string>> n;
  for (const auto& r : csvRows(d / "out/corridor_fig4.csv")) n[r[1]].insert(r[3]);
  EXPECT_EQ(n["ada"], std::set<std::string>{"2"});
  EXPECT_EQ(n["dsvp"], std::set<std::string>{"2"});
}

TEST(Plot, BandsStayWithinTheSeedsValues) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  for (const std::string band : {"minmax", "quartiles"}) {
    const fs::path d = freshDir("plot_band_" + band);
    ASSERT_EQ(run(kPlot + " " + kSource + "/tests/data/runs --band " + band + " --out " + d.string()), 0);
    int distance_rows = 0;
    for (const auto& file : {"corridor_fig4.csv", "corridor_fig5.csv"})
      for (const auto& r : csvRows(d / file)) {
        ASSERT_EQ(r.size(), 8u);
        const double mean = std::stod(r[5]), lo = std::stod(r[6]), hi = std::stod(r[7]);
        EXPECT_LE(lo, mean + 1e-9) << band << " " << r[0] << " t=" << r[4];
        EXPECT_LE(mean, hi + 1e-9) << band << " " << r[0] << " t=" << r[4];
        EXPECT_GE(lo, 0.0) << band << " " << r[0] << " t=" << r[4];  // none of these is ever negative
        distance_rows += r[0] == "distance";
      }
    EXPECT_GT(distance_rows, 100) << band;
  }
  EXPECT_NE(run(kPlot + " " + kSource + "/tests/data/runs --band std --out " + freshDir("plot_std").string()), 0);
}

// Fig. 4's third panel is the window's own time (windows.csv), at the window's time_s.
TEST(Plot, Fig4DrawsTheWindowsCpuAndWallTime) {
  if (!haveMatplotlib()) GTEST_SKIP() << "python3-matplotlib/numpy not installed";
  const fs::path d = freshDir("plot_window_time");
  const fs::path run_dir = d / "runs" / "corridor-ada-seed1";
  fs::create_directories(run_dir);
  fs::copy(kSource + "/tests/data/runs/corridor-ada-seed1/summary.json", run_dir);
  std::ofstream(run_dir / "metrics.csv") << "time_s,explored_volume_m3,traveled_m,runtime_ms\n"
                                          << "0,0,0,0\n60,10,5,999\n120,20,10,999\n";
  std::ofstream(run_dir / "windows.csv") << "index,time_s,attempts,successes,duration_ms,cpu_ms,stop\n"
                                          << "0,0,10,5,8,4,nodes\n1,120,10,5,8,4,nodes\n";
  ASSERT_EQ(run(kPlot + " " + (d / "runs").string() + " --out " + (d / "out").string()), 0);
  std::map<std::string, std::vector<std::pair<double, double>>> series;  // of window_time: (t, mean)
  for (const auto& r : csvRows(d / "out/corridor_fig4.csv"))
    if (r[0] == "window_time") series[r[2]].push_back({std::stod(r[4]), std::stod(r[5])});
  ASSERT_EQ(series.size(), 2u);
  ASSERT_EQ(series["cpu"].size(), 2u);  // the two windows, at 0 and 120 s: nothing of runtime_ms
  EXPECT_DOUBLE_EQ(series["cpu"][0].first, 0.0);
  EXPECT_DOUBLE_EQ(series["cpu"][1].first, 120.0);
  EXPECT_DOUBLE_EQ(series["cpu"][0].second, 4.0);
  EXPECT_DOUBLE_EQ(series["wall"][1].second, 8.0);
}

}  // namespace
