// `forage simulate`: episodes of a suite's world with scripted teams, no learning.
#include <cstdint>
#include <cstdio>

#include "cli/command.h"
#include "sim/simulate.h"
#include "suite/loader.h"

namespace forage::cli {
namespace {

class SimulateCommand : public Command {
 public:
  const char* Name() const override { return "simulate"; }
  const char* Help() const override { return "play episodes of a suite's world, no learning"; }
  bool Computes() const override { return true; }

  void AddOptions(CLI::App& c) override {
    c.add_option("suite", suite_, "suite file (TOML)")->required();
    c.add_option("--cell", cell_, "the cell to play, by name (needed when the suite has several)");
    c.add_option("--episodes", episodes_, "episodes to play")->check(CLI::PositiveNumber);
    c.add_option("--seed", seed_, "seed of the run's random streams")
        ->check(CLI::Range(std::uint64_t{0}, static_cast<std::uint64_t>(INT64_MAX)));
    c.add_option("--team-policy", policy_, "scripted policy of the team")
        ->check(CLI::IsMember({"greedy", "random"}));
    c.add_option("--trace", trace_, "directory for trace.csv, resources.csv, config.toml")
        ->required();
  }

  int Run(const Context&) override {
    const Suite suite = LoadSuite(suite_);
    const Cell* cell = nullptr;
    std::string names;
    for (const Cell& c : suite.cells) {
      names += (names.empty() ? "" : ", ") + c.name;
      if (c.name == cell_ || (cell_.empty() && suite.cells.size() == 1)) cell = &c;
    }
    if (!cell) {
      std::fprintf(stderr, "forage: simulate: %s: %s; its cells are: %s\n", suite_.c_str(),
                   cell_.empty() ? "the suite has several cells, name one with --cell"
                                 : ("no cell named '" + cell_ + "'").c_str(),
                   names.c_str());
      return kExitBadInput;
    }
    SimulateOptions o;
    o.episodes = episodes_;
    o.seed = seed_;
    o.team_policy = policy_ == "random" ? TeamPolicy::kRandom : TeamPolicy::kGreedy;
    o.trace_dir = trace_;
    Simulate(cell->config, o);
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
