// Evaluation of a team: epsilon 0, argmax, no learning, no sharing, on the worlds of
// WorldStreams(seed, "eval"). Its result depends only on the team's networks, the config
// and the seed, so a run's evaluation (train/execute.cc) and `forage eval` of its saved
// networks (cli/eval.cc) give the same eval.csv.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "config/config.h"
#include "env/world.h"
#include "learn/team.h"
#include "results/trace.h"
#include "train/episode.h"

namespace forage {

// Column names of an agent: leader, ally1.., adv1..
std::string AgentName(const World& w, AgentId id);

struct Evaluation {
  std::string eval_csv;             // a header and a row per episode (results-format.md)
  TraceWriter trace;                // the first trace_episodes episodes
  int successes = 0;                // episodes the team collected more than the adversaries
  std::vector<AgentTotals> totals;  // per agent over every episode
};

// Plays EPISODES evaluation episodes of LEARNER's team in CONFIG's world, tracing the
// first TRACE_EPISODES. BEFORE_EPISODE (may throw to stop) and AFTER_EPISODE, when set,
// are called around each episode.
Evaluation Evaluate(const Config& config, std::uint64_t seed, TeamLearner& learner, int episodes,
                    int trace_episodes, const std::function<void()>& before_episode = {},
                    const std::function<void()>& after_episode = {});

}  // namespace forage
