// The batch script of `forage submit`: which runs go into which array task, the script
// of one Slurm job array whose tasks run `forage run SUITE --out DIR --jobs 1 --only ID
// ...` (the code path of a local run), and reading the tasks back out of such a script.
// The script's format lives here alone: submit writes it, status reads its tasks back
// (and parses the "forage-task:" lines it makes each task print, in status.cc).
//
// Torch-free: the runner's facts (which runs a suite has, which are complete, how long
// each takes) come in as plain data from main.cc.
#pragma once

#include <string>
#include <vector>

namespace forage {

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

// Where the scripts of out_dir and the logs of their tasks go: out_dir/.slurm.
std::string SlurmDir(const std::string& out_dir);

// The run ids of each task of a script written by BatchScript, in task order; empty
// when the text is not such a script.
std::vector<std::vector<std::string>> ScriptTasks(const std::string& script);

}  // namespace forage
