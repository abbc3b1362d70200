// The runner: determinism across repeats and across --jobs, resume, the result files.
#include "train/runner.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <sstream>
#include <string>

#include "core/files.h"
#include "results/run_dir.h"
#include "suite/loader.h"
#include "support/test_files.h"
#include "train/progress.h"

// Last: CHECK is Catch's, not c10's.
#include "support/catch_after_torch.h"

namespace forage {
namespace {
namespace fs = std::filesystem;
using testing::TempDir;
using testing::WriteText;

const char* kTinySuite = R"(
[suite]
name = "tiny"
[env]
size = 12
radius = 3
steps = 15
allies = 2
adversaries = 3
[run]
approach = "sharing"
lifetimes = 2
episodes_per_lifetime = 1
eval_episodes = 2
seeds = [0, 1, 2]
[dqn]
warmup = 8
batch_size = 4
replay_capacity = 100
)";

// A result file without its timing, machine facts and checksums: the one definition of
// the run directory's deterministic content (results/run_dir.h).
std::string Deterministic(const fs::path& file) {
  std::string out;
  for (const std::string& line :
       results::DeterministicLines(file.filename().string(), ReadFile(file.string()))) {
    out += line + "\n";
  }
  return out;
}

void RequireSameResults(const std::string& a, const std::string& b) {
  size_t files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const fs::path rel = fs::relative(entry.path(), a);
    INFO(rel.string());
    REQUIRE(fs::exists(fs::path(b) / rel));
    REQUIRE(Deterministic(entry.path()) == Deterministic(fs::path(b) / rel));
    ++files;
  }
  REQUIRE(files == 3 * 8);
}

TEST_CASE("a run writes every result file, and the same seed gives the same results") {
  for (const char* approach : {"sharing", "marl", "centralised"}) {
    INFO(approach);
    std::string text = kTinySuite;
    text.replace(text.find("\"sharing\""), 9, std::string("\"") + approach + "\"");
    const Suite suite = ParseSuite(text, "tiny.toml");
    const TempDir tmp("runner-test");
    const std::string a = tmp / "a";
    const std::string b = tmp / "b";
    RunnerOptions o;
    o.out_dir = a;
    o.jobs = 1;
    REQUIRE(RunSuite(suite, o) == 0);
    o.out_dir = b;
    o.jobs = 2;
    REQUIRE(RunSuite(suite, o) == 0);
    RequireSameResults(a, b);
    for (const char* f : {"manifest.json", "train.csv", "eval.csv", "rewards.csv", "roles.csv",
                          "timing.csv", "cost.csv", "config.toml"}) {
      REQUIRE(fs::exists(fs::path(a) / "default" / "seed-1" / f));
    }
    // Different seeds differ.
    REQUIRE(Deterministic(fs::path(a) / "default/seed-0/eval.csv") !=
            Deterministic(fs::path(a) / "default/seed-1/eval.csv"));
    // The resolved config is itself a suite that reruns the run.
    const Suite again = LoadSuite((fs::path(a) / "default/seed-1/config.toml").string());
    REQUIRE(ConfigSha256(again.cells[0].config, 1) == ConfigSha256(suite.cells[0].config, 1));
  }
}

TEST_CASE("train.csv has a row per training episode with the paper's columns") {
  const Suite suite = ParseSuite(kTinySuite, "tiny.toml");
  const TempDir tmp("runner-test");
  const std::string dir = tmp / "columns";
  RunnerOptions o;
  o.out_dir = dir;
  o.only = {"default/seed-2"};
  REQUIRE(RunSuite(suite, o) == 0);
  REQUIRE(!fs::exists(fs::path(dir) / "default/seed-0"));
  const std::string train = ReadFile(dir + "/default/seed-2/train.csv");
  std::istringstream in(train);
  std::string header;
  std::getline(in, header);
  REQUIRE(header.rfind("episode,lifetime,active_allies,epsilon,team_resources,adversary_resources,"
                       "leader_resources,leader_r_c,leader_r_e,leader_r_a,ally1_resources",
                       0) == 0);
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    // Lifetime 0: no allies (active_allies 0); lifetime 1: both allies.
    REQUIRE(line.rfind(
                std::to_string(rows) + "," + std::to_string(rows) + "," + (rows == 0 ? "0," : "2,"),
                0) == 0);
    ++rows;
  }
  REQUIRE(rows == 2);
  const std::string eval = ReadFile(dir + "/default/seed-2/eval.csv");
  REQUIRE(eval.rfind("episode,team_resources,adversary_resources,success,leader_resources", 0) ==
          0);
  const std::string manifest = ReadFile(dir + "/default/seed-2/manifest.json");
  for (const char* key :
       {"\"suite\": \"tiny\"", "\"cell\": \"default\"", "\"approach\": \"sharing\"", "\"seed\": 2",
        "\"config_sha256\"", "\"torch_version\"", "\"blas\"", "\"threads\": 1",
        "\"status\": \"complete\"", "\"wall_s\"", "\"cpu_s\"",
        "\"config\": {\"env\": {\"size\": 12"}) {
    INFO(key);
    REQUIRE(manifest.find(key) != std::string::npos);
  }
}

