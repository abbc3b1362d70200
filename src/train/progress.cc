#include "train/progress.h"

#include <sys/resource.h>
#include <time.h>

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

double ProcessCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto s = [](const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; };
  return s(u.ru_utime) + s(u.ru_stime);
}

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

ProgressReport::ProgressReport(Progress mode, int runs_total, std::int64_t episodes_total,
                               std::FILE* out, std::chrono::milliseconds heartbeat)
    : mode_(mode),
      runs_total_(runs_total),
      episodes_total_(episodes_total),
      out_(out),
      heartbeat_(heartbeat),
      cpu_start_(ProcessCpuSeconds()) {}

double ProgressReport::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double ProgressReport::Eta() const {
  const std::int64_t done = episodes_done_.load();
  return done > 0 ? Elapsed() * (episodes_total_ - done) / done : 0;
}

std::string ProgressReport::Counts(std::int64_t done) const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "runs %d/%d  episodes %lld/%lld  elapsed %s  ETA %s", runs_done_,
                runs_total_, static_cast<long long>(done), static_cast<long long>(episodes_total_),
                Duration(Elapsed()).c_str(), Duration(Eta()).c_str());
  return buf;
}

void ProgressReport::ClearLine() {
  if (mode_ == Progress::kTerminal) std::fputs("\r\033[K", out_);
}

void ProgressReport::Episode() {
  const std::int64_t done = ++episodes_done_;
  if (mode_ == Progress::kOff) return;
  std::lock_guard<std::mutex> lock(mu_);
  if (mode_ == Progress::kLines) {  // a log: a heartbeat when nothing was said for a while
    const auto now = std::chrono::steady_clock::now();
    if (now - last_line_ < heartbeat_) return;
    last_line_ = now;
    std::fprintf(out_, "progress: %s\n", Counts(done).c_str());
    std::fflush(out_);
    return;
  }
  ClearLine();
  std::fprintf(out_, "  %s", Counts(done).c_str());
  std::fflush(out_);
}

void ProgressReport::Done(const std::string& id, int wins, int eval_episodes) {
  std::lock_guard<std::mutex> lock(mu_);
  ++runs_done_;
  if (mode_ == Progress::kOff) return;
  ClearLine();
  std::fprintf(out_, "done %s (%d/%d, %d/%d evaluation wins, elapsed %s, ETA %s)\n", id.c_str(),
               runs_done_, runs_total_, wins, eval_episodes, Duration(Elapsed()).c_str(),
               Duration(Eta()).c_str());
  std::fflush(out_);
  last_line_ = std::chrono::steady_clock::now();
}

void ProgressReport::Say(const std::string& line) {
  std::lock_guard<std::mutex> lock(mu_);
  ClearLine();
  std::fprintf(out_, "%s\n", line.c_str());
  std::fflush(out_);
}

void ProgressReport::Finish(double expected_cpu_s, const std::string& source) {
  if (mode_ == Progress::kTerminal) ClearLine();
  if (mode_ != Progress::kOff && runs_done_ > 0 && expected_cpu_s > 0) {
    const double cpu = ProcessCpuSeconds() - cpu_start_;
    std::fprintf(out_,
                 "%d run(s) made in %s wall time and %.0f CPU s; expected %.0f CPU s (%.2fx; "
                 "%s)\n",
                 runs_done_, Duration(Elapsed()).c_str(), cpu, expected_cpu_s, cpu / expected_cpu_s,
                 source.c_str());
  }
  std::fflush(out_);
}

}  // namespace forage
