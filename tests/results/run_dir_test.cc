// The deterministic content of result files (results/run_dir.h), which copies, status
// and verify compare, and the manifest keys they skip (an analysis plan is provenance).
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

TEST_CASE("the manifest names an analysis plan only when there is one, as provenance",
          "[manifest][plan]") {
  using forage::results::CopiedManifestText;
  using forage::results::Manifest;
  using forage::results::ManifestText;
  using forage::results::ParseManifest;
  Manifest m;
  m.suite = "s";
  m.cell = "c";
  m.approach = "sharing";
  m.config_sha256 = "abc";
  const std::string bare = ManifestText(m);
  CHECK(bare.find("\"plan") == std::string::npos);
  CHECK(ParseManifest(bare, "m.json").plan_sha256.empty());

  const std::string sha(64, 'f');
  m.plan = "plan.toml";
  m.plan_sha256 = sha;
  const std::string planned = ManifestText(m);
  CHECK(planned.find(
            "  \"config_sha256\": \"abc\",\n  \"plan\": \"plan.toml\",\n  \"plan_sha256\": \"" +
            sha + "\",\n") != std::string::npos);
  const Manifest read = ParseManifest(planned, "m.json");
  CHECK(read.plan == "plan.toml");
  CHECK(read.plan_sha256 == sha);
  // Provenance: not a result line, so verify compares runs of two plans bit for bit.
  CHECK(DeterministicLines("manifest.json", planned) == DeterministicLines("manifest.json", bare));

  // A copy records its own suite's plan, or none.
  const std::string other(64, 'e');
  const Manifest copy =
      ParseManifest(CopiedManifestText(read, "t", "c", "s/c/seed-0", "../p.toml", other), "c");
  CHECK(copy.plan == "../p.toml");
  CHECK(copy.plan_sha256 == other);
  CHECK(copy.same_as == "s/c/seed-0");
  const std::string unplanned = CopiedManifestText(read, "t", "c", "s/c/seed-0", "", "");
  CHECK(unplanned.find("\"plan") == std::string::npos);
  CHECK(CopiedManifestText(ParseManifest(bare, "m"), "t", "c", "x", "", "") ==
        CopiedManifestText(read, "t", "c", "x", "", ""));
}
