// The building blocks an approach is made of (learn/dqn.h and the Q-network), its
// settings, and the factory that knows every approach (learn/factory.cc). Adding an
// approach: docs/adding-an-approach.md. Torch.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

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

// Calls ADD(i, obs, action, reward, next_obs) for every team agent i (World::team() order)
// with its own window and its own reward: how agents that learn alone store a step.
template <class Add>
void ForEachAgentTransition(const World& world, const float* obs, std::span<const Action> actions,
                            std::span<const StepOutcome> outcomes, const float* next_obs, Add add) {
  const auto& team = world.team();
  for (size_t i = 0; i < team.size(); ++i) {
    const std::int64_t a = static_cast<std::int64_t>(actions[team[i]]);
    const float r = Reward(outcomes[team[i]]);
    const size_t off = i * world.observation_size();
    add(i, obs + off, &a, &r, next_obs + off);
  }
}

// The raw bytes of a learner's online and target networks (ParameterBytes).
inline void AppendLearnerBytes(const DqnLearner& learner, std::string& out) {
  AppendBytes(learner.online(), out);
  AppendBytes(learner.target(), out);
}
inline std::string LearnerBytes(const DqnLearner& learner) {
  std::string out;
  AppendLearnerBytes(learner, out);
  return out;
}

}  // namespace forage::learn
