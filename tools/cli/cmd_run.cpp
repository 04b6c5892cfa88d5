// explore run: one closed-loop exploration episode into a run directory.
#include "sim/config.hpp"
#include "sim/episode.hpp"
#include "sim/world.hpp"
#include "tools/cli/commands.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace explore::cli {

namespace {

std::atomic<bool> g_interrupted{false};
std::atomic<int> g_signal{0};  // which signal set g_interrupted (SIGINT or SIGTERM)

extern "C" void onStopSignal(int sig) {
  g_signal.store(sig);
  g_interrupted.store(true);
}

struct RunArgs {
  std::string world;
  std::string detector;
  std::string seed;            // empty: from the config (run.seed, 1 by default)
  std::string duration;        // empty: from the config (episode.duration_s)
  std::string out;
  std::vector<std::string> configs;
  std::vector<std::string> sets;
  bool force = false;
  std::string snapshot_every;  // empty: from the config (episode.snapshot_every_s)
  bool quiet = false;
  int threads = 0;             // 0: the CPUs this process may use
};

struct FlagError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A seed is a plain decimal in [0, 2^64 - 1]: strtoull alone takes "-1" as 2^64 - 1
// and saturates on overflow.
std::uint64_t parseSeed(const std::string& s) {
  const bool digits = !s.empty() && s.size() <= 20 && s.find_first_not_of("0123456789") == std::string::npos;
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(s.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE)
    throw FlagError("--seed: expected an integer in [0, 18446744073709551615], got '" + s + "'");
  return v;
}

// The shortest text that reads back exactly (as config.yaml writes numbers).
std::string number(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Seconds: a finite number, > 0 (or >= 0 with allow_zero), at most limits.max_duration_s.
double parseSeconds(const std::string& flag, const std::string& s, bool allow_zero, double max_s) {
  char* end = nullptr;
  errno = 0;
  const double v = s.empty() ? NAN : std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v) || errno == ERANGE || v < 0 || (v == 0 && !allow_zero))
    throw FlagError(flag + ": expected a number of seconds in " + (allow_zero ? "[0, " : "(0, ") + number(max_s) +
                    "] (the upper end is limits.max_duration_s), got '" + s + "'");
  if (v > max_s) {
    std::ostringstream m;
    m << flag << ": " << v << " s exceeds the limit " << max_s << " s ('limits.max_duration_s')";
    throw FlagError(m.str());
  }
  return v;
}


// What config.yaml records as run.world: a shipped world by its name, a file by its
// absolute path (so that the rerun finds it from any directory).
std::string recordedWorld(const std::string& world) {
  const std::string path = resolveWorldPath(world);
  if (path != world) return world;  // a name, looked up under worlds/
  std::error_code ec;
  const std::filesystem::path abs = std::filesystem::absolute(world, ec);
  return ec ? world : abs.lexically_normal().string();
}

