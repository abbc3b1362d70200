// What a `forage run` will do before it does it: which runs execute, which are copies of
// another run with the same resolved config, which are refused (a directory forage did
// not write, another config's results, no room to write, not enough memory), and in
// what order and how many at once they run.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "train/runner.h"

namespace forage {

struct Plan {
  std::vector<RunRequest> runs;  // to execute, longest first
  // Runs to copy once runs[index] is complete.
  std::vector<std::pair<std::size_t, RunRequest>> copies;
  int refused = 0;  // refused runs and copies, and copies that failed (said on stderr)
  int jobs = 1;     // at once: --jobs, fewer when memory is short
};

Plan MakePlan(const std::vector<const Suite*>& suites, const RunnerOptions& options);

// Writes TO's results as a copy of FROM's (complete) run: the same files, and a manifest
// naming TO's suite and cell and the run it is the same as.
void CopyRun(const RunRequest& from, const RunRequest& to);

}  // namespace forage
