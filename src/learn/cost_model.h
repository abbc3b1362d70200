// An estimate of a run's compute time from its configuration, for `forage list`, the
// start of `make reproduce` and the runner's longest-first ordering. Torch-free.
// The rates are measured on the 2-core project machine by bench/learn_bench.cc.
#pragma once

#include <cstdint>
#include <string>

#include "suite/config.h"

namespace forage {

// Multiply-accumulates of one forward pass of a Q-network on one sample.
double ForwardMacs(const Config& config, int in_channels, int heads);

// Estimated seconds of one training time step (averaged over lifetimes) and of a run.
double EstimateTrainStepSeconds(const Config& config);
double EstimateRunSeconds(const Config& config);

// The memory one run takes at its peak, from its config: the replay memories (never
// allocated beyond what the run can store: training steps x transitions per step), the
// networks with their targets, gradients, Adam moments and the allies' copies, the grid
// with every agent's map of the cells it visited,
// and the process's own (LibTorch loaded). An estimate, for refusing a run that cannot fit.
struct MemoryEstimate {
  std::int64_t replay = 0, networks = 0, grid = 0, base = 0;
  std::int64_t total() const { return replay + networks + grid + base; }
};
MemoryEstimate EstimatePeakMemory(const Config& config);
// The transitions one learner's replay memory holds at most.
std::int64_t ReplaySlots(const Config& config);
// "1.2 GB" / "340 MB".
std::string FormatBytes(std::int64_t bytes);

}  // namespace forage
