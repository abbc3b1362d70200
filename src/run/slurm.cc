#include "run/slurm.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>

#include "results/run_dir.h"
#include "core/files.h"

extern char** environ;

namespace forage {
namespace fs = std::filesystem;

namespace {

// A word for bash: single-quoted, a ' inside as '\''.
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

// The inverse of ShellQuote for one word of a line (quotes and backslashes).
std::string ShellUnquote(const std::string& word) {
  std::string out;
  bool quoted = false;
  for (size_t i = 0; i < word.size(); ++i) {
    const char c = word[i];
    if (quoted) {
      if (c == '\'') {
        quoted = false;
      } else {
        out += c;
      }
    } else if (c == '\'') {
      quoted = true;
    } else if (c == '\\' && i + 1 < word.size()) {
      out += word[++i];
    } else {
      out += c;
    }
  }
  return out;
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> SplitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

std::vector<std::string> SplitAt(const std::string& s, char sep) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t at = s.find(sep, start);
    out.push_back(s.substr(start, at == std::string::npos ? std::string::npos : at - start));
    if (at == std::string::npos) break;
    start = at + 1;
  }
  return out;
}

// A job name Slurm and a file name both take.
std::string SafeName(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    out += ok ? c : '_';
  }
  return out.empty() ? "suite" : out;
}

// The value of #SBATCH --output: the log of each task in `dir`. '%' is Slurm's pattern
// character, so a literal one in dir is "%%"; with blanks it is double-quoted (sbatch
// strips the quotes).
std::string SbatchOutput(const std::string& dir) {
  std::string out;
  for (char c : dir) {
    if (c == '%') out += '%';
    out += c;
  }
  out += "/%A_%a.out";
  if (out.find_first_of(" \t") != std::string::npos) out = "\"" + out + "\"";
  return out;
}

std::string HostShortName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof(buf) - 1) != 0) return "";
  std::string h = buf;
  const size_t dot = h.find('.');
  return dot == std::string::npos ? h : h.substr(0, dot);
}

std::string NowStamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", &tm);
  return buf;
}

std::string FindOnPath(const std::string& program) {
  if (program.find('/') != std::string::npos) return program;
  const char* path = std::getenv("PATH");
  for (const std::string& dir : SplitAt(path ? path : "/usr/local/bin:/usr/bin:/bin", ':')) {
    const std::string candidate = (dir.empty() ? "." : dir) + "/" + program;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
  }
  return "";
}

}  // namespace

// ---- submit ----------------------------------------------------------------------

std::vector<std::vector<std::string>> GroupRuns(const std::vector<PlannedRun>& runs,
                                                int runs_per_task) {
  std::vector<std::vector<std::string>> tasks;
  std::vector<std::string> current;
  double current_s = 0;
  auto flush = [&]() {
    if (!current.empty()) tasks.push_back(std::move(current));
    current.clear();
    current_s = 0;
  };
  for (const PlannedRun& r : runs) {
    if (r.complete) continue;
    if (runs_per_task > 0) {
      current.push_back(r.id);
      if (static_cast<int>(current.size()) == runs_per_task) flush();
      continue;
    }
    if (r.estimate_s >= kTaskTargetSeconds) {
      flush();
      tasks.push_back({r.id});
      continue;
    }
    if (!current.empty() && current_s + r.estimate_s > kTaskTargetSeconds) flush();
    current.push_back(r.id);
    current_s += r.estimate_s;
  }
  flush();
  return tasks;
}

