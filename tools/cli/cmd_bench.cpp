// explore bench: every world x detector x seed as its own `explore run` process,
// J at a time, resumable (complete runs of the same key are kept), then Table I and the curves.
#include "sim/bench_table.hpp"
#include "sim/paper_table.hpp"
#include "sim/config.hpp"
#include "sim/episode.hpp"
#include "tools/cli/bench_slurm.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/run_key.hpp"
#include "tools/cli/version.hpp"

#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace explore::cli {
namespace {

struct BenchOptions {
  std::string worlds = "corridor,forest,garage";
  std::string detectors = "ada,dsvp";
  int seeds = 10;
  int first_seed = 1;
  double duration = -1.0;  // <0: the run's own default
  int jobs = 1;
  std::string out;
  std::string config;
  std::vector<std::string> sets;
  bool no_plots = false;
  bool force = false;  // redo complete runs whose key differs (else they are an error)
  std::string backend = "local";
  SlurmOptions slurm;
};

struct Job {
  std::string world, detector, name;
  int seed = 0;
  fs::path dir, log;
  std::string key;       // run_key.txt as this call would write it
  double duration = 0;   // the effective episode.duration_s
};

// As `explore run` writes a number into a --set: exact, so the key matches the run's config.
std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::runtime_error("bench: cannot read " + p.string());
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("bench: cannot write " + p.string());
}

volatile std::sig_atomic_t g_interrupted = 0;
void onSignal(int) { g_interrupted = 1; }

std::vector<std::string> splitList(const std::string& s, const std::string& what) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  if (out.empty()) throw std::runtime_error("bench: --" + what + " is empty");
  return out;
}

// The directory-name form of a world: its name, or a file's stem.
std::string worldTag(const std::string& w) {
  return w.find('/') != std::string::npos || (w.size() > 5 && w.substr(w.size() - 5) == ".yaml")
             ? fs::path(w).stem().string()
             : w;
}

std::string selfExe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("bench: cannot resolve /proc/self/exe: " + ec.message());
  return p.string();
}

std::vector<std::string> runArgs(const std::string& exe, const Job& j, const BenchOptions& o) {
  // One snapshot period of the whole run: only the final snapshots (for `explore report`).
  std::vector<std::string> a = {exe, "run", "--world", j.world, "--detector", j.detector,
                                "--seed", std::to_string(j.seed), "--out", j.dir.string(),
                                "--snapshot-every", number(j.duration), "--quiet"};
  if (o.duration >= 0) a.insert(a.end(), {"--duration", number(o.duration)});
  if (!o.config.empty()) a.insert(a.end(), {"--config", o.config});
  for (const auto& s : o.sets) a.insert(a.end(), {"--set", s});
  // The jobs share the CPUs: a run alone on the machine gets all of them.
  if (o.backend != "slurm")
    a.insert(a.end(), {"--threads", std::to_string(std::max(1, runThreads(0) / std::max(1, o.jobs)))});
  if (fs::exists(j.dir)) a.push_back("--force");  // a stopped, incomplete run is redone
  return a;
}

