// `forage simulate`: episodes of a suite's world with scripted team policies (no
// learning), written as a trace.
#pragma once

#include <cstdint>
#include <string>

#include "config/config.h"

namespace forage {

enum class TeamPolicy { kGreedy, kRandom };

struct SimulateOptions {
  int episodes = 1;
  std::uint64_t seed = 0;
  TeamPolicy team_policy = TeamPolicy::kGreedy;
  std::string trace_dir;
};

// Writes trace_dir/{trace.csv,resources.csv,config.toml}. Throws OutputError.
void Simulate(const Config& config, const SimulateOptions& options);

}  // namespace forage
