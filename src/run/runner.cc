#include "run/runner.h"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "agents/scripted.h"
#include "core/sha256.h"
#include "env/world.h"
#include "learn/team.h"
#include "run/files.h"
#include "run/step_timer.h"
#include "run/trace.h"

namespace forage {
namespace fs = std::filesystem;

namespace {

double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + ts.tv_nsec * 1e-9;
}

std::string JsonString(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      default: out += c;
    }
  }
  return out + "\"";
}

// Per-agent sums over an episode or a whole training.
struct AgentTotals {
  std::int64_t resources = 0;
  double r_c = 0, r_e = 0, r_a = 0;
  void Add(const StepOutcome& o) {
    resources += o.collected;
    r_c += o.r_c;
    r_e += o.r_e;
    r_a += o.r_a;
  }
};

// Column names of an agent: leader, ally1.., adv1..
std::string AgentName(const World& w, AgentId id) {
  switch (w.role(id)) {
    case Role::kLeader: return "leader";
    case Role::kAlly: return "ally" + std::to_string(id);
    case Role::kAdversary: return "adv" + std::to_string(id - w.first_adversary() + 1);
  }
  return "?";
}

struct EpisodeResult {
  std::vector<AgentTotals> agents;
  std::int64_t team = 0, adversaries = 0;
  double step_seconds = 0;  // mean over the episode's steps
};

// Per-episode progress shared between the runs in flight.
struct Progress {
  std::atomic<std::int64_t> episodes_done{0};
  std::int64_t episodes_total = 0;
  std::atomic<int> runs_done{0};
  int runs_total = 0;
  bool enabled = false;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  std::mutex mu;

  void Tick() {
    const std::int64_t done = ++episodes_done;
    if (!enabled) return;
    std::lock_guard<std::mutex> lock(mu);
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double eta = done > 0 ? elapsed * (episodes_total - done) / done : 0;
    std::fprintf(stderr, "\r  runs %d/%d  episodes %lld/%lld  elapsed %.0fs  ETA %.0fs   ",
                 runs_done.load(), runs_total, static_cast<long long>(done),
                 static_cast<long long>(episodes_total), elapsed, eta);
    std::fflush(stderr);
  }
};

Progress* g_progress = nullptr;

class Episode {
 public:
  Episode(const Config& config, World& world, TeamLearner& learner, const GreedyPolicy& greedy)
      : config_(config), world_(world), learner_(learner), greedy_(greedy),
        actions_(world.num_agents()), outcomes_(world.num_agents()) {}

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
};

EpisodeResult Episode::Play(WorldStreams& streams, double epsilon, bool training,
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
    world_.Step(actions_, streams.contest, outcomes_);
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
      result.agents[id].Add(outcomes_[id]);
      if (!outcomes_[id].collected) continue;
      (IsTeam(world_.role(id)) ? result.team : result.adversaries) += 1;
    }
    if (trace) trace->AddStep(world_, step, actions_, outcomes_);
  }
  result.step_seconds = total_step / config_.world.env.steps;
  return result;
}

std::string TrainHeader(const World& w) {
  std::string h = "episode,lifetime,active_allies,epsilon,team_resources,adversary_resources";
  for (AgentId id = 0; id < w.first_adversary(); ++id) {
    const std::string a = AgentName(w, id);
    h += "," + a + "_resources," + a + "_r_c," + a + "_r_e," + a + "_r_a";
  }
  return h + ",mean_step_s\n";
}

std::string EvalHeader(const World& w) {
  std::string h = "episode,team_resources,adversary_resources,success";
  for (AgentId id = 0; id < w.num_agents(); ++id) h += "," + AgentName(w, id) + "_resources";
  for (AgentId id = 0; id < w.first_adversary(); ++id) {
    const std::string a = AgentName(w, id);
    h += "," + a + "_r_c," + a + "_r_e," + a + "_r_a";
  }
  return h + "\n";
}

