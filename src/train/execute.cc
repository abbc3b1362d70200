// One run from start to files: training, evaluation, the result tables and the manifest,
// published at once (results/publish.h).
#include <signal.h>
#include <time.h>

#include <atomic>
#include <chrono>
#include <ctime>

#include "agents/scripted.h"
#include "core/files.h"
#include "env/world.h"
#include "learn/team.h"
#include "results/manifest.h"
#include "results/publish.h"
#include "results/schema.h"
#include "results/table.h"
#include "results/trace.h"
#include "train/episode.h"
#include "train/evaluate.h"
#include "train/runner.h"
#include "train/step_timer.h"
#include "train/version.h"

namespace forage {
namespace fs = std::filesystem;
using results::Table;

namespace {

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

// ISO 8601 in UTC, to the second: when a run started and ended (provenance only).
std::string UtcTime(std::chrono::system_clock::time_point t) {
  const std::time_t secs = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "set from a signal handler");

void CheckStop() {
  if (const int sig = g_stop_signal.load()) {
    throw RunInterrupted(std::string("interrupted by ") + SignalName(sig));
  }
}

std::string I(std::int64_t v) { return std::to_string(v); }

struct TrainRow {
  int episode, lifetime, active_allies;
  double epsilon;
  const EpisodeResult* result;
};

Table<TrainRow> TrainTable(const World& w) {
  Table<TrainRow> t;
  t.Column("episode", [](const TrainRow& r) { return I(r.episode); });
  t.Column("lifetime", [](const TrainRow& r) { return I(r.lifetime); });
  t.Column("active_allies", [](const TrainRow& r) { return I(r.active_allies); });
  t.Column("epsilon", [](const TrainRow& r) { return Num(r.epsilon); });
  t.Column("team_resources", [](const TrainRow& r) { return I(r.result->team); });
  t.Column("adversary_resources", [](const TrainRow& r) { return I(r.result->adversaries); });
  for (AgentId id = 0; id < w.first_adversary(); ++id) {
    const std::string a = AgentName(w, id);
    auto agent = [id](const TrainRow& r) -> const AgentTotals& { return r.result->agents[id]; };
    t.Column(a + "_resources", [=](const TrainRow& r) { return I(agent(r).resources); });
    t.Column(a + "_r_c", [=](const TrainRow& r) { return Num(agent(r).r_c); });
    t.Column(a + "_r_e", [=](const TrainRow& r) { return Num(agent(r).r_e); });
    t.Column(a + "_r_a", [=](const TrainRow& r) { return Num(agent(r).r_a); });
  }
  t.Column("mean_step_s", [](const TrainRow& r) { return Num(r.result->step_seconds); });
  return t;
}

struct AgentRow {
  const char* phase;
  AgentId id;
  const AgentTotals* totals;
};

// Over training, per team agent: resources and reward parts.
Table<AgentRow> RewardsTable(const World& w) {
  Table<AgentRow> t;
  t.Column("agent", [](const AgentRow& r) { return I(r.id); });
  t.Column("role", [&w](const AgentRow& r) { return std::string(RoleName(w.role(r.id))); });
  t.Column("resources", [](const AgentRow& r) { return I(r.totals->resources); });
  t.Column("r_c", [](const AgentRow& r) { return Num(r.totals->r_c); });
  t.Column("r_e", [](const AgentRow& r) { return Num(r.totals->r_e); });
  t.Column("r_a", [](const AgentRow& r) { return Num(r.totals->r_a); });
  return t;
}

// Per team agent, from training and from evaluation: resources, the reward parts and
// their shares of the agent's total reward (the paper's Fig. 3), where it collects
// (mean distance to the nearest adversary and teammate at its collections), and how
// much ground it covers (distinct cells per episode). Empty fields where undefined.
Table<AgentRow> RolesTable(const World& w) {
  auto ratio = [](double a, double b) { return b > 0 ? Num(a / b) : std::string(); };
  auto total = [](const AgentTotals& a) { return a.r_c + a.r_e + a.r_a; };
  Table<AgentRow> t;
  t.Column("phase", [](const AgentRow& r) { return std::string(r.phase); });
  t.Column("agent", [](const AgentRow& r) { return I(r.id); });
  t.Column("role", [&w](const AgentRow& r) { return std::string(RoleName(w.role(r.id))); });
  t.Column("episodes", [](const AgentRow& r) { return I(r.totals->episodes); });
  t.Column("resources", [](const AgentRow& r) { return I(r.totals->resources); });
  t.Column("r_c", [](const AgentRow& r) { return Num(r.totals->r_c); });
  t.Column("r_e", [](const AgentRow& r) { return Num(r.totals->r_e); });
  t.Column("r_a", [](const AgentRow& r) { return Num(r.totals->r_a); });
  t.Column("share_c", [=](const AgentRow& r) { return ratio(r.totals->r_c, total(*r.totals)); });
  t.Column("share_e", [=](const AgentRow& r) { return ratio(r.totals->r_e, total(*r.totals)); });
  t.Column("share_a", [=](const AgentRow& r) { return ratio(r.totals->r_a, total(*r.totals)); });
  t.Column("mean_d_adversary", [=](const AgentRow& r) {
    return ratio(r.totals->d_adversary_sum, r.totals->d_adversary_count);
  });
  t.Column("mean_d_teammate", [=](const AgentRow& r) {
    return ratio(r.totals->d_teammate_sum, r.totals->d_teammate_count);
  });
  t.Column("cells_per_episode",
           [=](const AgentRow& r) { return ratio(r.totals->cells_visited, r.totals->episodes); });
  return t;
}

struct CostRow {
  std::string metric, value, unit;
};

Table<CostRow> CostTable() {
  Table<CostRow> t;
  t.Column("metric", [](const CostRow& r) { return r.metric; });
  t.Column("value", [](const CostRow& r) { return r.value; });
  t.Column("unit", [](const CostRow& r) { return r.unit; });
  return t;
}

// The manifest's "config" object, from the same declarations as the TOML: table by table,
// with run.seeds replaced by the run's one seed.
nlohmann::ordered_json ConfigJson(const Config& config, std::int64_t seed) {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const ParamSpec& p : AllParams()) {
    if (!Recorded(p, config)) continue;
    const ParamValue v =
        p.table == "run" && p.key == "seeds" ? ParamValue(IntList{seed}) : p.get(config);
    nlohmann::ordered_json& slot = out[std::string(p.table)][std::string(p.key)];
    std::visit([&](const auto& x) { slot = x; }, v);
  }
  return out;
}

}  // namespace

