// An estimate of a run's compute time from its configuration, for `forage list`, the
// start of `make reproduce` and the runner's longest-first ordering. Torch-free.
// The rates come from a benchmark run (bench/baseline.json, RatesFromBench), or are the
// ones measured on the project machine when no baseline is at hand.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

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
// The same, as its training and its evaluation episodes.
struct RunEstimate {
  double train_s = 0, eval_s = 0;
  double total() const { return train_s + eval_s; }
};
RunEstimate EstimateRunParts(const Config& config, const EstimateRates& rates = {});

// What runs measure against that floor (at the compiled-in rates), per CPU model and
// approach, for training and for evaluation: fitted from the record's runs by
// `python3 -m forage_report calibrate` into bench/calibration.json (docs/reproducing.md).
// The floor misses the replay sampling, the optimiser's bookkeeping and the caches a
// whole run meets, so measured seconds run two to three times over it.
struct TimeFactors {
  double train = 1, eval = 1;
};
struct Calibration {
  // cpu model -> approach -> factors.
  std::map<std::string, std::map<std::string, TimeFactors>> cpus;
  std::string source = "uncalibrated: the cost model's floor";
  // This CPU's factors for the approach. A CPU or approach the file lacks takes the mean
  // over the CPUs (or the approaches) it has, and *note says so.
  TimeFactors For(const std::string& cpu_model, const std::string& approach,
                  std::string* note = nullptr) const;
};
inline constexpr const char* kCalibrationFile = "bench/calibration.json";
// Parses a calibration file's text; throws std::invalid_argument naming PATH and the key.
Calibration ParseCalibration(const std::string& text, const std::string& path);
// kCalibrationFile under the working directory, else under the source tree forage was
// built from; the uncalibrated floor when neither exists. Throws when one is damaged.
Calibration LoadCalibration();
// The expected CPU seconds of one run on CPU_MODEL: the floor's parts times the factors.
double ExpectedRunSeconds(const Config& config, const Calibration& calibration,
                          const std::string& cpu_model, std::string* note = nullptr);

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
