// explore bench: a second call reuses finished runs, the table is the mean of the
// runs' summary.json, failed runs are reported and left out, bad options are errors.
#include "sim/bench_table.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const std::string kSource = EXPLORE_SOURCE_DIR;
const std::string kExplore = std::string(EXPLORE_BINARY_DIR) + "/tools/explore";

struct Result {
  int rc;
  std::string out;
};

// `env`: shell variable assignments for the command, e.g. "PATH=/x".
Result run(const std::string& args, const std::string& env = "") {
  Result r{-1, ""};
  FILE* p = popen((env + " " + kExplore + " " + args + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The bench the tests start from: 2 detectors x 2 seeds of 10 s in the corridor,
// made once per test process with real runs (each with its run_key.txt) and
// copied for each test.
const std::string kBase = "bench --worlds corridor --duration 10 --no-plots ";
const std::string kTemplateArgs = kBase + "--detectors ada,dsvp --seeds 2 --jobs 2 ";

fs::path benchWithRuns(const std::string& name) {
  static const fs::path tmpl = [] {
    // Per process: CTest runs every test as its own process, in parallel.
    const fs::path t = fs::path(EXPLORE_BINARY_DIR) / "tests" / ("bench_template_" + std::to_string(::getpid()));
    fs::remove_all(t);
    const Result r = run(kTemplateArgs + "--out " + t.string());
    EXPECT_EQ(r.rc, 0) << r.out;
    EXPECT_NE(r.out.find("4 runs, 0 already complete, 4 to run, 2 at a time"), std::string::npos) << r.out;
    return t;
  }();
  const fs::path d = fs::path(EXPLORE_BINARY_DIR) / "tests" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  fs::copy(tmpl / "runs", d / "runs", fs::copy_options::recursive);
  return d;
}

std::vector<std::string> csvRow(const fs::path& csv, const std::string& prefix) {
  std::ifstream in(csv);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(prefix, 0) == 0) {
      std::vector<std::string> cells;
      std::stringstream ss(line);
      std::string c;
      while (std::getline(ss, c, ',')) cells.push_back(c);
      return cells;
    }
  return {};
}

TEST(Bench, ReusesCompleteRunsAndTablesTheirMeans) {
  const fs::path d = benchWithRuns("bench_reuse");
  const auto stamp = fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json");
  const Result r = run(kTemplateArgs + "--out " + d.string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("4 runs, 4 already complete, 0 to run"), std::string::npos) << r.out;
  EXPECT_EQ(fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json"), stamp);
  ASSERT_TRUE(fs::exists(d / "table.md"));
  for (const char* det : {"ada", "dsvp"}) {
    const auto row = csvRow(d / "table.csv", std::string("corridor,") + det + ",");
    ASSERT_EQ(row.size(), 4 + 2 * explore::tableColumns().size()) << det;  // + runs_planned
    EXPECT_EQ(row[2], "2");
    const auto a = explore::readSummaryJson((d / "runs" / ("corridor-" + std::string(det) + "-seed1") / "summary.json").string());
    const auto b = explore::readSummaryJson((d / "runs" / ("corridor-" + std::string(det) + "-seed2") / "summary.json").string());
    EXPECT_EQ(a.str("seed"), "1");
    EXPECT_EQ(b.str("seed"), "2");
    EXPECT_LE(a.num("sim_time_s"), 10.0 + 1e-6);
    for (std::size_t c = 0; c < explore::tableColumns().size(); ++c) {
      const std::string& key = explore::tableColumns()[c].key;
      EXPECT_NEAR(std::stod(row[3 + 2 * c]), (a.num(key) + b.num(key)) / 2, 1e-6 * std::abs(a.num(key)) + 1e-9)
          << det << " " << key;
    }
  }
  const std::string text = readFile(d / "table.md");
  EXPECT_NE(text.find("| corridor | ada | 2 |"), std::string::npos) << text;
  EXPECT_NE(text.find("Ratio Ada / DSVP"), std::string::npos) << text;
  EXPECT_NE(text.find("; duration 10 s"), std::string::npos) << text;

  // Again, with the curves: still nothing re-run.
  const Result again = run("bench --worlds corridor --duration 10 --detectors ada,dsvp --seeds 2 --out " + d.string());
  ASSERT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("0 to run"), std::string::npos);
  EXPECT_EQ(fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json"), stamp);
  if (again.out.find("bench: curves in") != std::string::npos) {
    EXPECT_TRUE(fs::exists(d / "plots/corridor_fig4.png"));
  }
}

// A complete run is reused only with the key it was made with: another duration,
// --set, world file or program version is an error naming what differs, and
// --force runs it again.
TEST(Bench, ReuseNeedsTheSameConfigWorldAndVersion) {
  const fs::path d = benchWithRuns("bench_key");
  const auto stamp = fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json");
  const std::string ada = "bench --worlds corridor --no-plots --detectors ada --seeds 1 --out " + d.string();
  const std::string refused = "explore: error: bench: 1 complete run in " + (d / "runs").string() +
                              " was made with another config or version (corridor-ada-seed1: ";
  const std::string hint = "); use another --out, or --force to run it again";

  Result r = run(ada + " --duration 12");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "episode.duration_s: 10 in the run, 12 now" + hint), std::string::npos) << r.out;
  r = run(ada + " --duration 10 --set ada.tau=60");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "ada.tau: 120 in the run, 60 now" + hint), std::string::npos) << r.out;
  r = run(ada);  // the default duration is not the 10 s of the run either
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("episode.duration_s: 10 in the run, 1800 now"), std::string::npos) << r.out;

  // The world file's contents count, not its name.
  fs::copy_file(kSource + "/worlds/corridor.yaml", d / "corridor.yaml");
  const std::string by_file = "bench --worlds " + (d / "corridor.yaml").string() +
                              " --duration 10 --no-plots --detectors ada --seeds 1 --out " + d.string();
  r = run(by_file);
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("1 already complete, 0 to run"), std::string::npos) << r.out;
  std::ofstream(d / "corridor.yaml", std::ios::app) << "# edited\n";
  r = run(by_file);
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "world_file: "), std::string::npos) << r.out;

  EXPECT_EQ(fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json"), stamp);  // all refused so far

  // A run redone outside bench (same settings, but not the run that was keyed). Its
  // --force removes the key; put back, the key does not match its summary.json.
  const fs::path key_file = d / "runs/corridor-ada-seed1/run_key.txt";
  const std::string key_text = readFile(key_file);
  ASSERT_FALSE(key_text.empty());
  r = run("run --world corridor --detector ada --seed 1 --duration 10 --snapshot-every 10 --quiet --force --out " +
          (d / "runs/corridor-ada-seed1").string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_FALSE(fs::exists(key_file));
  r = run(ada + " --duration 10");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "no run_key.txt (not made by this bench)" + hint), std::string::npos) << r.out;
  std::ofstream(key_file) << key_text;
  r = run(ada + " --duration 10");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "its summary.json is not the one keyed (the run was redone outside bench)" + hint),
            std::string::npos) << r.out;
  r = run(ada + " --duration 10 --force");
  ASSERT_EQ(r.rc, 0) << r.out;
  const auto stamp2 = fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json");

  // A run made by another version of the program.
  const fs::path key = d / "runs/corridor-ada-seed1/run_key.txt";
  const std::string text = readFile(key);
  const auto v = text.find("\nversion: ") + 10;
  const std::string version = text.substr(v, text.find('\n', v) - v);
  std::ofstream(key) << text.substr(0, v) << "0.0.1" << text.substr(text.find('\n', v));
  r = run(ada + " --duration 10");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "version: 0.0.1 in the run, " + version + " now" + hint), std::string::npos)
      << r.out;
  fs::remove(key);  // or by none that wrote a key
  r = run(ada + " --duration 10");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(refused + "no run_key.txt (not made by this bench)"), std::string::npos) << r.out;
  EXPECT_EQ(fs::last_write_time(d / "runs/corridor-ada-seed1/summary.json"), stamp2);  // refused again

  // --force runs it again, with the new duration, and keys it.
  r = run(ada + " --duration 12 --force");
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("1 runs, 0 already complete, 1 to run (1 of them again: --force, made otherwise)"),
            std::string::npos) << r.out;
  const auto s = explore::readSummaryJson((d / "runs/corridor-ada-seed1/summary.json").string());
  EXPECT_GT(s.num("sim_time_s"), 10.0 + 1e-6);
  EXPECT_NE(readFile(key).find("    duration_s: 12\n"), std::string::npos);
  r = run(ada + " --duration 12");
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("1 already complete, 0 to run"), std::string::npos) << r.out;
}

