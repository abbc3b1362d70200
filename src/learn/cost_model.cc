#include "learn/cost_model.h"

#include <algorithm>
#include <cstdio>

#include "env/world.h"

namespace forage {
namespace {
// Measured with bench/learn_bench.cc (one thread, OpenBLAS, AMD EPYC 2.1 GHz): one batch-32
// update of the paper's network (1.06 M MACs a sample) took 4.9 ms, i.e. 4 passes per
// sample at 27.5 G MAC/s; one inference 86 us (12 G MAC/s); the simulator 3 us a step.
constexpr double kTrainMacsPerSecond = 27.5e9;
constexpr double kInferMacsPerSecond = 12e9;
constexpr double kEnvSecondsPerStep = 3e-6;
}  // namespace

double ForwardMacs(const Config& c, int in_channels, int heads) {
  const double w = c.world.env.window();
  const double s = (c.world.env.window() - 3) / 2 + 1;
  const NetworkParams& n = c.network;
  return w * w * n.conv1_channels * in_channels * 9 + s * s * n.conv2_channels * n.conv1_channels * 9 +
         s * s * n.conv2_channels * n.hidden + n.hidden * heads * 4.0;
}

double EstimateTrainStepSeconds(const Config& c) {
  const int team = 1 + c.world.env.allies;
  const double single = ForwardMacs(c, kObsChannels, 1);
  const double update = c.dqn.batch_size * 4.0 / kTrainMacsPerSecond / c.dqn.update_every;
  const double infer = 1.0 / kInferMacsPerSecond;
  double step = kEnvSecondsPerStep;
  const std::string& a = c.run.approach;
  if (a == "marl") {
    step += team * single * (infer + update);
  } else if (a == "centralised") {
    const double central = ForwardMacs(c, kObsChannels * team, team);
    step += central * (infer + update);
  } else {
    // Allies take part from the second lifetime on.
    const double with_allies = c.run.lifetimes > 1 ? (c.run.lifetimes - 1.0) / c.run.lifetimes : 0;
    step += single * (infer + update) + with_allies * c.world.env.allies * single * infer;
  }
  return step;
}

double EstimateRunSeconds(const Config& c) {
  const double train_steps = static_cast<double>(c.run.training_episodes()) * c.world.env.steps;
  const double eval_steps = static_cast<double>(c.run.eval_episodes) * c.world.env.steps;
  Config eval = c;
  eval.dqn.batch_size = 0;  // no updates in evaluation
  eval.run.lifetimes = 1 << 20;
  return train_steps * EstimateTrainStepSeconds(c) + eval_steps * EstimateTrainStepSeconds(eval);
}

std::int64_t ReplaySlots(const Config& c) {
  const std::int64_t steps = static_cast<std::int64_t>(c.run.training_episodes()) * c.world.env.steps;
  return std::max<std::int64_t>(1, std::min<std::int64_t>(c.dqn.replay_capacity, steps));
}

MemoryEstimate EstimatePeakMemory(const Config& c) {
  const std::int64_t team = 1 + c.world.env.allies;
  const std::int64_t window = c.world.env.window();
  const std::int64_t side = (window - 3) / 2 + 1;
  const NetworkParams& n = c.network;
  auto params = [&](std::int64_t in_channels, std::int64_t heads) {
    return in_channels * n.conv1_channels * 9 + n.conv1_channels +
           n.conv1_channels * n.conv2_channels * 9 + n.conv2_channels +
           side * side * n.conv2_channels * n.hidden + n.hidden + n.hidden * heads * 4 + heads * 4;
  };
  // A replay slot: observation and next observation (float), action (int64), reward.
  auto slot = [&](std::int64_t in_channels, std::int64_t heads) {
    return 2 * in_channels * window * window * 4 + heads * (8 + 4);
  };
  MemoryEstimate m;
  const std::int64_t slots = ReplaySlots(c);
  // Online and target networks, gradients and Adam's two moments: 5 copies of float.
  const std::int64_t per_learner = 5 * 4;
  const std::string& a = c.run.approach;
  if (a == "marl") {
    m.replay = team * slots * slot(kObsChannels, 1);
    m.networks = team * per_learner * params(kObsChannels, 1);
  } else if (a == "centralised") {
    m.replay = slots * slot(kObsChannels * team, team);
    m.networks = per_learner * params(kObsChannels * team, team);
  } else {
    m.replay = slots * slot(kObsChannels, 1);
    // The leader, and each ally's mutated copy, stacked once more for batched inference.
    m.networks = per_learner * params(kObsChannels, 1) + 2 * c.world.env.allies * 4 * params(kObsChannels, 1);
  }
  // The grid, and one byte a cell per agent for the cells it visited (roles.csv).
  const std::int64_t agents = team + c.world.env.adversaries;
  m.grid = static_cast<std::int64_t>(c.world.env.size) * c.world.env.size * (16 + agents);
  m.base = 300ll << 20;  // LibTorch and the process, measured at about 250 MB resident
  return m;
}

std::string FormatBytes(std::int64_t bytes) {
  char buf[32];
  if (bytes >= (1ll << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GB", bytes / double(1ll << 30));
  } else {
    std::snprintf(buf, sizeof buf, "%.0f MB", bytes / double(1ll << 20));
  }
  return buf;
}

}  // namespace forage
