#include "run/simulate.h"

#include <vector>

#include "agents/scripted.h"
#include "env/world.h"
#include "core/files.h"
#include "run/trace.h"

namespace forage {

TraceWriter::TraceWriter()
    : trace_("episode,step,agent,role,x,y,action,collected,r_c,r_e,r_a,reward\n"),
      resources_("episode,x,y\n") {}

void TraceWriter::BeginEpisode(const World& world, int episode) {
  episode_ = episode;
  const std::string ep = std::to_string(episode);
  for (AgentId id = 0; id < world.num_agents(); ++id) {
    if (!world.active(id)) continue;
    const Pos p = world.position(id);
    trace_ += ep + ",0," + std::to_string(id) + "," + std::string(RoleName(world.role(id))) +
              "," + std::to_string(p.x) + "," + std::to_string(p.y) + ",none,0,0,0,0,0\n";
  }
  for (int y = 0; y < world.size(); ++y) {
    for (int x = 0; x < world.size(); ++x) {
      if (world.resource({x, y})) {
        resources_ += ep + "," + std::to_string(x) + "," + std::to_string(y) + "\n";
      }
    }
  }
}

void TraceWriter::AddStep(const World& world, int step, std::span<const Action> actions,
                          std::span<const StepOutcome> outcomes) {
  const std::string prefix = std::to_string(episode_) + "," + std::to_string(step) + ",";
  for (AgentId id = 0; id < world.num_agents(); ++id) {
    if (!world.active(id)) continue;
    const Pos p = world.position(id);
    const StepOutcome& o = outcomes[id];
    trace_ += prefix + std::to_string(id) + "," + std::string(RoleName(world.role(id))) + "," +
              std::to_string(p.x) + "," + std::to_string(p.y) + "," +
              std::string(ActionName(actions[id])) + "," + (o.collected ? "1," : "0,") +
              Num(o.r_c) + "," + Num(o.r_e) + "," + Num(o.r_a) + "," + Num(o.reward()) + "\n";
  }
}

void TraceWriter::Write(const std::string& dir) const {
  MakeDirs(dir);
  WriteFileAtomic(dir + "/trace.csv", trace_);
  WriteFileAtomic(dir + "/resources.csv", resources_);
}

void Simulate(const Config& config, const SimulateOptions& options) {
  World world(config.world);
  WorldStreams streams(options.seed, "simulate");
  Stream team_stream(options.seed, "simulate/team");
  GreedyPolicy greedy(config.world.env.radius);
  std::vector<Action> actions(world.num_agents());
  std::vector<StepOutcome> outcomes(world.num_agents());
  TraceWriter trace;
  for (int episode = 0; episode < options.episodes; ++episode) {
    world.Reset(world.num_allies(), /*leader_at_centre=*/episode == 0, streams.spawn,
                streams.resources);
    trace.BeginEpisode(world, episode);
    for (int t = 1; t <= config.world.env.steps; ++t) {
      // Every choice is made from the same pre-step state.
      for (AgentId id = 0; id < world.num_agents(); ++id) {
        if (world.role(id) == Role::kAdversary) {
          actions[id] = greedy.Choose(world, id, streams.adversaries);
        } else if (options.team_policy == TeamPolicy::kGreedy) {
          actions[id] = greedy.Choose(world, id, team_stream);
        } else {
          actions[id] = RandomAction(team_stream);
        }
      }
      world.Step(actions, streams.contest, outcomes);
      trace.AddStep(world, t, actions, outcomes);
    }
  }
  trace.Write(options.trace_dir);
  WriteFileAtomic(options.trace_dir + "/config.toml", ResolvedToml(config, options.seed));
}

}  // namespace forage