// Each call writes table.md of its own runs; earlier calls' tables stay under tables/.
TEST(Bench, EveryCallKeepsItsTable) {
  const fs::path d = benchWithRuns("bench_tables");
  Result r = run(kTemplateArgs + "--out " + d.string());
  ASSERT_EQ(r.rc, 0) << r.out;
  r = run(kBase + "--detectors ada --seeds 2 --out " + d.string());
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string latest = readFile(d / "table.md");
  EXPECT_NE(latest.find("| corridor | ada | 2 |"), std::string::npos) << latest;
  EXPECT_EQ(latest.find("| corridor | dsvp |"), std::string::npos) << latest;
  EXPECT_EQ(readFile(d / "runs.txt"), "corridor-ada-seed1\ncorridor-ada-seed2\n");
  std::vector<std::string> kept;
  for (const auto& e : fs::directory_iterator(d / "tables")) kept.push_back(readFile(e.path() / "table.md"));
  ASSERT_EQ(kept.size(), 2u);
  const bool first_has_dsvp = kept[0].find("| corridor | dsvp | 2 |") != std::string::npos;
  EXPECT_NE(first_has_dsvp, kept[1].find("| corridor | dsvp | 2 |") != std::string::npos);
  EXPECT_EQ(first_has_dsvp ? kept[1] : kept[0], latest);
  // A resume of the same command writes the same tables/KEY/, not a third.
  r = run(kBase + "--detectors ada --seeds 2 --out " + d.string());
  ASSERT_EQ(r.rc, 0) << r.out;
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "tables"), fs::directory_iterator()), 2);
}