std::string TeamParts(const World& w, const EpisodeResult& r) {
  std::string row;
  for (AgentId id = 0; id < w.first_adversary(); ++id) {
    const AgentTotals& a = r.agents[id];
    row += "," + Num(a.r_c) + "," + Num(a.r_e) + "," + Num(a.r_a);
  }
  return row;
}

std::string RunDir(const std::string& out_dir, const RunRequest& run) {
  return out_dir + "/" + run.cell->name + "/seed-" + std::to_string(run.seed);
}

// A value of the manifest's "config" object, from the same declarations as the TOML.
std::string ConfigJson(const Config& config, std::int64_t seed) {
  std::string out = "{";
  std::string_view table;
  for (const ParamSpec& p : AllParams()) {
    if (p.table != table) {
      out += std::string(table.empty() ? "" : "}, ") + JsonString(p.table) + ": {";
      table = p.table;
    } else {
      out += ", ";
    }
    std::string value = p.table == "run" && p.key == "seeds" ? "[" + std::to_string(seed) + "]"
                                                             : FormatValue(p.get(config));
    out += JsonString(p.key) + ": " + value;
  }
  return out + "}}";
}

}  // namespace

std::vector<RunRequest> ExpandRuns(const Suite& suite) {
  std::vector<RunRequest> runs;
  for (const Cell& cell : suite.cells) {
    for (std::int64_t seed : cell.config.run.seeds) runs.push_back({&suite, &cell, seed});
  }
  return runs;
}

std::string ConfigSha256(const Config& config, std::int64_t seed) {
  return Sha256Hex(ResolvedToml(config, seed));
}

bool RunComplete(const std::string& out_dir, const RunRequest& run) {
  const std::string manifest = RunDir(out_dir, run) + "/manifest.json";
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return false;
  std::string text;
  try {
    text = ReadFile(manifest);
  } catch (const OutputError&) {
    return false;
  }
  const std::string want = "\"config_sha256\": \"" + ConfigSha256(run.cell->config, run.seed) + "\"";
  return text.find(want) != std::string::npos &&
         text.find("\"status\": \"complete\"") != std::string::npos;
}

