// forage: the command line. Subcommands: simulate, run, validate, params.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "learn/team.h"
#include "run/files.h"
#include "run/runner.h"
#include "run/simulate.h"
#include "suite/loader.h"

namespace {

// Page faults cost about 10 us each on these machines. With glibc's defaults every
// tensor over 128 KiB is mapped afresh per call; keep freed memory in the heap instead.
void TuneMalloc() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
}

std::string VersionText() {
  return std::string("forage 0.1.0\n") + "libtorch " + forage::TorchVersion() + "\n" +
         "blas " + forage::BlasLibrary() + "\n" + "blas core " + forage::BlasCore() + "\n" +
         "threads " + std::to_string(forage::TorchThreads()) + " per run\n";
}

}  // namespace

int main(int argc, char** argv) {
  TuneMalloc();
  forage::InitLearningThread();
  CLI::App app{"forage: a reproducible benchmark of model sharing in robotic foraging teams"};
  app.require_subcommand(0, 1);
  bool version = false;
  app.add_flag("--version", version, "print the versions of forage, LibTorch and BLAS");

  auto* simulate = app.add_subcommand("simulate", "play episodes of a suite's world, no learning");
  std::string sim_suite, sim_trace, sim_policy = "greedy";
  int sim_episodes = 1;
  std::uint64_t sim_seed = 0;
  simulate->add_option("suite", sim_suite, "suite file (TOML)")->required();
  simulate->add_option("--episodes", sim_episodes, "episodes to play")->check(CLI::PositiveNumber);
  simulate->add_option("--seed", sim_seed, "seed of the run's random streams");
  simulate->add_option("--team-policy", sim_policy, "scripted policy of the team")
      ->check(CLI::IsMember({"greedy", "random"}));
  simulate->add_option("--trace", sim_trace, "directory for trace.csv, resources.csv, config.toml")
      ->required();

  auto* run = app.add_subcommand("run", "train and evaluate every run of a suite");
  std::string run_suite;
  forage::RunnerOptions run_options;
  run->add_option("suite", run_suite, "suite file (TOML)")->required();
  run->add_option("--out", run_options.out_dir, "results directory")->required();
  run->add_option("--jobs", run_options.jobs, "runs at once, one thread each")
      ->check(CLI::Range(1, 256));
  run->add_option("--only", run_options.only, "run ids (CELL/seed-K) to run, others skipped")
      ->delimiter(',');

  auto* validate = app.add_subcommand("validate", "check suite files without running them");
  std::vector<std::string> validate_files;
  validate->add_option("suites", validate_files, "suite files")->required();

  auto* params = app.add_subcommand("params", "print every suite key with its default and meaning");

  CLI11_PARSE(app, argc, argv);
  if (version) {
    std::cout << VersionText();
    return 0;
  }
  try {
    if (*simulate) {
      const forage::Suite suite = forage::LoadSuite(sim_suite);
      forage::SimulateOptions o;
      o.episodes = sim_episodes;
      o.seed = sim_seed;
      o.team_policy = sim_policy == "random" ? forage::TeamPolicy::kRandom : forage::TeamPolicy::kGreedy;
      o.trace_dir = sim_trace;
      forage::Simulate(suite.cells.front().config, o);
      return 0;
    }
    if (*run) {
      const forage::Suite suite = forage::LoadSuite(run_suite);
      run_options.progress = ::isatty(2);
      const int failed = forage::RunSuite(suite, run_options);
      if (failed) {
        std::fprintf(stderr, "forage: %d run(s) failed\n", failed);
        return 1;
      }
      return 0;
    }
    if (*validate) {
      int bad = 0;
      for (const std::string& f : validate_files) {
        try {
          const forage::Suite s = forage::LoadSuite(f);
          std::size_t runs = 0;
          for (const auto& c : s.cells) runs += c.config.run.seeds.size();
          std::printf("%s: ok (%zu cells, %zu runs)\n", f.c_str(), s.cells.size(), runs);
        } catch (const forage::SuiteError& e) {
          std::fprintf(stderr, "forage: %s\n", e.what());
          ++bad;
        }
      }
      return bad ? 1 : 0;
    }
    if (*params) {
      std::cout << forage::ParamsMarkdown();
      return 0;
    }
    std::cout << app.help();
    return 0;
  } catch (const forage::SuiteError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return 2;
  } catch (const forage::OutputError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return 3;
  }
}