int runCommand(const RunArgs& a) {
  World world;
  Config config;
  std::uint64_t seed = 0;
  std::string detector;
  std::vector<std::string> layers;
  try {
    // The world's limits come from the user's files and --set alone (the layered config
    // needs the world's name); the full config is checked against the world before
    // anything is written. The user's files may say what to run (run.world, ...: a
    // run's config.yaml does); the flags win.
    Config user;
    for (const auto& f : a.configs) applyConfigFile(user, f);
    for (const auto& set : a.sets) applyConfigSet(user, set);
    const std::string world_arg = a.world.empty() ? user.run.world : a.world;
    detector = a.detector.empty() ? user.run.detector : a.detector;
    if (world_arg.empty())
      throw FlagError("--world is required (or a --config file with run.world, as a run's config.yaml has)");
    if (detector.empty())
      throw FlagError("--detector is required (or a --config file with run.detector, as a run's config.yaml has)");
    if (std::find(detectorList().begin(), detectorList().end(), detector) == detectorList().end())
      throw FlagError("run.detector: '" + detector + "' is not one of " + detectorNames());
    seed = a.seed.empty() ? user.run.seed : parseSeed(a.seed);
    const double max_s = user.limits.max_duration_s;
    std::vector<std::string> sets = a.sets;
    // The flags are settings too: appended last so that config.yaml shows them.
    if (!a.duration.empty())
      sets.push_back("episode.duration_s=" + number(parseSeconds("--duration", a.duration, false, max_s)));
    if (!a.snapshot_every.empty())
      sets.push_back("episode.snapshot_every_s=" +
                     number(parseSeconds("--snapshot-every", a.snapshot_every, true, max_s)));
    world = loadWorld(world_arg, user.limits);
    config = loadRunConfig(world.profile, detector, a.configs, sets, &layers);
    config.run.world = recordedWorld(world_arg);
    config.run.detector = detector;
    config.run.seed = seed;
    validateConfigForWorld(config, world, a.configs.empty() ? "config" : a.configs.back());
    prepareRunDirectory(a.out, a.force);
  } catch (const std::exception& e) {
    std::cerr << "explore: error: " << e.what() << "\n";
    return 1;
  }

  EpisodeOptions opt;
  opt.detector = detector;
  opt.config_layers = layers;
  opt.seed = seed;
  opt.out_dir = a.out;
  opt.force = true;  // checked (and cleaned when --force) above
  opt.progress = !a.quiet && isatty(fileno(stderr));
  opt.interrupt = &g_interrupted;
  opt.stop_signal = &g_signal;
  opt.threads = a.threads;

  g_interrupted.store(false);
  g_signal.store(0);
  struct sigaction sa {};
  sa.sa_handler = onStopSignal;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  // Past a file-size limit (ulimit -f) a write then fails with EFBIG, reported as a
  // write error naming the file, instead of SIGXFSZ killing the run without a summary.
  std::signal(SIGXFSZ, SIG_IGN);

  if (!a.quiet) {
    std::string list;
    for (const auto& l : layers) list += (list.empty() ? "" : ", ") + l;
    std::fprintf(stderr, "explore: config layers: %s%s\n", list.c_str(),
                 world.profile.empty() ? " (the world names no profile)" : "");
  }
  EpisodeSummary s;
  try {
    s = runExploration(world, config, opt);
  } catch (const std::exception& e) {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
    std::cerr << "explore: error: " << e.what() << "\n";
    return 1;
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);

  if (!a.quiet) {
    std::fprintf(stderr,
                 "explore: %s after %.1f s sim (%.1f s wall, RTF %.1f): explored %.1f m3 (coverage %.1f%%), "
                 "traveled %.1f m, %ld windows, %ld collisions -> %s\n",
                 s.status.c_str(), s.sim_time_s, s.wall_time_s, s.real_time_factor, s.explored_volume_m3,
                 100.0 * s.coverage, s.traveled_m, s.windows, s.collisions, a.out.c_str());
  }
  if (s.status == "error") {
    std::cerr << "explore: error: " << s.reason << "\n";
    return 1;
  }
  if (s.status == "interrupted") return 130;  // 128 + SIGINT, as a shell reports it
  if (s.status == "terminated") return 143;   // 128 + SIGTERM
  return 0;
}

}  // namespace

void addRun(CLI::App& app, int& rc) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run one closed-loop exploration episode into a run directory");
  cmd->add_option("--world", args->world,
                  "World name (worlds/NAME.yaml) or path to a world YAML file (required unless a --config "
                  "gives run.world)");
  cmd->add_option("--detector", args->detector, "Frontier detector (required unless a --config gives run.detector)")
      ->check(CLI::IsMember(detectorList()));
  cmd->add_option("--seed", args->seed,
                  "Run seed, 0..2^64-1 (default: run.seed, 1; the run is a pure function of world, config, seed)");
  cmd->add_option("--duration", args->duration,
                  "Sim time limit in seconds, in (0, limits.max_duration_s = 1e6] (default: episode.duration_s, "
                  "1800 s)");
  cmd->add_option("--out", args->out, "Run directory (must be empty or new unless --force)")->required();
  cmd->add_option("--config", args->configs, "Extra YAML config file, applied in order (repeatable)");
  cmd->add_option("--set", args->sets, "Override one setting: section.key=value (repeatable)");
  cmd->add_flag("--force", args->force, "Overwrite the run files in an existing non-empty --out");
  cmd->add_option("--snapshot-every", args->snapshot_every,
                  "Snapshot period in sim seconds; 0: only the final snapshot (default: episode.snapshot_every_s)");
  cmd->add_flag("--quiet", args->quiet, "No progress line and no closing line");
  cmd->add_option("--threads", args->threads,
                  "Threads the run may use, 0 = the CPUs it may run on (the run's files do not depend on it)")
      ->capture_default_str()
      ->check(CLI::Range(0, 256));
  cmd->callback([args, &rc] { rc = runCommand(*args); });
}

}  // namespace explore::cli
