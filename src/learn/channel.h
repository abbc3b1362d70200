// Model sharing's channel ([channel]): how a shared network reaches one ally. The sender
// encodes it (the whole network, or the largest changes since the ally's last received
// model), at a precision (fp32, fp16, int8 with a per-tensor scale); the message is lost
// with a probability; the ally decodes what arrives onto what it holds. Torch.
#pragma once

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <vector>

#include "config/config.h"
#include "core/random.h"
#include "learn/qnet.h"

namespace forage::learn {

// Bytes a value takes on the channel at a precision.
inline int BytesPerValue(const std::string& precision) {
  return precision == "fp16" ? 2 : precision == "int8" ? 1 : 4;
}

// The values as the receiver decodes them: fp16 rounds each to the nearest half; int8
// sends round(v / scale), scale = max |v| / 127 (one fp32 per tensor), and decodes q * scale.
inline void EncodeDecode(std::vector<float>& values, const std::string& precision) {
  if (precision == "fp16") {
    for (float& v : values) v = static_cast<float>(c10::Half(v));
  } else if (precision == "int8") {
    float max_abs = 0;
    for (float v : values) max_abs = std::max(max_abs, std::fabs(v));
    if (max_abs == 0) return;
    const float scale = max_abs / 127.0f;
    for (float& v : values) v = static_cast<float>(std::lround(v / scale)) * scale;
  }
}

// The indices of the K largest |d|, larger first, ties by index: the same set on every
// machine.
inline std::vector<int64_t> LargestChanges(const std::vector<float>& d, int64_t k) {
  std::vector<int64_t> idx(d.size());
  std::iota(idx.begin(), idx.end(), 0);
  auto larger = [&](int64_t a, int64_t b) {
    const float fa = std::fabs(d[a]), fb = std::fabs(d[b]);
    return fa != fb ? fa > fb : a < b;
  };
  k = std::clamp<int64_t>(k, 0, static_cast<int64_t>(d.size()));
  std::nth_element(idx.begin(), idx.begin() + k, idx.end(), larger);
  idx.resize(k);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// Sends SENT to an ally that holds RECEIVED: returns the bytes put on the channel (values,
// a 4-byte index per sparse value, a 4-byte scale per int8 tensor), and updates RECEIVED
// unless the message is lost (one draw of LOSS_STREAM per transmission).
inline int64_t Transmit(const QNet& sent, QNet& received, const ChannelParams& channel,
                        Stream& loss_stream) {
  torch::NoGradGuard no_grad;
  const bool lost = loss_stream.Uniform() < channel.loss;
  auto src = sent->parameters();
  auto dst = received->parameters();
  const bool sparse = channel.top_fraction < 1;
  // The network's changes, flat, for the global top fraction.
  std::vector<float> change;
  for (size_t t = 0; t < src.size(); ++t) {
    const float* s = FloatData(src[t]);
    const float* r = FloatData(dst[t]);
    for (int64_t i = 0; i < src[t].numel(); ++i) change.push_back(sparse ? s[i] - r[i] : s[i]);
  }
  const int64_t n = static_cast<int64_t>(change.size());
  std::vector<int64_t> chosen;
  if (sparse) {
    chosen = LargestChanges(change, static_cast<int64_t>(std::ceil(channel.top_fraction * n)));
  } else {
    chosen.resize(n);
    std::iota(chosen.begin(), chosen.end(), 0);
  }
  int64_t bytes =
      static_cast<int64_t>(chosen.size()) * (BytesPerValue(channel.precision) + (sparse ? 4 : 0));
  // Per tensor: its chosen values, encoded and decoded together (one int8 scale each).
  size_t at = 0;
  int64_t offset = 0;
  for (size_t t = 0; t < src.size(); ++t) {
    const int64_t size = src[t].numel();
    std::vector<int64_t> mine;
    while (at < chosen.size() && chosen[at] < offset + size) mine.push_back(chosen[at++] - offset);
    if (!mine.empty()) {
      std::vector<float> values;
      for (int64_t i : mine) values.push_back(change[offset + i]);
      EncodeDecode(values, channel.precision);
      if (channel.precision == "int8") bytes += 4;
      float* r = FloatData(dst[t]);
      if (!lost) {
        for (size_t j = 0; j < mine.size(); ++j) {
          r[mine[j]] = sparse ? r[mine[j]] + values[j] : values[j];
        }
      }
    }
    offset += size;
  }
  return bytes;
}

}  // namespace forage::learn