pid_t launch(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("bench: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      close(fd);
    }
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

int runBench(const BenchOptions& o) {
  if (o.out.empty()) throw std::runtime_error("bench: --out is required");
  if (o.seeds < 1) throw std::runtime_error("bench: --seeds must be >= 1");
  if (o.jobs < 1) throw std::runtime_error("bench: --jobs must be >= 1");
  const bool slurm = o.backend == "slurm";
  if (!slurm && o.backend != "local")
    throw std::runtime_error("bench: unknown --backend '" + o.backend + "' (local or slurm)");
  if (o.slurm.array_limit < 0) throw std::runtime_error("bench: --array-limit must be >= 0");
  if (!slurm && (!o.slurm.partition.empty() || !o.slurm.time_limit.empty() || !o.slurm.args.empty() ||
                 o.slurm.array_limit != 0 || o.slurm.no_wait))
    throw std::runtime_error("bench: --partition, --time-limit, --slurm-arg, --array-limit and "
                             "--no-wait need --backend slurm");
  const auto worlds = splitList(o.worlds, "worlds");
  const auto detectors = splitList(o.detectors, "detectors");
  for (const auto& d : detectors)
    if (std::find(detectorList().begin(), detectorList().end(), d) == detectorList().end())
      throw std::runtime_error("bench: unknown detector '" + d + "' (expected " + detectorNames() + ")");
  // Slurm's tasks start elsewhere: they get absolute paths.
  const fs::path out = slurm ? fs::absolute(o.out) : fs::path(o.out);
  fs::create_directories(out / "runs");
  fs::create_directories(out / "logs");

  // The key of every run: the effective config as `explore run` will build it
  // (the same layers, the flags appended as its --set), the world and the version.
  // A bad world or config stops here, before any run, with the config's message.
  std::vector<std::string> run_sets = o.sets;
  if (o.duration >= 0) run_sets.push_back("episode.duration_s=" + number(o.duration));
  const std::vector<std::string> run_configs =
      o.config.empty() ? std::vector<std::string>{} : std::vector<std::string>{o.config};
  std::vector<Job> all;
  for (const auto& w : worlds) {
    World world;
    std::string world_text;
    std::map<std::string, Config> configs;
    try {
      world = loadWorld(w);
      world_text = readText(resolveWorldPath(w));
      for (const auto& d : detectors) {
        // runArgs' --snapshot-every is the run's duration, which the config gives.
        std::vector<std::string> sets = run_sets;
        sets.push_back("episode.snapshot_every_s=" +
                       number(loadRunConfig(world.profile, d, run_configs, run_sets).episode.duration_s));
        configs[d] = loadRunConfig(world.profile, d, run_configs, sets);
      }
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      throw std::runtime_error(what.rfind("bench: ", 0) == 0 ? what : "bench: " + what);
    }
    for (const auto& d : detectors)
      for (int s = o.first_seed; s < o.first_seed + o.seeds; ++s) {
        Job j{w, d, worldTag(w) + "-" + d + "-seed" + std::to_string(s), s, {}, {}, {}, 0.0};
        j.dir = out / "runs" / j.name;
        j.log = out / "logs" / (j.name + ".log");
        j.key = runKeyText(programVersion(), world, world_text, d, static_cast<std::uint64_t>(s), configs[d]);
        j.duration = configs[d].episode.duration_s;
        all.push_back(j);
      }
  }
  // Reused: complete with the same key. Made otherwise: an error, so that no
  // run is silently replaced (nor silently reused), unless --force redoes them.
  std::vector<Job> todo;
  std::vector<std::string> stale;
  for (const auto& j : all) {
    if (!runComplete(j.dir.string())) {
      todo.push_back(j);
      continue;
    }
    const std::string why = runKeyMismatch(j.dir.string(), j.key);
    if (why.empty()) continue;
    stale.push_back(j.name + ": " + why);
    todo.push_back(j);
  }
  if (!stale.empty() && !o.force)
    throw std::runtime_error("bench: " + std::to_string(stale.size()) + " complete run" +
                             (stale.size() == 1 ? " in " : "s in ") + (out / "runs").string() +
                             (stale.size() == 1 ? " was" : " were") + " made with another config or version (" +
                             stale.front() + "); use another --out, or --force to run " +
                             (stale.size() == 1 ? "it" : "them") + " again");
  std::cout << "bench: " << all.size() << " runs, " << all.size() - todo.size()
            << " already complete, " << todo.size() << " to run";
  if (!stale.empty()) std::cout << " (" << stale.size() << " of them again: --force, made otherwise)";
  if (slurm)
    std::cout << " on Slurm\n";
  else
    std::cout << ", " << o.jobs << " at a time\n";
  std::cout << std::flush;

  const std::string exe = todo.empty() ? std::string() : selfExe();
  auto old_int = std::signal(SIGINT, onSignal);
  auto old_term = std::signal(SIGTERM, onSignal);
  std::map<pid_t, std::pair<Job, std::chrono::steady_clock::time_point>> running;
  std::size_t next = 0, done = 0;
  int failed = 0;
  if (slurm) {
    BenchOptions abs = o;
    if (!abs.config.empty()) abs.config = fs::absolute(abs.config).string();
    std::vector<SlurmRun> runs;
    for (const auto& j : todo) {
      auto argv = runArgs(exe, j, abs);
      // A task may start after an earlier attempt left files (a requeue after a node failure).
      if (argv.back() != "--force") argv.push_back("--force");
      runs.push_back({j.name, j.dir, j.log, argv, j.key});
    }
    const SlurmResult r = runOnSlurm(out, runs, o.slurm, g_interrupted);
    if (!r.collected) {  // submitted, or still running: the tables come with the collection
      std::signal(SIGINT, old_int);
      std::signal(SIGTERM, old_term);
      return r.interrupted ? 130 : 0;
    }
    failed = r.failed;
    next = todo.size();  // nothing for the local loop
  }
  while ((next < todo.size() && !g_interrupted) || !running.empty()) {
    while (!g_interrupted && next < todo.size() && static_cast<int>(running.size()) < o.jobs) {
      const Job& j = todo[next++];
      running[launch(runArgs(exe, j, o), j.log)] = {j, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;  // a signal: the loop stops launching, keeps reaping
      break;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Job j = it->second.first;
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - it->second.second).count();
    running.erase(it);
    ++done;
    const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const bool ok = rc == 0 && runComplete(j.dir.string());
    if (ok) writeRunKey(j.dir.string(), j.key);  // only a complete run gets a key
    if (!ok) ++failed;
    std::cout << "bench: [" << done << "/" << todo.size() << "] " << j.name
              << (ok ? " done" : " FAILED") << " (exit " << rc << ", " << static_cast<int>(secs)
              << " s)";
    if (!ok) std::cout << ": " << lastLine(j.log) << " (log " << j.log.string() << ")";
    std::cout << "\n" << std::flush;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);

  std::vector<RunSummary> summaries;
  std::vector<std::string> complete_dirs;
  std::ostringstream run_list;  // this call's tabled runs, one name a line (read by `explore report`)
  // The world name the summaries use, per world tag: a world file's own name may
  // differ from its stem. The runs asked for are counted under it.
  std::map<std::string, std::string> world_name;
  std::set<std::string> durations;
  std::string keys;
  for (const auto& j : all) {
    if (runComplete(j.dir.string())) stampRunKey(j.dir.string());  // a Slurm task's key
    keys += runKeyHash(j.key) + "\n";
    durations.insert(number(j.duration));
    // Only this call's runs: complete, and made with this key.
    if (runComplete(j.dir.string()) && runKeyMismatch(j.dir.string(), j.key).empty()) {
      summaries.push_back(readSummaryJson((j.dir / "summary.json").string()));
      complete_dirs.push_back(j.dir.string());
      run_list << j.name << "\n";
      world_name[worldTag(j.world)] = summaries.back().str("world");
    }
  }
  // One name for this call's set of runs: a rerun of the same command (a resume)
  // writes the same tables/KEY/, another config or version a new one.
  const std::string bench_key = fnv1a64Hex(keys);
  std::vector<std::string> order;
  for (const auto& w : worlds) order.push_back(worldTag(w));
  PlannedRuns planned;
  for (const auto& j : all) {
    const auto wn = world_name.find(worldTag(j.world));
    ++planned[{wn == world_name.end() ? worldTag(j.world) : wn->second, j.detector}];
  }
  const BenchTable table = makeBenchTable(summaries, order, planned);
  std::ostringstream md;
  md << "# explore bench\n\nworlds " << o.worlds << "; detectors " << o.detectors << "; seeds "
     << o.first_seed << ".." << o.first_seed + o.seeds - 1 << "; duration ";
  // The runs' own episode.duration_s (a world's config may set it), not the flag.
  for (auto it = durations.begin(); it != durations.end(); ++it)
    md << (it == durations.begin() ? "" : ", ") << *it;
  md << " s";
  if (!o.config.empty()) md << "; --config " << o.config;
  for (const auto& s : o.sets) md << "; --set " << s;
  md << "\nexplore " << programVersion() << "; bench key " << bench_key << " (this table is kept as tables/"
     << bench_key << "/table.md)\n"
     << summaries.size() << " of " << all.size()
     << " runs complete. Mean +- sample std over seeds; window duration is wall-clock.\n\n"
     << tableMarkdown(table);
  // Beside table.md: the same runs against the paper's Table I.
  const std::vector<PaperRow> paper = readPaperTable(sourceRoot() + "/tools/data/paper_table1.csv");
  const std::string comparison =
      "# explore bench beside the paper's Table I\n\n" + paperComparisonMarkdown(summaries, paper, order);
  // The latest call's tables at the top, every call's kept under tables/ (a bench
  // of other detectors or settings in the same directory does not lose them).
  const fs::path kept = out / "tables" / bench_key;
  fs::create_directories(kept);
  for (const fs::path& dir : {out, kept}) {
    writeText(dir / "table.md", md.str());
    writeText(dir / "table.csv", tableCsv(table));
    writeText(dir / "comparison.md", comparison);
    writeText(dir / "runs.txt", run_list.str());
  }
  std::cout << "\n" << md.str() << "\nbench: wrote " << (out / "table.md").string() << ", "
            << (out / "table.csv").string() << " and " << (out / "comparison.md").string() << " (kept in "
            << kept.string() << ")\n";

  if (!o.no_plots && !complete_dirs.empty() && !g_interrupted) {
    const fs::path plot = fs::path(sourceRoot()) / "tools" / "plot";
    std::string cmd = "'" + plot.string() + "' --out '" + (out / "plots").string() + "'";
    for (const auto& d : complete_dirs) cmd += " '" + d + "'";
    cmd += " > '" + (out / "logs" / "plot.log").string() + "' 2>&1";
    const int rc = fs::exists(plot) ? std::system(cmd.c_str()) : -1;
    if (rc == 0)
      std::cout << "bench: curves in " << (out / "plots").string() << "\n";
    else
      std::cout << "bench: no curves (tools/plot failed: " << lastLine(out / "logs" / "plot.log")
                << ")\n";
  }
  if (g_interrupted) return 130;
  return failed ? 1 : 0;
}

}  // namespace

void addBench(CLI::App& app, int& rc) {
  auto opt = std::make_shared<BenchOptions>();
  auto* cmd = app.add_subcommand(
      "bench", "Run worlds x detectors x seeds as separate processes and write Table I (table.md/csv)");
  cmd->add_option("--worlds", opt->worlds, "comma-separated world names or files")->capture_default_str();
  cmd->add_option("--detectors", opt->detectors, "comma-separated detectors (" + detectorNames() + ")")
      ->capture_default_str();
  cmd->add_option("--seeds", opt->seeds, "number of seeds per world x detector")->capture_default_str();
  cmd->add_option("--first-seed", opt->first_seed, "first seed")->capture_default_str();
  auto* duration = cmd->add_option("--duration", opt->duration,
                                   "sim seconds per run, in (0, limits.max_duration_s = 1e6] (default: the run's own, "
                                   "episode.duration_s: 1800 s)");
  cmd->add_option("--jobs,-j", opt->jobs, "runs at a time (local backend)")->capture_default_str();
  cmd->add_option("--out", opt->out, "bench directory (runs/, logs/, table.md, table.csv, plots/)")->required();
  cmd->add_option("--config", opt->config, "config file passed to every run");
  cmd->add_option("--set", opt->sets, "key=value passed to every run (repeatable)");
  cmd->add_flag("--no-plots", opt->no_plots, "do not call tools/plot");
  cmd->add_flag("--force", opt->force,
                "run again the complete runs made with another config or version (else an error)");
  cmd->add_option("--backend", opt->backend,
                  "local: processes on this machine; slurm: one Slurm job array (the bench "
                  "directory must be on a filesystem the nodes share)")
      ->capture_default_str();
  cmd->add_option("--partition", opt->slurm.partition, "slurm: partition to submit to");
  cmd->add_option("--time-limit", opt->slurm.time_limit, "slurm: time limit per run (sbatch --time)");
  cmd->add_option("--slurm-arg", opt->slurm.args,
                  "slurm: extra sbatch argument, e.g. --slurm-arg=--account=X (repeatable)");
  cmd->add_option("--array-limit", opt->slurm.array_limit, "slurm: runs at a time (0: no limit)");
  cmd->add_flag("--no-wait", opt->slurm.no_wait, "slurm: submit and return; rerun to collect");
  cmd->callback([opt, duration, &rc] {
    try {
      const double max_s = Limits().max_duration_s;
      if (duration->count() > 0 && !(opt->duration > 0 && opt->duration <= max_s)) {
        std::ostringstream m;
        m << "bench: --duration: expected a number of seconds in (0, " << max_s
          << "] (the upper end is limits.max_duration_s), got " << opt->duration;
        throw std::runtime_error(m.str());
      }
      rc = runBench(*opt);
    } catch (const std::exception& e) {
      std::cerr << "explore: error: " << e.what() << "\n";
      rc = 1;
    }
  });
}

}  // namespace explore::cli
