// The MARL baseline: every team agent is an independent DQN learner.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "learn/approach.h"

namespace forage::learn {

class MarlTeam final : public TeamLearner {
 public:
  explicit MarlTeam(const TeamSettings& team) : team_(team) {
    const int n = 1 + team.allies;
    for (int i = 0; i < n; ++i) {
      learners_.push_back(std::make_unique<DqnLearner>(team.agent_shape, team.dqn, team.seed, i));
    }
    cost_.learners = n;
    cost_.params_per_copy = 0;
    cost_.parameters_trained = n * CountParameters(learners_[0]->online());
  }

  int ActiveAllies(int) const override { return team_.allies; }

  void Act(const World& world, const float* obs, double epsilon, std::span<Action> out) override {
    float q[kNumActions];
    const int n = static_cast<int>(world.team().size());
    for (int i = 0; i < n; ++i) {
      learners_[i]->QValues(obs + static_cast<size_t>(i) * world.observation_size(), q);
      out[i] = EpsilonGreedy(q, epsilon, learners_[i]->explore_stream());
    }
    cost_.act_forwards += n;
  }

  void Record(const World& world, const float* obs, std::span<const Action> actions,
              std::span<const StepOutcome> outcomes, const float* next_obs) override {
    ForEachAgentTransition(world, obs, actions, outcomes, next_obs,
                           [&](size_t i, const float* o, const std::int64_t* a, const float* r,
                               const float* next) { learners_[i]->Add(o, a, r, next); });
  }

  void Learn() override {
    for (auto& l : learners_) UpdateIfDue(*l, cost_);
  }

  void EndLifetime(int) override {}
  LearnCost cost() const override { return cost_; }

  std::string ParameterBytes() const override {
    std::string out;
    for (const auto& l : learners_) AppendLearnerBytes(*l, out);
    return out;
  }

  std::vector<std::pair<std::string, std::string>> ModelFiles() const override {
    std::vector<std::pair<std::string, std::string>> files;
    for (size_t i = 0; i < learners_.size(); ++i) {
      files.push_back(LearnerModel(model_files::Agent(static_cast<int>(i)), *learners_[i]));
    }
    return files;
  }

  void LoadModels(const ReadModelFile& read_file) override {
    // Every file is read and checked before any network changes.
    std::vector<QNet> nets;
    for (size_t i = 0; i < learners_.size(); ++i) {
      nets.emplace_back(team_.agent_shape);
      LoadNet(nets.back(), read_file, model_files::Agent(static_cast<int>(i)));
    }
    for (size_t i = 0; i < learners_.size(); ++i) CopyInto(nets[i], learners_[i]->online());
  }

  std::string ActingParameterBytes() const override {
    std::string out;
    for (const auto& l : learners_) AppendBytes(l->online(), out);
    return out;
  }

  DqnLearner& learner(int i) { return *learners_[i]; }

 private:
  TeamSettings team_;
  std::vector<std::unique_ptr<DqnLearner>> learners_;
  LearnCost cost_;
};

}  // namespace forage::learn
