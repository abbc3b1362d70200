// What the src/cluster tests share beyond tests/support/test_files.h (temporary
// directories, files, lines): the #SBATCH values of a script, and the submit options and
// planned runs most cases start from.
#pragma once

#include <string>
#include <vector>

#include "cluster/batch_script.h"
#include "support/test_files.h"

namespace forage::cluster_test {

// The values of "#SBATCH --key=value" lines.
inline std::vector<std::string> SbatchValues(const std::string& script, const std::string& key) {
  std::vector<std::string> out;
  for (const std::string& line : testing::Lines(script)) {
    const std::string prefix = "#SBATCH --" + key + "=";
    if (line.rfind(prefix, 0) == 0) out.push_back(line.substr(prefix.size()));
  }
  return out;
}

// Runs with these ids, each estimated at `estimate_s`, none complete.
inline std::vector<PlannedRun> Runs(const std::vector<std::string>& ids, double estimate_s) {
  std::vector<PlannedRun> runs;
  for (const auto& id : ids) runs.push_back({id, estimate_s, false});
  return runs;
}

// The run ids of all the tasks, task after task.
inline std::vector<std::string> Flatten(const std::vector<std::vector<std::string>>& tasks) {
  std::vector<std::string> out;
  for (const auto& t : tasks) out.insert(out.end(), t.begin(), t.end());
  return out;
}

// Options that submit the quick suite into `out_dir`.
inline SubmitOptions Options(const std::string& out_dir) {
  SubmitOptions o;
  o.forage_binary = "/opt/forage/bin/forage";
  o.suite_path = "/home/me/suites/quick.toml";
  o.out_dir = out_dir;
  o.suite_name = "quick";
  return o;
}

}  // namespace forage::cluster_test
