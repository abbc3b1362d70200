// `forage params` and `forage schema`: the two references generated from the code
// (docs/params.md and plots/schema.json are their outputs, kept equal by tests).
#include <iostream>

#include "cli/command.h"
#include "config/config.h"
#include "results/schema.h"

namespace forage::cli {
namespace {

class ParamsCommand : public Command {
 public:
  const char* Name() const override { return "params"; }
  const char* Help() const override {
    return "print every suite key with its default and meaning (docs/params.md)";
  }
  void AddOptions(CLI::App&) override {}
  int Run(const Context&) override {
    std::cout << ParamsMarkdown();
    return kExitOk;
  }
};

class SchemaCommand : public Command {
 public:
  const char* Name() const override { return "schema"; }
  const char* Help() const override {
    return "print the run directory's format: files, manifest keys by kind, timing columns";
  }
  void AddOptions(CLI::App& c) override {
    auto* json = c.add_flag("--json", json_, "as JSON (what plots/schema.json holds)");
    c.add_flag("--markdown", markdown_, "as a Markdown page (docs/results-format.md)")
        ->excludes(json);
  }
  int Run(const Context&) override {
    std::cout << (json_       ? results::SchemaJson()
                  : markdown_ ? results::SchemaMarkdown()
                              : results::SchemaText());
    return kExitOk;
  }

 private:
  bool json_ = false, markdown_ = false;
};

[[maybe_unused]] const bool kParams = Register(std::make_unique<ParamsCommand>());
[[maybe_unused]] const bool kSchema = Register(std::make_unique<SchemaCommand>());

}  // namespace
}  // namespace forage::cli
