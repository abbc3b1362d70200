#include "train/probe.h"

#include "agents/scripted.h"
#include "env/world.h"
#include "learn/team.h"
#include "train/episode.h"
#include "train/progress.h"

namespace forage {
namespace {

// What decides a step's cost; configs that agree on it share one probe.
std::string StepKey(const Config& c) {
  const auto& e = c.world.env;
  const auto& n = c.network;
  return c.run.approach + "|" + std::to_string(e.size) + "|" + std::to_string(e.radius) + "|" +
         std::to_string(e.allies) + "|" + std::to_string(e.adversaries) + "|" +
         std::to_string(n.conv1_channels) + "|" + std::to_string(n.conv2_channels) + "|" +
         std::to_string(n.hidden) + "|" + std::to_string(c.dqn.batch_size) + "|" +
         std::to_string(c.dqn.update_every) + "|" + c.dqn.optimizer;
}

}  // namespace

StepProbe ProbeSteps(const Config& config, int steps) {
  Config p = config;
  p.world.env.steps = steps;
  p.dqn.warmup = p.dqn.batch_size;  // updates from the first batch on, as after a warm-up
  const double setup_start = ThreadCpuSeconds();
  World world(p.world);
  GreedyPolicy greedy(p.world.env.radius);
  std::unique_ptr<TeamLearner> learner = MakeTeamLearner(p, 0);
  EpisodePlayer player(p, world, *learner, greedy);
  WorldStreams streams(0, "probe");
  const double setup_s = ThreadCpuSeconds() - setup_start;
  int allies = learner->ActiveAllies(0);
  auto play = [&](bool training, double epsilon) {
    world.Reset(allies, /*leader_at_centre=*/false, streams);
    const double start = ThreadCpuSeconds();
    player.Play(streams, epsilon, training, nullptr, nullptr, 0);
    return (ThreadCpuSeconds() - start) / steps;
  };
  play(/*training=*/true, 1.0);  // fills the replay past its warm-up
  if (p.run.lifetimes > 1) {
    // The second lifetime's team: model sharing's allies take the field from there on.
    learner->EndLifetime(0);
    allies = learner->ActiveAllies(1);
    play(/*training=*/true, 1.0);
  }
  // Untimed, as the warm-up: a network's first calls at a batch shape set up its kernels,
  // a cost a run pays once and a short probe would count forty times over.
  play(/*training=*/false, 0.0);
  StepProbe probe;
  probe.setup_s = setup_s;
  probe.train_step_s = play(true, 0.5);
  probe.eval_step_s = play(false, 0.0);
  return probe;
}

double ProbedEstimates::Expected(const Config& config) {
  const std::string key = StepKey(config);
  auto it = factors_.find(key);
  if (it == factors_.end()) {
    const StepProbe probe = ProbeSteps(config);
    Config eval = config;
    eval.dqn.batch_size = 0;  // the floor's evaluation step (learn/cost_model.cc)
    eval.run.lifetimes = 1 << 20;
    const double train_floor = EstimateTrainStepSeconds(config);
    const double eval_floor = EstimateTrainStepSeconds(eval);
    TimeFactors f;
    f.train = train_floor > 0 ? probe.train_step_s / train_floor : 1;
    f.eval = eval_floor > 0 ? probe.eval_step_s / eval_floor : 1;
    it = factors_.emplace(key, Probed{f, probe.setup_s}).first;
  }
  const RunEstimate floor = EstimateRunParts(config);
  const TimeFactors& f = it->second.factors;
  return it->second.setup_s + floor.train_s * f.train + floor.eval_s * f.eval;
}

}  // namespace forage
