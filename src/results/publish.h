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

// The entries of DIR that LISTED does not name (the files forage's record there lists,
// the record among them), the first few comma-separated, or "" when there are none.
// forage replaces a directory only when it holds nothing else: it never deletes a file
// it did not write.
std::string UnlistedEntries(const std::string& dir, const std::vector<std::string>& listed);

// The lock file of FINAL_DIR's run: .<seed-K>.lock beside it (hidden, never results).
std::string LockPathFor(const std::string& final_dir);

// An exclusive lock on one run (an open-file-description lock on its lock file), held
// while the run is made, so two runners (processes, threads, or nodes sharing the
// directory) never make one run at once. The holder removes the lock file as it lets go;
// a lock taken on a file no longer at its path is taken again, so two never hold it.
class RunLock {
 public:
  // Takes the lock, creating the cell directory if need be; held() is false when another
  // holder has it. Throws OutputError when the lock file cannot be made or locked.
  explicit RunLock(const std::string& final_dir);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  bool held() const { return fd_ >= 0; }

 private:
  std::string path_;
  int fd_ = -1;
};

enum class LockState { kNone, kFree, kHeld };
// Whether FINAL_DIR's run has a lock file and whether someone holds it (tested, not taken).
LockState RunLockState(const std::string& final_dir);

// A run that failed says so beside its directory (.<seed-K>.failed, hidden, one line: the
// error), so that forage status reports it as failed rather than missing; best effort (a
// full disk may refuse even that line). Cleared when the run completes.
void RecordFailure(const std::string& final_dir, const std::string& message);
void ClearFailure(const std::string& final_dir);
// The recorded failure of FINAL_DIR's run, or "" when there is none.
std::string RecordedFailure(const std::string& final_dir);

// Removes every temporary directory of FINAL_DIR's run, whatever its pid and host: called
// with the run's lock held, when none of them can be a live runner's.
void ClearTemps(const std::string& final_dir);

// Removes the temporary directories of FINAL_DIR's run left by processes of this host
// that are gone (another host's are left to it; a live process's are its own).
void ClearStaleTemps(const std::string& final_dir);

}  // namespace forage::results