void ExecuteRun(const RunRequest& run, const std::string& out_dir) {
  const Config& config = run.cell->config;
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = ThreadCpuSeconds();
  const auto seed = static_cast<std::uint64_t>(run.seed);

  World world(config.world);
  GreedyPolicy greedy(config.world.env.radius);
  std::unique_ptr<TeamLearner> learner = MakeTeamLearner(config, seed);
  Episode episode_player(config, world, *learner, greedy);
  StepTimer timer;

  // Training.
  WorldStreams train_streams(seed, "train");
  std::string train_csv = TrainHeader(world);
  std::vector<AgentTotals> train_totals(world.num_agents());
  int episode = 0;
  for (int lifetime = 0; lifetime < config.run.lifetimes; ++lifetime) {
    const int active_allies = learner->ActiveAllies(lifetime);
    for (int e = 0; e < config.run.episodes_per_lifetime; ++e, ++episode) {
      const double epsilon = EpsilonAt(config.epsilon, episode);
      world.Reset(active_allies, /*leader_at_centre=*/episode == 0, train_streams.spawn,
                  train_streams.resources);
      const EpisodeResult r =
          episode_player.Play(train_streams, epsilon, /*training=*/true, &timer, nullptr, episode);
      train_csv += std::to_string(episode) + "," + std::to_string(lifetime) + "," +
                   std::to_string(active_allies) + "," + Num(epsilon) + "," +
                   std::to_string(r.team) + "," + std::to_string(r.adversaries);
      for (AgentId id = 0; id < world.first_adversary(); ++id) {
        const AgentTotals& a = r.agents[id];
        train_csv += "," + std::to_string(a.resources) + "," + Num(a.r_c) + "," + Num(a.r_e) +
                     "," + Num(a.r_a);
        train_totals[id].resources += a.resources;
        train_totals[id].r_c += a.r_c;
        train_totals[id].r_e += a.r_e;
        train_totals[id].r_a += a.r_a;
      }
      train_csv += "," + Num(r.step_seconds) + "\n";
      if (g_progress) g_progress->Tick();
    }
    timer.Start();
    learner->EndLifetime(lifetime);
    timer.Stop(Phase::kShare);
  }
  const double train_cpu = ThreadCpuSeconds() - cpu_start;

  // Evaluation: epsilon 0, no learning, no sharing, its own worlds.
  WorldStreams eval_streams(seed, "eval");
  std::string eval_csv = EvalHeader(world);
  const int eval_allies = learner->ActiveAllies(config.run.lifetimes);
  int successes = 0;
  for (int e = 0; e < config.run.eval_episodes; ++e) {
    world.Reset(eval_allies, /*leader_at_centre=*/false, eval_streams.spawn, eval_streams.resources);
    const EpisodeResult r = episode_player.Play(eval_streams, 0.0, /*training=*/false, nullptr,
                                                nullptr, e);
    const bool success = r.team > r.adversaries;
    successes += success;
    eval_csv += std::to_string(e) + "," + std::to_string(r.team) + "," +
                std::to_string(r.adversaries) + "," + (success ? "1" : "0");
    for (AgentId id = 0; id < world.num_agents(); ++id) {
      eval_csv += "," + std::to_string(r.agents[id].resources);
    }
    eval_csv += TeamParts(world, r) + "\n";
    if (g_progress) g_progress->Tick();
  }
  const double cpu_total = ThreadCpuSeconds() - cpu_start;
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();

  std::string rewards_csv = "agent,role,resources,r_c,r_e,r_a\n";
  for (AgentId id = 0; id < world.first_adversary(); ++id) {
    const AgentTotals& a = train_totals[id];
    rewards_csv += std::to_string(id) + "," + std::string(RoleName(world.role(id))) + "," +
                   std::to_string(a.resources) + "," + Num(a.r_c) + "," + Num(a.r_e) + "," +
                   Num(a.r_a) + "\n";
  }

  const LearnCost c = learner->cost();
  const std::int64_t train_steps =
      static_cast<std::int64_t>(config.run.training_episodes()) * config.world.env.steps;
  std::string cost_csv = "metric,value,unit\n";
  auto cost_row = [&](const std::string& metric, const std::string& value, const std::string& unit) {
    cost_csv += metric + "," + value + "," + unit + "\n";
  };
  cost_row("training_steps", std::to_string(train_steps), "steps");
  cost_row("learners", std::to_string(c.learners), "networks");
  cost_row("parameters_trained", std::to_string(c.parameters_trained), "parameters");
  cost_row("updates", std::to_string(c.updates), "optimiser steps");
  cost_row("update_samples", std::to_string(c.update_samples), "transitions");
  cost_row("act_forwards", std::to_string(c.act_forwards), "network evaluations");
  cost_row("sharings", std::to_string(c.sharings), "events");
  cost_row("params_per_copy", std::to_string(c.params_per_copy), "parameters");
  cost_row("bytes_shared", std::to_string(c.bytes_shared), "bytes");
  cost_row("central_obs_bytes", std::to_string(c.central_obs_bytes), "bytes");
  cost_row("central_obs_bytes_per_step",
           std::to_string(train_steps > 0 ? c.central_obs_bytes / train_steps : 0), "bytes");
  cost_row("train_cpu_s", Num(train_cpu), "seconds");
  cost_row("total_cpu_s", Num(cpu_total), "seconds");

  std::ostringstream m;
  m << "{\n"
    << "  \"suite\": " << JsonString(run.suite->name) << ",\n"
    << "  \"cell\": " << JsonString(run.cell->name) << ",\n"
    << "  \"approach\": " << JsonString(config.run.approach) << ",\n"
    << "  \"seed\": " << run.seed << ",\n"
    << "  \"config_sha256\": \"" << ConfigSha256(config, run.seed) << "\",\n"
    << "  \"status\": \"complete\",\n"
    << "  \"training_episodes\": " << config.run.training_episodes() << ",\n"
    << "  \"eval_episodes\": " << config.run.eval_episodes << ",\n"
    << "  \"eval_successes\": " << successes << ",\n"
    << "  \"torch_version\": " << JsonString(TorchVersion()) << ",\n"
    << "  \"blas\": " << JsonString(BlasLibrary()) << ",\n"
    << "  \"blas_core\": " << JsonString(BlasCore()) << ",\n"
    << "  \"threads\": " << TorchThreads() << ",\n"
    << "  \"wall_s\": " << Num(wall) << ",\n"
    << "  \"cpu_s\": " << Num(cpu_total) << ",\n"
    << "  \"config\": " << ConfigJson(config, run.seed) << "\n"
    << "}\n";

  // Everything goes into a hidden temporary directory, renamed into place at the end:
  // an interrupted run leaves nothing that looks like a result.
  const std::string final_dir = RunDir(out_dir, run);
  const std::string cell_dir = out_dir + "/" + run.cell->name;
  const std::string tmp_dir =
      cell_dir + "/.seed-" + std::to_string(run.seed) + ".tmp-" + std::to_string(::getpid());
  MakeDirs(tmp_dir);
  WriteFileAtomic(tmp_dir + "/train.csv", train_csv);
  WriteFileAtomic(tmp_dir + "/eval.csv", eval_csv);
  WriteFileAtomic(tmp_dir + "/rewards.csv", rewards_csv);
  WriteFileAtomic(tmp_dir + "/timing.csv", timer.Csv());
  WriteFileAtomic(tmp_dir + "/cost.csv", cost_csv);
  WriteFileAtomic(tmp_dir + "/config.toml", ResolvedToml(config, run.seed));
  WriteFileAtomic(tmp_dir + "/manifest.json", m.str());
  std::error_code ec;
  fs::remove_all(final_dir, ec);  // stale results of another config
  fs::rename(tmp_dir, final_dir, ec);
  if (ec) {
    fs::remove_all(tmp_dir);
    throw OutputError("cannot move results into " + final_dir + ": " + ec.message());
  }
}

