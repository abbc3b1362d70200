// Wall time of every phase of every training time step, kept whole so that timing.csv
// can give the mean, variance and percentiles the paper's Fig. 6 needs.
#pragma once

#include <array>
#include <chrono>
#include <string>
#include <string_view>
#include <vector>

namespace forage {

enum class Phase { kObserve, kAct, kAdversaries, kEnv, kLearn, kShare, kStep, kCount };
inline constexpr std::array<std::string_view, static_cast<int>(Phase::kCount)> kPhaseNames = {
    "observe", "act", "adversaries", "env", "learn", "share", "step"};

class StepTimer {
 public:
  using Clock = std::chrono::steady_clock;

  // Times the code between Start and Stop as one sample of `phase`.
  void Start() { start_ = Clock::now(); }
  double Stop(Phase phase) {
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    Add(phase, s);
    return s;
  }
  void Add(Phase phase, double seconds) { samples_[static_cast<int>(phase)].push_back(seconds); }
  const std::vector<double>& samples(Phase phase) const {
    return samples_[static_cast<int>(phase)];
  }

  // phase,count,mean_s,var_s,p50_s,p99_s, one row per phase that has samples.
  std::string Csv() const;

 private:
  Clock::time_point start_;
  std::array<std::vector<double>, static_cast<int>(Phase::kCount)> samples_;
};

}  // namespace forage
