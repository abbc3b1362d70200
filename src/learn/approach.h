// The building blocks an approach is made of (learn/dqn.h and the Q-network), its
// settings, and the factory that knows every approach (learn/factory.cc). Adding an
// approach: docs/adding-an-approach.md. Torch.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

// A network as a model file: torch::save of the module (its parameters by name).
inline std::string SaveNet(const QNet& net) {
  std::ostringstream out;
  torch::save(net, out);
  return out.str();
}

inline std::string ShapeText(c10::IntArrayRef sizes) {
  std::string out = "[";
  for (size_t i = 0; i < sizes.size(); ++i) out += (i ? ", " : "") + std::to_string(sizes[i]);
  return out + "]";
}

// Loads model file NAME (read through READ_FILE) into NET, whose shape it must have:
// every parameter by name, of the same sizes, float32. NET is unchanged on error.
inline void LoadNet(QNet& net, const ReadModelFile& read_file, const std::string& name) {
  const std::string bytes = read_file(name);
  QNet loaded(net->shape);
  try {
    std::istringstream in(bytes);
    torch::load(loaded, in);
  } catch (const c10::Error& e) {
    const std::string why = e.what_without_backtrace();
    throw ModelError(name + ": not a network of this run's shape that forage saved (" +
                     why.substr(0, why.find('\n')) + ")");
  }
  const auto want = net->named_parameters();
  const auto got = loaded->named_parameters();
  for (const auto& p : want) {
    const torch::Tensor* t = got.find(p.key());
    if (!t || !t->defined()) throw ModelError(name + ": has no parameter " + p.key());
    if (t->sizes() != p.value().sizes()) {
      throw ModelError(name + ": parameter " + p.key() + " is " + ShapeText(t->sizes()) +
                       ", the network of this run's config needs " + ShapeText(p.value().sizes()) +
                       " ([network] and env.window decide it)");
    }
    if (t->scalar_type() != torch::kFloat32) {
      throw ModelError(name + ": parameter " + p.key() + " is not float32");
    }
  }
  torch::NoGradGuard no_grad;
  for (const auto& p : want) p.value().copy_(*got.find(p.key()));
}

// The model file of a learner's online network (the one that acts).
inline std::pair<std::string, std::string> LearnerModel(const std::string& name,
                                                        const DqnLearner& learner) {
  return {name, SaveNet(learner.online())};
}

}  // namespace forage::learn
