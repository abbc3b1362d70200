// The building blocks an approach is made of (learn/dqn.h and the Q-network), its
// settings, and the factory that knows every approach (learn/factory.cc). Adding an
// approach: docs/adding-an-approach.md. Torch.
#pragma once

#include <cstdint>
#include <memory>

#include "config/config.h"
#include "core/check.h"
#include "learn/dqn.h"
#include "learn/qnet.h"
#include "learn/team.h"

namespace forage::learn {

// What every approach is built from: the team's size, a single agent's Q-network shape,
// its DQN settings (the replay capped at what the run can store) and the run's seed.
// Each approach takes these and only the settings of its own (sharing: mutation).
struct TeamSettings {
  int allies = 0;
  QNetShape agent_shape;  // one agent's window in, one head of Q-values out
  DqnParams dqn;
  std::uint64_t seed = 0;
};

TeamSettings TeamSettingsFor(const Config& c, std::uint64_t seed);

inline float Reward(const StepOutcome& o) { return static_cast<float>(o.reward()); }

}  // namespace forage::learn
