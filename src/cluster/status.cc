// The scan of a results directory and the task-log parsing behind `forage status`.
// See status.h.
#include "cluster/status.h"

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>
#include <utility>

#include "cluster/batch_script.h"
#include "cluster/process.h"
#include "cluster/text.h"
#include "core/files.h"
#include "results/publish.h"
#include "results/run_dir.h"
#include "results/schema.h"

namespace forage {
namespace fs = std::filesystem;

const char* RunStateName(RunState s) {
  // clang-format off
  switch (s) {
    case RunState::kDone: return "done";
    case RunState::kRunning: return "running";
    case RunState::kInterrupted: return "interrupted";
    case RunState::kFailed: return "failed";
    case RunState::kMissing: return "missing";
    case RunState::kDamaged: return "damaged";
  }
  // clang-format on
  return "?";
}

namespace {

// What the log of one array task says.
struct TaskLog {
  std::string file;
  std::string job;  // JOB_TASK
  std::string host;
  std::int64_t pid = 0;
  bool started = false, ended = false;
  int rc = 0;
  std::string cancelled;                      // Slurm's "*** JOB ... CANCELLED ... ***"
  std::map<std::string, std::string> failed;  // run id -> error
  std::vector<std::string> runs;
};

// The value of " key=value" in a "forage-task:" line; "" when absent.
std::string Field(const std::string& line, const std::string& key) {
  const size_t at = line.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const size_t start = at + key.size() + 2;
  const size_t end = line.find(' ', start);
  return line.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

// The log `text` of a task (named `file` in details), as BatchScript's tasks and
// `forage run` write it.
TaskLog ParseTaskLog(const std::string& file, const std::string& text) {
  TaskLog t;
  t.file = file;
  for (std::string line : cluster::SplitLines(text)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // The runner's progress line uses \r; the message follows the last one.
    const size_t cr = line.rfind('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.rfind("forage-task: start ", 0) == 0) {
      t.started = true;
      t.job = Field(line, "job");
      t.host = Field(line, "host");
      t.pid = std::atoll(Field(line, "pid").c_str());
    } else if (line.rfind("forage-task: run ", 0) == 0) {
      t.runs.push_back(line.substr(17));
    } else if (line.rfind("forage-task: end ", 0) == 0) {
      t.ended = true;
      t.rc = std::atoi(Field(line, "rc").c_str());
    } else if (line.rfind("forage: run ", 0) == 0) {
      const size_t at = line.find(" failed: ");
      if (at != std::string::npos) {
        t.failed[line.substr(12, at - 12)] = line.substr(at + 9);
      } else if (line.size() > 19 && line.compare(line.size() - 7, 7, " failed") == 0) {
        t.failed[line.substr(12, line.size() - 19)] = "failed";
      }
    } else if (line.find("***") != std::string::npos &&
               line.find("CANCELLED") != std::string::npos) {
      const size_t a = line.find("***");
      const size_t b = line.rfind("***");
      t.cancelled = cluster::Trim(b > a ? line.substr(a + 3, b - a - 3) : line);
    }
  }
  return t;
}

// "123_4.out" -> (123, 4); others sort after, by name.
std::pair<long long, long long> LogOrder(const std::string& name) {
  static const std::regex kLog(R"(([0-9]+)_([0-9]+)\.out)");
  std::smatch m;
  if (std::regex_match(name, m, kLog)) return {std::stoll(m[1]), std::stoll(m[2])};
  return {LLONG_MAX, LLONG_MAX};
}

// What the directory says of one run.
struct Found {
  bool has_dir = false;
  results::RunCheck check;                              // the run directory, read through results/
  std::vector<std::int64_t> tmp_pids;                   // this host's temporary directories
  std::string tmp_elsewhere;                            // the host of another node's one
  results::LockState lock = results::LockState::kNone;  // its lock file (results/publish.h)
  std::string failure;       // what forage run recorded when the run failed here, or ""
  int task = -1;             // the latest log naming it
  std::string submitted_in;  // the latest script naming it, and its job id
};

// Results and temporary directories: <cell>/seed-<k> or <suite>/<cell>/seed-<k>, and
// .seed-<k>.tmp-<pid>[@host] beside them (results::ParseTempDir).
void ScanRunDirs(const std::string& out_dir, const std::string& host,
                 std::map<std::string, Found>& found) {
  static const std::regex kSeedDir(R"(seed-[0-9]+)");
  std::error_code ec;
  if (!fs::is_directory(out_dir, ec)) return;
  fs::recursive_directory_iterator it(out_dir, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string name = p.filename().string();
    std::error_code e2;
    if (!it->is_directory(e2)) continue;
    const fs::path rel = p.lexically_relative(out_dir);
    const std::optional<results::TempDir> temp = results::ParseTempDir(name);
    if (std::regex_match(name, kSeedDir)) {
      it.disable_recursion_pending();
      Found& f = found[rel.generic_string()];
      f.has_dir = true;
      f.check = results::InspectRun(p.string());
    } else if (temp && std::regex_match(temp->run_name, kSeedDir)) {
      it.disable_recursion_pending();
      const std::string id = (rel.parent_path() / temp->run_name).generic_string();
      if (!temp->host.empty() && temp->host != host) {
        found[id].tmp_elsewhere = temp->host;  // another node's: its pid means nothing here
      } else {
        found[id].tmp_pids.push_back(temp->pid);
      }
    } else if (name[0] == '.' || it.depth() >= 2) {
      it.disable_recursion_pending();  // .slurm, other hidden ones, and deeper than suite/cell
    }
  }
}

// What was submitted (scripts, oldest first) and what the tasks said (logs, by job):
// notes in `found` which script and which task last named each run, and returns the
// task logs (Found::task indexes them).
std::vector<TaskLog> ScanSlurmDir(const std::string& out_dir, std::map<std::string, Found>& found) {
  std::vector<TaskLog> tasks;
  std::error_code ec;
  const std::string slurm_dir = SlurmDir(out_dir);
  if (!fs::is_directory(slurm_dir, ec)) return tasks;
  std::vector<fs::path> scripts, logs;
  for (const auto& e : fs::directory_iterator(slurm_dir, ec)) {
    if (e.path().extension() == ".sbatch") scripts.push_back(e.path());
    if (e.path().extension() == ".out") logs.push_back(e.path());
  }
  std::sort(scripts.begin(), scripts.end(), [](const fs::path& a, const fs::path& b) {
    std::error_code e;
    const auto ta = fs::last_write_time(a, e), tb = fs::last_write_time(b, e);
    return ta != tb ? ta < tb : a < b;
  });
  for (const fs::path& s : scripts) {
    std::string text, job;
    try {
      text = ReadFile(s.string());
      fs::path jobid = s;
      jobid.replace_extension(".jobid");
      if (fs::exists(jobid, ec)) job = cluster::Trim(ReadFile(jobid.string()));
    } catch (const OutputError&) {
      continue;
    }
    const std::string where = s.filename().string() +
                              (job.empty() ? " (no job id: sbatch failed?)" : " (job " + job + ")");
    for (const auto& t : ScriptTasks(text)) {
      for (const std::string& id : t) found[id].submitted_in = where;
    }
  }
  std::sort(logs.begin(), logs.end(), [](const fs::path& a, const fs::path& b) {
    const auto oa = LogOrder(a.filename().string()), ob = LogOrder(b.filename().string());
    return oa != ob ? oa < ob : a < b;
  });
  for (const fs::path& l : logs) {
    std::string text;
    try {
      text = ReadFile(l.string());
    } catch (const OutputError&) {
      continue;
    }
    TaskLog t = ParseTaskLog(".slurm/" + l.filename().string(), text);
    if (t.job.empty()) t.job = l.stem().string();
    const int index = static_cast<int>(tasks.size());
    for (const std::string& id : t.runs) found[id].task = index;
    for (const auto& [id, why] : t.failed) found[id].task = index;
    tasks.push_back(std::move(t));
  }
  return tasks;
}

// The state of run `id` from what was found of it; `sha` is the expected config's ("":
// any). Temporary directories come first, then the task's log, then the run directory.
// Whether a complete run's manifest lists a model file.
bool HasModelFiles(const results::RunCheck& check) {
  for (const results::FileEntry& e : check.manifest->files) {
    if (results::IsModelFile(e.name)) return true;
  }
  return false;
}

RunStatus Classify(const ExpectedRun& want, const Found& f, const std::vector<TaskLog>& tasks,
                   const std::string& host, const std::function<bool(std::int64_t)>& alive) {
  const std::string& id = want.id;
  RunStatus s;
  s.id = id;
  std::string note;
  if (f.check.state == results::RunState::kComplete) {
    const bool config_ok =
        want.config_sha256.empty() || f.check.manifest->config_sha256 == want.config_sha256;
    if (config_ok && (!want.needs_models || HasModelFiles(f.check))) {
      s.state = RunState::kDone;
      return s;
    }
    note =
        config_ok ? "no model files (its suite sets run.save_models)" : "results of another config";
  } else if (f.check.state == results::RunState::kDamaged) {
    note = "damaged: " + f.check.problem;
  } else if (f.has_dir) {
    note = "no manifest.json";
  }
  const TaskLog* task = f.task >= 0 ? &tasks[f.task] : nullptr;
  auto set = [&](RunState state, std::string detail) {
    s.state = state;
    s.detail = std::move(detail);
  };
  // A lock that no one holds says that the runner that took it is gone, whatever pids
  // and hosts its temporary directories name; without a lock file, only a live forage
  // process of this host (one older than the locks) still counts as running.
  const bool unlocked = f.lock == results::LockState::kFree;
  std::int64_t live_pid = 0;
  for (std::int64_t pid : f.tmp_pids) {
    if (alive(pid)) live_pid = pid;
  }
  if (f.lock == results::LockState::kHeld) {
    set(RunState::kRunning, "a forage process holds its lock (writing results)");
  } else if (live_pid && !unlocked) {
    set(RunState::kRunning,
        "pid " + std::to_string(live_pid) + " on " + host + " (writing results)");
  } else if (!f.failure.empty() && !(task && task->started && !task->ended)) {
    set(RunState::kFailed, "forage run: " + f.failure);
  } else if (task && task->failed.count(id)) {
    set(RunState::kFailed, task->failed.at(id) + " (" + task->file + ")");
  } else if (task && !task->cancelled.empty()) {
    set(RunState::kFailed, "task " + task->job + ": " + task->cancelled + " (" + task->file + ")");
  } else if (task && task->ended && task->rc != 0) {
    set(RunState::kFailed, "task " + task->job + " exited with code " + std::to_string(task->rc) +
                               " (" + task->file + ")");
  } else if (task && task->started && !task->ended) {
    if (task->host == host && task->pid > 0 && !alive(task->pid)) {
      set(RunState::kInterrupted,
          "task " + task->job + " on " + host + " is gone without ending (" + task->file + ")");
    } else {
      set(RunState::kRunning, "task " + task->job + " on " +
                                  (task->host.empty() ? "?" : task->host) + " (" + task->file +
                                  ")");
    }
  } else if (!f.tmp_elsewhere.empty() || (unlocked && !f.tmp_pids.empty())) {
    // Another node's runner holds the lock on a shared file system while it works.
    set(RunState::kInterrupted, "a temporary directory" +
                                    (f.tmp_elsewhere.empty() ? "" : " of " + f.tmp_elsewhere) +
                                    " is left and no process holds the run's lock (forage "
                                    "run clears it)");
  } else if (!f.tmp_pids.empty()) {
    set(RunState::kInterrupted, "pid " + std::to_string(f.tmp_pids.back()) + " left .seed-*.tmp-" +
                                    std::to_string(f.tmp_pids.back()) + " and is not running on " +
                                    host);
  } else {
    std::string detail = note;
    if (task && task->ended) {
      detail += (detail.empty() ? "" : "; ") + std::string("task ") + task->job +
                " ended without its results (" + task->file + ")";
    } else if (!f.submitted_in.empty()) {
      detail +=
          (detail.empty() ? "" : "; ") + std::string("in ") + f.submitted_in + ", not started";
    }
    set(f.check.state == results::RunState::kDamaged ? RunState::kDamaged : RunState::kMissing,
        detail);
  }
  return s;
}

}  // namespace

std::vector<RunStatus> ScanStatus(const std::string& out_dir, const StatusOptions& options) {
  const std::string host = options.host.empty() ? results::ThisHost() : options.host;
  const auto alive = options.pid_alive ? options.pid_alive : ForagePidAlive;
  std::map<std::string, Found> found;
  ScanRunDirs(out_dir, host, found);
  const std::vector<TaskLog> tasks = ScanSlurmDir(out_dir, found);

  // The runs to report.
  std::vector<ExpectedRun> ids;
  if (options.expected) {
    ids = *options.expected;
  } else {
    for (const auto& [id, f] : found) ids.push_back({id, "", false});
    // Cells in name order, seeds in numeric order.
    auto key = [](const std::string& id) {
      const size_t at = id.rfind("/seed-");
      return std::pair{id.substr(0, at), std::atoll(id.substr(at + 6).c_str())};
    };
    std::sort(ids.begin(), ids.end(),
              [&](const auto& a, const auto& b) { return key(a.id) < key(b.id); });
  }

  std::vector<RunStatus> out;
  for (const ExpectedRun& want : ids) {
    const auto it = found.find(want.id);
    Found f = it == found.end() ? Found{} : it->second;
    f.lock = results::RunLockState(out_dir + "/" + want.id);
    f.failure = results::RecordedFailure(out_dir + "/" + want.id);
    out.push_back(Classify(want, f, tasks, host, alive));
  }
  return out;
}

std::string StatusTable(const std::vector<RunStatus>& runs) {
  size_t width = 3;
  for (const RunStatus& r : runs) width = std::max(width, r.id.size());
  std::string out;
  auto row = [&](const std::string& id, const std::string& state, const std::string& detail) {
    std::string line = id + std::string(width - id.size() + 2, ' ') + state;
    if (!detail.empty())
      line += std::string(state.size() < 12 ? 12 - state.size() : 1, ' ') + detail;
    out += line + "\n";
  };
  row("run", "state", "detail");
  int counts[6] = {0, 0, 0, 0, 0, 0};
  for (const RunStatus& r : runs) {
    row(r.id, RunStateName(r.state), r.detail);
    counts[static_cast<int>(r.state)]++;
  }
  out += std::to_string(runs.size()) + " runs: " + std::to_string(counts[0]) + " done, " +
         std::to_string(counts[1]) + " running, " + std::to_string(counts[2]) + " interrupted, " +
         std::to_string(counts[3]) + " failed, " + std::to_string(counts[5]) + " damaged, " +
         std::to_string(counts[4]) + " missing\n";
  return out;
}

}  // namespace forage
