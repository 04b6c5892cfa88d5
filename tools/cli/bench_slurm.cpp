// explore bench --backend slurm: one job array per submission; see bench_slurm.hpp.
#include "tools/cli/bench_slurm.hpp"

#include "sim/bench_table.hpp"
#include "tools/cli/run_key.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace fs = std::filesystem;

namespace explore::cli {
namespace {

struct Output {
  int rc = -1;
  std::string out, err;
};

// Runs a command (no shell) and returns its exit code, stdout and stderr.
Output capture(const std::vector<std::string>& args) {
  int out_pipe[2], err_pipe[2];
  if (pipe(out_pipe) != 0 || pipe(err_pipe) != 0)
    throw std::runtime_error(std::string("bench: pipe failed: ") + std::strerror(errno));
  std::vector<char*> argv;
  for (const auto& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error(std::string("bench: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    dup2(out_pipe[1], STDOUT_FILENO);
    dup2(err_pipe[1], STDERR_FILENO);
    close(out_pipe[0]);
    close(out_pipe[1]);
    close(err_pipe[0]);
    close(err_pipe[1]);
    execvp(argv[0], argv.data());
    std::fprintf(stderr, "cannot run %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  close(out_pipe[1]);
  close(err_pipe[1]);
  Output o;
  // Both pipes at once, so that a chatty stderr cannot block the child.
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&o.out, &o.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  o.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return o;
}

std::string firstLine(const std::string& s) {
  std::string line;
  std::istringstream in(s);
  while (std::getline(in, line))
    if (!line.empty()) return line;
  return "";
}

std::string lastLineOf(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

bool onPath(const std::string& tool) {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string dir;
  while (std::getline(ss, dir, ':'))
    if (!dir.empty() && access((fs::path(dir) / tool).c_str(), X_OK) == 0) return true;
  return false;
}

void requireTools() {
  for (const char* t : {"sbatch", "squeue"})
    if (!onPath(t))
      throw std::runtime_error(std::string("bench: ") + t +
                               " not found on PATH: --backend slurm needs Slurm's client commands "
                               "(sbatch, squeue; sacct or scontrol) where bench runs");
}

// A task list line: name, run dir, run log, then the command, separated by tabs.
struct Task {
  std::string name;
  fs::path dir, log;
};

struct Job {
  std::string id;          // the array's job id
  fs::path tasks;          // its task list
  std::vector<Task> list;  // index = array task id
};

std::vector<Task> readTasks(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("bench: cannot read the task list " + file.string());
  std::vector<Task> out;
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    Task t;
    std::string dir, log;
    if (!std::getline(ss, t.name, '\t') || !std::getline(ss, dir, '\t') || !std::getline(ss, log, '\t'))
      throw std::runtime_error("bench: " + file.string() + ": malformed line '" + line + "'");
    t.dir = dir;
    t.log = log;
    out.push_back(t);
  }
  return out;
}

fs::path stateDir(const fs::path& bench) { return bench / "slurm"; }

// The last submission recorded for this bench (jobs.txt: "JOBID TASKLIST" per line).
std::optional<Job> lastJob(const fs::path& bench) {
  std::ifstream in(stateDir(bench) / "jobs.txt");
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  if (last.empty()) return std::nullopt;
  std::istringstream ss(last);
  Job j;
  std::string tasks;
  ss >> j.id >> tasks;
  j.tasks = stateDir(bench) / tasks;
  j.list = readTasks(j.tasks);
  return j;
}

fs::path collectedMark(const fs::path& bench, const std::string& id) {
  return stateDir(bench) / ("collected-" + id);
}

struct TaskState {
  std::string state;   // PENDING, RUNNING, COMPLETING, ...
  std::string reason;  // why it is pending (Resources, Priority, ReqNodeNotAvail, ...)
};

// The array's tasks still known to squeue (pending, running, completing), by task id.
// nullopt when squeue fails for another reason than the job being gone.
std::optional<std::map<int, TaskState>> activeTasks(const Job& job, const fs::path& script) {
  const Output o = capture({"squeue", "-h", "-r", "-j", job.id, "-o", "%K|%T|%r|%o"});
  std::map<int, TaskState> active;
  if (o.rc != 0) {
    // A job that has left the controller's memory is reported as an invalid id.
    if (o.err.find("Invalid job id") != std::string::npos) return active;
    std::cerr << "bench: squeue failed (retrying): " << firstLine(o.err) << "\n";
    return std::nullopt;
  }
  std::istringstream in(o.out);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '|')) f.push_back(c);
    // A job id of another bench (ids restart with a new controller) is not ours:
    // ours runs this bench's job script (squeue shows it with its arguments).
    if (f.size() < 4 || f[3].rfind(script.string(), 0) != 0) continue;
    char* end = nullptr;
    const long idx = std::strtol(f[0].c_str(), &end, 10);
    if (end == f[0].c_str()) continue;
    active[static_cast<int>(idx)] = {f[1], f[2]};
  }
  return active;
}

// How a finished task ended: Slurm's state and exit code ("CANCELLED", "0:15").
// sacct where there is accounting, else `scontrol show job` (finished jobs stay there
// for MinJobAge), else the exit code the job script wrote.
std::pair<std::string, std::string> finalState(const fs::path& bench, const Job& job, int idx) {
  const std::string task = job.id + "_" + std::to_string(idx);
  if (onPath("sacct")) {
    const Output o = capture({"sacct", "-n", "-P", "-X", "-j", task, "-o", "State,ExitCode"});
    const std::string line = firstLine(o.out);
    const auto bar = line.find('|');
    if (o.rc == 0 && bar != std::string::npos) return {line.substr(0, bar), line.substr(bar + 1)};
  }
  if (onPath("scontrol")) {
    const Output o = capture({"scontrol", "-o", "show", "job", task});
    auto field = [&](const std::string& key) {
      const auto at = o.out.find(" " + key + "=");
      if (at == std::string::npos) return std::string();
      const auto begin = at + key.size() + 2;
      return o.out.substr(begin, o.out.find(' ', begin) - begin);
    };
    const std::string state = field("JobState");
    if (o.rc == 0 && !state.empty()) return {state, field("ExitCode")};
  }
  std::ifstream rc(stateDir(bench) / "exit" / task);
  std::string code;
  if (rc >> code) return {"ENDED", code};
  return {"state unknown", "?"};
}

// Follows an array until none of its tasks is active, reporting each task as it ends.
// Returns false when interrupted. `failed` collects the names of failed runs.
bool follow(const fs::path& bench, const Job& job, const SlurmOptions& o,
            const volatile std::sig_atomic_t& interrupted, std::map<std::string, fs::path>& failed) {
  const fs::path script = stateDir(bench) / "job.sh";
  const auto start = std::chrono::steady_clock::now();
  const std::size_t n = job.list.size();
  std::set<int> ended;
  std::map<int, std::chrono::steady_clock::time_point> settling;  // ended well, run not seen yet
  std::string last_progress;
  int squeue_failures = 0, ok = 0, bad = 0;
  for (;;) {
    const auto active = activeTasks(job, script);
    if (!active) {
      // A busy controller times out now and then; give up only when it stays away.
      if (++squeue_failures > 30) throw std::runtime_error("bench: squeue keeps failing; rerun to collect");
    } else {
      squeue_failures = 0;
      int pending = 0, running = 0;
      std::string reason;  // of the first pending task: a stuck array says why
      for (const auto& [idx, t] : *active) {
        if (t.state != "PENDING") {
          ++running;
        } else if (pending++ == 0) {
          reason = t.reason;
        }
      }
      for (std::size_t i = 0; i < n; ++i) {
        const int idx = static_cast<int>(i);
        if (active->count(idx) || ended.count(idx)) continue;
        const Task& t = job.list[i];
        // The job script gives a run its key after the run: both or it is not there yet.
        const bool complete = runComplete(t.dir.string()) && fs::exists(t.dir / kRunKeyFile);
        std::pair<std::string, std::string> end;
        if (!complete) {
          end = finalState(bench, job, idx);
          // Slurm says it went well but the run's files are not here yet: on a
          // shared filesystem another host's new files can take a while to show.
          const bool said_ok = (end.first == "COMPLETED" && end.second == "0:0") ||
                               (end.first == "ENDED" && end.second == "0");
          const auto now = std::chrono::steady_clock::now();
          if (said_ok && now - settling.try_emplace(idx, now).first->second < std::chrono::seconds(90)) {
            ++running;
            continue;
          }
        }
        settling.erase(idx);
        ended.insert(idx);
        std::cout << "bench: [" << ended.size() << "/" << n << "] " << t.name;
        if (complete) {
          ++ok;
          failed.erase(t.name);
          std::cout << " done\n";
        } else {
          ++bad;
          failed[t.name] = t.dir;
          const fs::path slurm_log = bench / "logs" / ("slurm-" + job.id + "_" + std::to_string(idx) + ".log");
          std::string why = fs::exists(t.log) ? lastLineOf(t.log) : "";
          if (why.empty()) why = lastLineOf(slurm_log);
          if (why.empty()) why = "no output (the task never started)";
          std::cout << " FAILED (" << end.first << ", exit " << end.second << "): " << why << " (log "
                    << t.log.string() << "; Slurm's log " << slurm_log.string() << ")\n";
        }
      }
      std::ostringstream p;
      p << "bench: Slurm job " << job.id << ": " << pending << " pending";
      if (pending && !reason.empty() && reason != "None") p << " (" << reason << ")";
      p << ", " << running
        << " running, " << ok << " done, " << bad << " failed";
      if (p.str() != last_progress) {
        last_progress = p.str();
        std::cout << last_progress << "\n";
      }
      std::cout << std::flush;
      if (active->empty() && settling.empty()) break;
      if (o.no_wait) return true;  // a status, not a wait
    }
    // Poll gently: every second at first, then up to every 15 s for a long sweep.
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::milliseconds(static_cast<int>(1000 * std::min(15.0, 1.0 + elapsed / 20)));
    while (std::chrono::steady_clock::now() < until) {
      if (interrupted) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  std::ofstream(collectedMark(bench, job.id)) << "";
  return true;
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
  if (!out) throw std::runtime_error("bench: cannot write " + p.string());
}

Job submit(const fs::path& bench, const std::vector<SlurmRun>& runs, const SlurmOptions& o) {
  const fs::path dir = stateDir(bench);
  fs::create_directories(dir / "exit");
  const fs::path script = dir / "job.sh";
  writeFile(script, slurmJobScript());
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec);
  // A new task list per submission: an earlier array's tasks keep reading theirs.
  int k = 1;
  while (fs::exists(dir / ("tasks-" + std::to_string(k) + ".txt"))) ++k;
  const fs::path tasks = dir / ("tasks-" + std::to_string(k) + ".txt");
  // Per submission too: an earlier array still running keeps the keys of its own config.
  const fs::path keys = dir / ("keys-" + std::to_string(k));
  fs::create_directories(keys);
  std::ostringstream list;
  for (const auto& r : runs) {
    const fs::path key = keys / (r.name + ".txt");
    writeFile(key, r.key);
    std::vector<std::string> fields = {r.name, r.dir.string(), r.log.string(), key.string()};
    fields.insert(fields.end(), r.argv.begin(), r.argv.end());
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].empty() || fields[i].find_first_of("\t\n") != std::string::npos)
        throw std::runtime_error("bench: --backend slurm cannot pass the argument '" + fields[i] +
                                 "' (empty, or with a tab or newline) to a task");
      list << (i ? "\t" : "") << fields[i];
    }
    list << "\n";
    // An old log would be taken for this attempt's if the task never starts.
    std::error_code ec;
    fs::remove(r.log, ec);
  }
  writeFile(tasks, list.str());