std::string BatchScript(const std::vector<std::vector<std::string>>& tasks,
                        const SubmitOptions& o) {
  if (tasks.empty()) throw std::invalid_argument("no runs to submit");
  static const std::regex kPartition(R"([A-Za-z0-9_.,-]+)");
  static const std::regex kTime(
      R"(([0-9]+(-[0-9]+)?(:[0-9]+){0,2})|UNLIMITED|INFINITE|unlimited|infinite)");
  if (!o.partition.empty() && !std::regex_match(o.partition, kPartition)) {
    throw std::invalid_argument("--partition '" + o.partition + "': not a partition name");
  }
  if (!o.time.empty() && !std::regex_match(o.time, kTime)) {
    throw std::invalid_argument("--time '" + o.time +
                                "': not a Slurm time (MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM:SS)");
  }
  if (o.out_dir.find('"') != std::string::npos || o.out_dir.find('\n') != std::string::npos) {
    throw std::invalid_argument("the results directory's path cannot hold '\"' or a newline");
  }
  size_t runs = 0;
  for (const auto& t : tasks) runs += t.size();
  const std::string slurm_dir = o.out_dir + "/.slurm";
  std::string s;
  s += "#!/bin/bash\n";
  s += "# Written by `forage submit`: suite " + o.suite_name + ", " + std::to_string(runs) +
       " run(s) in " + std::to_string(tasks.size()) + " array task(s).\n";
  s += "# Each task runs the code path of a local run on its runs:\n";
  s += "#   forage run SUITE --out DIR --jobs 1 --only ID [--only ID ...]\n";
  s += "#SBATCH --job-name=forage-" + SafeName(o.suite_name) + "\n";
  s += "#SBATCH --array=0-" + std::to_string(tasks.size() - 1) +
       (o.array_limit > 0 ? "%" + std::to_string(o.array_limit) : "") + "\n";
  s += "#SBATCH --ntasks=1\n";
  s += "#SBATCH --cpus-per-task=1\n";
  s += "#SBATCH --output=" + SbatchOutput(slurm_dir) + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) s += "#SBATCH --time=" + o.time + "\n";
  s += "set -u\n";
  s += "forage=" + ShellQuote(o.forage_binary) + "\n";
  s += "suite=" + ShellQuote(o.suite_path) + "\n";
  s += "out=" + ShellQuote(o.out_dir) + "\n";
  // One run id per line (a cell name holds no newline), and where each task's runs
  // start: task t runs runs[first[t]] .. runs[first[t+1] - 1], one --only per id.
  s += "# The run ids, one per line; task t runs runs[first[t]] .. runs[first[t+1]-1].\n";
  s += "runs=(\n";
  for (const auto& t : tasks) {
    for (const std::string& id : t) s += "  " + ShellQuote(id) + "\n";
  }
  s += ")\n";
  s += "first=(";
  size_t at = 0;
  for (const auto& t : tasks) {
    s += std::to_string(at) + " ";
    at += t.size();
  }
  s += std::to_string(at) + ")\n";
  s += "task=${SLURM_ARRAY_TASK_ID:?not a Slurm array task}\n";
  s += "[ \"$task\" -lt $((${#first[@]} - 1)) ] || { echo \"no runs for task $task\" >&2; exit 2; }\n";
  s += "job=${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-0}}_$task\n";
  s += "echo \"forage-task: start job=$job host=$(hostname -s) pid=$$\"\n";
  s += "only=()\n";
  s += "for ((i = first[task]; i < first[task + 1]; i++)); do\n";
  s += "  echo \"forage-task: run ${runs[$i]}\"\n";
  s += "  only+=(--only \"${runs[$i]}\")\n";
  s += "done\n";
  s += "\"$forage\" run \"$suite\" --out \"$out\" --jobs 1 \"${only[@]}\"\n";
  s += "rc=$?\n";
  s += "echo \"forage-task: end job=$job rc=$rc\"\n";
  s += "exit $rc\n";
  return s;
}

