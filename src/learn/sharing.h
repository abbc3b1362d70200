// The paper's approach: one DQN leader learns; at the end of each lifetime its model,
// mutated, is shared with the allies, who act on it without exploring or learning. The
// sharing goes through [channel] (learn/channel.h); its defaults are a perfect channel.
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "learn/approach.h"
#include "learn/channel.h"
#include "learn/stacked_allies.h"

namespace forage::learn {

class SharingTeam final : public TeamLearner {
 public:
  SharingTeam(const TeamSettings& team, const MutationParams& mutation,
              const ChannelParams& channel = {})
      : team_(team),
        mutation_(mutation),
        channel_(channel),
        leader_(team.agent_shape, team.dqn, team.seed, 0),
        mutation_stream_(team.seed, "mutation"),
        loss_stream_(team.seed, "channel/loss") {
    // What an ally holds before its first share arrives: the leader's initial network.
    if (!channel_.perfect()) {
      for (int i = 0; i < team_.allies; ++i) received_.push_back(DeepCopy(leader_.online()));
    }
    cost_.learners = 1;
    cost_.params_per_copy = CountParameters(leader_.online());
    cost_.parameters_trained = cost_.params_per_copy;
  }

  int ActiveAllies(int lifetime) const override { return lifetime == 0 ? 0 : team_.allies; }

  void Act(const World& world, const float* obs, double epsilon, std::span<Action> out) override {
    float q[kNumActions];
    leader_.QValues(obs, q);
    out[0] = EpsilonGreedy(q, epsilon, leader_.explore_stream());
    const int allies = static_cast<int>(world.team().size()) - 1;
    cost_.act_forwards += 1 + allies;
    if (allies == 0) return;
    FORAGE_CHECK_EQ(allies, static_cast<int>(allies_.size()));
    ally_q_.resize(static_cast<size_t>(allies) * kNumActions);
    stacked_.QValues(obs + world.observation_size(), ally_q_.data());
    // Allies never explore: epsilon 0.
    for (int i = 0; i < allies; ++i)
      out[1 + i] = static_cast<Action>(Argmax(&ally_q_[i * kNumActions]));
  }

  void Record(const World& world, const float* obs, std::span<const Action> actions,
              std::span<const StepOutcome> outcomes, const float* next_obs) override {
    // Only the leader's experience is stored; the allies' rewards are recorded by the
    // runner for the role analysis.
    const std::int64_t a = static_cast<std::int64_t>(actions[0]);
    const float r = Reward(outcomes[0]);
    leader_.Add(obs, &a, &r, next_obs);
  }

  void Learn() override { UpdateIfDue(leader_, cost_); }

  void EndLifetime(int lifetime) override {
    allies_.clear();
    for (int i = 0; i < team_.allies; ++i) {
      QNet copy = DeepCopy(leader_.online());
      if (mutation_.lineage == "persistent") {
        // The same stream from its start at every sharing: ally i's noise is drawn once.
        Stream lineage(team_.seed, "lineage", i);
        Mutate(copy, mutation_, lineage);
      } else {
        Mutate(copy, mutation_, mutation_stream_);
      }
      if (channel_.perfect()) {
        allies_.push_back(copy);
        cost_.bytes_shared += cost_.params_per_copy * 4;
        continue;
      }
      cost_.bytes_shared += Transmit(copy, received_[i], channel_, loss_stream_);
      allies_.push_back(DeepCopy(received_[i]));
    }
    stacked_.Stack(allies_);
    cost_.sharings++;
  }

  LearnCost cost() const override { return cost_; }

  std::string ParameterBytes() const override {
    std::string out;
    AppendLearnerBytes(leader_, out);
    for (const auto& a : allies_) AppendBytes(a, out);
    return out;
  }

  std::vector<std::pair<std::string, std::string>> ModelFiles() const override {
    std::vector<std::pair<std::string, std::string>> files = {
        LearnerModel(model_files::Leader(), leader_)};
    for (size_t i = 0; i < allies_.size(); ++i) {
      files.emplace_back(model_files::Ally(static_cast<int>(i) + 1), SaveNet(allies_[i]));
    }
    return files;
  }

  void LoadModels(const ReadModelFile& read_file) override {
    std::vector<QNet> allies;
    for (int i = 0; i < team_.allies; ++i) {
      QNet ally(team_.agent_shape);
      LoadNet(ally, read_file, model_files::Ally(i + 1));
      allies.push_back(ally);
    }
    LoadNet(leader_.online(), read_file, model_files::Leader());
    allies_ = std::move(allies);
    stacked_.Stack(allies_);
  }

  std::string ActingParameterBytes() const override {
    std::string out;
    AppendBytes(leader_.online(), out);
    for (const auto& a : allies_) AppendBytes(a, out);
    return out;
  }

  // For tests: the allies' networks.
  const std::vector<QNet>& allies() const { return allies_; }
  const QNet& leader() const { return leader_.online(); }

 private:
  TeamSettings team_;
  MutationParams mutation_;
  ChannelParams channel_;
  DqnLearner leader_;
  std::vector<QNet> allies_;
  StackedAllies stacked_;
  std::vector<float> ally_q_;
  Stream mutation_stream_;
  Stream loss_stream_;
  std::vector<QNet> received_;  // what each ally holds, through an imperfect channel
  LearnCost cost_;
};

}  // namespace forage::learn
