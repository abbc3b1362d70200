// forage: the command line. The subcommands are the other files of src/cli/, each
// registering itself; this file sets up the process, parses, and maps errors to exit codes.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <string_view>

#include "cli/command.h"
#include "core/files.h"
#include "learn/team.h"
#include "results/manifest.h"
#include "suite/loader.h"
#include "train/version.h"

namespace forage::cli {

std::vector<std::unique_ptr<Command>>& Registry() {
  static std::vector<std::unique_ptr<Command>> commands;
  return commands;
}

bool Register(std::unique_ptr<Command> command) {
  Registry().push_back(std::move(command));
  return true;
}

const std::vector<std::unique_ptr<Command>>& Commands() {
  // The help lists what a user does first, first; the rest by name.
  static constexpr std::string_view kOrder[] = {"run", "list", "validate", "verify", "simulate"};
  auto rank = [](const std::unique_ptr<Command>& c) {
    const auto* it = std::find(std::begin(kOrder), std::end(kOrder), c->Name());
    return it - std::begin(kOrder);
  };
  std::stable_sort(Registry().begin(), Registry().end(), [&](const auto& a, const auto& b) {
    return rank(a) != rank(b) ? rank(a) < rank(b) : std::string_view(a->Name()) < b->Name();
  });
  return Registry();
}

}  // namespace forage::cli

namespace {

// Page faults cost about 10 us each on these machines. With glibc's defaults every
// tensor over 128 KiB is mapped afresh per call; keep freed memory in the heap instead.
void TuneMalloc() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
}

// Before anything computes: the kernels that decide the bits, and a BLAS that can.
// Returns the problem, or "".
std::string SetUpNumerics(const std::string& mode_name) {
  forage::numerics::Mode mode = forage::numerics::Mode::kPortable;
  forage::numerics::ParseMode(mode_name, &mode);
  std::string problem = forage::numerics::SetUp(mode);
  if (problem.empty()) problem = forage::numerics::BlasProblem(forage::numerics::LoadedFacts());
  if (problem.empty()) forage::InitLearningThread();
  return problem;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace forage::cli;
  TuneMalloc();
  // Past a file-size limit, write() then fails with EFBIG and the run ends with a clear
  // error, instead of the process being killed mid-write by SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{
      "forage: a reproducible benchmark of model sharing in robotic foraging teams.\n"
      "Exit codes: 0 ok, 1 a run or check failed, 2 bad input or usage, 128+N "
      "stopped by signal N."};
  app.option_defaults()->always_capture_default();
  app.require_subcommand(0, 1);
  app.fallthrough();  // --numerics after the subcommand too
  bool version = false;
  app.add_flag("-V,--version", version,
               "print forage's version and every fact that decides the bits of a run");
  std::string numerics_mode = "portable";
  CLI::Option* numerics_option =
      app.add_option("--numerics", numerics_mode,
                     "portable: the same kernels (AVX2) on every x86-64 machine, so the same bits; "
                     "native: this CPU's fastest kernels, the same bits only on this kind of CPU")
          ->check(CLI::IsMember({"portable", "native"}));
  std::vector<std::pair<Command*, CLI::App*>> subcommands;
  for (const auto& command : Commands()) {
    CLI::App* sub = app.add_subcommand(command->Name(), command->Help());
    command->AddOptions(*sub);
    subcommands.emplace_back(command.get(), sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "forage: %s\nRun with --help for more information.\n", e.what());
    return kExitBadInput;
  }
  Command* chosen = nullptr;
  for (const auto& [command, sub] : subcommands) {
    if (sub->parsed()) chosen = command;
  }
  if (chosen && numerics_option->count() == 0) {
    if (const std::string mode = chosen->DefaultNumerics(); !mode.empty()) numerics_mode = mode;
  }
  if (version || (chosen && chosen->Computes())) {
    // The other subcommands only read and write files, on any machine.
    if (const std::string problem = SetUpNumerics(numerics_mode); !problem.empty()) {
      std::fprintf(stderr, "forage: %s\n", problem.c_str());
      return kExitBadInput;
    }
  }
  if (version) {
    std::cout << "forage " << forage::kForageVersion << " (" << forage::kForageGitCommit << ")\n"
              << forage::numerics::FactsText(forage::NumericsFacts());
    return kExitOk;
  }
  if (!chosen) {
    std::fprintf(stderr, "forage: no subcommand given\n%s", app.help().c_str());
    return kExitBadInput;
  }
  try {
    return chosen->Run(Context{argv[0]});
  } catch (const forage::SuiteError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return kExitBadInput;
  } catch (const forage::results::ResultsError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return kExitBadInput;
  } catch (const forage::OutputError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return kExitFailed;
  }
}
