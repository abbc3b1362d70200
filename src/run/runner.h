// `forage run`: every (cell, seed) of a suite, trained and evaluated, `jobs` at a time,
// each run's results written atomically under out/<cell>/seed-<k>/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "suite/loader.h"

namespace forage {

struct RunRequest {
  const Suite* suite = nullptr;
  const Cell* cell = nullptr;
  std::int64_t seed = 0;
  std::string id() const { return cell->name + "/seed-" + std::to_string(seed); }
};

struct RunnerOptions {
  std::string out_dir;
  int jobs = 2;
  std::vector<std::string> only;  // run ids; empty means all
  bool progress = false;          // a progress line on stderr
};

// The runs a suite expands to, cells in order, seeds in order.
std::vector<RunRequest> ExpandRuns(const Suite& suite);

// sha256 of the resolved config of one run (its seed included).
std::string ConfigSha256(const Config& config, std::int64_t seed);

// True when out/<run id>/ holds complete results for the same resolved config.
bool RunComplete(const std::string& out_dir, const RunRequest& run);

// Trains and evaluates one run and writes its files. Throws OutputError.
void ExecuteRun(const RunRequest& run, const std::string& out_dir);

// Runs every requested run that is not already complete. Returns the number of runs that
// failed (their errors are printed to stderr).
int RunSuite(const Suite& suite, const RunnerOptions& options);

}  // namespace forage
