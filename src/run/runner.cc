#include "run/runner.h"

#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <atomic>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>

#include "agents/scripted.h"
#include "core/sha256.h"
#include "env/world.h"
#include "learn/cost_model.h"
#include "learn/team.h"
#include "core/files.h"
#include "run/episode.h"
#include "run/step_timer.h"
#include "run/trace.h"
#include "run/version.h"
#include "results/publish.h"
#include "results/run_dir.h"
#include "results/schema.h"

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

// ISO 8601 in UTC, to the second: when a run started and ended (provenance only).
std::string UtcTime(std::chrono::system_clock::time_point t) {
  const std::time_t secs = std::chrono::system_clock::to_time_t(t);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// Column names of an agent: leader, ally1.., adv1..
std::string AgentName(const World& w, AgentId id) {
  switch (w.role(id)) {
    case Role::kLeader: return "leader";
    case Role::kAlly: return "ally" + std::to_string(id);
    case Role::kAdversary: return "adv" + std::to_string(id - w.first_adversary() + 1);
  }
  return "?";
}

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
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "set from a signal handler");

void CheckStop() {
  if (const int sig = g_stop_signal.load()) {
    throw RunInterrupted(std::string("interrupted by ") + (sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "a signal"));
  }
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

// Per team agent, from training and from evaluation: resources, the reward parts and
// their shares of the agent's total reward (the paper's Fig. 3), where it collects
// (mean distance to the nearest adversary and teammate at its collections), and how
// much ground it covers (distinct cells per episode). Empty fields where undefined.
std::string RolesCsv(const World& w, const std::vector<AgentTotals>& train,
                     const std::vector<AgentTotals>& eval) {
  std::string out =
      "phase,agent,role,episodes,resources,r_c,r_e,r_a,share_c,share_e,share_a,"
      "mean_d_adversary,mean_d_teammate,cells_per_episode\n";
  auto ratio = [](double a, double b) { return b > 0 ? Num(a / b) : std::string(); };
  for (const auto& [phase, totals] : {std::pair{"train", &train}, std::pair{"eval", &eval}}) {
    for (AgentId id = 0; id < w.first_adversary(); ++id) {
      const AgentTotals& a = (*totals)[id];
      const double total = a.r_c + a.r_e + a.r_a;
      out += std::string(phase) + "," + std::to_string(id) + "," +
             std::string(RoleName(w.role(id))) + "," + std::to_string(a.episodes) + "," +
             std::to_string(a.resources) + "," + Num(a.r_c) + "," + Num(a.r_e) + "," +
             Num(a.r_a) + "," + ratio(a.r_c, total) + "," + ratio(a.r_e, total) + "," +
             ratio(a.r_a, total) + "," + ratio(a.d_adversary_sum, a.d_adversary_count) + "," +
             ratio(a.d_teammate_sum, a.d_teammate_count) + "," +
             ratio(a.cells_visited, a.episodes) + "\n";
    }
  }
  return out;
}

// A run whose resolved config equals another's: its results are the other's files, with
// the manifest naming this suite and cell and the run it is the same as.
void CopyRun(const RunRequest& from, const RunRequest& to) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& entry : fs::directory_iterator(from.dir)) {
    const std::string name = entry.path().filename().string();
    std::string text = ReadFile(entry.path().string());
    if (name == results::kManifest) {
      results::Manifest m = results::ReadManifest(entry.path().string());
      nlohmann::ordered_json out;
      for (const auto& [key, value] : m.json.items()) {
        if (key == "config_sha256") out["same_as"] = from.id;
        if (key == "same_as") continue;
        out[key] = key == "suite" ? nlohmann::ordered_json(to.suite->name)
                   : key == "cell" ? nlohmann::ordered_json(to.cell->name)
                                   : value;
      }
      text = out.dump(2) + "\n";
    }
    files.emplace_back(name, text);
  }
  results::PublishRun(to.dir, files);
}

// Whether the results of `from` hold every trace `to` asks for.
bool CoversTraces(const RunRequest& from, const RunRequest& to) {
  return from.cell->config.run.trace_eval >= to.cell->config.run.trace_eval;
}

}  // namespace

