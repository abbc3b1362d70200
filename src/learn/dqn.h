// One DQN learner (online and target networks, its optimiser, replay, its streams) and
// epsilon-greedy action choice. Torch.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <memory>

#include "learn/qnet.h"
#include "learn/replay.h"
#include "learn/team.h"

namespace forage::learn {

// FORAGE_FAULT=td-sign breaks every DQN learner on purpose (its TD target negated), so that
// tests/run/learning_test.sh can show the golden check failing for a learner that does not
// learn. Never set otherwise: it is said on stderr once per process.
inline bool TdSignFault() {
  static const bool on = [] {
    const char* v = std::getenv("FORAGE_FAULT");
    const bool set = v && std::string(v) == "td-sign";
    if (set) std::fprintf(stderr, "forage: FORAGE_FAULT=td-sign: every DQN learner is broken on purpose\n");
    return set;
  }();
  return on;
}

// dqn.optimizer at dqn.learning_rate, with torch's defaults otherwise.
inline std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(
    const DqnParams& p, std::vector<torch::Tensor> parameters) {
  if (p.optimizer == "sgd")
    return std::make_unique<torch::optim::SGD>(parameters,
                                               torch::optim::SGDOptions(p.learning_rate));
  if (p.optimizer == "rmsprop")
    return std::make_unique<torch::optim::RMSprop>(parameters,
                                                   torch::optim::RMSpropOptions(p.learning_rate));
  return std::make_unique<torch::optim::Adam>(parameters,
                                              torch::optim::AdamOptions(p.learning_rate));
}

// One DQN learner: online and target networks, dqn.optimizer, replay, its own streams.
class DqnLearner {
 public:
  DqnLearner(const QNetShape& shape, const DqnParams& p, std::uint64_t seed, int index)
      : params_(p),
        shape_(shape),
        online_(shape),
        target_(shape),
        replay_(p.replay_capacity, shape.in_channels * shape.window * shape.window, shape.heads),
        sample_stream_(seed, "replay", index),
        explore_stream_(seed, "explore", index) {
    Stream init(seed, "init", index);
    InitParameters(online_, init);
    CopyInto(online_, target_);
    optimizer_ = MakeOptimizer(p, online_->parameters());
  }

  QNet& online() { return online_; }
  const QNet& online() const { return online_; }
  const QNet& target() const { return target_; }
  Stream& explore_stream() { return explore_stream_; }

  // Q-values of one observation (heads x 4 floats) into q.
  void QValues(const float* obs, float* q) { online_->Infer(obs, q); }

  void Add(const float* obs, const std::int64_t* actions, const float* rewards,
           const float* next_obs) {
    replay_.Add(obs, actions, rewards, next_obs);
    ++steps_;
  }

  // An update every update_every stored steps, once the warm-up is over.
  bool UpdateDue() const {
    return replay_.size() >= std::max(params_.warmup, 1) && steps_ % params_.update_every == 0;
  }

  void Update() {
    const int B = params_.batch_size;
    auto batch = replay_.Sample(B, sample_stream_);
    const auto view = std::vector<int64_t>{B, shape_.in_channels, shape_.window, shape_.window};
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      auto next_q =
          target_->forward(batch.next_states.view(view)).view({B, shape_.heads, kNumActions});
      // Episodes end by time limit only: bootstrap from the next state (not terminal).
      y = batch.rewards + params_.discount * std::get<0>(next_q.max(2));
      if (TdSignFault()) y = -y;
    }
    auto q = online_->forward(batch.states.view(view))
                 .view({B, shape_.heads, kNumActions})
                 .gather(2, batch.actions.unsqueeze(2))
                 .squeeze(2);
    auto loss = torch::nn::functional::huber_loss(
        q, y, torch::nn::functional::HuberLossFuncOptions().delta(params_.huber_delta));
    optimizer_->zero_grad();
    loss.backward();
    if (params_.grad_clip > 0)
      torch::nn::utils::clip_grad_norm_(online_->parameters(), params_.grad_clip);
    optimizer_->step();
    ++updates_;
    if (updates_ % params_.target_update == 0) CopyInto(online_, target_);
  }

  int64_t updates() const { return updates_; }
  int64_t stored() const { return replay_.size(); }
  const DqnParams& params() const { return params_; }
  int batch_size() const { return params_.batch_size; }

 private:
  DqnParams params_;
  QNetShape shape_;
  QNet online_, target_;
  std::unique_ptr<torch::optim::Optimizer> optimizer_;
  Replay replay_;
  Stream sample_stream_, explore_stream_;
  int64_t steps_ = 0, updates_ = 0;
};

inline void UpdateIfDue(DqnLearner& learner, LearnCost& cost) {
  if (!learner.UpdateDue()) return;
  learner.Update();
  cost.updates++;
  cost.update_samples += learner.batch_size();
}

// epsilon-greedy over a row of 4 Q-values. The uniform draw is always made so that the
// stream's use does not depend on the network's output.
inline Action EpsilonGreedy(const float* q, double epsilon, Stream& stream) {
  const bool explore = stream.Uniform() < epsilon;
  if (explore) return static_cast<Action>(stream.Below(kNumActions));
  return static_cast<Action>(Argmax(q));
}

}  // namespace forage::learn