void RequestStop(int signal) { g_stop_signal.store(signal); }
int StopSignal() { return g_stop_signal.load(); }
const char* SignalName(int signal) {
  return signal == SIGINT    ? "SIGINT"
         : signal == SIGTERM ? "SIGTERM"
         : signal == SIGHUP  ? "SIGHUP"
                             : "a signal";
}

namespace {

// What training leaves for the tables: train.csv, each team agent's totals, and the CPU
// seconds from the run's start to the end of training.
struct Trained {
  std::string train_csv;
  std::vector<AgentTotals> totals;
  double cpu_s = 0;
};

// The training lifetimes: each episode's row, the totals, and the sharing at each end.
Trained Train(const Config& config, World& world, TeamLearner& learner, EpisodePlayer& player,
              StepTimer& timer, std::uint64_t seed, const std::function<void()>& on_episode) {
  WorldStreams streams(seed, "train");
  const Table<TrainRow> table = TrainTable(world);
  Trained t{table.Header(), std::vector<AgentTotals>(world.num_agents()), 0};
  int episode = 0;
  for (int lifetime = 0; lifetime < config.run.lifetimes; ++lifetime) {
    const int active_allies = learner.ActiveAllies(lifetime);
    for (int e = 0; e < config.run.episodes_per_lifetime; ++e, ++episode) {
      const double epsilon = EpsilonAt(config.epsilon, episode);
      world.Reset(active_allies, /*leader_at_centre=*/episode == 0, streams.spawn,
                  streams.resources);
      CheckStop();
      const EpisodeResult r =
          player.Play(streams, epsilon, /*training=*/true, &timer, nullptr, episode);
      t.train_csv += table.Line({episode, lifetime, active_allies, epsilon, &r});
      for (AgentId id = 0; id < world.first_adversary(); ++id) t.totals[id].Merge(r.agents[id]);
      if (on_episode) on_episode();
    }
    timer.Start();
    learner.EndLifetime(lifetime);
    timer.Stop(Phase::kShare);
  }
  return t;
}

// rewards.csv (training) and roles.csv (training and evaluation), per team agent.
std::pair<std::string, std::string> AgentTables(const World& world, const Trained& trained,
                                                const Evaluation& eval) {
  const Table<AgentRow> rewards_table = RewardsTable(world), roles_table = RolesTable(world);
  std::string rewards_csv = rewards_table.Header(), roles_csv = roles_table.Header();
  for (AgentId id = 0; id < world.first_adversary(); ++id) {
    rewards_csv += rewards_table.Line({"train", id, &trained.totals[id]});
  }
  for (const auto& [phase, totals] :
       {std::pair{"train", &trained.totals}, std::pair{"eval", &eval.totals}}) {
    for (AgentId id = 0; id < world.first_adversary(); ++id) {
      roles_csv += roles_table.Line({phase, id, &(*totals)[id]});
    }
  }
  return {rewards_csv, roles_csv};
}

// cost.csv: what the learner did (docs/results-format.md) and the CPU seconds.
std::string CostCsv(const Config& config, const LearnCost& c, double train_cpu, double cpu_total) {
  const std::int64_t train_steps =
      static_cast<std::int64_t>(config.run.training_episodes()) * config.world.env.steps;
  const Table<CostRow> cost_table = CostTable();
  std::string cost_csv = cost_table.Header();
  for (const CostRow& row :
       std::vector<CostRow>{{"training_steps", I(train_steps), "steps"},
                            {"learners", I(c.learners), "networks"},
                            {"parameters_trained", I(c.parameters_trained), "parameters"},
                            {"updates", I(c.updates), "optimiser steps"},
                            {"update_samples", I(c.update_samples), "transitions"},
                            {"act_forwards", I(c.act_forwards), "network evaluations"},
                            {"sharings", I(c.sharings), "events"},
                            {"params_per_copy", I(c.params_per_copy), "parameters"},
                            {"bytes_shared", I(c.bytes_shared), "bytes"},
                            {"central_obs_bytes", I(c.central_obs_bytes), "bytes"},
                            {"central_obs_bytes_per_step",
                             I(train_steps > 0 ? c.central_obs_bytes / train_steps : 0), "bytes"},
                            {"train_cpu_s", Num(train_cpu), "seconds"},
                            {"total_cpu_s", Num(cpu_total), "seconds"}}) {
    cost_csv += cost_table.Line(row);
  }
  return cost_csv;
}

// The facts that decide the bits and the machine's, as the manifest records them.
void RecordFacts(results::Manifest& m) {
  const numerics::Facts facts = NumericsFacts();
  m.numerics = facts.numerics;
  m.torch_version = facts.torch_version;
  m.blas = facts.blas;
  m.openblas = facts.openblas;
  m.blas_variant = facts.blas_variant;
  m.blas_core = facts.openblas_core + " (" + facts.openblas_config + ")";
  m.openblas_core = facts.openblas_core;
  m.onednn_version = facts.onednn_version;
  m.onednn_isa = facts.onednn_isa;
  m.aten_capability = facts.aten_capability;
  m.threads = facts.threads;
  m.openblas_coretype = numerics::CurrentPins().openblas_coretype;
  m.cpu_model = facts.cpu_model;
}

// When and how long a run took.
struct RunClock {
  std::chrono::system_clock::time_point started;
  double wall_s = 0, cpu_s = 0;
};

// The manifest of a finished run: what it is, its facts, its clock, and the size and
// sha256 of every file (a run is complete only while they all match).
results::Manifest ManifestFor(const RunRequest& run, int successes, const RunClock& clock,
                              const std::vector<std::pair<std::string, std::string>>& files) {
  const Config& config = run.cell->config;
  results::Manifest m;
  m.suite = run.suite->name;
  m.cell = run.cell->name;
  m.approach = config.run.approach;
  m.seed = run.seed;
  m.config_sha256 = ConfigSha256(config, run.seed);
  // Hashed once when the suite was loaded: every run of this invocation records one plan.
  m.plan = config.run.plan;
  m.plan_sha256 = run.suite->plan_sha256;
  m.training_episodes = config.run.training_episodes();
  m.eval_episodes = config.run.eval_episodes;
  m.eval_successes = successes;
  RecordFacts(m);
  m.forage_version = kForageVersion;
  m.git_commit = kForageGitCommit;
  m.started_utc = UtcTime(clock.started);
  m.finished_utc = UtcTime(std::chrono::system_clock::now());
  m.wall_s = clock.wall_s;
  m.cpu_s = clock.cpu_s;
  for (const auto& [name, content] : files) m.files.push_back(results::EntryFor(name, content));
  m.config = ConfigJson(config, run.seed);
  return m;
}

int ExecuteRunInTemp(const RunRequest& run, const std::function<void()>& on_episode) {
  const Config& config = run.cell->config;
  const auto wall_start = std::chrono::steady_clock::now();
  RunClock clock{std::chrono::system_clock::now(), 0, 0};
  const double cpu_start = ThreadCpuSeconds();
  const auto seed = static_cast<std::uint64_t>(run.seed);

  World world(config.world);
  GreedyPolicy greedy(config.world.env.radius);
  std::unique_ptr<TeamLearner> learner = MakeTeamLearner(config, seed);
  EpisodePlayer episode_player(config, world, *learner, greedy);
  StepTimer timer;
  Trained trained = Train(config, world, *learner, episode_player, timer, seed, on_episode);
  trained.cpu_s = ThreadCpuSeconds() - cpu_start;
  // Evaluation: epsilon 0, no learning, no sharing, its own worlds (train/evaluate.h).
  Evaluation eval = Evaluate(config, seed, *learner, config.run.eval_episodes,
                             config.run.trace_eval, CheckStop, on_episode);
  clock.cpu_s = ThreadCpuSeconds() - cpu_start;
  clock.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  const auto [rewards_csv, roles_csv] = AgentTables(world, trained, eval);
  std::vector<std::pair<std::string, std::string>> files = {
      {"train.csv", trained.train_csv},
      {"eval.csv", eval.eval_csv},
      {"rewards.csv", rewards_csv},
      {"roles.csv", roles_csv},
      {"timing.csv", timer.Csv()},
      {"cost.csv", CostCsv(config, learner->cost(), trained.cpu_s, clock.cpu_s)},
      {"config.toml", ResolvedToml(config, run.seed)}};
  if (config.run.trace_eval > 0) {
    files.emplace_back("trace.csv", eval.trace.TraceCsv());
    files.emplace_back("resources.csv", eval.trace.ResourcesCsv());
  }
  if (config.run.save_models) {
    for (auto& model : learner->ModelFiles()) files.push_back(std::move(model));
  }
  files.emplace_back(results::kManifest,
                     results::ManifestText(ManifestFor(run, eval.successes, clock, files)));
  CheckStop();
  results::PublishRun(run.dir, files);
  return eval.successes;
}

}  // namespace

int ExecuteRun(const RunRequest& run, const std::function<void()>& on_episode) {
  const std::string tmp_dir = results::TempDirFor(run.dir);
  MakeDirs(tmp_dir);
  try {
    return ExecuteRunInTemp(run, on_episode);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp_dir, ec);
    throw;
  }
}

}  // namespace forage
