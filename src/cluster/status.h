// `forage status`: the state of every run of a results directory (done, running,
// interrupted, failed, damaged, missing), read from the directory alone: its run
// directories (through results/), the temporary directories of runs in progress
// (results/publish.h names them), and the scripts and task logs under .slurm/.
// Needs no Slurm accounting, so it works the same on a laptop and on a login node.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace forage {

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
  bool needs_models = false;  // its cell sets run.save_models: done only with model files
};

struct StatusOptions {
  // The suite's runs: then exactly these are reported, and a manifest of another config
  // does not count as done. Without it (nullopt), the runs found in the directory: its
  // results, temporary directories, and the runs named in its .slurm scripts and logs.
  std::optional<std::vector<ExpectedRun>> expected;
  // Whether a pid is a live forage process on this host. Default: ForagePidAlive.
  std::function<bool(std::int64_t pid)> pid_alive;
  // This host's short name, to tell whose pids can be checked. Default: results::ThisHost.
  std::string host;
};

// Classifies every run of out_dir:
//   done        complete (results/run_dir.h InspectRun), with the expected config and,
//               when the suite asks for them, model files (as forage run decides);
//   running     a process holds the run's lock (results/publish.h RunLock); without a
//               lock file, a .seed-<k>.tmp-<pid>[@host] directory whose pid is alive here
//               (or of another host, whose task has not ended), or the log of
//               the task holding it has started and not ended (on another host, or its
//               shell still alive here);
//   failed      forage run recorded its failure beside it (.seed-<k>.failed), or the
//               task's log under .slurm/ has "forage: run <id> failed:", or the task
//               ended with a non-zero code or was cancelled (a time limit) without it;
//   interrupted a temporary directory whose run's lock no one holds, or of a process
//               that is gone, or a started task whose process is gone;
//   damaged     its manifest.json is there but does not parse, is not complete, or a file
//               it lists is missing or has another size or sha256 (forage run reruns it);
//   missing     expected (by the suite, or by a submitted script) and none of the above.
// Reads only the directory (no squeue: accounting may not exist).
std::vector<RunStatus> ScanStatus(const std::string& out_dir, const StatusOptions& options);

// The table (run, state, detail) and a closing summary line
// "N runs: a done, b running, c interrupted, d failed, e damaged, f missing".
std::string StatusTable(const std::vector<RunStatus>& runs);

}  // namespace forage
