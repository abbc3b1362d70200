// The learning machinery, for the learners, their tests and their benchmarks: the
// Q-network, replay memory, the DQN learner, model sharing, and the three approaches
// behind TeamLearner. Includes torch: only learn/, tests/learn and bench/ include it.
//
// No torch random generator is used anywhere: initial weights, mutation noise, replay
// sampling and exploration all draw from the run's named Streams, so that two runs in
// two threads of one process cannot disturb each other's numbers.
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "core/check.h"
#include "core/random.h"
#include "learn/cost_model.h"
#include "learn/team.h"

namespace forage::learn {

// ---------------------------------------------------------------------------------------
// Q-network: Conv(in->c1, 3x3, pad 1), ReLU, Conv(c1->c2, 3x3, stride 2), ReLU,
// Linear(c2*k*k -> hidden), ReLU, Linear(hidden -> heads*4).
struct QNetShape {
  int in_channels = 3;
  int heads = 1;
  int window = 21;
  NetworkParams net;
  int conv2_side() const { return (window - 3) / 2 + 1; }
  int flat() const { return net.conv2_channels * conv2_side() * conv2_side(); }
  int outputs() const { return heads * kNumActions; }
};

struct QNetImpl : torch::nn::Module {
  explicit QNetImpl(const QNetShape& s)
      : shape(s),
        conv1(register_module(
            "conv1", torch::nn::Conv2d(torch::nn::Conv2dOptions(s.in_channels, s.net.conv1_channels, 3)
                                           .padding(1)))),
        conv2(register_module(
            "conv2", torch::nn::Conv2d(torch::nn::Conv2dOptions(s.net.conv1_channels,
                                                                s.net.conv2_channels, 3)
                                           .stride(2)))),
        fc1(register_module("fc1", torch::nn::Linear(s.flat(), s.net.hidden))),
        fc2(register_module("fc2", torch::nn::Linear(s.net.hidden, s.outputs()))) {}

  torch::Tensor forward(torch::Tensor x) {
    x = torch::relu(conv1->forward(x));
    x = torch::relu(conv2->forward(x));
    x = torch::relu(fc1->forward(x.flatten(1)));
    return fc2->forward(x);
  }

  // Q-values of one observation, without autograd. The fully connected layers run as
  // matrix-vector products: OpenBLAS's GEMM packs the whole 3200x128 weight matrix for a
  // single row, which made the layer five times slower than GEMV (measured 133 vs 27 us).
  void Infer(const float* obs, float* q) {
    torch::NoGradGuard no_grad;
    auto x = torch::from_blob(const_cast<float*>(obs),
                              {1, shape.in_channels, shape.window, shape.window});
    x = torch::relu(conv1->forward(x));
    x = torch::relu(conv2->forward(x));
    x = torch::relu(torch::addmv(fc1->bias, fc1->weight, x.flatten()));
    auto out = torch::addmv(fc2->bias, fc2->weight, x);
    std::memcpy(q, out.data_ptr<float>(), sizeof(float) * shape.outputs());
  }

