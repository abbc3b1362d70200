// A subcommand of `forage`: its options, what it does, and the exit code it returns.
// Each lives in its own file here and registers itself (Register), so adding one is one
// file; main.cc knows none of them by name.
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

namespace forage::cli {

// The exit codes of every subcommand (docs/architecture.md): a signal stop is 128 + the
// signal.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailed = 1,    // a run or a check failed
  kExitBadInput = 2,  // bad input or usage: a suite, a results directory, an option
};

struct Context {
  const char* argv0 = "forage";  // as the user typed it, for messages naming the binary
};

class Command {
 public:
  virtual ~Command() = default;
  virtual const char* Name() const = 0;
  virtual const char* Help() const = 0;
  // Trains or plays episodes: the numerics mode is set up and checked before Run.
  virtual bool Computes() const { return false; }
  // The numerics mode it computes under when --numerics is not given ("" for portable),
  // asked after parsing and before the mode is set up.
  virtual std::string DefaultNumerics() const { return ""; }
  virtual void AddOptions(CLI::App& command) = 0;
  virtual int Run(const Context& context) = 0;
};

// Called once per subcommand file at static initialisation; returns true.
bool Register(std::unique_ptr<Command> command);
// Every registered subcommand, in the order of kOrder in main.cc's help (then by name).
const std::vector<std::unique_ptr<Command>>& Commands();

}  // namespace forage::cli