  std::string array = "0-" + std::to_string(runs.size() - 1);
  if (o.array_limit > 0) array += "%" + std::to_string(o.array_limit);
  std::vector<std::string> cmd = {"sbatch", "--parsable", "--job-name=explore-bench",
                                  "--array=" + array,
                                  "--output=" + (bench / "logs" / "slurm-%A_%a.log").string()};
  if (!o.partition.empty()) cmd.push_back("--partition=" + o.partition);
  if (!o.time_limit.empty()) cmd.push_back("--time=" + o.time_limit);
  cmd.insert(cmd.end(), o.args.begin(), o.args.end());
  cmd.push_back(script.string());
  cmd.push_back(tasks.string());
  const Output out = capture(cmd);
  const std::string id = firstLine(out.out).substr(0, firstLine(out.out).find(';'));
  if (out.rc != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    fs::remove(tasks);
    fs::remove_all(keys);
    const std::string why = firstLine(out.err).empty() ? firstLine(out.out) : firstLine(out.err);
    throw std::runtime_error("bench: sbatch failed (exit " + std::to_string(out.rc) + "): " + why);
  }
  std::ofstream(dir / "jobs.txt", std::ios::app) << id << " " << tasks.filename().string() << "\n";
  std::cout << "bench: submitted " << runs.size() << " run" << (runs.size() == 1 ? "" : "s")
            << " as Slurm job " << id << " (array " << array
            << (o.partition.empty() ? "" : ", partition " + o.partition) << "); Slurm's logs in "
            << (bench / "logs").string() << "/slurm-" << id << "_*.log\n"
            << std::flush;
  Job job;
  job.id = id;
  job.tasks = tasks;
  job.list = readTasks(tasks);
  return job;
}

}  // namespace