TEST(Bench, FailedRunsAreReportedAndLeftOut) {
  const fs::path d = benchWithRuns("bench_fail");
  // Seed 3's run directory is a file in the way: its run must fail.
  std::ofstream(d / "runs/corridor-ada-seed3") << "in the way\n";
  const Result r = run(kBase + "--detectors ada --seeds 3 --out " + d.string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("corridor-ada-seed3 FAILED"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(d / "logs/corridor-ada-seed3.log"));
  const auto row = csvRow(d / "table.csv", "corridor,ada,");
  ASSERT_FALSE(row.empty());
  EXPECT_EQ(row[2], "2");  // the two complete runs
}

// A bad config stops the bench before any run, with the config's message.
TEST(Bench, BadConfigIsAnErrorBeforeAnyRun) {
  const fs::path d = fs::path(EXPLORE_BINARY_DIR) / "tests" / "bench_bad_config";
  fs::remove_all(d);
  const Result r = run(kBase + "--detectors ada --seeds 1 --set no_such_section.no_such_key=1 --out " + d.string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("explore: error: bench: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no_such_section"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "runs/corridor-ada-seed1"));
}

TEST(Bench, BadOptionsAreErrors) {
  const fs::path d = fs::path(EXPLORE_BINARY_DIR) / "tests" / "bench_bad";
  EXPECT_NE(run("bench --seeds 0 --out " + d.string()).rc, 0);
  EXPECT_NE(run("bench --jobs 0 --out " + d.string()).rc, 0);
  EXPECT_NE(run("bench --worlds , --out " + d.string()).rc, 0);
  EXPECT_NE(run("bench --seeds 2").rc, 0);  // --out is required
  const Result backend = run("bench --backend pbs --out " + d.string());
  EXPECT_EQ(backend.rc, 1);
  EXPECT_NE(backend.out.find("explore: error: bench: unknown --backend 'pbs' (local or slurm)"), std::string::npos)
      << backend.out;
  const Result local = run("bench --no-wait --out " + d.string());
  EXPECT_EQ(local.rc, 1);
  EXPECT_NE(local.out.find("need --backend slurm"), std::string::npos) << local.out;
  EXPECT_NE(run("bench --backend slurm --array-limit -1 --out " + d.string()).rc, 0);
}

TEST(Bench, SlurmWithoutSbatchIsAnError) {
  const fs::path d = fs::path(EXPLORE_BINARY_DIR) / "tests" / "bench_no_sbatch";
  fs::remove_all(d);
  const Result r = run("bench --backend slurm --worlds corridor --detectors ada --seeds 1 --no-plots --out " +
                       d.string(), "PATH=" + (d / "no-such-dir").string());
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find("explore: error: bench: sbatch not found on PATH: --backend slurm needs Slurm's"),
            std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(d / "runs/corridor-ada-seed1/summary.json"));
}

