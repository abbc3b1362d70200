// `forage validate`: suite files checked without running them.
#include <cstdio>

#include "cli/command.h"
#include "suite/loader.h"

namespace forage::cli {
namespace {

class ValidateCommand : public Command {
 public:
  const char* Name() const override { return "validate"; }
  const char* Help() const override {
    return "check suite files without running them (exit 2 when one is bad)";
  }
  void AddOptions(CLI::App& c) override {
    c.add_option("suites", files_, "suite files")->required();
  }
  int Run(const Context&) override {
    int bad = 0;
    for (const std::string& f : files_) {
      try {
        const Suite s = LoadSuite(f);
        std::size_t runs = 0;
        for (const auto& c : s.cells) runs += c.config.run.seeds.size();
        std::printf("%s: ok (%zu cells, %zu runs)\n", f.c_str(), s.cells.size(), runs);
      } catch (const SuiteError& e) {
        std::fprintf(stderr, "forage: %s\n", e.what());
        ++bad;
      }
    }
    return bad ? kExitBadInput : kExitOk;
  }

 private:
  std::vector<std::string> files_;
};

[[maybe_unused]] const bool kRegistered = Register(std::make_unique<ValidateCommand>());

}  // namespace
}  // namespace forage::cli
