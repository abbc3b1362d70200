// Parameter sharing (beyond the paper): one Q-network that every team agent acts on, and
// one replay memory fed by every agent's transitions, as IQL with parameter sharing in
// EPyMARL and BenchMARL. Each agent explores with the leader's epsilon schedule. One
// update every dqn.update_every steps, as a single DQN learner makes: the same compute
// as model sharing's leader, on five times the experience. No mutation, no sharings.
// A robot team would send every transition to wherever the network learns and the
// network back to every robot; in simulation nothing is communicated.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "learn/approach.h"

namespace forage::learn {

class SharedDqnTeam final : public TeamLearner {
 public:
  // DQN: the team's settings with the replay capped at team x training steps (Capped).
  SharedDqnTeam(const TeamSettings& team, const DqnParams& dqn)
      : team_(team), learner_(team.agent_shape, dqn, team.seed, 0) {
    cost_.learners = 1;
    cost_.parameters_trained = CountParameters(learner_.online());
  }

  int ActiveAllies(int) const override { return team_.allies; }

  void Act(const World& world, const float* obs, double epsilon, std::span<Action> out) override {
    float q[kNumActions];
    const int n = static_cast<int>(world.team().size());
    for (int i = 0; i < n; ++i) {
      learner_.QValues(obs + static_cast<size_t>(i) * world.observation_size(), q);
      out[i] = EpsilonGreedy(q, epsilon, learner_.explore_stream());
    }
    cost_.act_forwards += n;
  }

  void Record(const World& world, const float* obs, std::span<const Action> actions,
              std::span<const StepOutcome> outcomes, const float* next_obs) override {
    // Every agent's transition, with its own window and reward, into the one memory.
    ForEachAgentTransition(world, obs, actions, outcomes, next_obs,
                           [&](size_t, const float* o, const std::int64_t* a, const float* r,
                               const float* next) { learner_.Add(o, a, r, next); });
  }

  void Learn() override {
    // By environment steps, not by stored transitions (which come five at a time).
    ++steps_;
    const DqnParams& p = learner_.params();
    if (learner_.stored() < std::max(p.warmup, 1) || steps_ % p.update_every != 0) return;
    learner_.Update();
    cost_.updates++;
    cost_.update_samples += learner_.batch_size();
  }

  void EndLifetime(int) override {}
  LearnCost cost() const override { return cost_; }

  std::string ParameterBytes() const override { return LearnerBytes(learner_); }

  std::vector<std::pair<std::string, std::string>> ModelFiles() const override {
    return {LearnerModel(model_files::Shared(), learner_)};
  }
  void LoadModels(const ReadModelFile& read_file) override {
    LoadNet(learner_.online(), read_file, model_files::Shared());
  }
  std::string ActingParameterBytes() const override {
    std::string out;
    AppendBytes(learner_.online(), out);
    return out;
  }

  // For tests: the one learner every agent's transitions go to.
  const DqnLearner& learner() const { return learner_; }

 private:
  TeamSettings team_;
  DqnLearner learner_;
  std::int64_t steps_ = 0;
  LearnCost cost_;
};

}  // namespace forage::learn
