#include "sim/simulate.h"

#include <vector>

#include "agents/scripted.h"
#include "core/files.h"
#include "env/world.h"
#include "results/trace.h"

namespace forage {

void Simulate(const Config& config, const SimulateOptions& options) {
  World world(config.world);
  WorldStreams streams(options.seed, "simulate");
  Stream team_stream(options.seed, "simulate/team");
  GreedyPolicy greedy(config.world.env.radius);
  std::vector<Action> actions(world.num_agents());
  std::vector<StepOutcome> outcomes(world.num_agents());
  TraceWriter trace;
  for (int episode = 0; episode < options.episodes; ++episode) {
    world.Reset(world.num_allies(), /*leader_at_centre=*/episode == 0, streams);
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
      world.Step(actions, streams, outcomes);
      trace.AddStep(world, t, actions, outcomes);
    }
  }
  trace.Write(options.trace_dir);
  WriteFileAtomic(options.trace_dir + "/config.toml", ResolvedToml(config, options.seed));
}

}  // namespace forage