// Slurm's client commands stood in for by scripts: sbatch runs the array's tasks
// one after the other through the generated job script, as a node would, and
// there is neither sacct nor scontrol, so a task's end is read from the exit
// code the job script writes. This checks the job script, the task list, what
// sbatch is given, the failure report, --no-wait and the collection by a rerun,
// without a cluster (tests/slurm has the real one).
TEST(Bench, SlurmBackendThroughStandInCommands) {
  const fs::path d = benchWithRuns("bench_slurm_standin");
  const fs::path bin = d / "bin";
  fs::create_directories(bin);
  auto script = [&](const char* name, const std::string& text) {
    std::ofstream(bin / name) << "#!/bin/bash\n" << text;
    fs::permissions(bin / name, fs::perms::owner_all);
  };
  script("sbatch", R"(echo "$@" >> "$(dirname "$0")/sbatch.args"
id=$(( $(cat "$(dirname "$0")/next-id" 2>/dev/null || echo 42) ))
echo $((id + 1)) > "$(dirname "$0")/next-id"
for a in "$@"; do case $a in --output=*) out=${a#--output=} ;; esac; done
script=${@: -2:1}
tasks=${@: -1}
n=$(wc -l < "$tasks")
for ((i = 0; i < n; i++)); do
  log=${out//%A/$id}
  SLURM_ARRAY_JOB_ID=$id SLURM_ARRAY_TASK_ID=$i "$script" "$tasks" > "${log//%a/$i}" 2>&1
done
echo "$id;cluster"
)");
  script("squeue", "exit 0\n");  // nothing is left in the queue
  script("sacct", "echo 'Slurm accounting storage is disabled' >&2; exit 1\n");
  script("scontrol", "exit 1\n");
  const std::string env = "PATH=" + bin.string() + ":/usr/bin:/bin";
  // Seeds 1 and 2 are complete; seed 3 fails: its run directory is a file in the way.
  std::ofstream(d / "runs/corridor-ada-seed3") << "in the way\n";
  const std::string args = "bench --backend slurm --worlds corridor --detectors ada --seeds 3 --duration 10 --no-plots "
                           "--partition part1 --time-limit 0:10:00 "
                           "--slurm-arg=--account=acc1 --array-limit 3 --out " + d.string();

  const Result submit = run(args + " --no-wait", env);
  EXPECT_EQ(submit.rc, 0) << submit.out;
  EXPECT_NE(submit.out.find("3 runs, 2 already complete, 1 to run on Slurm"), std::string::npos) << submit.out;
  EXPECT_NE(submit.out.find("submitted 1 run as Slurm job 42 (array 0-0%3, partition part1)"), std::string::npos)
      << submit.out;
  EXPECT_NE(submit.out.find("rerun the same command to collect"), std::string::npos) << submit.out;
  EXPECT_FALSE(fs::exists(d / "table.md"));  // nothing collected yet
  std::ifstream sb(bin / "sbatch.args");
  std::string sbatch_args;
  std::getline(sb, sbatch_args);
  for (const std::string& a : std::vector<std::string>{"--parsable", "--array=0-0%3", "--partition=part1", "--time=0:10:00",
           "--account=acc1", "--output=" + (d / "logs").string() + "/slurm-%A_%a.log",
           (d / "slurm/job.sh").string() + " " + (d / "slurm/tasks-1.txt").string()})
    EXPECT_NE(sbatch_args.find(a), std::string::npos) << a << " not in: " << sbatch_args;
  std::ifstream tl(d / "slurm/tasks-1.txt");
  std::string task;
  std::getline(tl, task);
  const std::string head = "corridor-ada-seed3\t" + (d / "runs/corridor-ada-seed3").string() + "\t" +
                           (d / "logs/corridor-ada-seed3.log").string() + "\t/";
  EXPECT_EQ(task.rfind(head, 0), 0u) << task;
  EXPECT_NE(task.find("\trun\t--world\tcorridor\t--detector\tada\t--seed\t3\t"), std::string::npos) << task;
  EXPECT_NE(task.find("\t--force"), std::string::npos) << task;
  // The run's key, which the job script copies into the run when it ends well.
  EXPECT_NE(task.find("\t" + (d / "slurm/keys-1/corridor-ada-seed3.txt").string() + "\t"), std::string::npos) << task;
  EXPECT_NE(readFile(d / "slurm/keys-1/corridor-ada-seed3.txt").find("\nseed: 3\n"), std::string::npos);

  // The rerun collects job 42 (its task failed), submits the failed run again as 43.
  const Result collect = run(args, env);
  EXPECT_EQ(collect.rc, 1) << collect.out;
  const std::string report = "corridor-ada-seed3 FAILED (ENDED, exit 1): ";
  EXPECT_NE(collect.out.find("collecting Slurm job 42 (submitted earlier for this bench)"), std::string::npos)
      << collect.out;
  const auto first = collect.out.find("[1/1] " + report);
  ASSERT_NE(first, std::string::npos) << collect.out;
  EXPECT_NE(collect.out.find("not a directory", first), std::string::npos) << collect.out;  // the run's last line
  EXPECT_NE(collect.out.find("(log " + (d / "logs/corridor-ada-seed3.log").string() + "; Slurm's log " +
                             (d / "logs/slurm-42_0.log").string() + ")"),
            std::string::npos)
      << collect.out;
  EXPECT_NE(collect.out.find("submitted 1 run as Slurm job 43"), std::string::npos) << collect.out;
  EXPECT_NE(collect.out.find("Slurm job 43: 0 pending, 0 running, 0 done, 1 failed"), std::string::npos)
      << collect.out;
  EXPECT_TRUE(fs::exists(d / "slurm/exit/43_0"));
  const auto row = csvRow(d / "table.csv", "corridor,ada,");
  ASSERT_FALSE(row.empty());
  EXPECT_EQ(row[2], "2");
  EXPECT_EQ(row.back(), "3");  // runs_planned
  std::ifstream md(d / "table.md");
  const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("| corridor | ada | 2 of 3 |"), std::string::npos) << text;
}

