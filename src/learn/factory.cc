// The torch-facing entry points of learn/team.h, and the factory: one line per approach.
#include <torch/version.h>

#include "learn/approach.h"
#include "learn/centralised.h"
#include "learn/marl.h"
#include "learn/shared_dqn.h"
#include "learn/sharing.h"

#if __has_include(<omp.h>)
#include <omp.h>
#define FORAGE_HAVE_OMP 1
#endif

namespace forage {

namespace learn {

TeamSettings TeamSettingsFor(const Config& c, std::uint64_t seed) {
  TeamSettings t;
  t.allies = c.world.env.allies;
  t.agent_shape = ShapeFor(c, kObsChannels, 1);
  t.dqn = Capped(c);
  t.seed = seed;
  return t;
}

namespace {
using Make = std::unique_ptr<TeamLearner> (*)(const Config&, std::uint64_t seed);
struct Approach {
  std::string_view name;  // run.approach (config/approaches.h kApproachRows)
  Make make;
};

// Every approach, one line each.
const Approach kApproachFactory[] = {
    {"sharing",
     [](const Config& c, std::uint64_t s) -> std::unique_ptr<TeamLearner> {
       return std::make_unique<SharingTeam>(TeamSettingsFor(c, s), c.mutation, c.channel);
     }},
    {"marl",
     [](const Config& c, std::uint64_t s) -> std::unique_ptr<TeamLearner> {
       return std::make_unique<MarlTeam>(TeamSettingsFor(c, s));
     }},
    {"centralised",
     [](const Config& c, std::uint64_t s) -> std::unique_ptr<TeamLearner> {
       return std::make_unique<CentralisedTeam>(TeamSettingsFor(c, s));
     }},
    {"shared-dqn",
     [](const Config& c, std::uint64_t s) -> std::unique_ptr<TeamLearner> {
       return std::make_unique<SharedDqnTeam>(TeamSettingsFor(c, s),
                                              Capped(c, 1 + c.world.env.allies));
     }},
};

const Approach* FindApproach(std::string_view name) {
  for (const Approach& a : kApproachFactory) {
    if (a.name == name) return &a;
  }
  return nullptr;
}
}  // namespace
}  // namespace learn

bool HasApproach(std::string_view name) { return learn::FindApproach(name) != nullptr; }

std::unique_ptr<TeamLearner> MakeTeamLearner(const Config& config, std::uint64_t seed) {
  const learn::Approach* a = learn::FindApproach(config.run.approach);
  FORAGE_CHECK_EQ(a != nullptr, true);  // the loader accepts only kApproaches, all built here
  return a->make(config, seed);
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
