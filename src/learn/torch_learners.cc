// The torch-facing entry points of learn/team.h. The machinery is in torch_learners.h.
#include <dlfcn.h>
#include <torch/version.h>

#include <fstream>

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

std::string BlasLibrary() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    if (path.find("libblas.so") != std::string::npos || path.find("libopenblas") != std::string::npos) {
      return path;
    }
  }
  return "unknown";
}

std::string BlasCore() {
  using Fn = char* (*)();
  if (auto f = reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, "openblas_get_corename"))) {
    std::string core = f();
    if (auto g = reinterpret_cast<Fn>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) {
      return core + " (" + std::string(g()) + ")";
    }
    return core;
  }
  return "unknown";
}

int TorchThreads() { return torch::get_num_threads(); }

double EpsilonAt(const EpsilonParams& p, int episode) {
  if (p.schedule == "exponential") return std::max(p.min, p.start * std::exp(-p.decay * episode));
  double eps = p.start;
  for (int e = 0; e < episode; ++e) eps = std::max(p.min, eps * p.decay);
  return std::max(p.min, eps);
}

}  // namespace forage