int RunSuite(const Suite& suite, const RunnerOptions& options) {
  std::vector<RunRequest> runs;
  for (const RunRequest& r : ExpandRuns(suite)) {
    if (!options.only.empty() &&
        std::find(options.only.begin(), options.only.end(), r.id()) == options.only.end()) {
      continue;
    }
    if (RunComplete(options.out_dir, r)) {
      std::fprintf(stderr, "skip %s: complete results exist\n", r.id().c_str());
      continue;
    }
    runs.push_back(r);
  }
  // Leftovers of interrupted runs are never results; clear them.
  for (const Cell& cell : suite.cells) {
    std::error_code ec;
    const fs::path dir = options.out_dir + "/" + cell.name;
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind(".seed-", 0) == 0 && name.find(".tmp-") != std::string::npos) {
        fs::remove_all(entry.path(), ec);
      }
    }
  }
  Progress progress;
  progress.enabled = options.progress;
  progress.runs_total = static_cast<int>(runs.size());
  for (const RunRequest& r : runs) {
    const Config& c = r.cell->config;
    progress.episodes_total += c.run.training_episodes() + c.run.eval_episodes;
  }
  g_progress = &progress;
  std::atomic<size_t> next{0};
  std::atomic<int> failures{0};
  std::mutex print_mu;
  auto worker = [&]() {
    InitLearningThread();
    for (size_t i = next++; i < runs.size(); i = next++) {
      try {
        ExecuteRun(runs[i], options.out_dir);
        progress.runs_done++;
        std::lock_guard<std::mutex> lock(print_mu);
        std::fprintf(stderr, "%sdone %s\n", options.progress ? "\r" : "", runs[i].id().c_str());
      } catch (const std::exception& e) {
        failures++;
        std::lock_guard<std::mutex> lock(print_mu);
        std::fprintf(stderr, "%sforage: run %s failed: %s\n", options.progress ? "\r" : "",
                     runs[i].id().c_str(), e.what());
      }
    }
  };
  const int jobs = std::max(1, std::min<int>(options.jobs, static_cast<int>(runs.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  g_progress = nullptr;
  if (options.progress) std::fprintf(stderr, "\n");
  return failures;
}

}  // namespace forage