std::vector<std::vector<std::string>> ScriptTasks(const std::string& script) {
  std::vector<std::string> ids;
  std::vector<size_t> first;
  bool in_runs = false, have_runs = false;
  for (const std::string& raw : SplitLines(script)) {
    const std::string line = Trim(raw);
    if (in_runs) {
      if (line == ")") {
        in_runs = false;
        have_runs = true;
      } else if (!line.empty() && line[0] != '#') {
        ids.push_back(ShellUnquote(line));
      }
    } else if (line == "runs=(") {
      in_runs = true;
    } else if (have_runs && line.rfind("first=(", 0) == 0 && line.back() == ')') {
      for (const std::string& n : SplitAt(line.substr(7, line.size() - 8), ' ')) {
        if (!n.empty()) first.push_back(std::strtoul(n.c_str(), nullptr, 10));
      }
      break;
    }
  }
  // Not one of ours unless the task bounds cover the ids exactly, in order.
  if (first.size() < 2 || first.front() != 0 || first.back() != ids.size()) return {};
  std::vector<std::vector<std::string>> tasks;
  for (size_t t = 0; t + 1 < first.size(); ++t) {
    if (first[t + 1] <= first[t]) return {};
    tasks.emplace_back(ids.begin() + static_cast<long>(first[t]),
                       ids.begin() + static_cast<long>(first[t + 1]));
  }
  return tasks;
}

std::string AbsolutePath(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec).lexically_normal();
  if (!p.has_filename() && p.has_parent_path() && p != p.root_path()) p = p.parent_path();
  return p.string();
}

std::string SelfExecutable(const char* argv0) {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && self.is_absolute()) return self.string();
  return fs::absolute(argv0 ? argv0 : "forage", ec).lexically_normal().string();
}

