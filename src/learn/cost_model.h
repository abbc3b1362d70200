// An estimate of a run's compute time from its configuration, for `forage list`, the
// start of `make reproduce` and the runner's longest-first ordering. Torch-free.
// The rates are measured on the 2-core project machine by bench/learn_bench.cc.
#pragma once

#include "suite/config.h"

namespace forage {

// Multiply-accumulates of one forward pass of a Q-network on one sample.
double ForwardMacs(const Config& config, int in_channels, int heads);

// Estimated seconds of one training time step (averaged over lifetimes) and of a run.
double EstimateTrainStepSeconds(const Config& config);
double EstimateRunSeconds(const Config& config);

}  // namespace forage
