// RunSuites: the plan (train/plan.h) executed on `jobs` threads, one run each, with
// progress, a clean stop on SIGINT/SIGTERM, and the copies made once their source is done.
#include <signal.h>

#include <atomic>
#include <cstdio>
#include <thread>

#include "learn/team.h"
#include "train/plan.h"
#include "train/progress.h"

namespace forage {

int RunSuites(const std::vector<const Suite*>& suites, const RunnerOptions& options) {
  Plan plan = MakePlan(suites, options);
  std::int64_t episodes_total = 0;
  for (const RunRequest& r : plan.runs) {
    episodes_total += r.cell->config.run.training_episodes() + r.cell->config.run.eval_episodes;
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
        const int wins = ExecuteRun(run, [&] { progress.Episode(); });
        ok[k] = 1;
        progress.Done(run.id, wins, run.cell->config.run.eval_episodes);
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
  progress.Finish();
  if (const int sig = StopSignal()) {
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
                 sig == SIGINT ? "SIGINT" : "SIGTERM", n_complete, complete.empty() ? "" : ": ",
                 complete.c_str(), n_interrupted, interrupted.empty() ? "" : ": ",
                 interrupted.c_str());
    return failures;
  }
  for (const auto& [index, copy] : plan.copies) {
    if (!ok[index]) {
      failures++;
      continue;
    }
    try {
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

}  // namespace forage
