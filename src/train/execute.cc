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
#include "train/progress.h"
#include "train/run_tables.h"
#include "train/runner.h"
#include "train/step_timer.h"
#include "train/version.h"

namespace forage {
namespace fs = std::filesystem;
using results::Table;

namespace {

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
      world.Reset(active_allies, /*leader_at_centre=*/episode == 0, streams);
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

  const std::int64_t train_steps =
      static_cast<std::int64_t>(config.run.training_episodes()) * config.world.env.steps;
  const auto [rewards_csv, roles_csv] = AgentTables(world, &trained.totals, eval.totals);
  std::vector<std::pair<std::string, std::string>> files = {
      {"train.csv", trained.train_csv},
      {"eval.csv", eval.eval_csv},
      {"rewards.csv", rewards_csv},
      {"roles.csv", roles_csv},
      {"timing.csv", timer.Csv()},
      {"cost.csv", CostCsv(train_steps, learner->cost(), trained.cpu_s, clock.cpu_s)},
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
