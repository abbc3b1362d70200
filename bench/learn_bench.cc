// The learners at the paper's sizes (21x21 windows, the SPEC's Q-network, batch 32), one
// torch thread. The whole training step of each approach is measured with the runner's
// own EpisodePlayer; the sum of its parts measured alone is its floor.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <string>
#include <vector>

#include "learn/approach.h"
#include "learn/centralised.h"
#include "learn/marl.h"
#include "learn/sharing.h"
#include "learn/stacked_allies.h"
#include "train/episode.h"

namespace forage {
namespace {

struct Setup {
  Setup() {
    mallopt(M_MMAP_THRESHOLD, 1 << 30);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    mallopt(M_TOP_PAD, 64 << 20);
    InitLearningThread();
  }
};
const Setup kSetup;

learn::QNetShape PaperShape(int in_channels = 3, int heads = 1) {
  learn::QNetShape s;
  s.in_channels = in_channels;
  s.heads = heads;
  return s;
}

std::vector<float> RandomObs(size_t floats, std::uint64_t seed) {
  Stream s(seed, "bench/obs");
  std::vector<float> v(floats);
  for (float& x : v) x = s.Bernoulli(0.1) ? 1.f : 0.f;
  return v;
}

void BM_Forward1(benchmark::State& state) {
  learn::QNet net(PaperShape());
  Stream init(0, "init");
  learn::InitParameters(net, init);
  auto obs = RandomObs(3 * 21 * 21, 1);
  float q[4];
  for (auto _ : state) {
    net->Infer(obs.data(), q);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_Forward1);

// The autograd forward on one observation, as a training update would run it.
void BM_Forward1Autograd(benchmark::State& state) {
  learn::QNet net(PaperShape());
  Stream init(0, "init");
  learn::InitParameters(net, init);
  auto obs = RandomObs(3 * 21 * 21, 1);
  torch::NoGradGuard no_grad;
  for (auto _ : state) {
    auto q = net->forward(torch::from_blob(obs.data(), {1, 3, 21, 21}));
    benchmark::DoNotOptimize(q.data_ptr<float>());
  }
}
BENCHMARK(BM_Forward1Autograd);

std::vector<learn::QNet> FiveNets() {
  std::vector<learn::QNet> nets;
  for (int i = 0; i < 5; ++i) {
    nets.emplace_back(PaperShape());
    Stream init(i, "init");
    learn::InitParameters(nets.back(), init);
  }
  return nets;
}

// The team of 5, each agent on its own network: five separate forward passes...
void BM_ForwardTeamSeparate(benchmark::State& state) {
  auto nets = FiveNets();
  auto obs = RandomObs(5 * 3 * 21 * 21, 2);
  float q[4];
  for (auto _ : state) {
    for (int i = 0; i < 5; ++i) {
      nets[i]->Infer(obs.data() + i * 3 * 441, q);
      benchmark::DoNotOptimize(q);
    }
  }
}
BENCHMARK(BM_ForwardTeamSeparate);

// ...against one batched computation over stacked parameters.
void BM_ForwardTeamBatched(benchmark::State& state) {
  auto nets = FiveNets();
  learn::StackedAllies stacked;
  stacked.Stack(nets);
  auto obs = RandomObs(5 * 3 * 21 * 21, 2);
  float q[5 * 4];
  for (auto _ : state) {
    stacked.QValues(obs.data(), q);
    benchmark::DoNotOptimize(q);
  }
}
BENCHMARK(BM_ForwardTeamBatched);

void BM_Update(benchmark::State& state) {
  DqnParams p;
  p.warmup = 32;
  learn::DqnLearner learner(PaperShape(), p, 0, 0);
  auto obs = RandomObs(3 * 441, 3);
  const std::int64_t a = 1;
  const float r = 1.f;
  for (int i = 0; i < 1000; ++i) learner.Add(obs.data(), &a, &r, obs.data());
  for (auto _ : state) learner.Update();
}
BENCHMARK(BM_Update)->Unit(benchmark::kMillisecond);

// One sharing: deep copy + mutation for each of the 4 allies, and the restack.
void BM_Share(benchmark::State& state) {
  Config c;
  learn::SharingTeam team(learn::TeamSettingsFor(c, 0), c.mutation);
  int lifetime = 0;
  for (auto _ : state) team.EndLifetime(lifetime++);
}
BENCHMARK(BM_Share)->Unit(benchmark::kMillisecond);

// The same sharing over a limited channel ([channel]): every ally's share encoded (and
// for a sparse one, the largest changes found), the communication study's levels.
void BM_ShareChannel(benchmark::State& state, const char* precision, double top_fraction) {
  Config c;
  c.channel.precision = precision;
  c.channel.top_fraction = top_fraction;
  learn::SharingTeam team(learn::TeamSettingsFor(c, 0), c.mutation, c.channel);
  int lifetime = 0;
  for (auto _ : state) team.EndLifetime(lifetime++);
}
BENCHMARK_CAPTURE(BM_ShareChannel, fp16, "fp16", 1.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ShareChannel, int8, "int8", 1.0)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_ShareChannel, top_0_01, "fp32", 0.01)->Unit(benchmark::kMillisecond);

// One whole training time step of an approach, after the warm-up, at the paper's sizes.
void BM_TrainingStep(benchmark::State& state, const char* approach) {
  Config c;
  c.run.approach = approach;
  World world(c.world);
  GreedyPolicy greedy(c.world.env.radius);
  auto learner = MakeTeamLearner(c, 0);
  if (c.run.approach == "sharing") learner->EndLifetime(0);  // allies on the field
  EpisodePlayer player(c, world, *learner, greedy);
  WorldStreams streams(0, "bench");
  Config one_step = c;
  one_step.world.env.steps = 1;
  EpisodePlayer step_player(one_step, world, *learner, greedy);
  const int allies = learner->ActiveAllies(1);
  world.Reset(allies, false, streams.spawn, streams.resources);
  // Past the replay warm-up, so updates happen at their steady rate.
  for (int e = 0; e < 6; ++e) {
    world.Reset(allies, false, streams.spawn, streams.resources);
    player.Play(streams, 0.5, true, nullptr, nullptr, e);
  }
  world.Reset(allies, false, streams.spawn, streams.resources);
  int steps = 0;
  for (auto _ : state) {
    step_player.Play(streams, 0.5, true, nullptr, nullptr, 0);  // one step, world continues
    if (++steps == c.world.env.steps) {
      state.PauseTiming();
      world.Reset(allies, false, streams.spawn, streams.resources);
      steps = 0;
      state.ResumeTiming();
    }
  }
}
// BM_TrainingStep/<approach>, one per row of config/approaches.h.
[[maybe_unused]] const bool kTrainingSteps = [] {
  for (const ApproachRow& row : kApproachRows) {
    const std::string name(row.name);
    benchmark::RegisterBenchmark(("BM_TrainingStep/" + name).c_str(), [name](
                                                                          benchmark::State& state) {
      BM_TrainingStep(state, name.c_str());
    })->Unit(benchmark::kMillisecond);
  }
  return true;
}();

}  // namespace
}  // namespace forage
