// Replay memory of a DQN learner. Torch.
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cstdint>

#include "config/config.h"
#include "core/check.h"
#include "core/random.h"
#include "learn/cost_model.h"

namespace forage::learn {

// Replay memory: preallocated tensors, a ring buffer, uniform sampling from a Stream.
// A run's DQN settings with the replay memory no larger than what the run can store
// (training steps x the transitions the learner gets per step): the same draws, the
// same bits, no memory that is never written.
inline DqnParams Capped(const Config& c, int transitions_per_step = 1) {
  DqnParams p = c.dqn;
  p.replay_capacity = static_cast<int>(ReplaySlots(c, transitions_per_step));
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

}  // namespace forage::learn