  QNetShape shape;
  torch::nn::Conv2d conv1;
  torch::nn::Conv2d conv2;
  torch::nn::Linear fc1, fc2;
};
TORCH_MODULE(QNet);

inline float* FloatData(const torch::Tensor& t) { return t.data_ptr<float>(); }

// PyTorch's default layer init (uniform within +-1/sqrt(fan_in) for weights and biases),
// drawn from our own stream.
inline void InitParameters(QNet& net, Stream& stream) {
  torch::NoGradGuard no_grad;
  double bound = 1.0;
  for (auto& p : net->parameters()) {
    if (p.dim() > 1) bound = 1.0 / std::sqrt(static_cast<double>(p.numel() / p.size(0)));
    float* d = FloatData(p);
    for (int64_t i = 0; i < p.numel(); ++i) d[i] = static_cast<float>((2 * stream.Uniform() - 1) * bound);
  }
}

// A deep copy: a new module whose parameters are copies, never aliases (a module handle
// copied with = would share them).
inline QNet DeepCopy(const QNet& source) {
  QNet copy(source->shape);
  torch::NoGradGuard no_grad;
  auto dst = copy->parameters();
  auto src = source->parameters();
  for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
  return copy;
}

inline void CopyInto(const QNet& source, QNet& target) {
  torch::NoGradGuard no_grad;
  auto dst = target->parameters();
  auto src = source->parameters();
  for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
}

inline void AppendBytes(const QNet& net, std::string& out) {
  for (const auto& p : net->parameters()) {
    out.append(reinterpret_cast<const char*>(p.data_ptr<float>()), p.numel() * sizeof(float));
  }
}

inline int64_t CountParameters(const QNet& net) {
  int64_t n = 0;
  for (const auto& p : net->parameters()) n += p.numel();
  return n;
}

// Model sharing's mutation: every parameter tensor p <- p + scale * N(0,1) of its shape,
// scale = sigma (absolute) or sigma * mean|p| (relative).
inline void Mutate(QNet& net, const MutationParams& m, Stream& stream) {
  torch::NoGradGuard no_grad;
  for (auto& p : net->parameters()) {
    float* d = FloatData(p);
    double scale = m.sigma;
    if (m.mode == "relative") {
      double mean_abs = 0;
      for (int64_t i = 0; i < p.numel(); ++i) mean_abs += std::fabs(d[i]);
      scale *= mean_abs / static_cast<double>(p.numel());
    }
    for (int64_t i = 0; i < p.numel(); ++i) d[i] += static_cast<float>(scale * stream.Normal());
  }
}

inline int Argmax(const float* q) {
  int best = 0;
  for (int a = 1; a < kNumActions; ++a) {
    if (q[a] > q[best]) best = a;
  }
  return best;
}

// ---------------------------------------------------------------------------------------
// Replay memory: preallocated tensors, a ring buffer, uniform sampling from a Stream.
// A run's DQN settings with the replay memory no larger than what the run can store
// (training steps; one transition per learner per step): the same draws, the same bits.
inline DqnParams Capped(const Config& c) {
  DqnParams p = c.dqn;
  p.replay_capacity = static_cast<int>(ReplaySlots(c));
  return p;
}

class Replay {
 public:
  Replay(int capacity, int obs_floats, int heads)
      : capacity_(capacity),
        obs_floats_(obs_floats),
        heads_(heads),
        states_(torch::zeros({capacity, obs_floats})),
        next_states_(torch::zeros({capacity, obs_floats})),
        actions_(torch::zeros({capacity, heads}, torch::kInt64)),
        rewards_(torch::zeros({capacity, heads})) {}

  void Add(const float* obs, const std::int64_t* actions, const float* rewards,
           const float* next_obs) {
    const int64_t i = next_;
    std::memcpy(FloatData(states_) + i * obs_floats_, obs, sizeof(float) * obs_floats_);
    std::memcpy(FloatData(next_states_) + i * obs_floats_, next_obs, sizeof(float) * obs_floats_);
    std::memcpy(actions_.data_ptr<int64_t>() + i * heads_, actions, sizeof(int64_t) * heads_);
    std::memcpy(FloatData(rewards_) + i * heads_, rewards, sizeof(float) * heads_);
    next_ = (next_ + 1) % capacity_;
    size_ = std::min<int64_t>(size_ + 1, capacity_);
  }

  int64_t size() const { return size_; }

  struct Batch {
    torch::Tensor states, actions, rewards, next_states;
  };
  Batch Sample(int batch, Stream& stream) {
    auto index = torch::empty({batch}, torch::kInt64);
    auto* idx = index.data_ptr<int64_t>();
    for (int b = 0; b < batch; ++b) idx[b] = static_cast<int64_t>(stream.Below(size_));
    return {states_.index_select(0, index), actions_.index_select(0, index),
            rewards_.index_select(0, index), next_states_.index_select(0, index)};
  }

 private:
  int64_t capacity_, obs_floats_, heads_;
  torch::Tensor states_, next_states_, actions_, rewards_;
  int64_t next_ = 0, size_ = 0;
};

// ---------------------------------------------------------------------------------------
// One DQN learner: online and target networks, Adam, replay, its own streams.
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
    optimizer_ = std::make_unique<torch::optim::Adam>(
        online_->parameters(), torch::optim::AdamOptions(p.learning_rate));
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
      auto next_q = target_->forward(batch.next_states.view(view)).view({B, shape_.heads, kNumActions});
      // Episodes end by time limit only: bootstrap from the next state (not terminal).
      y = batch.rewards + params_.discount * std::get<0>(next_q.max(2));
    }
    auto q = online_->forward(batch.states.view(view))
                 .view({B, shape_.heads, kNumActions})
                 .gather(2, batch.actions.unsqueeze(2))
                 .squeeze(2);
    auto loss = torch::nn::functional::huber_loss(
        q, y, torch::nn::functional::HuberLossFuncOptions().delta(params_.huber_delta));
    optimizer_->zero_grad();
    loss.backward();
    if (params_.grad_clip > 0) torch::nn::utils::clip_grad_norm_(online_->parameters(), params_.grad_clip);
    optimizer_->step();
    ++updates_;
    if (updates_ % params_.target_update == 0) CopyInto(online_, target_);
  }

  int64_t updates() const { return updates_; }
  int batch_size() const { return params_.batch_size; }

 private:
  DqnParams params_;
  QNetShape shape_;
  QNet online_, target_;
  std::unique_ptr<torch::optim::Adam> optimizer_;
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

