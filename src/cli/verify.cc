// `forage verify`: new results against a published record (src/verify/).
#include "verify/verify.h"

#include "cli/command.h"

namespace forage::cli {
namespace {

class VerifyCommand : public Command {
 public:
  const char* Name() const override { return "verify"; }
  const char* Help() const override {
    return "check new results against a published record: bit-identical runs, runs that agree "
           "statistically, runs that differ, and the claims' verdicts (exit 0 all agree, 1 "
           "something differs, 2 bad input)";
  }
  void AddOptions(CLI::App& c) override {
    c.add_option("reference", options_.reference, "results root of the record (e.g. results)")
        ->required();
    c.add_option("new", options_.candidate, "results root to check (e.g. out/reproduce)")
        ->required();
    c.add_option("--report", options_.report,
                 "report prefix: writes FILE.md and FILE.csv (default NEW/verification)");
  }
  int Run(const Context&) override { return verify::Verify(options_); }

 private:
  verify::Options options_;
};

[[maybe_unused]] const bool kRegistered = Register(std::make_unique<VerifyCommand>());

}  // namespace
}  // namespace forage::cli
