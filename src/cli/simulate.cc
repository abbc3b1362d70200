// `forage simulate`: episodes of a suite's world with scripted teams, no learning.
#include "sim/simulate.h"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "cli/command.h"
#include "config/config.h"
#include "results/publish.h"
#include "suite/loader.h"
#include "suite/select.h"

namespace forage::cli {
namespace {

// Why DIR may not take simulate's files, or "": it must be new, or hold only what
// simulate writes there (never a run's directory, whose config.toml it would replace).
std::string RefuseTraceDir(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto status = fs::symlink_status(dir, ec);
  if (!fs::exists(status)) return "";
  if (!fs::is_directory(status)) return dir + " exists and is not a directory";
  const std::string extra =
      results::UnlistedEntries(dir, {"trace.csv", "resources.csv", "config.toml"});
  if (extra.empty()) return "";
  return dir + " holds what forage simulate does not write (" + extra +
         "): name a new directory for --trace";
}

class SimulateCommand : public Command {
 public:
  const char* Name() const override { return "simulate"; }
  const char* Help() const override { return "play episodes of a suite's world, no learning"; }
  bool Computes() const override { return true; }

  void AddOptions(CLI::App& c) override {
    c.add_option("suite", suite_, "suite file (TOML)")->required();
    c.add_option("--cell", cell_,
                 "the cell to play, by name (needed when the cells' worlds differ)");
    c.add_option("--episodes", episodes_, "episodes to play")->check(CLI::Range(1, 1000000));
    c.add_option("--seed", seed_, "seed of the run's random streams")
        ->check(CLI::Range(std::uint64_t{0}, static_cast<std::uint64_t>(INT64_MAX)));
    c.add_option("--team-policy", policy_, "scripted policy of the team")
        ->check(CLI::IsMember({"greedy", "random"}));
    c.add_option("--trace", trace_, "directory for trace.csv, resources.csv, config.toml")
        ->required();
  }

  int Run(const Context&) override {
    const Suite suite = LoadSuite(suite_);
    if (const std::string refusal = RefuseTraceDir(trace_); !refusal.empty()) {
      std::fprintf(stderr, "forage: simulate: --trace %s\n", refusal.c_str());
      return kExitBadInput;
    }
    const Cell& cell = WorldCell(suite, cell_);
    if (cell_.empty() && suite.cells.size() > 1) {
      std::fprintf(
          stderr,
          "forage: simulate: the %zu cells of %s play one world; config.toml is cell %s's\n",
          suite.cells.size(), suite_.c_str(), cell.name.c_str());
    }
    SimulateOptions o;
    o.episodes = episodes_;
    o.seed = seed_;
    o.team_policy = policy_ == "random" ? TeamPolicy::kRandom : TeamPolicy::kGreedy;
    o.trace_dir = trace_;
    Simulate(cell.config, o);
    return kExitOk;
  }

 private:
  std::string suite_, cell_, trace_, policy_ = "greedy";
  int episodes_ = 1;
  std::uint64_t seed_ = 0;
};

[[maybe_unused]] const bool kRegistered = Register(std::make_unique<SimulateCommand>());

}  // namespace
}  // namespace forage::cli