TEST_CASE("complete results of the same config are skipped; a changed config reruns with --force") {
  Suite suite = ParseSuite(kTinySuite, "tiny.toml");
  const TempDir tmp("runner-test");
  const std::string dir = tmp / "resume";
  RunnerOptions o;
  o.out_dir = dir;
  o.only = {"default/seed-0"};
  REQUIRE(RunSuite(suite, o) == 0);
  const RunRequest run = ExpandRuns(suite, o)[0];
  REQUIRE(RunComplete(run));
  const auto stamp = fs::last_write_time(dir + "/default/seed-0/manifest.json");
  REQUIRE(RunSuite(suite, o) == 0);
  REQUIRE(fs::last_write_time(dir + "/default/seed-0/manifest.json") == stamp);
  suite.cells[0].config.world.reward.w_ally = 0.25;
  REQUIRE_FALSE(RunComplete(run));
  // Another config's results are never replaced silently.
  REQUIRE(RunSuite(suite, o) == 1);
  REQUIRE(fs::last_write_time(dir + "/default/seed-0/manifest.json") == stamp);
  o.force = true;
  REQUIRE(RunSuite(suite, o) == 0);
  REQUIRE(RunComplete(run));
  o.force = false;
  // Leftovers of an interrupted run are cleared and never taken for results.
  // Leftovers of a dead process are cleared and never taken for results; those of a
  // live one (another task writing its results) are left alone.
  fs::create_directories(dir + "/default/.seed-1.tmp-999999");
  // Another node's (a shared file system): its pid means nothing here, never cleared.
  const std::string elsewhere = dir + "/default/.seed-1.tmp-999999@another-node";
  fs::create_directories(elsewhere);
  const std::string live = dir + "/default/.seed-2.tmp-" + std::to_string(::getppid());
  fs::create_directories(live);
  REQUIRE(RunSuite(suite, o) == 0);
  REQUIRE(!fs::exists(dir + "/default/.seed-1.tmp-999999"));
  REQUIRE(fs::exists(elsewhere));
  REQUIRE(fs::exists(live));
}

TEST_CASE("a run identical to another is trained once and copied, unless it asks for traces") {
  auto tiny = [](const std::string& name, int trace_eval) {
    std::string text = kTinySuite;
    text.replace(text.find("name = \"tiny\""), 13, "name = \"" + name + "\"");
    text.replace(text.find("seeds = [0, 1, 2]"), 17,
                 "seeds = [0]\ntrace_eval = " + std::to_string(trace_eval));
    return ParseSuite(text, name + ".toml");
  };
  const Suite a = tiny("tiny", 0), b = tiny("same", 0), traced = tiny("traced", 1);
  REQUIRE(ConfigSha256(a.cells[0].config, 0) == ConfigSha256(traced.cells[0].config, 0));
  const TempDir tmp("runner-test");
  const std::string dir = tmp / "copies";
  RunnerOptions o;
  o.out_dir = dir;
  o.per_suite = true;
  REQUIRE(RunSuites({&a, &b, &traced}, o) == 0);
  const std::string ma = ReadFile(dir + "/tiny/default/seed-0/manifest.json");
  const std::string mb = ReadFile(dir + "/same/default/seed-0/manifest.json");
  const std::string mt = ReadFile(dir + "/traced/default/seed-0/manifest.json");
  // The copy names its own suite and the run it is the same as; its files are the source's.
  CHECK(ma.find("same_as") == std::string::npos);
  CHECK(mb.find("\"suite\": \"same\"") != std::string::npos);
  CHECK(mb.find("\"same_as\": \"tiny/default/seed-0\"") != std::string::npos);
  for (const char* f : {"train.csv", "eval.csv", "rewards.csv", "roles.csv", "cost.csv"}) {
    INFO(f);
    CHECK(ReadFile(dir + "/tiny/default/seed-0/" + f) ==
          ReadFile(dir + "/same/default/seed-0/" + f));
  }
  // The run that asks for traces is not served by a copy without them: it runs, and
  // gives the same results (traces are extra output, not another result).
  CHECK(mt.find("same_as") == std::string::npos);
  CHECK(fs::exists(dir + "/traced/default/seed-0/trace.csv"));
  CHECK(!fs::exists(dir + "/tiny/default/seed-0/trace.csv"));
  CHECK(Deterministic(dir + "/tiny/default/seed-0/eval.csv") ==
        Deterministic(dir + "/traced/default/seed-0/eval.csv"));
  // Resumed with a run of the untraced kind missing: the traced run, complete, can serve it.
  fs::remove_all(dir + "/same");
  REQUIRE(RunSuites({&b, &traced}, o) == 0);
  CHECK(ReadFile(dir + "/same/default/seed-0/manifest.json")
            .find("\"same_as\": \"traced/default/seed-0\"") != std::string::npos);
}

TEST_CASE("an output directory that cannot be written is a clear error") {
  const Suite suite = ParseSuite(kTinySuite, "tiny.toml");
  const TempDir tmp("runner-test");
  const std::string file = tmp / "not-a-dir";
  WriteText(file, "x");
  RunnerOptions o;
  o.out_dir = file;  // a file, not a directory
  o.only = {"default/seed-0"};
  REQUIRE(RunSuite(suite, o) == 1);
}

TEST_CASE("in a log, progress says a heartbeat line between finished runs") {
  std::FILE* out = std::tmpfile();
  REQUIRE(out);
  auto text = [&] {
    std::fflush(out);
    std::rewind(out);
    std::string s;
    for (int c; (c = std::fgetc(out)) != EOF;) s += static_cast<char>(c);
    return s;
  };
  {
    ProgressReport quiet(Progress::kLines, 2, 10, out, std::chrono::hours(1));
    for (int i = 0; i < 5; ++i) quiet.Episode();
  }
  CHECK(text().empty());  // within the heartbeat: nothing
  ProgressReport beat(Progress::kLines, 2, 10, out, std::chrono::milliseconds(0));
  beat.Episode();
  beat.Done("a/seed-0", 1, 2);
  const std::string said = text();
  CHECK(said.find("progress: runs 0/2  episodes 1/10  elapsed") == 0);
  CHECK(said.find("\ndone a/seed-0 (1/2, 1/2 evaluation wins") != std::string::npos);
  std::fclose(out);
}

}  // namespace
}  // namespace forage
