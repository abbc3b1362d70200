// The deterministic content of result files (results/run_dir.h), which copies, status
// and verify compare.
#include "results/run_dir.h"

#include <catch2/catch.hpp>

#include "results/schema.h"

using forage::results::DeterministicLines;

TEST_CASE("deterministic lines leave timing columns out and keep fields apart") {
  const auto a = DeterministicLines("eval.csv", "episode,name,step_s\n0,\"x,y\",0.5\n");
  const auto b = DeterministicLines("eval.csv", "episode,name,step_s\n0,\"x,y\",0.7\n");
  CHECK(a == b);  // timing apart
  REQUIRE(a.size() == 2);
  CHECK(a[0] == "\"episode\",\"name\"");
  // A comma inside a field is not a field boundary: these two rows differ.
  const auto c = DeterministicLines("t.csv", "p,q\n\"x,y\",z\n");
  const auto d = DeterministicLines("t.csv", "p,q\nx,\"y,z\"\n");
  CHECK(c != d);
}

TEST_CASE("deterministic lines of cost.csv leave its CPU-time metrics out") {
  const auto a = DeterministicLines(
      "cost.csv", "metric,value,unit\nupdates,5,steps\ntrain_cpu_s,1.5,seconds\n");
  const auto b = DeterministicLines(
      "cost.csv", "metric,value,unit\nupdates,5,steps\ntrain_cpu_s,9.0,seconds\n");
  CHECK(a == b);
  CHECK(a.size() == 2);
}

TEST_CASE("a run directory holds run, trace and model files, and no other names") {
  using forage::results::IsKnownFile;
  using forage::results::IsModelFile;
  for (const char* name :
       {"leader.pt", "ally-1.pt", "ally-12.pt", "agent-0.pt", "central.pt", "shared.pt"}) {
    CHECK(IsModelFile(name));
    CHECK(IsKnownFile(name));
  }
  for (const char* name :
       {".pt", "../leader.pt", "sub/leader.pt", "Leader.pt", "leader.pth", "leader.pt.tmp"}) {
    CHECK_FALSE(IsModelFile(name));
    CHECK_FALSE(IsKnownFile(name));
  }
  CHECK(IsKnownFile("eval.csv"));
  CHECK(IsKnownFile("trace.csv"));
  CHECK_FALSE(IsKnownFile("manifest.json"));  // the manifest does not list itself
  CHECK_FALSE(IsKnownFile("notes.txt"));
}
