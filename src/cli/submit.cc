// `forage submit` and `forage status`: a suite on Slurm, and the state of every run of a
// results directory (src/cluster/).
#include "cluster/submit.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/command.h"
#include "cluster/process.h"
#include "cluster/status.h"
#include "learn/cost_model.h"
#include "suite/loader.h"
#include "train/runner.h"

namespace forage::cli {
namespace {

class SubmitCommand : public Command {
 public:
  const char* Name() const override { return "submit"; }
  const char* Help() const override {
    return "run a suite on Slurm: one job array, a task per run (tiny runs share one)";
  }
  void AddOptions(CLI::App& c) override {
    c.add_option("suite", suite_, "suite file (TOML)")->required();
    c.add_option("-o,--out", options_.out_dir,
                 "results as DIR/<cell>/seed-<k>/, as forage run --out")
        ->required();
    c.add_option("--partition", options_.partition, "Slurm partition (default: the cluster's)");
    c.add_option("--time", options_.time, "time limit of each array task, as sbatch --time");
    c.add_option("--array-limit", options_.array_limit,
                 "at most N tasks at once (--array=...%N); 0: no limit")
        ->check(CLI::NonNegativeNumber);
    c.add_option("--runs-per-task", options_.runs_per_task,
                 "K runs per task (0: runs estimated under 60 s share tasks of about 60 s)")
        ->check(CLI::NonNegativeNumber);
    c.add_flag("--dry-run", dry_run_, "print the batch script; write and submit nothing");
  }
  int Run(const Context& context) override {
    const Suite suite = LoadSuite(suite_);
    options_.out_dir = AbsolutePath(options_.out_dir);
    options_.suite_path = AbsolutePath(suite_);
    options_.forage_binary = SelfExecutable(context.argv0);
    options_.suite_name = suite.name;
    RunnerOptions where;
    where.out_dir = options_.out_dir;
    std::vector<PlannedRun> planned;
    for (const RunRequest& r : ExpandRuns(suite, where)) {
      planned.push_back({r.id, EstimateRunSeconds(r.cell->config), RunComplete(r)});
    }
    return forage::SubmitCommand(planned, options_, dry_run_, context.argv0);
  }

 private:
  std::string suite_;
  SubmitOptions options_;
  bool dry_run_ = false;
};

class StatusCommand : public Command {
 public:
  const char* Name() const override { return "status"; }
  const char* Help() const override {
    return "which runs of a results directory are done, running, interrupted, failed, damaged "
           "or missing (exit 0 only when all are done)";
  }
  void AddOptions(CLI::App& c) override {
    c.add_option("dir", dir_, "results directory (the --out of forage run or submit)")->required();
    c.add_option("suite", suite_, "suite file (TOML): report exactly its runs");
  }
  int Run(const Context&) override {
    StatusOptions so;
    if (!suite_.empty()) {
      const Suite suite = LoadSuite(suite_);
      RunnerOptions where;
      where.out_dir = dir_;
      so.expected.emplace();
      for (const RunRequest& r : ExpandRuns(suite, where)) {
        so.expected->push_back(
            {r.id, ConfigSha256(r.cell->config, r.seed), r.cell->config.run.save_models});
      }
    }
    std::error_code ec;
    if (std::filesystem::exists(dir_, ec) && !std::filesystem::is_directory(dir_, ec)) {
      std::fprintf(stderr, "forage: status: %s is not a directory\n", dir_.c_str());
      return kExitBadInput;
    }
    if (suite_.empty() && !std::filesystem::exists(dir_, ec)) {
      std::fprintf(stderr, "forage: status: no results directory %s\n", dir_.c_str());
      return kExitBadInput;
    }
    const auto statuses = ScanStatus(dir_, so);
    if (statuses.empty()) {  // nothing to report is no success
      std::fprintf(stderr,
                   "forage: status: %s holds no runs (no run directory, temporary directory or "
                   "Slurm record)%s\n",
                   dir_.c_str(), suite_.empty() ? ": name a suite to list its runs" : "");
      return kExitBadInput;
    }
    std::cout << StatusTable(statuses);
    const bool all_done = std::all_of(statuses.begin(), statuses.end(),
                                      [](const auto& r) { return r.state == RunState::kDone; });
    return all_done ? kExitOk : kExitFailed;
  }

 private:
  std::string dir_, suite_;
};

[[maybe_unused]] const bool kSubmit = Register(std::make_unique<SubmitCommand>());
[[maybe_unused]] const bool kStatus = Register(std::make_unique<StatusCommand>());

}  // namespace
}  // namespace forage::cli
