// `forage eval`: a run's saved networks (run.save_models) played again in evaluation
// episodes (train/evaluate.h), with the run's seed and episodes by default, so that its
// eval.csv comes out byte for byte; another seed or more episodes evaluate the same team
// on other worlds.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "core/files.h"
#include "core/sha256.h"
#include "learn/team.h"
#include "numerics/numerics.h"
#include "results/manifest.h"
#include "results/publish.h"
#include "results/run_dir.h"
#include "results/schema.h"
#include "suite/loader.h"
#include "train/evaluate.h"
#include "train/runner.h"
#include "train/saved_team.h"
#include "train/version.h"

namespace forage::cli {
namespace {
namespace fs = std::filesystem;

constexpr const char* kEvalJson = "eval.json";
constexpr const char* kWrittenBy = "forage eval";

// Whether DIR is absent, or a directory that forage eval wrote (its eval.json says so):
// returns why it may not be replaced, or "".
std::string RefuseOut(const std::string& dir) {
  std::error_code ec;
  const auto status = fs::symlink_status(dir, ec);
  if (!fs::exists(status)) return "";
  if (!fs::is_directory(status)) return dir + " exists and is not a directory";
  const auto text = results::ReadText(dir + "/" + kEvalJson);
  if (text) {
    const auto j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.value("written_by", "") == kWrittenBy && j.contains("files") &&
        j["files"].is_object()) {
      std::vector<std::string> listed = {kEvalJson};
      for (const auto& [name, entry] : j["files"].items()) listed.push_back(name);
      const std::string extra = results::UnlistedEntries(dir, listed);
      if (extra.empty()) return "";
      return dir + " holds what its eval.json does not list (" + extra +
             "): forage eval replaces only its own output, move it away or name another --out";
    }
  }
  return dir +
         " exists and holds no eval.json written by forage eval: it is not forage eval's "
         "output, move it away or name another --out";
}

class EvalCommand : public Command {
 public:
  const char* Name() const override { return "eval"; }
  const char* Help() const override {
    return "play a run's saved networks (made with run.save_models = true) in evaluation "
           "episodes again: the run's seed and episodes give its eval.csv byte for byte";
  }
  bool Computes() const override { return true; }

  void AddOptions(CLI::App& c) override {
    c.add_option("run_dir", run_dir_, "a complete run directory (RESULTS/<cell>/seed-<k>)")
        ->required();
    c.add_option("--episodes", episodes_, "evaluation episodes to play")
        ->check(CLI::Range(0, 100000000))
        ->default_str("the run's run.eval_episodes");
    c.add_option("--seed", seed_, "seed of the evaluation worlds (their streams: seed, \"eval\")")
        ->check(CLI::Range(std::int64_t{0}, INT64_MAX))
        ->default_str("the run's seed");
    c.add_option("--out", out_,
                 "directory for eval.csv and eval.json (replaced only if forage "
                 "eval wrote it)")
        ->required();
    c.add_option("--trace", trace_, "write trace.csv and resources.csv of the first K episodes")
        ->check(CLI::Range(0, 100000000));
  }

  // The run's own numerics mode, so that its eval.csv comes out bit for bit.
  std::string DefaultNumerics() const override {
    try {
      const results::Manifest m = results::ReadManifest(run_dir_ + "/" + results::kManifest);
      numerics::Mode mode;
      if (numerics::ParseMode(m.numerics, &mode)) return m.numerics;
    } catch (const std::exception&) {
      // Run reports what is wrong with the run.
    }
    return "";
  }

  int Run(const Context&) override {
    SavedTeam team;
    try {
      team = LoadSavedTeam(run_dir_);
    } catch (const SavedTeamError& e) {
      std::fprintf(stderr, "forage: eval: %s\n", e.what());
      return e.no_run() ? kExitBadInput : kExitFailed;
    }
    const results::Manifest& m = team.manifest;
    const Config& config = team.config;
    const std::int64_t run_seed = team.seed;
    const std::uint64_t seed = static_cast<std::uint64_t>(seed_ >= 0 ? seed_ : run_seed);
    const int episodes = episodes_ >= 0 ? episodes_ : config.run.eval_episodes;
    const std::string out = OutDir();
    if (const std::string refusal = RefuseOut(out); !refusal.empty()) {
      std::fprintf(stderr, "forage: eval: %s\n", refusal.c_str());
      return kExitFailed;
    }
    const Evaluation eval = Evaluate(config, seed, *team.learner, episodes, trace_);

    std::vector<std::pair<std::string, std::string>> files = {{"eval.csv", eval.eval_csv}};
    if (trace_ > 0) {
      files.emplace_back("trace.csv", eval.trace.TraceCsv());
      files.emplace_back("resources.csv", eval.trace.ResourcesCsv());
    }
    nlohmann::ordered_json j;
    j["written_by"] = kWrittenBy;
    j["run_dir"] = run_dir_;
    j["run_manifest_sha256"] =
        Sha256Hex(results::ReadText(run_dir_ + "/" + results::kManifest).value_or(""));
    j["suite"] = m.suite;
    j["cell"] = m.cell;
    j["approach"] = m.approach;
    j["run_seed"] = run_seed;
    j["seed"] = seed;
    j["episodes"] = episodes;
    j["trace"] = trace_;
    j["eval_successes"] = eval.successes;
    j["numerics"] = numerics::ModeName(numerics::CurrentMode());
    j["run_numerics"] = m.numerics;
    j["forage_version"] = kForageVersion;
    j["git_commit"] = kForageGitCommit;
    nlohmann::ordered_json sums = nlohmann::ordered_json::object();
    for (const auto& [name, content] : files) {
      sums[name] = {{"bytes", content.size()}, {"sha256", Sha256Hex(content)}};
    }
    j["files"] = sums;
    files.emplace_back(kEvalJson, j.dump(2) + "\n");
    // Written into a temporary directory beside OUT and renamed into place at once.
    results::PublishRun(out, files);
    std::fprintf(stderr, "eval %s: %d/%d evaluation wins (seed %llu), written to %s\n",
                 run_dir_.c_str(), eval.successes, episodes, static_cast<unsigned long long>(seed),
                 out.c_str());
    return kExitOk;
  }

 private:
  // --out without trailing separators: the temporary directory is named after it.
  std::string OutDir() const {
    fs::path p = fs::path(out_).lexically_normal();
    if (p.filename().empty()) p = p.parent_path();
    return p.string();
  }

  std::string run_dir_, out_;
  int episodes_ = -1;       // -1: the run's
  std::int64_t seed_ = -1;  // -1: the run's
  int trace_ = 0;
};

[[maybe_unused]] const bool kRegistered = Register(std::make_unique<EvalCommand>());

}  // namespace
}  // namespace forage::cli