CommandResult RunCommand(const std::vector<std::string>& argv) {
  CommandResult result;
  if (argv.empty()) {
    result.error = "no command";
    return result;
  }
  const std::string program = FindOnPath(argv[0]);
  if (program.empty()) {
    result.error = argv[0] + ": command not found on PATH";
    return result;
  }
  if (::access(program.c_str(), X_OK) != 0) {
    result.error = program + ": " + std::strerror(errno);
    return result;
  }
  int out_pipe[2], err_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    result.error = std::string("pipe: ") + std::strerror(errno);
    return result;
  }
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    result.error = std::string("pipe: ") + std::strerror(errno);
    ::close(out_pipe[0]);
    ::close(out_pipe[1]);
    return result;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&actions, err_pipe[1], 2);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawn(&pid, program.c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out_pipe[1]);
  ::close(err_pipe[1]);
  if (rc != 0) {
    ::close(out_pipe[0]);
    ::close(err_pipe[0]);
    result.error = program + ": " + std::strerror(rc);
    return result;
  }
  result.started = true;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&result.out, &result.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (::poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      char buf[4096];
      const ssize_t n = ::read(fds[i].fd, buf, sizeof(buf));
      if (n > 0) {
        sinks[i]->append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
        --open_fds;
      }
    }
  }
  for (auto& f : fds) {
    if (f.fd >= 0) ::close(f.fd);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

std::string Sbatch(const std::string& script_path, const std::string& sbatch) {
  const CommandResult r = RunCommand({sbatch, "--parsable", script_path});
  if (!r.started) {
    throw std::runtime_error("cannot run sbatch: " + r.error +
                             " (not a Slurm login node? `forage submit --dry-run` prints the "
                             "batch script without submitting it)");
  }
  if (r.exit_code != 0) {
    std::string why = Trim(r.err);
    if (why.empty()) why = Trim(r.out);
    throw std::runtime_error("sbatch failed (exit code " + std::to_string(r.exit_code) +
                             ")" + (why.empty() ? "" : ":\n" + why));
  }
  // --parsable: "<jobid>" or "<jobid>;<cluster>".
  const std::string first = Trim(SplitLines(r.out).empty() ? "" : SplitLines(r.out).front());
  const std::string id = first.substr(0, first.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("sbatch printed no job id: '" + Trim(r.out) + "'" +
                             (Trim(r.err).empty() ? "" : "\n" + Trim(r.err)));
  }
  return id;
}

int SubmitCommand(const std::vector<PlannedRun>& runs, const SubmitOptions& options,
                  bool dry_run, const std::string& forage_command, const std::string& sbatch) {
  const auto tasks = GroupRuns(runs, options.runs_per_task);
  size_t todo = 0;
  for (const auto& t : tasks) todo += t.size();
  const size_t complete = runs.size() - todo;
  if (tasks.empty()) {
    std::printf("nothing to submit: all %zu run(s) of suite %s are complete in %s\n", runs.size(),
                options.suite_name.c_str(), options.out_dir.c_str());
    return 0;
  }
  std::string script;
  try {
    script = BatchScript(tasks, options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "forage: submit: %s\n", e.what());
    return 2;
  }
  if (dry_run) {
    std::fputs(script.c_str(), stdout);
    std::fprintf(stderr,
                 "dry run: %zu run(s) in %zu array task(s) (%zu complete, skipped); nothing "
                 "written or submitted\n",
                 todo, tasks.size(), complete);
    return 0;
  }
  const std::string slurm_dir = options.out_dir + "/.slurm";
  std::string name = SafeName(options.suite_name) + "-" + NowStamp();
  for (int k = 2; fs::exists(slurm_dir + "/" + name + ".sbatch"); ++k) {
    name = SafeName(options.suite_name) + "-" + NowStamp() + "-" + std::to_string(k);
  }
  const std::string script_path = slurm_dir + "/" + name + ".sbatch";
  try {
    MakeDirs(slurm_dir);
    WriteFileAtomic(script_path, script);
  } catch (const OutputError& e) {
    std::fprintf(stderr, "forage: submit: %s\n", e.what());
    return 3;
  }
  // Runs an unfinished earlier submission is still working on would run twice.
  {
    StatusOptions so;
    so.expected.emplace();
    for (const auto& t : tasks) {
      for (const std::string& id : t) so.expected->push_back({id, ""});
    }
    int running = 0;
    for (const RunStatus& s : ScanStatus(options.out_dir, so)) running += s.state == RunState::kRunning;
    if (running > 0) {
      std::fprintf(stderr,
                   "forage: warning: %d of these runs look running in an earlier task "
                   "(%s status %s); they are submitted again\n",
                   running, forage_command.c_str(), options.out_dir.c_str());
    }
  }
  std::string job;
  try {
    job = Sbatch(script_path, sbatch);
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "forage: submit: %s\nforage: the batch script is %s\n", e.what(),
                 script_path.c_str());
    return 4;
  }
  try {
    WriteFileAtomic(slurm_dir + "/" + name + ".jobid", job + "\n");
  } catch (const OutputError&) {
    // Only a convenience for `forage status`; the job is submitted.
  }
  std::printf("submitted job %s: %zu run(s) of suite %s in %zu array task(s)", job.c_str(), todo,
              options.suite_name.c_str(), tasks.size());
  if (complete) std::printf(", %zu complete run(s) skipped", complete);
  std::printf("\n  script: %s\n  logs:   %s/%s_<task>.out\n", script_path.c_str(),
              slurm_dir.c_str(), job.c_str());
  std::printf("follow it with:\n  squeue -j %s\n  %s status %s\n", job.c_str(),
              forage_command.c_str(), options.out_dir.c_str());
  return 0;
}

// ---- status ----------------------------------------------------------------------

const char* RunStateName(RunState s) {
  switch (s) {
    case RunState::kDone: return "done";
    case RunState::kRunning: return "running";
    case RunState::kInterrupted: return "interrupted";
    case RunState::kFailed: return "failed";
    case RunState::kMissing: return "missing";
    case RunState::kDamaged: return "damaged";
  }
  return "?";
}

