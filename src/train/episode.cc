#include "train/episode.h"

namespace forage {

EpisodeResult EpisodePlayer::Play(WorldStreams& streams, double epsilon, bool training,
                                  StepTimer* timer, TraceWriter* trace, int episode) {
  const auto& team = world_.team();
  const size_t n = team.size();
  const size_t os = world_.observation_size();
  obs_.resize(n * os);
  next_obs_.resize(n * os);
  team_actions_.resize(n);
  EpisodeResult result;
  result.agents.resize(world_.num_agents());
  if (trace) trace->BeginEpisode(world_, episode);
  StepTimer local;
  StepTimer& t = timer ? *timer : local;
  for (size_t i = 0; i < n; ++i) world_.Observe(team[i], obs_.data() + i * os);
  const int cells = world_.size() * world_.size();
  visited_.resize(world_.num_agents());
  auto visit = [&](AgentId id) {
    const Pos p = world_.position(id);
    std::uint8_t& v = visited_[id][p.y * world_.size() + p.x];
    result.agents[id].cells_visited += v == 0;
    v = 1;
  };
  for (AgentId id = 0; id < world_.num_agents(); ++id) {
    if (!world_.active(id)) continue;
    visited_[id].assign(cells, 0);
    result.agents[id].episodes = 1;
    visit(id);
  }
  double total_step = 0;
  for (int step = 1; step <= config_.world.env.steps; ++step) {
    const auto step_start = StepTimer::Clock::now();
    t.Start();
    learner_.Act(world_, obs_.data(), epsilon, team_actions_);
    for (size_t i = 0; i < n; ++i) actions_[team[i]] = team_actions_[i];
    t.Stop(Phase::kAct);
    t.Start();
    for (AgentId id = world_.first_adversary(); id < world_.num_agents(); ++id) {
      actions_[id] = greedy_.Choose(world_, id, streams.adversaries);
    }
    t.Stop(Phase::kAdversaries);
    t.Start();
    world_.Step(actions_, streams, outcomes_);
    t.Stop(Phase::kEnv);
    t.Start();
    for (size_t i = 0; i < n; ++i) world_.Observe(team[i], next_obs_.data() + i * os);
    t.Stop(Phase::kObserve);
    if (training) {
      t.Start();
      learner_.Record(world_, obs_.data(), actions_, outcomes_, next_obs_.data());
      learner_.Learn();
      t.Stop(Phase::kLearn);
    }
    obs_.swap(next_obs_);
    const double step_s =
        std::chrono::duration<double>(StepTimer::Clock::now() - step_start).count();
    t.Add(Phase::kStep, step_s);
    total_step += step_s;
    for (AgentId id = 0; id < world_.num_agents(); ++id) {
      if (!world_.active(id)) continue;
      AgentTotals& a = result.agents[id];
      a.Add(outcomes_[id]);
      visit(id);
      if (!outcomes_[id].collected) continue;
      (IsTeam(world_.role(id)) ? result.team : result.adversaries) += 1;
      if (const int d = world_.NearestAdversary(id); d >= 0) {
        a.d_adversary_sum += d;
        a.d_adversary_count++;
      }
      if (const int d = world_.NearestTeammate(id); d >= 0) {
        a.d_teammate_sum += d;
        a.d_teammate_count++;
      }
    }
    if (trace) trace->AddStep(world_, step, actions_, outcomes_);
  }
  result.step_seconds = total_step / config_.world.env.steps;
  return result;
}

}  // namespace forage
