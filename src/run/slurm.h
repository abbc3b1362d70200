// `forage submit` and `forage status`: a suite as one Slurm job array whose tasks run
// `forage run SUITE --out DIR --jobs 1 --only ID ...` (the code path of a local run), and
// the state of every run read from a results directory alone.
//
// Torch-free: the runner's facts (which runs a suite has, which are complete, how long
// each takes, the config sha of each) come in as plain data from main.cc, so this builds
// into forage_sim and is tested in forage_tests_sim.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace forage {

// ---- submit ----------------------------------------------------------------------

// One run of a suite as `forage submit` sees it.
struct PlannedRun {
  std::string id;         // CELL/seed-K, as `forage run --only` takes it
  double estimate_s = 0;  // EstimateRunSeconds of its config
  bool complete = false;  // RunComplete: results for the same config exist
};

// Runs estimated under this are "tiny": by default several share one array task, up to
// this many estimated seconds per task, so that Slurm's per-task overhead stays small.
inline constexpr double kTaskTargetSeconds = 60;

// The array tasks: the ids of the runs that are not complete, in suite order. With
// runs_per_task K > 0, K runs per task (the last may have fewer). With 0, every run
// estimated at kTaskTargetSeconds or more is alone in its task and consecutive shorter
// ones are packed together while their estimates add up to at most kTaskTargetSeconds.
std::vector<std::vector<std::string>> GroupRuns(const std::vector<PlannedRun>& runs,
                                                int runs_per_task);

struct SubmitOptions {
  std::string forage_binary;  // absolute path of the forage the tasks run
  std::string suite_path;     // absolute
  std::string out_dir;        // absolute
  std::string suite_name;     // for the job's name
  std::string partition;      // empty: the cluster's default
  std::string time;           // Slurm time limit per task; empty: the partition's default
  int array_limit = 0;        // at most this many tasks at once (%N); 0: no limit
  int runs_per_task = 0;      // 0: chosen by GroupRuns
};

// The batch script of a job array with one task per element of `tasks`. Every path in
// it is taken as given (pass absolute ones). Throws std::invalid_argument on an empty
// task list or a partition/time that would break the script.
std::string BatchScript(const std::vector<std::vector<std::string>>& tasks,
                        const SubmitOptions& options);

// The run ids of each task of a script written by BatchScript, in task order; empty
// when the text is not such a script.
std::vector<std::vector<std::string>> ScriptTasks(const std::string& script);

// `path` made absolute and normal, without a trailing '/'.
std::string AbsolutePath(const std::string& path);

// The absolute path of the running executable (/proc/self/exe), else argv0 made absolute.
std::string SelfExecutable(const char* argv0);

// What running a command gave.
struct CommandResult {
  bool started = false;  // false: not found or not executable (error says why)
  int exit_code = -1;    // 128 + signal when killed by one
  std::string out, err;
  std::string error;
};

// Runs argv[0] (searched on PATH when it has no '/') with the arguments, stdin from
// /dev/null, and collects stdout and stderr.
CommandResult RunCommand(const std::vector<std::string>& argv);

// Submits `script_path` with `<sbatch> --parsable`, returns the job id. Throws
// std::runtime_error with a message a person can act on: sbatch not found, sbatch
// failed (its exit code and stderr), or output that is not a job id.
std::string Sbatch(const std::string& script_path, const std::string& sbatch = "sbatch");

// `forage submit`: groups the runs that are not complete, writes the script atomically
// to out_dir/.slurm/<suite>-<time>.sbatch, and submits it (unless dry_run: then the
// script goes to stdout and nothing is written). Prints what it did and how to follow
// the job; `status_command` is how a user types `forage status` ("build/forage").
// Returns the exit code: 0 also when nothing is left to run. Errors go to stderr.
int SubmitCommand(const std::vector<PlannedRun>& runs, const SubmitOptions& options,
                  bool dry_run, const std::string& forage_command,
                  const std::string& sbatch = "sbatch");

// ---- status ----------------------------------------------------------------------

enum class RunState { kDone, kRunning, kInterrupted, kFailed, kMissing, kDamaged };
const char* RunStateName(RunState s);

struct RunStatus {
  std::string id;
  RunState state = RunState::kMissing;
  std::string detail;  // why: the pid, the task and host, the error, ...
};

// A run the suite expects, and the sha of its resolved config (ConfigSha256).
struct ExpectedRun {
  std::string id;
  std::string config_sha256;
};

struct StatusOptions {
  // The suite's runs: then exactly these are reported, and a manifest of another config
  // does not count as done. Without it (nullopt), the runs found in the directory: its
  // results, temporary directories, and the runs named in its .slurm scripts and logs.
  std::optional<std::vector<ExpectedRun>> expected;
  // Whether a pid is a live forage process on this host. Default: /proc.
  std::function<bool(std::int64_t pid)> pid_alive;
  // This host's short name, to tell whose pids can be checked. Default: gethostname.
  std::string host;
};

// Classifies every run of out_dir:
//   done        complete (results/run_dir.h InspectRun), with the expected config;
//   running     a .seed-<k>.tmp-<pid>[@host] directory whose pid is alive here (or of
//               another host, whose task has not ended), or the log of
//               the task holding it has started and not ended (on another host, or its
//               shell still alive here);
//   failed      the task's log under .slurm/ has "forage: run <id> failed:", or the task
//               ended with a non-zero code or was cancelled (a time limit) without it;
//   interrupted a temporary directory or a started task whose process is gone;
//   damaged     its manifest.json is there but does not parse, is not complete, or a file
//               it lists is missing or has another size or sha256 (forage run reruns it);
//   missing     expected (by the suite, or by a submitted script) and none of the above.
// Reads only the directory (no squeue: accounting may not exist).
std::vector<RunStatus> ScanStatus(const std::string& out_dir, const StatusOptions& options);

// The table (run, state, detail) and a closing summary line
// "N runs: a done, b running, c interrupted, d failed, e damaged, f missing".
std::string StatusTable(const std::vector<RunStatus>& runs);

// The live check of StatusOptions::pid_alive's default: the pid exists here and its
// command is a forage binary.
bool ForagePidAlive(std::int64_t pid);

}  // namespace forage
