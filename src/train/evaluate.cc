#include "train/evaluate.h"

#include "agents/scripted.h"
#include "core/files.h"
#include "results/table.h"

namespace forage {
using results::Table;

std::string AgentName(const World& w, AgentId id) {
  switch (w.role(id)) {
    case Role::kLeader:
      return "leader";
    case Role::kAlly:
      return "ally" + std::to_string(id);
    case Role::kAdversary:
      return "adv" + std::to_string(id - w.first_adversary() + 1);
  }
  return "?";
}

namespace {

struct EvalRow {
  int episode;
  const EpisodeResult* result;
};

Table<EvalRow> EvalTable(const World& w) {
  auto i = [](std::int64_t v) { return std::to_string(v); };
  Table<EvalRow> t;
  t.Column("episode", [=](const EvalRow& r) { return i(r.episode); });
  t.Column("team_resources", [=](const EvalRow& r) { return i(r.result->team); });
  t.Column("adversary_resources", [=](const EvalRow& r) { return i(r.result->adversaries); });
  t.Column("success", [](const EvalRow& r) {
    return std::string(r.result->team > r.result->adversaries ? "1" : "0");
  });
  for (AgentId id = 0; id < w.num_agents(); ++id) {
    t.Column(AgentName(w, id) + "_resources",
             [=](const EvalRow& r) { return i(r.result->agents[id].resources); });
  }
  // The reward parts of every team agent.
  for (AgentId id = 0; id < w.first_adversary(); ++id) {
    const std::string a = AgentName(w, id);
    t.Column(a + "_r_c", [=](const EvalRow& r) { return Num(r.result->agents[id].r_c); });
    t.Column(a + "_r_e", [=](const EvalRow& r) { return Num(r.result->agents[id].r_e); });
    t.Column(a + "_r_a", [=](const EvalRow& r) { return Num(r.result->agents[id].r_a); });
  }
  return t;
}

}  // namespace

Evaluation Evaluate(const Config& config, std::uint64_t seed, TeamLearner& learner, int episodes,
                    int trace_episodes, const std::function<void()>& before_episode,
                    const std::function<void()>& after_episode) {
  // A world of its own: World::Reset sets every position and resource, so this is the
  // world a run's evaluation plays after training too.
  World world(config.world);
  GreedyPolicy greedy(config.world.env.radius);
  EpisodePlayer player(config, world, learner, greedy);
  WorldStreams streams(seed, "eval");
  const Table<EvalRow> table = EvalTable(world);
  Evaluation out;
  out.eval_csv = table.Header();
  out.totals.resize(world.num_agents());
  const int allies = learner.ActiveAllies(config.run.lifetimes);
  for (int e = 0; e < episodes; ++e) {
    if (before_episode) before_episode();
    world.Reset(allies, /*leader_at_centre=*/false, streams);
    const EpisodeResult r = player.Play(streams, /*epsilon=*/0.0, /*training=*/false, nullptr,
                                        e < trace_episodes ? &out.trace : nullptr, e);
    for (AgentId id = 0; id < world.num_agents(); ++id) out.totals[id].Merge(r.agents[id]);
    out.successes += r.team > r.adversaries;
    out.eval_csv += table.Line({e, &r});
    if (after_episode) after_episode();
  }
  return out;
}

}  // namespace forage