// On a shared filesystem a node's new files can show late on the submitting host:
// a task that Slurm says COMPLETED with exit 0 is given time for its run to appear
// instead of being reported as failed. Here sbatch starts the task a moment after
// it returns, and scontrol says COMPLETED from the start.
TEST(Bench, SlurmTaskThatEndedWellIsGivenTimeToShowItsRun) {
  const fs::path d = fs::path(EXPLORE_BINARY_DIR) / "tests" / "bench_slurm_late";
  fs::remove_all(d);
  const fs::path bin = d / "bin";
  fs::create_directories(bin);
  auto script = [&](const char* name, const std::string& text) {
    std::ofstream(bin / name) << "#!/bin/bash\n" << text;
    fs::permissions(bin / name, fs::perms::owner_all);
  };
  script("sbatch", R"(script=${@: -2:1}
tasks=${@: -1}
(sleep 2; SLURM_ARRAY_JOB_ID=7 SLURM_ARRAY_TASK_ID=0 "$script" "$tasks") > /dev/null 2>&1 < /dev/null &
echo 7
)");
  script("squeue", "exit 0\n");
  script("sacct", "exit 1\n");
  script("scontrol", "echo 'JobId=8 ArrayJobId=7 ArrayTaskId=0 JobState=COMPLETED Reason=None ExitCode=0:0 RunTime=00:00:03'\n");
  const std::string base = "bench --backend slurm --worlds corridor --detectors ada --first-seed 3 --seeds 1 "
                           "--no-plots --out " + d.string();
  const std::string args = base + " --duration 5";
  const std::string env = "PATH=" + bin.string() + ":/usr/bin:/bin";
  const Result r = run(args, env);
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("[1/1] corridor-ada-seed3 done"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("FAILED"), std::string::npos) << r.out;
  EXPECT_TRUE(explore::runComplete((d / "runs/corridor-ada-seed3").string()));
  // The job script gave the run its key: the same bench reuses it, another duration does not.
  EXPECT_TRUE(fs::exists(d / "runs/corridor-ada-seed3/run_key.txt"));
  const Result again = run(args, env);
  EXPECT_EQ(again.rc, 0) << again.out;
  EXPECT_NE(again.out.find("1 runs, 1 already complete, 0 to run on Slurm"), std::string::npos) << again.out;
  const Result other = run(base + " --duration 6", env);
  EXPECT_EQ(other.rc, 1) << other.out;
  EXPECT_NE(other.out.find("episode.duration_s: 5 in the run, 6 now"), std::string::npos) << other.out;
}

}  // namespace
