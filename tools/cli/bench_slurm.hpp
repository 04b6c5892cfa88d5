#pragma once
// explore bench --backend slurm: the runs as one Slurm job array. Slurm places the
// tasks (and retries what it can); this writes the job script and the task list,
// submits with sbatch, follows the array with squeue and reads each finished task's
// state from sacct, or `scontrol show job` where there is no accounting.
//
// Files under BENCH/slurm/: job.sh (array task i runs line i+1 of a task list),
// tasks-K.txt (the task list of the K-th submission), keys-K/RUN.txt (the run keys
// of its runs, copied into each run that ends well), jobs.txt (one line per
// submission: job id and task list), exit/JOB_TASK (each task's exit code, written
// by the job script). Slurm's own output of a task goes to BENCH/logs/slurm-JOB_TASK.log,
// the run's output to BENCH/logs/RUN.log as with the local backend.
#include <csignal>
#include <filesystem>
#include <string>
#include <vector>

namespace explore::cli {

struct SlurmOptions {
  std::string partition;          // --partition
  std::string time_limit;         // --time-limit, in sbatch's --time format
  std::vector<std::string> args;  // --slurm-arg: given to sbatch as they are
  int array_limit = 0;            // --array-limit: tasks running at a time (0: no limit)
  bool no_wait = false;           // --no-wait: submit and return
};

// One run of the bench; all paths absolute (the nodes see the same paths).
struct SlurmRun {
  std::string name;
  std::filesystem::path dir, log;
  std::vector<std::string> argv;  // the `explore run` command
  std::string key;                // its run_key.txt: the job script puts it into the run once it is complete
};

struct SlurmResult {
  bool collected = false;    // the array is over: the tables can be written
  bool interrupted = false;  // stopped waiting at a signal (the array goes on)
  int failed = 0;            // tasks that ended without a complete run
};

// Runs `todo` (the runs not yet complete with their key) through Slurm from the bench directory
// `bench`. When an array an earlier call submitted for this bench is still active,
// it is waited for instead (nothing is submitted twice); its tasks that failed
// are submitted again by the next call. Throws std::runtime_error (one line) when
// Slurm's commands are missing or sbatch refuses the job.
SlurmResult runOnSlurm(const std::filesystem::path& bench, const std::vector<SlurmRun>& todo,
                       const SlurmOptions& options, const volatile std::sig_atomic_t& interrupted);

// The job script that maps SLURM_ARRAY_TASK_ID to a line of the task list given as $1.
std::string slurmJobScript();

}  // namespace explore::cli
