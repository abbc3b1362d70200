#include "results/trace.h"

#include "core/files.h"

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
    trace_ += ep + ",0," + std::to_string(id) + "," + std::string(RoleName(world.role(id))) + "," +
              std::to_string(p.x) + "," + std::to_string(p.y) + ",none,0,0,0,0,0\n";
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

}  // namespace forage
