// explore run (tools/cli/cmd_run.cpp): bad flags are one line and exit 1; signals end
// a run as interrupted (130) or terminated (143); a failed write ends it as an error
// naming the file and the OS's reason; a running run is recognisable by its summary.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

namespace {

const std::string kExplore = std::string(EXPLORE_BINARY_DIR) + "/tools/explore";
const std::string kTiny = std::string(EXPLORE_SOURCE_DIR) + "/tests/data/worlds/tiny.yaml";

std::string scratch(const std::string& name) {
  const fs::path d = fs::path(testing::TempDir()) / ("explore_cmd_run_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d.string();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Result {
  int rc = -1;
  std::string out;
};

Result run(const std::string& args) {
  Result r;
  FILE* p = popen((kExplore + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// One line on stderr, naming `what`, exit 1, and nothing written to --out.
void expectRefused(const std::string& args, const std::string& what, const std::string& world = kTiny) {
  const std::string out = scratch("refused");
  const Result r = run("run --world " + world + " --detector ada --quiet --out " + out + " " + args);
  EXPECT_EQ(r.rc, 1) << args << "\n" << r.out;
  EXPECT_EQ(r.out.rfind("explore: error: ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_NE(r.out.find(what), std::string::npos) << args << "\n" << r.out;
  EXPECT_LT(r.out.size(), 300u) << r.out;
  EXPECT_FALSE(fs::exists(out + "/summary.json")) << args;
}

TEST(CmdRun, NanAndOverflowingDurationsAreRefused) {
  expectRefused("--duration nan", "--duration");
  expectRefused("--duration inf", "--duration");
  expectRefused("--duration -1", "--duration");
  expectRefused("--duration 0", "--duration");
  expectRefused("--duration 5e16", "--duration: 5e+16 s exceeds the limit 1e+06 s ('limits.max_duration_s')");
  expectRefused("--duration 1e300", "--duration");
  expectRefused("--duration 10 --snapshot-every nan", "--snapshot-every");
  expectRefused("--duration 10 --snapshot-every -1", "--snapshot-every");
}

TEST(CmdRun, SeedMustBeAnUnsigned64BitInteger) {
  expectRefused("--seed -1", "--seed");
  expectRefused("--seed 18446744073709551616", "--seed");
  expectRefused("--seed 1.5", "--seed");
  const Result r = run("run --world " + kTiny + " --detector ada --quiet --snapshot-every 0 --duration 1 --seed " +
                       "18446744073709551615 --out " + scratch("maxseed"));
  EXPECT_EQ(r.rc, 0) << r.out;
}

TEST(CmdRun, BadSettingsRefusedBeforeTheRunDirectoryIsWritten) {
  expectRefused("--set 'lidar.vertical_angles_deg=[1000,-1000]'", "lidar.vertical_angles_deg");
  expectRefused("--set map.resolution=1e-6", "map.resolution");
  expectRefused("--set lidar.channels=100000 --set lidar.azimuth_samples=100000", "limits.max_rays_per_scan");
  expectRefused("--set render.width=100000", "render.width");
  expectRefused("--set render.height=100000", "render.height");
  expectRefused("", "not a regular file", "/tmp");
}

TEST(CmdRun, WorldLimitsFollowTheUserConfig) {
  // The tiny world is 20 m across: a 10 m extent limit refuses it, naming the limit.
  expectRefused("--set limits.max_world_extent_m=10", "limits.max_world_extent_m");
}

// config.yaml without its comment lines (the layers it names differ on a rerun).
std::string settings(const std::string& config_yaml) {
  std::string out;
  std::istringstream in(config_yaml);
  for (std::string l; std::getline(in, l);)
    if (l.rfind("#", 0) != 0) out += l + "\n";
  return out;
}

std::string jsonLine(const std::string& json, const std::string& key) {
  const auto b = json.find("\"" + key + "\":");
  return b == std::string::npos ? "" : json.substr(b, json.find('\n', b) - b);
}

TEST(CmdRun, ConfigYamlRerunsTheRunByItself) {
  const std::string a = scratch("rerun_a"), b = scratch("rerun_b");
  Result r = run("run --world " + kTiny + " --detector dsvp --seed 7 --duration 6 --snapshot-every 0 --quiet " +
                 "--set planner.merge_radius=0.3 --out " + a);
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string cfg = readFile(a + "/config.yaml");
  EXPECT_NE(cfg.find("run:\n  world: " + fs::absolute(kTiny).lexically_normal().string() +
                     "\n  detector: dsvp\n  seed: 7\n"),
            std::string::npos)
      << cfg;
  EXPECT_NE(cfg.find("  duration_s: 6\n"), std::string::npos) << cfg;
  EXPECT_NE(cfg.find("  merge_radius: 0.3\n"), std::string::npos) << cfg;  // shortest text, read back exactly
  EXPECT_EQ(cfg.find("0.29999"), std::string::npos) << cfg;
  EXPECT_EQ(cfg.find("0.30000"), std::string::npos) << cfg;
  // Rerun from another directory, with nothing but the config.
  r = run("run --config " + a + "/config.yaml --quiet --out " + b);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(readFile(a + "/trajectory.csv"), readFile(b + "/trajectory.csv"));
  EXPECT_EQ(settings(readFile(a + "/config.yaml")), settings(readFile(b + "/config.yaml")));
  const std::string ja = readFile(a + "/summary.json"), jb = readFile(b + "/summary.json");
  for (const char* key : {"world", "detector", "seed", "duration_s", "explored_volume_m3", "coverage", "traveled_m"}) {
    EXPECT_FALSE(jsonLine(ja, key).empty()) << key;
    EXPECT_EQ(jsonLine(ja, key), jsonLine(jb, key)) << key;
  }
  // Flags still win over the config's run section.
  const std::string c = scratch("rerun_c");
  r = run("run --config " + a + "/config.yaml --detector ada --seed 8 --duration 1 --quiet --out " + c);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(readFile(c + "/config.yaml").find("  detector: ada\n  seed: 8\n"), std::string::npos);
  // Without a world anywhere: one line saying what is missing.
  r = run("run --detector ada --quiet --out " + scratch("noworld"));
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("--world is required"), std::string::npos) << r.out;
}

// A world file named like a shipped world, without `profile`, gets base.yaml's
// settings only; with `profile: forest` the forest's; an unknown profile is refused.
TEST(CmdRun, TheConfigProfileIsTheWorldFilesOwnAndIsRecorded) {
  std::string tiny = readFile(kTiny);
  const auto at = tiny.find("name: tiny");
  ASSERT_NE(at, std::string::npos);
  const std::string dir = scratch("profile");
  fs::create_directories(dir);
  const std::string named = dir + "/named_forest.yaml", profiled = dir + "/profiled.yaml", bad = dir + "/bad.yaml";
  std::ofstream(named) << std::string(tiny).replace(at, 10, "name: forest");
  std::ofstream(profiled) << std::string(tiny).replace(at, 10, "name: tiny\nprofile: forest");
  std::ofstream(bad) << std::string(tiny).replace(at, 10, "name: tiny\nprofile: forests");

  Result r = run("run --world " + named + " --detector ada --duration 1 --snapshot-every 0 --out " + dir + "/a");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("explore: config layers: config/base.yaml, --set episode.duration_s=1"), std::string::npos)
      << r.out;
  std::string cfg = readFile(dir + "/a/config.yaml");
  EXPECT_EQ(cfg.find("config/worlds/forest.yaml"), std::string::npos) << cfg;
  EXPECT_NE(cfg.find("map:\n  resolution: 0.3\n"), std::string::npos) << cfg;  // the default, not the forest's 0.35
  EXPECT_NE(readFile(dir + "/a/summary.json").find("\"config_layers\": [\n    \"config/base.yaml\",\n"),
            std::string::npos);

  r = run("run --world " + profiled + " --detector ada --duration 1 --snapshot-every 0 --out " + dir + "/b");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("explore: config layers: config/base.yaml, config/worlds/forest.yaml,"), std::string::npos)
      << r.out;
  cfg = readFile(dir + "/b/config.yaml");
  EXPECT_NE(cfg.find("#   config/worlds/forest.yaml\n"), std::string::npos) << cfg;
  EXPECT_NE(cfg.find("map:\n  resolution: 0.35\n"), std::string::npos) << cfg;
  EXPECT_NE(readFile(dir + "/b/summary.json").find("\"config/worlds/forest.yaml\""), std::string::npos);

  expectRefused("", bad + ": key 'profile': unknown config profile 'forests'", bad);
}

TEST(CmdRun, SnapshotEveryZeroStillWritesTheFinalSnapshot) {
  const std::string out = scratch("final_snapshot");
  const Result r = run("run --world " + kTiny + " --detector ada --duration 1 --snapshot-every 0 --quiet --out " + out);
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_TRUE(fs::exists(out + "/snapshots/topdown_000001s.png"));
  EXPECT_TRUE(fs::exists(out + "/snapshots/oblique_000001s.png"));
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(out + "/snapshots")) n += e.path().extension() == ".png";
  EXPECT_EQ(n, 2u);  // no periodic ones
}

// Starts `explore run` in the background; the child's stdout/stderr go to `log`.
pid_t spawn(const std::vector<std::string>& args, const std::string& log, long fsize_limit = -1) {
  const pid_t pid = fork();
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "w");
    if (f) {
      dup2(fileno(f), 1);
      dup2(fileno(f), 2);
    }
    if (fsize_limit > 0) {
      // A full disk, as far as the run's files are concerned: writes past the limit
      // fail with EFBIG (SIGXFSZ would kill the process instead).
      signal(SIGXFSZ, SIG_IGN);
      struct rlimit rl {};
      rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(fsize_limit);
      setrlimit(RLIMIT_FSIZE, &rl);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(kExplore.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(kExplore.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int waitExit(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

// Waits until the run's summary.json says `running` (written at the start).
bool waitRunning(const std::string& out) {
  for (int i = 0; i < 600; ++i) {
    if (readFile(out + "/summary.json").find("\"status\": \"running\"") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

void expectCsvWhole(const std::string& path) {
  const std::string text = readFile(path);
  ASSERT_FALSE(text.empty()) << path;
  EXPECT_EQ(text.back(), '\n') << path << " ends inside a row";
}

std::string stopWith(int sig, const std::string& status, int expected_rc) {
  const std::string out = scratch(status);
  const pid_t pid = spawn({"run", "--world", "corridor", "--detector", "ada", "--duration", "1800", "--snapshot-every",
                           "0", "--quiet", "--out", out},
                          out + ".log");
  if (!waitRunning(out)) {
    kill(pid, SIGKILL);
    waitExit(pid);
    ADD_FAILURE() << "no running summary.json: " << readFile(out + ".log");
    return out;
  }
  kill(pid, sig);
  EXPECT_EQ(waitExit(pid), expected_rc) << readFile(out + ".log");
  const std::string j = readFile(out + "/summary.json");
  EXPECT_NE(j.find("\"status\": \"" + status + "\""), std::string::npos) << j;
  for (const char* f : {"metrics.csv", "trajectory.csv", "windows.csv"}) expectCsvWhole(out + "/" + f);
  EXPECT_TRUE(fs::exists(out + "/map.bt"));
  return out;
}

TEST(CmdRun, SigintEndsInterrupted130) { stopWith(SIGINT, "interrupted", 130); }

TEST(CmdRun, SigtermEndsTerminated143) {
  const std::string j = readFile(stopWith(SIGTERM, "terminated", 143) + "/summary.json");
  EXPECT_NE(j.find("SIGTERM"), std::string::npos) << j;
}

TEST(CmdRun, KilledRunLeavesARunningSummaryAndWholeRows) {
  const std::string out = scratch("killed");
  const pid_t pid = spawn({"run", "--world", "corridor", "--detector", "ada", "--duration", "1800", "--snapshot-every",
                           "0", "--quiet", "--out", out},
                          out + ".log");
  const bool running = waitRunning(out);
  if (!running) kill(pid, SIGKILL);
  ASSERT_TRUE(running);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGKILL);
  waitExit(pid);
  const std::string j = readFile(out + "/summary.json");
  EXPECT_NE(j.find("\"status\": \"running\""), std::string::npos) << j;
  EXPECT_EQ(j.back(), '\n');  // whole: written to a temporary name and renamed
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// A write that fails (here: the file-size limit, as a full disk would) ends the run
// with status error, the file and the OS's reason, and a non-zero exit; no file is
// left with half a row.
void expectWriteError(const std::vector<std::string>& extra, long limit, const std::string& file) {
  const std::string out = scratch("full_" + file);
  std::vector<std::string> args = {"run", "--world", kTiny, "--detector", "ada", "--duration", "300", "--quiet",
                                   "--out", out};
  args.insert(args.end(), extra.begin(), extra.end());
  const pid_t pid = spawn(args, out + ".log", limit);
  const int rc = waitExit(pid);
  const std::string log = readFile(out + ".log");
  EXPECT_EQ(rc, 1) << log;
  EXPECT_NE(log.find(file), std::string::npos) << log;
  EXPECT_NE(log.find("File too large"), std::string::npos) << log;
  const std::string j = readFile(out + "/summary.json");
  EXPECT_NE(j.find("\"status\": \"error\""), std::string::npos) << j;
  EXPECT_NE(j.find("File too large"), std::string::npos) << j;
  for (const char* f : {"metrics.csv", "trajectory.csv", "windows.csv"})
    if (fs::exists(out + "/" + f)) expectCsvWhole(out + "/" + f);
}

TEST(CmdRun, FullDiskOnCsvIsAnError) { expectWriteError({"--snapshot-every", "0"}, 20000, "trajectory.csv"); }

TEST(CmdRun, FullDiskOnSnapshotIsAnError) { expectWriteError({"--snapshot-every", "5"}, 20000, ".png"); }

}  // namespace
