// The allies of model sharing, evaluated as one batched computation. Torch.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "core/check.h"
#include "learn/qnet.h"

namespace forage::learn {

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
    x = torch::relu(
        torch::conv2d(x, w1_, b1_, /*stride=*/one, /*padding=*/one, /*dilation=*/one, n_));
    x = torch::relu(
        torch::conv2d(x, w2_, b2_, /*stride=*/two, /*padding=*/zero, /*dilation=*/one, n_));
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

}  // namespace forage::learn
