// How a run directory comes into being: every file is written into a hidden temporary
// directory named after its process and host, and the directory is renamed into place
// once complete, so an interrupted run leaves nothing that looks like a result.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace forage::results {

// This host's short name (before the first '.'): temporary directories carry it, so a run
// on a shared file system never clears another node's live one.
std::string ThisHost();

// The temporary directory of a run in progress beside FINAL_DIR:
// .<name>.tmp-<pid>@<host>, hidden and never taken for results.
std::string TempDirFor(const std::string& final_dir);

// A temporary directory's name taken apart; nullopt for any other name.
struct TempDir {
  std::string run_name;  // seed-K
  std::int64_t pid = 0;
  std::string host;  // "" in names written before hosts were recorded
};
std::optional<TempDir> ParseTempDir(const std::string& name);

// Writes FILES (name, content) into TempDirFor(final_dir) and renames it to FINAL_DIR,
// replacing what was there (the caller has decided it may). Throws OutputError; on
// failure nothing is left behind.
void PublishRun(const std::string& final_dir,
                const std::vector<std::pair<std::string, std::string>>& files);

// Removes the temporary directories of FINAL_DIR's run left by processes of this host
// that are gone (another host's are left to it; a live process's are its own).
void ClearStaleTemps(const std::string& final_dir);

}  // namespace forage::results
