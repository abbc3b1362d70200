#include "train/external.h"

#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "agents/scripted.h"
#include "config/approaches.h"
#include "core/files.h"
#include "core/sha256.h"
#include "learn/team.h"
#include "results/publish.h"
#include "results/run_dir.h"
#include "results/schema.h"
#include "suite/select.h"
#include "train/evaluate.h"
#include "train/progress.h"
#include "train/run_tables.h"
#include "train/runner.h"
#include "train/version.h"

namespace forage {
namespace fs = std::filesystem;

namespace {

// The caller's policy as a team that acts and never learns: Evaluate plays it as it plays
// a forage team, every ally active.
class PolicyTeam final : public TeamLearner {
 public:
  PolicyTeam(const TeamPolicy& policy, int allies) : policy_(policy), allies_(allies) {}
  int ActiveAllies(int) const override { return allies_; }
  void Act(const World& world, const float* obs, double, std::span<Action> out) override {
    policy_(world, obs, out);
  }
  void Record(const World&, const float*, std::span<const Action>, std::span<const StepOutcome>,
              const float*) override {}
  void Learn() override {}
  void EndLifetime(int) override {}
  LearnCost cost() const override { return {}; }
  std::string ParameterBytes() const override { return ""; }
  std::vector<std::pair<std::string, std::string>> ModelFiles() const override { return {}; }
  void LoadModels(const ReadModelFile&) override {
    throw ModelError("an external team has no forage model files");
  }
  std::string ActingParameterBytes() const override { return ""; }

 private:
  const TeamPolicy& policy_;
  int allies_;
};

void CheckName(const std::string& approach) {
  bool ok = !approach.empty() && approach.size() <= 64;
  for (char c : approach) ok &= (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-';
  if (!ok) {
    throw std::invalid_argument("approach '" + approach +
                                "': an external team's name is 1-64 lower-case letters, digits "
                                "or '-'");
  }
  if (FindApproachRow(approach)) {
    throw std::invalid_argument("approach '" + approach +
                                "' is one of forage's own: name the external team otherwise "
                                "(for example " +
                                approach + "-py)");
  }
}

// Why forage may not write RUN_DIR, or "": absent, or an external run forage provably wrote
// (its manifest parses, is external and lists everything there).
std::string RefuseToReplace(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(dir, ec))) return "";
  const std::string advice = ": forage replaces only an external run it wrote; move it away";
  const results::RunCheck check = results::InspectRun(dir);
  if (!check.manifest) return dir + " exists and holds no forage manifest" + advice;
  if (check.manifest->external.is_null()) return dir + " holds a forage run" + advice;
  std::vector<std::string> listed = {results::kManifest};
  for (const results::FileEntry& f : check.manifest->files) listed.push_back(f.name);
  if (const std::string extra = results::UnlistedEntries(dir, listed); !extra.empty()) {
    return dir + " holds what its manifest does not list (" + extra + ")" + advice;
  }
  return "";
}

// The manifest's config: the world and run tables the team was played in, run.approach
// its name; the learner tables (the cell's forage learners') are left out.
nlohmann::ordered_json ExternalConfigJson(const ExternalRun& run, const ExternalTeam& team) {
  const nlohmann::ordered_json all = ConfigJson(run.config, run.seed);
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& [table, keys] : all.items()) {
    if (table == "run" || table == "env" || table == "reward") out[table] = keys;
  }
  out["run"]["approach"] = team.approach;
  // What it wrote is what the caller's evaluation writes: no traces, no forage models.
  out["run"].erase("save_models");
  out["run"].erase("trace_eval");
  return out;
}

}  // namespace

const Config& ExternalCellConfig(const Suite& suite, const std::string& cell_name) {
  const Cell& cell = WorldCell(suite, cell_name);
  if (cell_name.empty()) {
    for (const Cell& c : suite.cells) {
      if (c.config.run.eval_episodes != cell.config.run.eval_episodes) {
        throw SuiteError(suite.path, 0, 0, "cell",
                         "its cells play different evaluation episodes (" + cell.name + " and " +
                             c.name + " differ in run.eval_episodes): name one");
      }
    }
  }
  return cell.config;
}

std::string ExternalConfigSha256(const ExternalRun& run, const ExternalTeam& team) {
  return Sha256Hex("external approach=" + team.approach + "\nversion=" + team.version +
                   "\nplayed=" + ConfigSha256(run.config, run.seed) + "\n");
}

int WriteExternalRun(const ExternalRun& run, const ExternalTeam& team, const TeamPolicy& policy) {
  CheckName(team.approach);
  if (team.training_episodes < 0 || team.training_steps < 0 || team.bytes_shared < 0 ||
      !(team.train_cpu_s >= 0)) {
    throw std::invalid_argument("training episodes, steps, bytes and CPU seconds are >= 0");
  }
  if (const std::string why = RefuseToReplace(run.dir); !why.empty()) throw OutputError(why);
  const auto started = std::chrono::system_clock::now();
  const auto wall_start = std::chrono::steady_clock::now();
  const double cpu_start = ThreadCpuSeconds();

  PolicyTeam learner(policy, run.config.world.env.allies);
  const Evaluation eval = Evaluate(run.config, static_cast<std::uint64_t>(run.seed), learner,
                                   run.config.run.eval_episodes, /*trace_episodes=*/0);
  const double eval_cpu = ThreadCpuSeconds() - cpu_start;
  const World world(run.config.world);
  const auto [rewards_csv, roles_csv] = AgentTables(world, nullptr, eval.totals);
  LearnCost reported;
  reported.bytes_shared = team.bytes_shared;
  std::vector<std::pair<std::string, std::string>> files = {
      {"eval.csv", eval.eval_csv},
      {"rewards.csv", rewards_csv},
      {"roles.csv", roles_csv},
      {"cost.csv",
       CostCsv(team.training_steps, reported, team.train_cpu_s, team.train_cpu_s + eval_cpu)}};

  results::Manifest m;
  m.suite = run.suite;
  m.cell = team.approach;  // its directory: <out>/<approach>/seed-K
  m.approach = team.approach;
  m.external = {{"version", team.version},
                {"facts", team.facts},
                {"played", run.suite + (run.cell.empty() ? "" : "/" + run.cell) + " seed " +
                               std::to_string(run.seed) + " evaluation worlds"},
                {"reported", "training episodes, training steps, train CPU seconds, bytes"}};
  m.seed = run.seed;
  m.config_sha256 = ExternalConfigSha256(run, team);
  m.training_episodes = static_cast<int>(team.training_episodes);
  m.eval_episodes = run.config.run.eval_episodes;
  m.eval_successes = eval.successes;
  RecordFacts(m);
  m.forage_version = kForageVersion;
  m.git_commit = kForageGitCommit;
  m.started_utc = UtcTime(started);
  m.finished_utc = UtcTime(std::chrono::system_clock::now());
  m.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  m.cpu_s = team.train_cpu_s + eval_cpu;
  for (const auto& [name, content] : files) m.files.push_back(results::EntryFor(name, content));
  m.config = ExternalConfigJson(run, team);
  files.emplace_back(results::kManifest, results::ManifestText(m));
  results::PublishRun(run.dir, files);
  return eval.successes;
}

}  // namespace forage
