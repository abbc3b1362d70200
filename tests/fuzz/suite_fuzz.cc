// libFuzzer target for the suite loader (make fuzz; ci/fuzz.sh builds it with clang).
//
// Properties checked on every input:
//  - ParseSuite either returns a Suite or throws forage::SuiteError; any other exception
//    escaping is a finding (reported and aborted on, so libFuzzer saves the input).
//  - ASan/UBSan (built with -fno-sanitize-recover) abort on memory errors and UB.
//  - Round trip: for each cell (the first kMaxCells), the resolved config of a run,
//    ResolvedToml(config, seed), is itself a suite: it parses without error into exactly
//    one cell, whose resolved text is the same text again (a fixed point), so config.toml
//    reruns the run and config_sha256 is stable. The same for ResolvedToml(config) (all
//    seeds) and the results-only text config_sha256 is computed from.
//  - What `forage list`, `make reproduce` and the runner derive from every cell is defined:
//    training_episodes() and EstimateRunSeconds() (UBSan catches an overflow), and the
//    estimate is a finite number >= 0.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <string_view>

#include "learn/cost_model.h"
#include "config/config.h"
#include "suite/loader.h"

namespace {

constexpr size_t kMaxCells = 8;

[[noreturn]] void Finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "suite_fuzz finding: %s\n%s\n", what, detail.c_str());
  std::abort();
}

void CheckRoundTrip(const forage::Cell& cell, std::int64_t seed, bool results_only) {
  const std::string text = forage::ResolvedToml(cell.config, seed, results_only);
  forage::Suite again;
  try {
    again = forage::ParseSuite(text, "resolved.toml");
  } catch (const forage::SuiteError& e) {
    Finding("resolved config does not parse back",
            "cell " + cell.name + "\nerror: " + e.what() + "\ntext:\n" + text);
  }
  if (again.cells.size() != 1) {
    Finding("resolved config is not one cell",
            "cell " + cell.name + ": " + std::to_string(again.cells.size()) + " cells\n" + text);
  }
  const std::string twice = forage::ResolvedToml(again.cells[0].config, seed, results_only);
  if (twice != text) {
    Finding("resolved config is not a fixed point",
            "cell " + cell.name + "\nfirst:\n" + text + "\nsecond:\n" + twice);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  forage::Suite suite;
  try {
    suite = forage::ParseSuite(text, "fuzz.toml");
  } catch (const forage::SuiteError&) {
    return 0;  // a rejected suite: the expected outcome for most inputs
  } catch (const std::exception& e) {
    Finding("exception other than SuiteError escaped ParseSuite", e.what());
  } catch (...) {
    Finding("non-std exception escaped ParseSuite", "");
  }
  if (suite.cells.empty()) Finding("a parsed suite has no cell", std::string(text));
  for (const forage::Cell& cell : suite.cells) {
    if (cell.config.run.training_episodes() <= 0) Finding("a cell trains no episode", cell.name);
    const double seconds = forage::EstimateRunSeconds(cell.config);
    if (!std::isfinite(seconds) || seconds < 0) {
      Finding("the run estimate is not a finite number >= 0",
              cell.name + ": " + std::to_string(seconds));
    }
  }
  try {
    for (size_t i = 0; i < suite.cells.size() && i < kMaxCells; ++i) {
      const forage::Cell& cell = suite.cells[i];
      if (cell.config.run.seeds.empty()) Finding("a parsed cell has no seed", cell.name);
      CheckRoundTrip(cell, cell.config.run.seeds.front(), false);
      CheckRoundTrip(cell, -1, false);
      CheckRoundTrip(cell, cell.config.run.seeds.front(), true);
    }
  } catch (const std::exception& e) {
    Finding("exception escaped the round trip", e.what());
  }
  return 0;
}
