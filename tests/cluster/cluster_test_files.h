// What the src/cluster tests share: a scratch directory, files and executables written
// into it, and the submit options and planned runs most cases start from.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cluster/batch_script.h"

namespace forage::cluster_test {

// A fresh directory under the system's temporary one, removed with everything in it.
struct ScratchDir {
  std::filesystem::path path;
  ScratchDir() {
    static int counter = 0;
    path = std::filesystem::temp_directory_path() /
           ("forage-slurm-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

// Writes `text` to `path`, creating its directory.
inline void Write(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

// Writes a script its owner may run.
inline void WriteExecutable(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  Write(path, text);
  fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
}

inline std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// The values of "#SBATCH --key=value" lines.
inline std::vector<std::string> SbatchValues(const std::string& script, const std::string& key) {
  std::vector<std::string> out;
  for (const std::string& line : Lines(script)) {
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

inline std::vector<std::string> Flatten(const std::vector<std::vector<std::string>>& tasks) {
  std::vector<std::string> out;
  for (const auto& t : tasks) out.insert(out.end(), t.begin(), t.end());
  return out;
}

inline SubmitOptions Options(const std::string& out_dir) {
  SubmitOptions o;
  o.forage_binary = "/opt/forage/bin/forage";
  o.suite_path = "/home/me/suites/quick.toml";
  o.out_dir = out_dir;
  o.suite_name = "quick";
  return o;
}

}  // namespace forage::cluster_test
