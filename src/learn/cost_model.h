// An estimate of a run's compute time from its configuration, for `forage list`, the
// start of `make reproduce` and the runner's longest-first ordering. Torch-free.
// The rates come from a benchmark run (bench/baseline.json, RatesFromBench), or are the
// ones measured on the project machine when no baseline is at hand.
#pragma once

#include <cstdint>
#include <string>

#include "config/config.h"

namespace forage {

// Multiply-accumulates of one forward pass of a Q-network on one sample.
double ForwardMacs(const Config& config, int in_channels, int heads);

// What one core computes: multiply-accumulates a second in training (four passes per
// sample: forward, target forward, two backward) and in inference, and the simulator.
struct EstimateRates {
  double train_macs_per_s = 27.5e9;  // bench/learn_bench.cc, AMD EPYC 2.1 GHz, one thread
  double infer_macs_per_s = 12e9;
  double env_s_per_step = 3e-6;
  std::string source = "compiled-in rates (AMD EPYC 2.1 GHz)";
};

// Rates from benchmark times of the paper's network (config PAPER): one batch update,
// one single-sample forward pass, one simulator step, in seconds.
EstimateRates RatesFromBench(const Config& paper, double update_s, double forward_s,
                             double env_step_s, std::string source);

// Estimated seconds of one training time step (averaged over lifetimes) and of a run,
// on one core.
double EstimateTrainStepSeconds(const Config& config, const EstimateRates& rates = {});
double EstimateRunSeconds(const Config& config, const EstimateRates& rates = {});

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
// The transitions one learner's replay memory holds at most: its capacity, or what the
// run can store (training steps x the transitions it gets per step), whichever is less.
std::int64_t ReplaySlots(const Config& config, int transitions_per_step = 1);
// "1.2 GB" / "340 MB".
std::string FormatBytes(std::int64_t bytes);

}  // namespace forage
