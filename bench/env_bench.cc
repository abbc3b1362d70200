// The simulator at the paper's sizes: 100x100 grid, 1 leader + 4 allies + 5 adversaries,
// radius 10. A Python+numpy version of the same step costs hundreds of microseconds.
#include <benchmark/benchmark.h>

#include <vector>

#include "agents/scripted.h"
#include "env/world.h"

namespace forage {
namespace {

struct PaperWorld {
  explicit PaperWorld(WorldConfig c = {}) : config(c) { Reset(); }
  WorldConfig config;
  World world{config};
  WorldStreams streams{0, "bench"};
  Stream team{0, "bench/team"};
  GreedyPolicy greedy{config.env.radius};
  std::vector<Action> actions = std::vector<Action>(world.num_agents());
  std::vector<StepOutcome> outcomes = std::vector<StepOutcome>(world.num_agents());
  std::vector<float> obs = std::vector<float>(5 * world.observation_size());
  int step = 0;

  void Reset() {
    world.Reset(world.num_allies(), false, streams);  // an episode's reset, with its sensor key
    step = 0;
  }
};

// One full time step: greedy choices for the 5 adversaries, random team moves, the joint
// step, and the 5 team observations written. A reset every 200 steps is included.
void StepLoop(benchmark::State& state, PaperWorld& w) {
  for (auto _ : state) {
    for (AgentId id = 0; id < w.world.num_agents(); ++id) {
      w.actions[id] = w.world.role(id) == Role::kAdversary
                          ? w.greedy.Choose(w.world, id, w.streams.adversaries)
                          : RandomAction(w.team);
    }
    w.world.Step(w.actions, w.streams, w.outcomes);
    const auto& team = w.world.team();
    for (size_t i = 0; i < team.size(); ++i) {
      w.world.Observe(team[i], w.obs.data() + i * w.world.observation_size());
    }
    benchmark::DoNotOptimize(w.obs.data());
    if (++w.step == w.config.env.steps) w.Reset();
  }
  state.counters["steps_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}

void BM_EnvStep(benchmark::State& state) {
  PaperWorld w;
  StepLoop(state, w);
}
BENCHMARK(BM_EnvStep);

// The same step with the robots' limits on every agent (env.limits_apply_to "all"): the
// communication study's levels, against BM_EnvStep in the same run.
void BM_EnvStepLimits(benchmark::State& state, double sensor_noise, double actuator_failure) {
  WorldConfig c;
  c.env.sensor_noise = sensor_noise;
  c.env.actuator_failure = actuator_failure;
  PaperWorld w(c);
  StepLoop(state, w);
}
BENCHMARK_CAPTURE(BM_EnvStepLimits, sensor_noise_0_1, 0.1, 0.0);
BENCHMARK_CAPTURE(BM_EnvStepLimits, actuator_failure_0_2, 0.0, 0.2);

void BM_Observe(benchmark::State& state) {
  PaperWorld w;
  for (auto _ : state) {
    w.world.Observe(0, w.obs.data());
    benchmark::DoNotOptimize(w.obs.data());
  }
  state.counters["obs_per_s"] = benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Observe);

void BM_GreedyChoice(benchmark::State& state) {
  PaperWorld w;
  const AgentId id = w.world.first_adversary();
  for (auto _ : state) benchmark::DoNotOptimize(w.greedy.Choose(w.world, id, w.streams.adversaries));
}
BENCHMARK(BM_GreedyChoice);

}  // namespace
}  // namespace forage
