// One episode of a run: the team's learner and the greedy adversaries acting on the same
// pre-step state, the joint step, the next observations and (in training) the learner's
// update, each phase timed. Shared by the runner and the whole-step benchmarks.
#pragma once

#include <cstdint>
#include <vector>

#include "agents/scripted.h"
#include "config/config.h"
#include "env/world.h"
#include "learn/team.h"
#include "results/trace.h"
#include "train/step_timer.h"

namespace forage {

// Per-agent sums over an episode or a whole training: resources, reward parts, and the
// behaviour behind roles (where an agent collects, how much ground it covers).
struct AgentTotals {
  std::int64_t resources = 0;
  double r_c = 0, r_e = 0, r_a = 0;
  // At collection moments: sums of the distance to the nearest adversary / teammate.
  double d_adversary_sum = 0, d_teammate_sum = 0;
  std::int64_t d_adversary_count = 0, d_teammate_count = 0;
  std::int64_t cells_visited = 0;  // distinct cells, summed over episodes
  std::int64_t episodes = 0;       // episodes the agent took part in

  void Add(const StepOutcome& o) {
    resources += o.collected;
    r_c += o.r_c;
    r_e += o.r_e;
    r_a += o.r_a;
  }
  void Merge(const AgentTotals& o) {
    resources += o.resources;
    r_c += o.r_c;
    r_e += o.r_e;
    r_a += o.r_a;
    d_adversary_sum += o.d_adversary_sum;
    d_teammate_sum += o.d_teammate_sum;
    d_adversary_count += o.d_adversary_count;
    d_teammate_count += o.d_teammate_count;
    cells_visited += o.cells_visited;
    episodes += o.episodes;
  }
};

struct EpisodeResult {
  std::vector<AgentTotals> agents;
  std::int64_t team = 0, adversaries = 0;
  double step_seconds = 0;  // mean over the episode's steps
};

class EpisodePlayer {
 public:
  EpisodePlayer(const Config& config, World& world, TeamLearner& learner,
                const GreedyPolicy& greedy)
      : config_(config),
        world_(world),
        learner_(learner),
        greedy_(greedy),
        actions_(world.num_agents()),
        outcomes_(world.num_agents()) {}

  // Plays one episode from a freshly reset world. With `training`, transitions are
  // stored and learners update; `timer` (may be null) receives every phase's time.
  EpisodeResult Play(WorldStreams& streams, double epsilon, bool training, StepTimer* timer,
                     TraceWriter* trace, int episode);

 private:
  const Config& config_;
  World& world_;
  TeamLearner& learner_;
  const GreedyPolicy& greedy_;
  std::vector<Action> actions_;
  std::vector<StepOutcome> outcomes_;
  std::vector<Action> team_actions_;
  std::vector<float> obs_, next_obs_;
  std::vector<std::vector<std::uint8_t>> visited_;  // per agent, per cell, this episode
};

}  // namespace forage
