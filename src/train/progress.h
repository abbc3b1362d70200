// What a `forage run` says while it works: on a terminal, one line rewritten per episode
// (runs, episodes, elapsed, ETA); otherwise (a log, a pipe) a plain line per finished run
// and, between them, a heartbeat line (the same counts) at most once a minute.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>

#include "train/runner.h"

namespace forage {

// User and system CPU seconds of this process so far.
double ProcessCpuSeconds();
// CPU seconds of the calling thread so far: one run's, whatever runs beside it.
double ThreadCpuSeconds();

class ProgressReport {
 public:
  ProgressReport(Progress mode, int runs_total, std::int64_t episodes_total,
                 std::FILE* out = stderr,
                 std::chrono::milliseconds heartbeat = std::chrono::seconds(60));
  // An episode of some run ended (any thread).
  void Episode();
  // A run ended: "done ID (k/N, W/E evaluation wins, elapsed, ETA)".
  void Done(const std::string& id, int wins, int eval_episodes);
  // Any other message (an error), on its own line.
  void Say(const std::string& line);
  // The end: a terminal's line is closed, and (when runs were made) the wall time and the
  // process's CPU seconds beside the expected CPU seconds, from SOURCE.
  void Finish(double expected_cpu_s = 0, const std::string& source = "");

 private:
  double Elapsed() const;
  double Eta() const;
  void ClearLine();  // on a terminal, the progress line goes before a message
  std::string Counts(std::int64_t episodes_done) const;

  const Progress mode_;
  const int runs_total_;
  const std::int64_t episodes_total_;
  std::atomic<std::int64_t> episodes_done_{0};
  int runs_done_ = 0;
  std::FILE* const out_;
  const std::chrono::milliseconds heartbeat_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_line_ = start_;
  const double cpu_start_;
  std::mutex mu_;
};

}  // namespace forage
