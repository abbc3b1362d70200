// forage_bench's main: Google Benchmark's, after the numerics mode
// (`--numerics portable|native`, default portable), so both modes can be measured.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "learn/team.h"
#include "numerics/numerics.h"

int main(int argc, char** argv) {
  forage::numerics::Mode mode = forage::numerics::Mode::kPortable;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    std::string value;
    if (arg == "--numerics" && i + 1 < argc) {
      value = argv[++i];
    } else if (arg.rfind("--numerics=", 0) == 0) {
      value = arg.substr(11);
    } else {
      rest.push_back(argv[i]);
      continue;
    }
    if (!forage::numerics::ParseMode(value, &mode)) {
      std::fprintf(stderr, "forage_bench: --numerics %s: expected portable or native\n", value.c_str());
      return 2;
    }
  }
  const std::string error = forage::numerics::SetUp(mode);
  if (!error.empty()) {
    std::fprintf(stderr, "forage_bench: %s\n", error.c_str());
    return 2;
  }
  forage::InitLearningThread();
  const forage::numerics::Facts facts = forage::NumericsFacts();
  benchmark::AddCustomContext("numerics", facts.numerics);
  benchmark::AddCustomContext("openblas_core", facts.openblas_core);
  benchmark::AddCustomContext("onednn_isa", facts.onednn_isa);
  benchmark::AddCustomContext("aten_capability", facts.aten_capability);
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
