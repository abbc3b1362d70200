#include "train/step_timer.h"

#include <algorithm>
#include <cmath>

#include "core/files.h"

namespace forage {
namespace {
// Nearest-rank percentile of a sorted sample.
double Percentile(const std::vector<double>& sorted, double q) {
  const size_t rank = static_cast<size_t>(std::ceil(q * sorted.size()));
  return sorted[std::clamp<size_t>(rank, 1, sorted.size()) - 1];
}
}  // namespace

std::string StepTimer::Csv() const {
  std::string out = "phase,count,mean_s,var_s,p50_s,p99_s\n";
  for (int p = 0; p < static_cast<int>(Phase::kCount); ++p) {
    std::vector<double> s = samples_[p];
    if (s.empty()) continue;
    double mean = 0;
    for (double v : s) mean += v;
    mean /= s.size();
    double var = 0;
    for (double v : s) var += (v - mean) * (v - mean);
    var = s.size() > 1 ? var / (s.size() - 1) : 0.0;
    std::sort(s.begin(), s.end());
    out += std::string(kPhaseNames[p]) + "," + std::to_string(s.size()) + "," + Num(mean) + "," +
           Num(var) + "," + Num(Percentile(s, 0.5)) + "," + Num(Percentile(s, 0.99)) + "\n";
  }
  return out;
}

}  // namespace forage
