// sbatch and `forage submit`'s steps and messages. See submit.h.
#include "cluster/submit.h"

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <stdexcept>

#include "cluster/process.h"
#include "cluster/status.h"
#include "cluster/text.h"
#include "core/files.h"

namespace forage {
namespace fs = std::filesystem;

namespace {

// The local time as YYYYMMDD-HHMMSS, for the script's file name.
std::string NowStamp() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  ::localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", &tm);
  return buf;
}

}  // namespace

std::string Sbatch(const std::string& script_path, const std::string& sbatch) {
  const CommandResult r = RunCommand({sbatch, "--parsable", script_path});
  if (!r.started) {
    throw std::runtime_error("cannot run sbatch: " + r.error +
                             " (not a Slurm login node? `forage submit --dry-run` prints the "
                             "batch script without submitting it)");
  }
  const std::string out = cluster::Trim(r.out), err = cluster::Trim(r.err);
  if (r.exit_code != 0) {
    const std::string why = err.empty() ? out : err;
    throw std::runtime_error("sbatch failed (exit code " + std::to_string(r.exit_code) + ")" +
                             (why.empty() ? "" : ":\n" + why));
  }
  // --parsable: "<jobid>" or "<jobid>;<cluster>".
  const std::vector<std::string> lines = cluster::SplitLines(r.out);
  const std::string first = lines.empty() ? "" : cluster::Trim(lines.front());
  const std::string id = first.substr(0, first.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    throw std::runtime_error("sbatch printed no job id: '" + out + "'" +
                             (err.empty() ? "" : "\n" + err));
  }
  return id;
}

int SubmitCommand(const std::vector<PlannedRun>& runs, const SubmitOptions& options, bool dry_run,
                  const std::string& forage_command, const std::string& sbatch) {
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
  const std::string slurm_dir = SlurmDir(options.out_dir);
  std::string name = cluster::SafeName(options.suite_name) + "-" + NowStamp();
  for (int k = 2; fs::exists(slurm_dir + "/" + name + ".sbatch"); ++k) {
    name = cluster::SafeName(options.suite_name) + "-" + NowStamp() + "-" + std::to_string(k);
  }
  const std::string script_path = slurm_dir + "/" + name + ".sbatch";
  try {
    MakeDirs(slurm_dir);
    WriteFileAtomic(script_path, script);
  } catch (const OutputError& e) {
    std::fprintf(stderr, "forage: submit: %s (-o names a directory that cannot be written)\n",
                 e.what());
    return 2;  // a bad option, as for forage run
  }
  // Runs an unfinished earlier submission is still working on would run twice.
  {
    StatusOptions so;
    so.expected.emplace();
    for (const auto& t : tasks) {
      for (const std::string& id : t) so.expected->push_back({id, "", false});
    }
    int running = 0;
    for (const RunStatus& s : ScanStatus(options.out_dir, so)) {
      running += s.state == RunState::kRunning;
    }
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
    return 1;  // the submission failed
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

}  // namespace forage
