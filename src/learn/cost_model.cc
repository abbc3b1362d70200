#include "learn/cost_model.h"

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

}  // namespace forage