std::vector<RunRequest> ExpandRuns(const std::vector<const Suite*>& suites,
                                   const RunnerOptions& options) {
  std::vector<RunRequest> runs;
  for (const Suite* suite : suites) {
    const std::string base = options.per_suite ? options.out_dir + "/" + suite->name : options.out_dir;
    for (const Cell& cell : suite->cells) {
      for (std::int64_t seed : cell.config.run.seeds) {
        if (!options.seeds.empty() &&
            std::find(options.seeds.begin(), options.seeds.end(), seed) == options.seeds.end()) {
          continue;
        }
        RunRequest r{suite, &cell, seed, "", ""};
        r.id = (options.per_suite ? suite->name + "/" : "") + cell.name + "/seed-" + std::to_string(seed);
        r.dir = base + "/" + cell.name + "/seed-" + std::to_string(seed);
        runs.push_back(r);
      }
    }
  }
  return runs;
}

std::string ConfigSha256(const Config& config, std::int64_t seed) {
  return Sha256Hex(ResolvedToml(config, seed, /*results_only=*/true));
}

bool RunComplete(const RunRequest& run) {
  const results::RunCheck check = results::InspectRun(run.dir);
  return check.state == results::RunState::kComplete &&
         check.manifest->config_sha256 == ConfigSha256(run.cell->config, run.seed) &&
         results::KeyText(*check.manifest, "numerics") == numerics::ModeName(numerics::CurrentMode());
}

namespace {
// Whether forage may write run.dir: absent, a damaged run of forage's (rerun, said so), or
// forage's results of another config only with --force. A user's file or folder there is
// never replaced. Returns the reason it may not, or "".
std::string RefuseToReplace(const RunRequest& run, const RunnerOptions& options) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(run.dir, ec))) return "";
  if (!fs::is_directory(fs::symlink_status(run.dir, ec))) {
    return run.dir + " exists and is not a directory forage wrote: move it away";
  }
  const results::RunCheck check = results::InspectRun(run.dir);
  if (check.state == results::RunState::kMissing) {
    return run.dir + " exists and holds no forage manifest" +
           (check.problem.empty() ? "" : " (" + check.problem + ")") +
           ": it is not forage's results, move it away";
  }
  if (check.state == results::RunState::kDamaged) {  // a manifest.json is there: forage's
    std::fprintf(stderr, "rerun %s: damaged results: %s\n", run.id.c_str(), check.problem.c_str());
    return "";
  }
  const std::string sha = ConfigSha256(run.cell->config, run.seed);
  const std::string numerics_there = results::KeyText(*check.manifest, "numerics");
  const std::string numerics_now(numerics::ModeName(numerics::CurrentMode()));
  if (check.manifest->config_sha256 == sha && numerics_there != numerics_now && !options.force) {
    return run.dir + " holds this config's results made under " +
           (numerics_there.empty() ? std::string("the numerics before forage 0.2") : "--numerics " + numerics_there) +
           ", not --numerics " + numerics_now + " (one record, one numerics setting): --force replaces them";
  }
  if (check.manifest->config_sha256 != sha && !options.force) {
    return run.dir + " holds the results of another config (suite " + check.manifest->suite +
           ", cell " + check.manifest->cell + ", config_sha256 " +
           check.manifest->config_sha256.substr(0, 12) + "; this run's is " + sha.substr(0, 12) +
           "): --force replaces them";
  }
  return "";
}
}  // namespace

void RequestStop(int signal) { g_stop_signal.store(signal); }

std::int64_t AvailableMemory() {
  FILE* f = std::fopen("/proc/meminfo", "r");
  if (!f) return 0;
  char line[256];
  std::int64_t kb = 0;
  while (std::fgets(line, sizeof line, f)) {
    if (std::sscanf(line, "MemAvailable: %ld kB", &kb) == 1) break;
  }
  std::fclose(f);
  return kb * 1024;
}
int StopSignal() { return g_stop_signal.load(); }

namespace {
void ExecuteRunInTemp(const RunRequest& run);
}

void ExecuteRun(const RunRequest& run) {
  const std::string tmp_dir = results::TempDirFor(run.dir);
  MakeDirs(tmp_dir);
  try {
    ExecuteRunInTemp(run);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp_dir, ec);
    throw;
  }
}

