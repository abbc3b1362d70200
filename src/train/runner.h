// `forage run`: every (cell, seed) of a suite, trained and evaluated, `jobs` at a time,
// each run's results written atomically under out/<cell>/seed-<k>/.
#pragma once

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "config/config.h"
#include "suite/loader.h"

namespace forage {

struct RunRequest {
  const Suite* suite = nullptr;
  const Cell* cell = nullptr;
  std::int64_t seed = 0;
  std::string dir;  // where its results go
  std::string id;   // CELL/seed-K, or SUITE/CELL/seed-K when several suites share a root
};

// What a run says while it works (train/progress.h).
enum class Progress { kOff, kLines, kTerminal };

struct RunnerOptions {
  std::string out_dir;
  // Results under out_dir/<suite>/<cell>/seed-<k> instead of out_dir/<cell>/seed-<k>.
  bool per_suite = false;
  int jobs = 2;
  std::vector<std::string> only;    // run ids; empty means all
  std::vector<std::int64_t> seeds;  // only the runs of these seeds; empty means all
  Progress progress = Progress::kLines;
  bool force = false;           // replace run directories that hold another config's results
  std::int64_t max_memory = 0;  // bytes the runs at once may take; 0: the machine's available
};

// The memory this machine has available now (MemAvailable of /proc/meminfo), in bytes.
std::int64_t AvailableMemory();
std::int64_t TotalMemory();  // the machine's memory (MemTotal); 0 when unknown

// The runs of the suites, cells in order, seeds in order.
std::vector<RunRequest> ExpandRuns(const std::vector<const Suite*>& suites,
                                   const RunnerOptions& options);
inline std::vector<RunRequest> ExpandRuns(const Suite& suite, const RunnerOptions& options) {
  return ExpandRuns(std::vector<const Suite*>{&suite}, options);
}

// sha256 of the resolved config of one run (its seed included).
std::string ConfigSha256(const Config& config, std::int64_t seed);

// True when run.dir holds complete results for the same resolved config: the manifest
// parses, its status is complete, every file it lists has its size and sha256
// (results/run_dir.h), and its config_sha256 is this run's.
bool RunComplete(const RunRequest& run);

// SIGINT, SIGTERM and SIGHUP: the handler records the signal (async-signal-safe); runs in flight
// stop at their next episode and remove their temporary directories, runs not started
// are not started, and RunSuites says which runs were complete and which interrupted.
void RequestStop(int signal);
int StopSignal();                    // 0 while no stop was requested
const char* SignalName(int signal);  // "SIGINT", "SIGTERM", "SIGHUP" or "a signal"

// Trains and evaluates one run and writes its files; returns its evaluation wins, and
// calls ON_EPISODE after every episode. Its temporary directory exists from the start
// (forage status sees the run in progress; an unwritable output fails before the first
// episode). Throws OutputError, and RunInterrupted on a stop request.
struct RunInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};
int ExecuteRun(const RunRequest& run, const std::function<void()>& on_episode = {});

// Runs every requested run that is not already complete, longest first. A run whose
// resolved config equals another's runs once; the other gets a copy of its results.
// Returns the number of runs that failed (their errors are printed to stderr).
int RunSuites(const std::vector<const Suite*>& suites, const RunnerOptions& options);
inline int RunSuite(const Suite& suite, const RunnerOptions& options) {
  return RunSuites({&suite}, options);
}

}  // namespace forage
