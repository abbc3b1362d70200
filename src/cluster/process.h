// Processes as `forage submit` and `forage status` see them: running a command (sbatch)
// and collecting its output, where the running forage binary is, and whether a pid is a
// live forage process. The only file of src/cluster that spawns or signals anything.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace forage {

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

// The live check of StatusOptions::pid_alive's default: the pid exists here and its
// command is a forage binary.
bool ForagePidAlive(std::int64_t pid);

}  // namespace forage
