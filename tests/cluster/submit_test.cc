// `forage submit` (src/cluster/submit.h): sbatch's job id and its error paths, and the
// script of the missing runs written under .slurm/ and submitted, or not.
#include "cluster/submit.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cluster/status.h"
#include "cluster_test_files.h"
#include "core/files.h"

using namespace forage;
using namespace forage::cluster_test;
using namespace forage::testing;
namespace fs = std::filesystem;

namespace {

// Status of `out` from the directory alone: `count` runs, all missing, each detail
// holding `why`.
void CheckAllMissing(const std::string& out, size_t count, const std::string& why) {
  StatusOptions so;
  so.host = "here";
  const auto st = ScanStatus(out, so);
  REQUIRE(st.size() == count);
  for (const auto& s : st) {
    CHECK(s.state == RunState::kMissing);
    CHECK(s.detail.find(why) != std::string::npos);
  }
}

}  // namespace

TEST_CASE("sbatch: job id, missing command, failure with its stderr", "[slurm]") {
  TempDir tmp("cluster-test");
  const std::string script = tmp / "x.sbatch";
  WriteText(script, "#!/bin/bash\n");
  const std::string good = tmp / "good-sbatch";
  WriteExecutable(good, "#!/bin/bash\necho \"$@\" > \"$0.args\"\necho '4242;cluster'\n");
  CHECK(Sbatch(script, good) == "4242");
  CHECK(forage::ReadFile(good + ".args") == "--parsable " + script + "\n");

  const std::string bad = tmp / "bad-sbatch";
  WriteExecutable(
      bad, "#!/bin/bash\necho 'sbatch: error: invalid partition specified: gpu' >&2\nexit 1\n");
  try {
    Sbatch(script, bad);
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("exit code 1") != std::string::npos);
    CHECK(what.find("invalid partition specified: gpu") != std::string::npos);
  }
  const std::string chatty = tmp / "chatty-sbatch";
  WriteExecutable(chatty, "#!/bin/bash\necho 'Submitted batch job 12'\n");
  CHECK_THROWS_WITH(Sbatch(script, chatty), Catch::Contains("no job id"));
  CHECK_THROWS_WITH(Sbatch(script, tmp / "nowhere/sbatch"), Catch::Contains("cannot run sbatch"));
  CHECK_THROWS_WITH(Sbatch(script, "forage-no-such-sbatch-on-path"), Catch::Contains("not found"));
}

TEST_CASE("submit writes the script of the missing runs only, and submits it", "[slurm]") {
  TempDir tmp("cluster-test");
  const std::string out = tmp / "results";
  const std::string sbatch = tmp / "sbatch";
  // Keeps a copy of what it was given, says job 99.
  WriteExecutable(sbatch, "#!/bin/bash\ncp \"$2\" \"$0.got\"\necho 99\n");
  std::vector<PlannedRun> runs =
      Runs({"a/seed-0", "a/seed-1", "b/seed-0", "b/seed-1", "c/seed-0"}, 5);
  runs[1].complete = runs[2].complete = true;
  SubmitOptions o = Options(out);
  o.runs_per_task = 1;
  o.array_limit = 3;

  SECTION("submitted: a script under .slurm, the job id beside it") {
    REQUIRE(SubmitCommand(runs, o, false, "forage", sbatch) == 0);
    std::vector<fs::path> scripts;
    for (const auto& e : fs::directory_iterator(out + "/.slurm")) {
      if (e.path().extension() == ".sbatch") scripts.push_back(e.path());
    }
    REQUIRE(scripts.size() == 1);
    const std::string text = forage::ReadFile(scripts[0].string());
    CHECK(text == forage::ReadFile(sbatch + ".got"));
    const auto tasks = ScriptTasks(text);
    CHECK(Flatten(tasks) == std::vector<std::string>{"a/seed-0", "b/seed-1", "c/seed-0"});
    CHECK(SbatchValues(text, "array") == std::vector<std::string>{"0-2%3"});
    fs::path jobid = scripts[0];
    jobid.replace_extension(".jobid");
    CHECK(forage::ReadFile(jobid.string()) == "99\n");
    // Not started yet: status says so.
    CheckAllMissing(out, 3, "job 99");
  }
  SECTION("nothing to do: success, nothing written or submitted") {
    for (auto& r : runs) r.complete = true;
    CHECK(SubmitCommand(runs, o, false, "forage", sbatch) == 0);
    CHECK(!fs::exists(out + "/.slurm"));
    CHECK(!fs::exists(sbatch + ".got"));
  }
  SECTION("dry run: nothing written or submitted") {
    CHECK(SubmitCommand(runs, o, true, "forage", sbatch) == 0);
    CHECK(!fs::exists(out));
    CHECK(!fs::exists(sbatch + ".got"));
  }
  SECTION("an -o that is a file: exit 2, a bad option, and no job") {
    WriteText(tmp / "afile", "x");
    SubmitOptions bad = Options(tmp / "afile");
    CHECK(SubmitCommand(runs, bad, false, "forage", sbatch) == 2);
    CHECK(!fs::exists(sbatch + ".got"));
  }
  SECTION("sbatch missing or failing: an error exit") {
    CHECK(SubmitCommand(runs, o, false, "forage", tmp / "no-sbatch") == 1);
    const std::string failing = tmp / "failing";
    WriteExecutable(failing, "#!/bin/bash\necho nope >&2\nexit 3\n");
    CHECK(SubmitCommand(runs, o, false, "forage", failing) == 1);
    // The scripts stay for a person to look at; status does not take them for jobs.
    CheckAllMissing(out, 3, "no job id");
  }
}
