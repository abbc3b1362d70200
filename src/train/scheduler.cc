// RunSuites: the plan (train/plan.h) executed on `jobs` threads, one run each, with
// progress, a clean stop on SIGINT/SIGTERM, and the copies made once their source is done.
// Each run is made under its lock (results/publish.h): a run another process is making
// is skipped, said so.
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <thread>

#include "learn/cost_model.h"
#include "learn/team.h"
#include "results/publish.h"
#include "train/plan.h"
#include "train/probe.h"
#include "train/progress.h"

namespace forage {

namespace {

// Makes one run under its lock; returns whether its results are complete (made here or,
// meanwhile, by another process). Throws what the run throws.
bool MakeOne(const RunRequest& run, ProgressReport& progress) {
  const results::RunLock lock(run.dir);
  if (!lock.held()) {  // not complete: a copy waiting on it is not made
    progress.Say("skip " + run.id + ": another forage process is making it (it holds " +
                 results::LockPathFor(run.dir) + ")");
    return false;
  }
  if (RunComplete(run)) {
    progress.Say("skip " + run.id + ": complete results exist (made by another process)");
    return true;
  }
  results::ClearTemps(run.dir);
  try {
    const int wins = ExecuteRun(run, [&] { progress.Episode(); });
    results::ClearFailure(run.dir);
    progress.Done(run.id, wins, run.cell->config.run.eval_episodes);
  } catch (const RunInterrupted&) {
    throw;
  } catch (const std::exception& e) {
    const std::string what = e.what();  // LibTorch's errors carry a backtrace: the first line
    results::RecordFailure(run.dir, what.substr(0, what.find('\n')));
    throw;
  }
  return true;
}

// After a stop: which runs were complete and which not.
void SayStopped(const Plan& plan, const std::vector<char>& ok, int sig) {
  std::string complete, interrupted;
  int n_complete = 0, n_interrupted = 0;
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    std::string& list = ok[i] ? complete : interrupted;
    (ok[i] ? n_complete : n_interrupted)++;
    list += (list.empty() ? "" : " ") + plan.runs[i].id;
  }
  std::fprintf(stderr,
               "forage: stopped by %s: %d run(s) complete%s%s, %d not complete%s%s "
               "(run again to resume)\n",
               SignalName(sig), n_complete, complete.empty() ? "" : ": ", complete.c_str(),
               n_interrupted, interrupted.empty() ? "" : ": ", interrupted.c_str());
}

// The copies of the complete runs, each under its lock; returns the copies not made.
int MakeCopies(const Plan& plan, const std::vector<char>& ok) {
  int failures = 0;
  for (const auto& [index, copy] : plan.copies) {
    if (!ok[index]) {
      failures++;
      continue;
    }
    try {
      const results::RunLock lock(copy.dir);
      if (!lock.held()) {
        failures++;
        std::fprintf(stderr, "forage: run %s refused: another forage process holds %s\n",
                     copy.id.c_str(), results::LockPathFor(copy.dir).c_str());
        continue;
      }
      CopyRun(plan.runs[index], copy);
      std::fprintf(stderr, "copy %s: same config as %s\n", copy.id.c_str(),
                   plan.runs[index].id.c_str());
    } catch (const std::exception& e) {
      failures++;
      std::fprintf(stderr, "forage: run %s failed: %s\n", copy.id.c_str(), e.what());
    }
  }
  return failures;
}

}  // namespace

int RunSuites(const std::vector<const Suite*>& suites, const RunnerOptions& options) {
  Plan plan = MakePlan(suites, options);
  std::int64_t episodes_total = 0;
  for (const RunRequest& r : plan.runs) {
    episodes_total += r.cell->config.run.training_episodes() + r.cell->config.run.eval_episodes;
  }
  // The expected CPU seconds, from a few steps of each distinct network measured now.
  ProbedEstimates probed;
  double expected = 0;
  if (options.progress != Progress::kOff) {
    for (const RunRequest& r : plan.runs) expected += probed.Expected(r.cell->config);
  }
  ProgressReport progress(options.progress, static_cast<int>(plan.runs.size()), episodes_total);
  std::atomic<size_t> next{0};
  std::atomic<int> failures{plan.refused};
  std::vector<char> ok(plan.runs.size(), 0);
  auto worker = [&]() {
    InitLearningThread();
    for (size_t k = next++; k < plan.runs.size(); k = next++) {
      const RunRequest& run = plan.runs[k];
      if (StopSignal()) break;
      try {
        ok[k] = MakeOne(run, progress) ? 1 : 0;
      } catch (const RunInterrupted&) {
        failures++;
      } catch (const std::exception& e) {
        failures++;
        std::string what = e.what();  // LibTorch's errors carry a backtrace: the first line
        progress.Say("forage: run " + run.id + " failed: " + what.substr(0, what.find('\n')));
      }
    }
  };
  std::vector<std::thread> threads;
  for (int j = 1; j < plan.jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  progress.Finish(StopSignal() ? 0 : expected,
                  "measured at the start: a few steps of each of " +
                      std::to_string(probed.probes()) + " distinct network(s)");
  if (const int sig = StopSignal()) {
    SayStopped(plan, ok, sig);
    return failures;
  }
  return failures + MakeCopies(plan, ok);
}

}  // namespace forage