namespace {
void ExecuteRunInTemp(const RunRequest& run) {
  const Config& config = run.cell->config;
  const auto wall_start = std::chrono::steady_clock::now();
  const auto wall_clock_start = std::chrono::system_clock::now();
  const double cpu_start = ThreadCpuSeconds();
  const auto seed = static_cast<std::uint64_t>(run.seed);

  World world(config.world);
  GreedyPolicy greedy(config.world.env.radius);
  std::unique_ptr<TeamLearner> learner = MakeTeamLearner(config, seed);
  EpisodePlayer episode_player(config, world, *learner, greedy);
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
      CheckStop();
      const EpisodeResult r =
          episode_player.Play(train_streams, epsilon, /*training=*/true, &timer, nullptr, episode);
      train_csv += std::to_string(episode) + "," + std::to_string(lifetime) + "," +
                   std::to_string(active_allies) + "," + Num(epsilon) + "," +
                   std::to_string(r.team) + "," + std::to_string(r.adversaries);
      for (AgentId id = 0; id < world.first_adversary(); ++id) {
        const AgentTotals& a = r.agents[id];
        train_csv += "," + std::to_string(a.resources) + "," + Num(a.r_c) + "," + Num(a.r_e) +
                     "," + Num(a.r_a);
        train_totals[id].Merge(a);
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
  std::vector<AgentTotals> eval_totals(world.num_agents());
  TraceWriter trace;
  for (int e = 0; e < config.run.eval_episodes; ++e) {
    CheckStop();
    world.Reset(eval_allies, /*leader_at_centre=*/false, eval_streams.spawn, eval_streams.resources);
    const EpisodeResult r = episode_player.Play(eval_streams, 0.0, /*training=*/false, nullptr,
                                                e < config.run.trace_eval ? &trace : nullptr, e);
    for (AgentId id = 0; id < world.num_agents(); ++id) eval_totals[id].Merge(r.agents[id]);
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

  std::string roles_csv = RolesCsv(world, train_totals, eval_totals);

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

  std::vector<std::pair<std::string, std::string>> files = {{"train.csv", train_csv},
                       {"eval.csv", eval_csv},
                       {"rewards.csv", rewards_csv},
                       {"roles.csv", roles_csv},
                       {"timing.csv", timer.Csv()},
                       {"cost.csv", cost_csv},
                       {"config.toml", ResolvedToml(config, run.seed)}};
  if (config.run.trace_eval > 0) {
    files.emplace_back("trace.csv", trace.TraceCsv());
    files.emplace_back("resources.csv", trace.ResourcesCsv());
  }
  // Size and sha256 of every file: a run is complete only while they all match.
  std::string files_json = "{";
  for (size_t i = 0; i < files.size(); ++i) {
    files_json += std::string(i ? ", " : "") + JsonString(files[i].first) + ": {\"bytes\": " +
                  std::to_string(files[i].second.size()) + ", \"sha256\": \"" +
                  Sha256Hex(files[i].second) + "\"}";
  }
  files_json += "}";

  const numerics::Facts facts = NumericsFacts();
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
    << "  \"numerics\": " << JsonString(facts.numerics) << ",\n"
    << "  \"torch_version\": " << JsonString(facts.torch_version) << ",\n"
    << "  \"blas\": " << JsonString(facts.blas) << ",\n"
    << "  \"openblas\": " << JsonString(facts.openblas) << ",\n"
    << "  \"blas_variant\": " << JsonString(facts.blas_variant) << ",\n"
    << "  \"blas_core\": " << JsonString(facts.openblas_core + " (" + facts.openblas_config + ")") << ",\n"
    << "  \"openblas_core\": " << JsonString(facts.openblas_core) << ",\n"
    << "  \"onednn_version\": " << JsonString(facts.onednn_version) << ",\n"
    << "  \"onednn_isa\": " << JsonString(facts.onednn_isa) << ",\n"
    << "  \"aten_capability\": " << JsonString(facts.aten_capability) << ",\n"
    << "  \"threads\": " << facts.threads << ",\n"
    << "  \"openblas_coretype\": " << JsonString(numerics::CurrentPins().openblas_coretype) << ",\n"
    << "  \"cpu_model\": " << JsonString(facts.cpu_model) << ",\n"
    << "  \"forage_version\": " << JsonString(kForageVersion) << ",\n"
    << "  \"git_commit\": " << JsonString(kForageGitCommit) << ",\n"
    << "  \"started_utc\": " << JsonString(UtcTime(wall_clock_start)) << ",\n"
    << "  \"finished_utc\": " << JsonString(UtcTime(std::chrono::system_clock::now())) << ",\n"
    << "  \"wall_s\": " << Num(wall) << ",\n"
    << "  \"cpu_s\": " << Num(cpu_total) << ",\n"
    << "  \"files\": " << files_json << ",\n"
    << "  \"config\": " << ConfigJson(config, run.seed) << "\n"
    << "}\n";
  files.emplace_back("manifest.json", m.str());
  CheckStop();
  results::PublishRun(run.dir, files);
}
}  // namespace

int RunSuites(const std::vector<const Suite*>& suites, const RunnerOptions& options) {
  std::vector<RunRequest> runs;      // to execute
  std::vector<std::pair<size_t, RunRequest>> copies;  // (index in runs or SIZE_MAX, copy)
  std::vector<std::pair<std::string, RunRequest>> done_by_sha;
  std::vector<std::string> run_sha;
  int refused = 0;
  for (const RunRequest& r : ExpandRuns(suites, options)) {
    if (!options.only.empty() &&
        std::find(options.only.begin(), options.only.end(), r.id) == options.only.end()) {
      continue;
    }
    const std::string sha = ConfigSha256(r.cell->config, r.seed);
    if (RunComplete(r)) {
      std::fprintf(stderr, "skip %s: complete results exist\n", r.id.c_str());
      done_by_sha.emplace_back(sha, r);
      continue;
    }
    if (const std::string refusal = RefuseToReplace(r, options); !refusal.empty()) {
      std::fprintf(stderr, "forage: run %s refused: %s\n", r.id.c_str(), refusal.c_str());
      ++refused;
      continue;
    }
    // run.trace_eval is left out of the sha (traces are extra output, not a different
    // result), so a copy serves only a run that asks for no more traces than its source.
    size_t same = 0;
    while (same < runs.size() && !(run_sha[same] == sha && CoversTraces(runs[same], r))) ++same;
    if (same < runs.size()) {
      copies.emplace_back(same, r);
      continue;
    }
    run_sha.push_back(sha);
    runs.push_back(r);
  }
  // A run identical to one already complete elsewhere is copied, not rerun.
  for (size_t i = 0; i < runs.size();) {
    auto it = std::find_if(done_by_sha.begin(), done_by_sha.end(), [&](const auto& d) {
      return d.first == run_sha[i] && CoversTraces(d.second, runs[i]);
    });
    if (it == done_by_sha.end()) {
      ++i;
      continue;
    }
    try {
      CopyRun(it->second, runs[i]);
      std::fprintf(stderr, "copy %s: same config as %s\n", runs[i].id.c_str(), it->second.id.c_str());
    } catch (const std::exception& e) {
      ++refused;  // a failed copy is a failed run
      std::fprintf(stderr, "forage: run %s failed: %s\n", runs[i].id.c_str(), e.what());
    }
    // Copies waiting on this run can copy from the complete one at once.
    for (auto& c : copies) {
      if (c.first == i) {
        try {
          CopyRun(it->second, c.second);
        } catch (const std::exception& e) {
          ++refused;
          std::fprintf(stderr, "forage: run %s failed: %s\n", c.second.id.c_str(), e.what());
        }
        c.first = SIZE_MAX;
      } else if (c.first != SIZE_MAX && c.first > i) {
        --c.first;
      }
    }
    runs.erase(runs.begin() + static_cast<long>(i));
    run_sha.erase(run_sha.begin() + static_cast<long>(i));
  }
  // Leftovers of interrupted runs are never results; clear them, unless their process
  // is still alive (another array task or `forage run` writing its results).
  for (const RunRequest& r : ExpandRuns(suites, options)) results::ClearStaleTemps(r.dir);
  // Drops runs[i] as failed, and the copies that were to be made of it.
  auto refuse = [&](size_t i) {
    ++refused;
    for (auto& c : copies) {
      if (c.first == i) {
        ++refused;
        c.first = SIZE_MAX;
      } else if (c.first != SIZE_MAX && c.first > i) {
        --c.first;
      }
    }
    runs.erase(runs.begin() + static_cast<long>(i));
    run_sha.erase(run_sha.begin() + static_cast<long>(i));
  };
  // Every output directory must be creatable and writable before the first episode: a run
  // that cannot write its results is refused now, not after its training.
  for (size_t i = 0; i < runs.size();) {
    const std::string probe = results::TempDirFor(runs[i].dir);
    std::string error;
    try {
      MakeDirs(probe);
      WriteFileAtomic(probe + "/.probe", "");
    } catch (const OutputError& e) {
      error = e.what();
    }
    std::error_code ec;
    fs::remove_all(probe, ec);
    if (error.empty()) {
      ++i;
      continue;
    }
    std::fprintf(stderr, "forage: run %s refused: %s\n", runs[i].id.c_str(), error.c_str());
    refuse(i);
  }
  // Memory: refuse a run that cannot fit before anything is allocated, and run fewer at
  // once when the largest `jobs` runs together would not.
  const std::int64_t limit = options.max_memory > 0 ? options.max_memory : AvailableMemory();
  int jobs_that_fit = options.jobs;
  if (limit > 0) {
    std::vector<std::int64_t> sizes;
    for (size_t i = 0; i < runs.size();) {
      const MemoryEstimate m = EstimatePeakMemory(runs[i].cell->config);
      if (m.total() > limit) {
        std::fprintf(stderr,
                     "forage: run %s refused: it needs about %s (replay %s, networks %s, grid %s), "
                     "more than the %s %s\n",
                     runs[i].id.c_str(), FormatBytes(m.total()).c_str(), FormatBytes(m.replay).c_str(),
                     FormatBytes(m.networks).c_str(), FormatBytes(m.grid).c_str(),
                     FormatBytes(limit).c_str(),
                     options.max_memory > 0 ? "of --max-memory" : "this machine has available");
        refuse(i);
        continue;
      }
      sizes.push_back(m.total());
      ++i;
    }
    std::sort(sizes.rbegin(), sizes.rend());
    std::int64_t sum = 0;
    int k = 0;
    while (k < options.jobs && k < static_cast<int>(sizes.size()) && sum + sizes[k] <= limit) sum += sizes[k++];
    if (k < std::min<int>(options.jobs, static_cast<int>(sizes.size()))) {
      jobs_that_fit = std::max(1, k);
      std::fprintf(stderr, "forage: running %d run(s) at once instead of %d: the largest %d together "
                   "would need more than %s\n", jobs_that_fit, options.jobs, options.jobs,
                   FormatBytes(limit).c_str());
    }
  }
  // Longest first, so that the last runs to finish are short ones.
  std::vector<size_t> order(runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return EstimateRunSeconds(runs[a].cell->config) > EstimateRunSeconds(runs[b].cell->config);
  });
  Progress progress;
  progress.enabled = options.progress;
  progress.runs_total = static_cast<int>(runs.size());
  for (const RunRequest& r : runs) {
    const Config& c = r.cell->config;
    progress.episodes_total += c.run.training_episodes() + c.run.eval_episodes;
  }
  g_progress = &progress;
  std::atomic<size_t> next{0};
  std::atomic<int> failures{refused};
  std::vector<char> ok(runs.size(), 0);
  std::mutex print_mu;
  auto worker = [&]() {
    InitLearningThread();
    for (size_t k = next++; k < order.size(); k = next++) {
      const RunRequest& run = runs[order[k]];
      if (StopSignal()) break;
      try {
        ExecuteRun(run);
        ok[order[k]] = 1;
        progress.runs_done++;
        std::lock_guard<std::mutex> lock(print_mu);
        std::fprintf(stderr, "%sdone %s\n", options.progress ? "\r" : "", run.id.c_str());
      } catch (const RunInterrupted&) {
        failures++;
      } catch (const std::exception& e) {
        failures++;
        std::lock_guard<std::mutex> lock(print_mu);
        std::string what = e.what();  // LibTorch's errors carry a backtrace: the first line
        what = what.substr(0, what.find('\n'));
        std::fprintf(stderr, "%sforage: run %s failed: %s\n", options.progress ? "\r" : "",
                     run.id.c_str(), what.c_str());
      }
    }
  };
  const int jobs = std::max(1, std::min<int>(jobs_that_fit, static_cast<int>(runs.size())));
  std::vector<std::thread> threads;
  for (int j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  g_progress = nullptr;
  if (options.progress) std::fprintf(stderr, "\n");
  if (const int sig = StopSignal()) {
    std::string complete, interrupted;
    int n_complete = 0, n_interrupted = 0;
    for (size_t i = 0; i < runs.size(); ++i) {
      std::string& list = ok[i] ? complete : interrupted;
      (ok[i] ? n_complete : n_interrupted)++;
      list += (list.empty() ? "" : " ") + runs[i].id;
    }
    std::fprintf(stderr, "forage: stopped by %s: %d run(s) complete%s%s, %d not complete%s%s "
                 "(run again to resume)\n", sig == SIGINT ? "SIGINT" : "SIGTERM", n_complete,
                 complete.empty() ? "" : ": ", complete.c_str(), n_interrupted,
                 interrupted.empty() ? "" : ": ", interrupted.c_str());
    return failures;
  }
  for (const auto& [index, copy] : copies) {
    if (index == SIZE_MAX) continue;
    if (!ok[index]) {
      failures++;
      continue;
    }
    try {
      CopyRun(runs[index], copy);
      std::fprintf(stderr, "copy %s: same config as %s\n", copy.id.c_str(), runs[index].id.c_str());
    } catch (const std::exception& e) {
      failures++;
      std::fprintf(stderr, "forage: run %s failed: %s\n", copy.id.c_str(), e.what());
    }
  }
  return failures;
}

}  // namespace forage