bool ForagePidAlive(std::int64_t pid) {
  if (pid <= 0 || pid > 0x7fffffff) return false;
  if (::kill(static_cast<pid_t>(pid), 0) != 0 && errno != EPERM) return false;
  std::string cmdline;
  try {
    cmdline = ReadFile("/proc/" + std::to_string(pid) + "/cmdline");
  } catch (const OutputError&) {
    return true;  // alive, and no /proc to say what it is
  }
  // A forage binary, or the batch script of a Slurm task running one.
  return cmdline.find("forage") != std::string::npos ||
         cmdline.find("slurm_script") != std::string::npos;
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
  std::string cancelled;                     // Slurm's "*** JOB ... CANCELLED ... ***"
  std::map<std::string, std::string> failed;  // run id -> error
  std::vector<std::string> runs;
};

std::string Field(const std::string& line, const std::string& key) {
  const size_t at = line.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const size_t start = at + key.size() + 2;
  const size_t end = line.find(' ', start);
  return line.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

TaskLog ParseTaskLog(const std::string& file, const std::string& text) {
  TaskLog t;
  t.file = file;
  for (std::string line : SplitLines(text)) {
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
    } else if (line.find("***") != std::string::npos && line.find("CANCELLED") != std::string::npos) {
      const size_t a = line.find("***");
      const size_t b = line.rfind("***");
      t.cancelled = Trim(b > a ? line.substr(a + 3, b - a - 3) : line);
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

struct Found {
  bool has_dir = false;
  results::RunCheck check;  // the run directory, read through results/
  std::vector<std::int64_t> tmp_pids;  // this host's temporary directories
  std::string tmp_elsewhere;           // the host of another node's one
  int task = -1;  // the latest log naming it
  std::string submitted_in;  // the latest script naming it, and its job id
};

}  // namespace

std::vector<RunStatus> ScanStatus(const std::string& out_dir, const StatusOptions& options) {
  const std::string host = options.host.empty() ? HostShortName() : options.host;
  const auto alive = options.pid_alive ? options.pid_alive : ForagePidAlive;
  std::map<std::string, Found> found;
  std::error_code ec;

  // Results and temporary directories: <cell>/seed-<k> or <suite>/<cell>/seed-<k>.
  static const std::regex kSeedDir(R"(seed-[0-9]+)");
  static const std::regex kTmpDir(R"(\.(seed-[0-9]+)\.tmp-([0-9]+)(@(.*))?)");
  if (fs::is_directory(out_dir, ec)) {
    fs::recursive_directory_iterator it(out_dir, fs::directory_options::skip_permission_denied, ec);
    for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      const fs::path& p = it->path();
      const std::string name = p.filename().string();
      std::error_code e2;
      if (!it->is_directory(e2)) continue;
      std::smatch m;
      const fs::path rel = p.lexically_relative(out_dir);
      if (std::regex_match(name, kSeedDir)) {
        it.disable_recursion_pending();
        Found& f = found[rel.generic_string()];
        f.has_dir = true;
        f.check = results::InspectRun(p.string());
      } else if (std::regex_match(name, m, kTmpDir)) {
        it.disable_recursion_pending();
        const std::string id = (rel.parent_path() / m[1].str()).generic_string();
        if (m[4].matched && m[4].str() != host) {
          found[id].tmp_elsewhere = m[4].str();  // another node's: its pid means nothing here
        } else {
          found[id].tmp_pids.push_back(std::atoll(m[2].str().c_str()));
        }
      } else if (name[0] == '.' || it.depth() >= 2) {
        it.disable_recursion_pending();  // .slurm, other hidden ones, and deeper than suite/cell
      }
    }
  }

  // What was submitted (scripts, oldest first) and what the tasks said (logs, by job).
  std::vector<TaskLog> tasks;
  const std::string slurm_dir = out_dir + "/.slurm";
  if (fs::is_directory(slurm_dir, ec)) {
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
        if (fs::exists(jobid, ec)) job = Trim(ReadFile(jobid.string()));
      } catch (const OutputError&) {
        continue;
      }
      const std::string where =
          s.filename().string() + (job.empty() ? " (no job id: sbatch failed?)" : " (job " + job + ")");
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
  }

  // The runs to report.
  std::vector<std::pair<std::string, std::string>> ids;  // id, expected sha
  if (options.expected) {
    for (const ExpectedRun& e : *options.expected) ids.emplace_back(e.id, e.config_sha256);
  } else {
    for (const auto& [id, f] : found) ids.emplace_back(id, "");
    // Cells in name order, seeds in numeric order.
    auto key = [](const std::string& id) {
      const size_t at = id.rfind("/seed-");
      return std::pair{id.substr(0, at), std::atoll(id.substr(at + 6).c_str())};
    };
    std::sort(ids.begin(), ids.end(), [&](const auto& a, const auto& b) {
      return key(a.first) < key(b.first);
    });
  }

  std::vector<RunStatus> out;
  for (const auto& [id, sha] : ids) {
    RunStatus s;
    s.id = id;
    const auto it = found.find(id);
    const Found f = it == found.end() ? Found{} : it->second;
    std::string note;
    if (f.check.state == results::RunState::kComplete) {
      if (sha.empty() || f.check.manifest->config_sha256 == sha) {
        s.state = RunState::kDone;
        out.push_back(s);
        continue;
      }
      note = "results of another config";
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
    std::int64_t live_pid = 0;
    for (std::int64_t pid : f.tmp_pids) {
      if (alive(pid)) live_pid = pid;
    }
    if (live_pid) {
      set(RunState::kRunning, "pid " + std::to_string(live_pid) + " on " + host + " (writing results)");
    } else if (!f.tmp_elsewhere.empty() && !(task && task->ended)) {
      set(RunState::kRunning, "a temporary directory of " + f.tmp_elsewhere);
    } else if (task && task->failed.count(id)) {
      set(RunState::kFailed, task->failed.at(id) + " (" + task->file + ")");
    } else if (task && !task->cancelled.empty()) {
      set(RunState::kFailed, "task " + task->job + ": " + task->cancelled + " (" + task->file + ")");
    } else if (task && task->ended && task->rc != 0) {
      set(RunState::kFailed, "task " + task->job + " exited with code " + std::to_string(task->rc) +
                                 " (" + task->file + ")");
    } else if (task && task->started && !task->ended) {
      if (task->host == host && task->pid > 0 && !alive(task->pid)) {
        set(RunState::kInterrupted, "task " + task->job + " on " + host +
                                        " is gone without ending (" + task->file + ")");
      } else {
        set(RunState::kRunning, "task " + task->job + " on " +
                                    (task->host.empty() ? "?" : task->host) + " (" + task->file + ")");
      }
    } else if (!f.tmp_pids.empty()) {
      set(RunState::kInterrupted, "pid " + std::to_string(f.tmp_pids.back()) +
                                      " left .seed-*.tmp-" + std::to_string(f.tmp_pids.back()) +
                                      " and is not running on " + host);
    } else {
      std::string detail = note;
      if (task && task->ended) {
        detail += (detail.empty() ? "" : "; ") + std::string("task ") + task->job +
                  " ended without its results (" + task->file + ")";
      } else if (!f.submitted_in.empty()) {
        detail += (detail.empty() ? "" : "; ") + std::string("in ") + f.submitted_in +
                  ", not started";
      }
      set(f.check.state == results::RunState::kDamaged ? RunState::kDamaged : RunState::kMissing,
          detail);
    }
    out.push_back(s);
  }
  return out;
}

std::string StatusTable(const std::vector<RunStatus>& runs) {
  size_t width = 3;
  for (const RunStatus& r : runs) width = std::max(width, r.id.size());
  std::string out;
  auto row = [&](const std::string& id, const std::string& state, const std::string& detail) {
    std::string line = id + std::string(width - id.size() + 2, ' ') + state;
    if (!detail.empty()) line += std::string(state.size() < 12 ? 12 - state.size() : 1, ' ') + detail;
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