inline QNetShape ShapeFor(const Config& c, int in_channels, int heads) {
  QNetShape s;
  s.in_channels = in_channels;
  s.heads = heads;
  s.window = c.world.env.window();
  s.net = c.network;
  return s;
}

inline float Reward(const StepOutcome& o) { return static_cast<float>(o.reward()); }

// ---------------------------------------------------------------------------------------
// Allies of the sharing approach run their fixed networks as one batched computation:
// grouped convolutions over stacked conv weights (one call per layer for the whole
// team), then a matrix-vector product per network for the linear layers. Restacked only
// at a sharing, when the allies' models change.
class StackedAllies {
 public:
  void Stack(const std::vector<QNet>& nets) {
    torch::NoGradGuard no_grad;
    n_ = static_cast<int>(nets.size());
    fc1_w_.clear();
    fc1_b_.clear();
    fc2_w_.clear();
    fc2_b_.clear();
    if (n_ == 0) return;
    shape_ = nets[0]->shape;
    auto cat = [&](auto get) {
      std::vector<torch::Tensor> parts;
      for (const auto& n : nets) parts.push_back(get(n));
      return torch::cat(parts, 0).contiguous();
    };
    w1_ = cat([](const QNet& n) { return n->conv1->weight; });
    b1_ = cat([](const QNet& n) { return n->conv1->bias; });
    w2_ = cat([](const QNet& n) { return n->conv2->weight; });
    b2_ = cat([](const QNet& n) { return n->conv2->bias; });
    for (const auto& n : nets) {
      fc1_w_.push_back(n->fc1->weight);
      fc1_b_.push_back(n->fc1->bias);
      fc2_w_.push_back(n->fc2->weight);
      fc2_b_.push_back(n->fc2->bias);
    }
  }

  // obs: n observations back to back; q: n x 4 Q-values.
  void QValues(const float* obs, float* q) const {
    torch::NoGradGuard no_grad;
    const int w = shape_.window;
    auto x = torch::from_blob(const_cast<float*>(obs), {1, n_ * shape_.in_channels, w, w});
    const std::vector<int64_t> zero{0, 0}, one{1, 1}, two{2, 2};
    x = torch::relu(torch::conv2d(x, w1_, b1_, /*stride=*/one, /*padding=*/one, /*dilation=*/one, n_));
    x = torch::relu(torch::conv2d(x, w2_, b2_, /*stride=*/two, /*padding=*/zero, /*dilation=*/one, n_));
    x = x.view({n_, shape_.flat()});
    // Per-network matrix-vector products: batched GEMM over [n,1,flat] rows is slower
    // than n GEMVs here (measured 585 vs 179 us for 5 networks).
    for (int i = 0; i < n_; ++i) {
      auto h = torch::relu(torch::addmv(fc1_b_[i], fc1_w_[i], x[i]));
      auto out = torch::addmv(fc2_b_[i], fc2_w_[i], h);
      std::memcpy(q + i * kNumActions, FloatData(out), sizeof(float) * kNumActions);
    }
  }

 private:
  int n_ = 0;
  QNetShape shape_;
  torch::Tensor w1_, b1_, w2_, b2_;
  // The networks' own fully connected parameters (shared, read-only between sharings).
  std::vector<torch::Tensor> fc1_w_, fc1_b_, fc2_w_, fc2_b_;
};

// ---------------------------------------------------------------------------------------
class SharingTeam final : public TeamLearner {
 public:
  SharingTeam(const Config& c, std::uint64_t seed)
      : config_(c),
        leader_(ShapeFor(c, kObsChannels, 1), Capped(c), seed, 0),
        mutation_stream_(seed, "mutation") {
    cost_.learners = 1;
    cost_.params_per_copy = CountParameters(leader_.online());
    cost_.parameters_trained = cost_.params_per_copy;
  }

