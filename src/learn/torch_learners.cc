// The torch-facing entry points of learn/team.h. The machinery is in torch_learners.h.
#include <torch/version.h>


#include "learn/torch_learners.h"

#if __has_include(<omp.h>)
#include <omp.h>
#define FORAGE_HAVE_OMP 1
#endif

namespace forage {

std::unique_ptr<TeamLearner> MakeTeamLearner(const Config& config, std::uint64_t seed) {
  const std::string& a = config.run.approach;
  if (a == "sharing") return std::make_unique<learn::SharingTeam>(config, seed);
  if (a == "marl") return std::make_unique<learn::MarlTeam>(config, seed);
  if (a == "centralised") return std::make_unique<learn::CentralisedTeam>(config, seed);
  FORAGE_CHECK_EQ(a, "a known approach");
  return nullptr;
}

void InitLearningThread() {
  torch::set_num_threads(1);
#ifdef FORAGE_HAVE_OMP
  // The OpenMP thread count is per thread: a new std::thread starts from the default.
  omp_set_num_threads(1);
#endif
}

std::string TorchVersion() { return TORCH_VERSION; }

int TorchThreads() { return torch::get_num_threads(); }

numerics::Facts NumericsFacts() {
  numerics::Facts f = numerics::LoadedFacts();
  f.torch_version = TorchVersion();
  f.threads = TorchThreads();
  // ATen reports the capability its dispatch chose (after ATEN_CPU_CAPABILITY).
  const std::string config = at::show_config();
  const std::string key = "CPU capability usage: ";
  const auto at = config.find(key);
  if (at != std::string::npos) {
    const auto start = at + key.size();
    f.aten_capability = config.substr(start, config.find('\n', start) - start);
  }
  return f;
}

double EpsilonAt(const EpsilonParams& p, int episode) {
  if (p.schedule == "exponential") return std::max(p.min, p.start * std::exp(-p.decay * episode));
  double eps = p.start;
  for (int e = 0; e < episode; ++e) eps = std::max(p.min, eps * p.decay);
  return std::max(p.min, eps);
}

}  // namespace forage
