#include "train/progress.h"

#include <cstdio>

namespace forage {

namespace {
std::string Duration(double s) {
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600),
                  static_cast<int>(s / 60) % 60);
  } else if (s >= 60) {
    std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  }
  return buf;
}
}  // namespace

ProgressReport::ProgressReport(Progress mode, int runs_total, std::int64_t episodes_total)
    : mode_(mode), runs_total_(runs_total), episodes_total_(episodes_total) {}

double ProgressReport::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double ProgressReport::Eta() const {
  const std::int64_t done = episodes_done_.load();
  return done > 0 ? Elapsed() * (episodes_total_ - done) / done : 0;
}

void ProgressReport::ClearLine() {
  if (mode_ == Progress::kTerminal) std::fputs("\r\033[K", stderr);
}

void ProgressReport::Episode() {
  const std::int64_t done = ++episodes_done_;
  if (mode_ != Progress::kTerminal) return;
  std::lock_guard<std::mutex> lock(mu_);
  ClearLine();
  std::fprintf(stderr, "  runs %d/%d  episodes %lld/%lld  elapsed %s  ETA %s", runs_done_,
               runs_total_, static_cast<long long>(done), static_cast<long long>(episodes_total_),
               Duration(Elapsed()).c_str(), Duration(Eta()).c_str());
  std::fflush(stderr);
}

void ProgressReport::Done(const std::string& id, int wins, int eval_episodes) {
  std::lock_guard<std::mutex> lock(mu_);
  ++runs_done_;
  if (mode_ == Progress::kOff) return;
  ClearLine();
  std::fprintf(stderr, "done %s (%d/%d, %d/%d evaluation wins, elapsed %s, ETA %s)\n", id.c_str(),
               runs_done_, runs_total_, wins, eval_episodes, Duration(Elapsed()).c_str(),
               Duration(Eta()).c_str());
}

void ProgressReport::Say(const std::string& line) {
  std::lock_guard<std::mutex> lock(mu_);
  ClearLine();
  std::fprintf(stderr, "%s\n", line.c_str());
}

void ProgressReport::Finish() {
  if (mode_ == Progress::kTerminal) {
    ClearLine();
    std::fflush(stderr);
  }
}

}  // namespace forage