std::string slurmJobScript() {
  return R"SH(#!/bin/bash
# Generated by `explore bench --backend slurm` (rewritten at every submission).
# Array task i runs line i+1 of the task list given as $1. A line holds, separated
# by tabs: the run's name, its directory, its log, its run key file, then the
# `explore run` command. A run that ends well gets its key (RUN/run_key.txt),
# by which a later bench knows what it was made with.
# The exit code goes to exit/JOB_TASK beside the task list as well, for clusters
# where neither sacct nor scontrol can tell it afterwards.
set -u
tasks=$1
mapfile -t -s "$SLURM_ARRAY_TASK_ID" -n 1 line < "$tasks"
if [ -z "${line[0]:-}" ]; then
  echo "explore bench: no line $((SLURM_ARRAY_TASK_ID + 1)) in $tasks" >&2
  exit 2
fi
IFS=$'\t' read -r -a f <<< "${line[0]}"
task="${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}"
echo "explore bench: task $task on $(hostname): ${f[0]} (log ${f[2]})"
# The run goes in the background so that a cancel (SIGTERM to this script) reaches it
# even when it comes as the run is forked: a child that Slurm's process tracking missed
# would otherwise go on alone. The trap is set before the fork for that reason.
child=""
term=0
trap 'term=1; [ -n "$child" ] && kill -TERM "$child" 2>/dev/null' TERM
"${f[@]:4}" > "${f[2]}" 2>&1 &
child=$!
[ "$term" -eq 0 ] || kill -TERM "$child" 2>/dev/null
wait "$child"
rc=$?
# A trapped signal ends `wait` early (128 + 15): wait again for the run's own exit code.
while [ "$term" -eq 1 ] && kill -0 "$child" 2>/dev/null; do
  wait "$child"
  rc=$?
done
if [ "$rc" -eq 0 ] && [ -f "${f[1]}/summary.json" ]; then
  cp "${f[3]}" "${f[1]}/run_key.txt" || rc=1
fi
echo "$rc" > "$(dirname "$tasks")/exit/$task"
echo "explore bench: ${f[0]} ended with exit code $rc"
exit "$rc"
)SH";
}