  int ActiveAllies(int lifetime) const override {
    return lifetime == 0 ? 0 : config_.world.env.allies;
  }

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
    for (int i = 0; i < allies; ++i) out[1 + i] = static_cast<Action>(Argmax(&ally_q_[i * kNumActions]));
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
    for (int i = 0; i < config_.world.env.allies; ++i) {
      QNet copy = DeepCopy(leader_.online());
      Mutate(copy, config_.mutation, mutation_stream_);
      allies_.push_back(copy);
    }
    stacked_.Stack(allies_);
    cost_.sharings++;
    cost_.bytes_shared += static_cast<int64_t>(allies_.size()) * cost_.params_per_copy * 4;
  }

  LearnCost cost() const override { return cost_; }

  std::string ParameterBytes() const override {
    std::string out;
    AppendBytes(leader_.online(), out);
    AppendBytes(leader_.target(), out);
    for (const auto& a : allies_) AppendBytes(a, out);
    return out;
  }

  // For tests: the allies' networks.
  const std::vector<QNet>& allies() const { return allies_; }
  const QNet& leader() const { return leader_.online(); }

 private:
  Config config_;
  DqnLearner leader_;
  std::vector<QNet> allies_;
  StackedAllies stacked_;
  std::vector<float> ally_q_;
  Stream mutation_stream_;
  LearnCost cost_;
};

class MarlTeam final : public TeamLearner {
 public:
  MarlTeam(const Config& c, std::uint64_t seed) : config_(c) {
    const int n = 1 + c.world.env.allies;
    for (int i = 0; i < n; ++i) {
      learners_.push_back(std::make_unique<DqnLearner>(ShapeFor(c, kObsChannels, 1), Capped(c), seed, i));
    }
    cost_.learners = n;
    cost_.params_per_copy = 0;
    cost_.parameters_trained = n * CountParameters(learners_[0]->online());
  }

  int ActiveAllies(int) const override { return config_.world.env.allies; }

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
    const auto& team = world.team();
    for (size_t i = 0; i < team.size(); ++i) {
      const std::int64_t a = static_cast<std::int64_t>(actions[team[i]]);
      const float r = Reward(outcomes[team[i]]);
      const size_t off = i * world.observation_size();
      learners_[i]->Add(obs + off, &a, &r, next_obs + off);
    }
  }

  void Learn() override {
    for (auto& l : learners_) UpdateIfDue(*l, cost_);
  }

  void EndLifetime(int) override {}
  LearnCost cost() const override { return cost_; }

  std::string ParameterBytes() const override {
    std::string out;
    for (const auto& l : learners_) {
      AppendBytes(l->online(), out);
      AppendBytes(l->target(), out);
    }
    return out;
  }

  DqnLearner& learner(int i) { return *learners_[i]; }

 private:
  Config config_;
  std::vector<std::unique_ptr<DqnLearner>> learners_;
  LearnCost cost_;
};

class CentralisedTeam final : public TeamLearner {
 public:
  CentralisedTeam(const Config& c, std::uint64_t seed)
      : config_(c),
        n_(1 + c.world.env.allies),
        learner_(ShapeFor(c, kObsChannels * n_, n_), Capped(c), seed, 0),
        q_(static_cast<size_t>(n_) * kNumActions) {
    cost_.learners = 1;
    cost_.parameters_trained = CountParameters(learner_.online());
  }

  int ActiveAllies(int) const override { return config_.world.env.allies; }

  void Act(const World& world, const float* obs, double epsilon, std::span<Action> out) override {
    // The team's windows, back to back, are exactly the stacked 3n-channel input.
    learner_.QValues(obs, q_.data());
    for (int i = 0; i < n_; ++i) {
      out[i] = EpsilonGreedy(&q_[static_cast<size_t>(i) * kNumActions], epsilon, learner_.explore_stream());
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

  std::string ParameterBytes() const override {
    std::string out;
    AppendBytes(learner_.online(), out);
    AppendBytes(learner_.target(), out);
    return out;
  }

 private:
  Config config_;
  int n_;
  DqnLearner learner_;
  std::vector<float> q_;
  LearnCost cost_;
};

}  // namespace forage::learn
