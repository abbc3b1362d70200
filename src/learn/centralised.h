// The centralised baseline: one DQN sees the whole team and acts for every agent.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "learn/approach.h"

namespace forage::learn {

// The team's windows stacked (3n channels in), one head of Q-values per agent out.
inline QNetShape CentralShape(QNetShape agent, int agents) {
  agent.in_channels *= agents;
  agent.heads = agents;
  return agent;
}

class CentralisedTeam final : public TeamLearner {
 public:
  explicit CentralisedTeam(const TeamSettings& team)
      : team_(team),
        n_(1 + team.allies),
        learner_(CentralShape(team.agent_shape, n_), team.dqn, team.seed, 0),
        q_(static_cast<size_t>(n_) * kNumActions) {
    cost_.learners = 1;
    cost_.parameters_trained = CountParameters(learner_.online());
  }

  int ActiveAllies(int) const override { return team_.allies; }

  void Act(const World& world, const float* obs, double epsilon, std::span<Action> out) override {
    // The team's windows, back to back, are exactly the stacked 3n-channel input.
    learner_.QValues(obs, q_.data());
    for (int i = 0; i < n_; ++i) {
      out[i] = EpsilonGreedy(&q_[static_cast<size_t>(i) * kNumActions], epsilon,
                             learner_.explore_stream());
    }
    cost_.act_forwards += 1;
    // Every agent sends its window to the central learner each step (float32).
    cost_.central_obs_bytes += static_cast<int64_t>(n_) * world.observation_size() * 4;
  }

  void Record(const World& world, const float* obs, std::span<const Action> actions,
              std::span<const StepOutcome> outcomes, const float* next_obs) override {
    std::vector<std::int64_t> a(n_);
    std::vector<float> r(n_);
    const auto& team = world.team();
    for (int i = 0; i < n_; ++i) {
      a[i] = static_cast<std::int64_t>(actions[team[i]]);
      r[i] = Reward(outcomes[team[i]]);  // each head's target uses its own agent's reward
    }
    learner_.Add(obs, a.data(), r.data(), next_obs);
  }

  void Learn() override { UpdateIfDue(learner_, cost_); }

  void EndLifetime(int) override {}
  LearnCost cost() const override { return cost_; }

  std::string ParameterBytes() const override { return LearnerBytes(learner_); }

  std::vector<std::pair<std::string, std::string>> ModelFiles() const override {
    return {LearnerModel(model_files::Central(), learner_)};
  }
  void LoadModels(const ReadModelFile& read_file) override {
    LoadNet(learner_.online(), read_file, model_files::Central());
  }
  std::string ActingParameterBytes() const override {
    std::string out;
    AppendBytes(learner_.online(), out);
    return out;
  }

 private:
  TeamSettings team_;
  int n_;
  DqnLearner learner_;
  std::vector<float> q_;
  LearnCost cost_;
};

}  // namespace forage::learn
