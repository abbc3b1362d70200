// What a `forage run` says while it works: on a terminal, one line rewritten per episode
// (runs, episodes, elapsed, ETA); otherwise (a log, a pipe) a plain line per finished run.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

#include "train/runner.h"

namespace forage {

class ProgressReport {
 public:
  ProgressReport(Progress mode, int runs_total, std::int64_t episodes_total);
  // An episode of some run ended (any thread).
  void Episode();
  // A run ended: "done ID (k/N, W/E evaluation wins, elapsed, ETA)".
  void Done(const std::string& id, int wins, int eval_episodes);
  // Any other message (an error), on its own line.
  void Say(const std::string& line);
  // The end: a terminal's line is closed.
  void Finish();

 private:
  double Elapsed() const;
  double Eta() const;
  void ClearLine();  // on a terminal, the progress line goes before a message

  const Progress mode_;
  const int runs_total_;
  const std::int64_t episodes_total_;
  std::atomic<std::int64_t> episodes_done_{0};
  int runs_done_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mu_;
};

}  // namespace forage
