// The Q-network of every approach, its initialisation, copies and mutation. Torch.
//
// No torch random generator is used anywhere: initial weights, mutation noise, replay
// sampling and exploration all draw from the run's named Streams, so that two runs in
// two threads of one process cannot disturb each other's numbers.
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "config/config.h"
#include "core/random.h"
#include "env/world.h"

namespace forage::learn {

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
            "conv1",
            torch::nn::Conv2d(
                torch::nn::Conv2dOptions(s.in_channels, s.net.conv1_channels, 3).padding(1)))),
        conv2(register_module(
            "conv2", torch::nn::Conv2d(
                         torch::nn::Conv2dOptions(s.net.conv1_channels, s.net.conv2_channels, 3)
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
    for (int64_t i = 0; i < p.numel(); ++i)
      d[i] = static_cast<float>((2 * stream.Uniform() - 1) * bound);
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
    if (m.probability >= 1.0) {
      for (int64_t i = 0; i < p.numel(); ++i) d[i] += static_cast<float>(scale * stream.Normal());
      continue;
    }
    // Each scalar is chosen with the probability; both draws are made for every scalar so
    // that the stream's use does not depend on which were chosen.
    for (int64_t i = 0; i < p.numel(); ++i) {
      const bool chosen = stream.Uniform() < m.probability;
      const double z = stream.Normal();
      if (chosen) d[i] += static_cast<float>(scale * z);
    }
  }
}

inline int Argmax(const float* q) {
  int best = 0;
  for (int a = 1; a < kNumActions; ++a) {
    if (q[a] > q[best]) best = a;
  }
  return best;
}

// The shape for a run's window and network, IN_CHANNELS in and HEADS heads of 4 out.
inline QNetShape ShapeFor(const Config& c, int in_channels, int heads) {
  QNetShape s;
  s.in_channels = in_channels;
  s.heads = heads;
  s.window = c.world.env.window();
  s.net = c.network;
  return s;
}

}  // namespace forage::learn