SlurmResult runOnSlurm(const fs::path& bench, const std::vector<SlurmRun>& todo, const SlurmOptions& o,
                       const volatile std::sig_atomic_t& interrupted) {
  SlurmResult result;
  std::map<std::string, fs::path> failed;  // run name -> dir, of the tasks reported FAILED
  auto stopped = [&](const std::string& id) {
    std::cout << "bench: stopped waiting; Slurm job " << id << " goes on (scancel " << id
              << " ends it); rerun the same command to collect\n";
    result.interrupted = true;
    return result;
  };

  // An earlier call's array that nobody has collected yet: follow it first, so
  // that nothing is submitted twice and its failures are reported.
  if (const auto prev = lastJob(bench); prev && !fs::exists(collectedMark(bench, prev->id))) {
    requireTools();
    const auto active = activeTasks(*prev, stateDir(bench) / "job.sh");
    if (active && !active->empty())
      std::cout << "bench: Slurm job " << prev->id << " (submitted earlier for this bench) is still active"
                << (o.no_wait ? "" : "; waiting for it") << "\n";
    else
      std::cout << "bench: collecting Slurm job " << prev->id << " (submitted earlier for this bench)\n";
    if (!follow(bench, *prev, o, interrupted, failed)) return stopped(prev->id);
    if (!fs::exists(collectedMark(bench, prev->id))) return result;  // --no-wait: still active
  }

  std::vector<SlurmRun> left;
  for (const auto& r : todo)  // an earlier array may have made some of them, maybe otherwise
    if (!runComplete(r.dir.string()) || !runKeyMismatch(r.dir.string(), r.key).empty()) left.push_back(r);
  if (!left.empty()) {
    requireTools();
    if (left.size() < todo.size())
      std::cout << "bench: " << left.size() << " of the " << todo.size() << " runs to do are left\n";
    const Job job = submit(bench, left, o);
    if (o.no_wait) {
      std::cout << "bench: not waiting (--no-wait); rerun the same command to collect "
                   "(complete runs are kept, failed ones submitted again)\n";
      return result;
    }
    if (!follow(bench, job, o, interrupted, failed)) return stopped(job.id);
  }
  result.collected = true;
  // Failed unless made good by a resubmission: complete *and* keyed, as the tables count
  // it. A process that escaped its cancelled task (proctrack/linuxproc can lose a child
  // forked as the signal came) may still finish the run, but without the job script's key.
  for (const auto& [name, dir] : failed)
    if (!runComplete(dir.string()) || !fs::exists(dir / kRunKeyFile)) ++result.failed;
  return result;
}

}  // namespace explore::cli
