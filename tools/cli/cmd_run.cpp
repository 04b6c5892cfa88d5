// explore run: one closed-loop exploration episode into a run directory.
#include "sim/config.hpp"
#include "sim/episode.hpp"
#include "sim/world.hpp"
#include "tools/cli/commands.hpp"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace explore::cli {

namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void onSigint(int) { g_interrupted.store(true); }

struct RunArgs {
  std::string world;
  std::string detector;
  std::uint64_t seed = 1;
  double duration = -1;        // < 0: from the config (episode.duration_s)
  std::string out;
  std::vector<std::string> configs;
  std::vector<std::string> sets;
  bool force = false;
  double snapshot_every = -1;  // < 0: from the config (episode.snapshot_every_s)
  bool quiet = false;
};

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

int runCommand(const RunArgs& a) {
  World world;
  Config config;
  try {
    world = loadWorld(a.world);
    std::vector<std::string> sets = a.sets;
    // The flags are settings too: appended last so that config.yaml shows them.
    if (a.duration >= 0) sets.push_back("episode.duration_s=" + number(a.duration));
    if (a.snapshot_every >= 0) sets.push_back("episode.snapshot_every_s=" + number(a.snapshot_every));
    config = loadRunConfig(world.name, a.detector, a.configs, sets);
    prepareRunDirectory(a.out, a.force);
  } catch (const std::exception& e) {
    std::cerr << "explore: error: " << e.what() << "\n";
    return 1;
  }

  EpisodeOptions opt;
  opt.detector = a.detector;
  opt.seed = a.seed;
  opt.out_dir = a.out;
  opt.force = true;  // checked (and cleaned when --force) above
  opt.progress = !a.quiet && isatty(fileno(stderr));
  opt.interrupt = &g_interrupted;

  g_interrupted.store(false);
  struct sigaction sa {};
  sa.sa_handler = onSigint;
  sigemptyset(&sa.sa_mask);
  struct sigaction old_int {}, old_term {};
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);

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
  if (s.status == "interrupted") return 130;
  return 0;
}

}  // namespace

void addRun(CLI::App& app, int& rc) {
  auto args = std::make_shared<RunArgs>();
  auto* cmd = app.add_subcommand("run", "Run one closed-loop exploration episode into a run directory");
  cmd->add_option("--world", args->world, "World name (worlds/NAME.yaml) or path to a world YAML file")
      ->required();
  cmd->add_option("--detector", args->detector, "Frontier detector")
      ->required()
      ->check(CLI::IsMember(detectorList()));
  cmd->add_option("--seed", args->seed, "Run seed (the run is a pure function of world, config, seed)")
      ->capture_default_str();
  cmd->add_option("--duration", args->duration, "Sim time limit in seconds (default: episode.duration_s)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--out", args->out, "Run directory (must be empty or new unless --force)")->required();
  cmd->add_option("--config", args->configs, "Extra YAML config file, applied in order (repeatable)");
  cmd->add_option("--set", args->sets, "Override one setting: section.key=value (repeatable)");
  cmd->add_flag("--force", args->force, "Overwrite the run files in an existing non-empty --out");
  cmd->add_option("--snapshot-every", args->snapshot_every,
                  "Snapshot period in sim seconds, 0 = off (default: episode.snapshot_every_s)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", args->quiet, "No progress line and no closing line");
  cmd->callback([args, &rc] { rc = runCommand(*args); });
}

}  // namespace explore::cli
