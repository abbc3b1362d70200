// The job array's batch script (src/cluster/batch_script.h): how runs are grouped into
// tasks, the script's size, limit, resources, paths and run ids, reading the tasks back,
// and what a task of the script actually executes.
#include "cluster/batch_script.h"

#include <catch2/catch.hpp>
#include <regex>
#include <string>
#include <vector>

#include "cluster/process.h"
#include "cluster_test_files.h"

using namespace forage;
using namespace forage::cluster_test;
using namespace forage::testing;

TEST_CASE("runs per task: K given, or tiny runs packed up to the target", "[slurm]") {
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) ids.push_back("c/seed-" + std::to_string(i));

  SECTION("K per task, the last has the rest") {
    for (int k : {1, 2, 3, 7, 10}) {
      const auto tasks = GroupRuns(Runs(ids, 1000), k);
      CHECK(tasks.size() == (ids.size() + k - 1) / k);
      for (size_t t = 0; t + 1 < tasks.size(); ++t)
        CHECK(tasks[t].size() == static_cast<size_t>(k));
      CHECK(Flatten(tasks) == ids);
    }
  }
  SECTION("long runs get a task each by default") {
    const auto tasks = GroupRuns(Runs(ids, kTaskTargetSeconds), 0);
    CHECK(tasks.size() == ids.size());
    CHECK(Flatten(tasks) == ids);
  }
  SECTION("tiny runs share tasks of at most the target") {
    const double each = kTaskTargetSeconds / 3.5;  // three fit, four do not
    const auto tasks = GroupRuns(Runs(ids, each), 0);
    CHECK(Flatten(tasks) == ids);
    CHECK(tasks.size() == 3);  // 3 + 3 + 1
    for (const auto& t : tasks) CHECK(t.size() * each <= kTaskTargetSeconds);
    CHECK(tasks.front().size() == 3);
  }
  SECTION("a long run between tiny ones is alone and keeps the order") {
    auto runs = Runs(ids, 1);
    runs[3].estimate_s = 10 * kTaskTargetSeconds;
    const auto tasks = GroupRuns(runs, 0);
    REQUIRE(tasks.size() == 3);
    CHECK(tasks[0] == std::vector<std::string>(ids.begin(), ids.begin() + 3));
    CHECK(tasks[1] == std::vector<std::string>{ids[3]});
    CHECK(tasks[2] == std::vector<std::string>(ids.begin() + 4, ids.end()));
  }
  SECTION("complete runs are left out, whatever the grouping") {
    auto runs = Runs(ids, 1);
    runs[0].complete = runs[2].complete = runs[6].complete = true;
    const std::vector<std::string> missing = {ids[1], ids[3], ids[4], ids[5]};
    CHECK(Flatten(GroupRuns(runs, 0)) == missing);
    CHECK(Flatten(GroupRuns(runs, 1)) == missing);
    CHECK(GroupRuns(runs, 1).size() == missing.size());
    for (auto& r : runs) r.complete = true;
    CHECK(GroupRuns(runs, 0).empty());
    CHECK(GroupRuns(runs, 2).empty());
  }
}

TEST_CASE("the batch script: array size and limit, resources, paths, run ids", "[slurm]") {
  const std::vector<std::vector<std::string>> tasks = {
      {"sharing-2x12,lr=0.001/seed-0", "sharing-2x12,lr=0.001/seed-1"},
      {"marl/seed-0"},
      {"it's/seed-4"},  // a quote in a name survives the shell
      {"centralised/seed-0", "centralised/seed-1", "centralised/seed-2"}};
  SubmitOptions o = Options("/scratch/results/quick");

  SECTION("array, limit and resources") {
    o.array_limit = 2;
    const std::string s = BatchScript(tasks, o);
    CHECK(s.rfind("#!/bin/bash\n", 0) == 0);
    CHECK(SbatchValues(s, "array") ==
          std::vector<std::string>{"0-" + std::to_string(tasks.size() - 1) + "%2"});
    CHECK(SbatchValues(s, "cpus-per-task") == std::vector<std::string>{"1"});
    CHECK(SbatchValues(s, "output") == std::vector<std::string>{o.out_dir + "/.slurm/%A_%a.out"});
    CHECK(SbatchValues(s, "partition").empty());
    CHECK(SbatchValues(s, "time").empty());
    o.array_limit = 0;
    CHECK(SbatchValues(BatchScript(tasks, o), "array") ==
          std::vector<std::string>{"0-" + std::to_string(tasks.size() - 1)});
    CHECK(SbatchValues(BatchScript({{"a/seed-0"}}, o), "array") == std::vector<std::string>{"0-0"});
  }
  SECTION("partition and time when given") {
    o.partition = "short";
    o.time = "0-01:30:00";
    const std::string s = BatchScript(tasks, o);
    CHECK(SbatchValues(s, "partition") == std::vector<std::string>{"short"});
    CHECK(SbatchValues(s, "time") == std::vector<std::string>{"0-01:30:00"});
    o.time = "1 hour";
    CHECK_THROWS_AS(BatchScript(tasks, o), std::invalid_argument);
    o.time = "90";
    CHECK_NOTHROW(BatchScript(tasks, o));
    o.partition = "a b";
    CHECK_THROWS_AS(BatchScript(tasks, o), std::invalid_argument);
    CHECK_THROWS_AS(BatchScript({}, Options("/x")), std::invalid_argument);
  }
  SECTION("every task's run ids are in the script, in order") {
    const std::string s = BatchScript(tasks, o);
    CHECK(ScriptTasks(s) == tasks);
    for (const std::string& id : Flatten(tasks)) {
      if (id.find('\'') == std::string::npos) CHECK(s.find(id) != std::string::npos);
    }
    CHECK(ScriptTasks("#!/bin/bash\necho hi\n").empty());
    // Task bounds that do not cover the ids exactly: not one of ours.
    const std::string one = BatchScript({{"a,b=1/seed-0", "c/seed-1"}, {"d/seed-2"}}, o);
    CHECK(ScriptTasks(one) ==
          std::vector<std::vector<std::string>>{{"a,b=1/seed-0", "c/seed-1"}, {"d/seed-2"}});
    CHECK(one.find("first=(0 2 3)") != std::string::npos);
    std::string broken = one;
    broken.replace(broken.find("first=(0 2 3)"), 13, "first=(0 2 4)");
    CHECK(ScriptTasks(broken).empty());
  }
  SECTION("the absolute paths of forage, the suite and the results") {
    const std::string s = BatchScript(tasks, o);
    CHECK(s.find("'" + o.forage_binary + "'") != std::string::npos);
    CHECK(s.find("'" + o.suite_path + "'") != std::string::npos);
    CHECK(s.find("'" + o.out_dir + "'") != std::string::npos);
    CHECK(std::regex_search(
        s, std::regex(R"("\$forage" run "\$suite" --out "\$out" --jobs 1 "\$\{only\[@\]\}")")));
  }
}

TEST_CASE("a task of the script runs forage run with its own run ids", "[slurm]") {
  TempDir tmp("cluster-test");
  const std::string fake = tmp / "bin/forage";
  // A stand-in forage: prints each argument on a line, and the task id it ran under.
  WriteExecutable(fake, "#!/bin/bash\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done\n");
  std::vector<std::vector<std::string>> tasks;
  for (int t = 0; t < 4; ++t) {
    tasks.push_back(
        {"cell,lr=0." + std::to_string(t) + "/seed-0", "other/seed-" + std::to_string(t)});
  }
  SubmitOptions o = Options(tmp / "out dir");  // a blank in the path, quoted all the way
  o.forage_binary = fake;
  const std::string script = tmp / "job.sbatch";
  WriteText(script, BatchScript(tasks, o));
  for (int t = 0; t < static_cast<int>(tasks.size()); ++t) {
    const CommandResult r = RunCommand({"env", "SLURM_ARRAY_TASK_ID=" + std::to_string(t),
                                        "SLURM_ARRAY_JOB_ID=77", "bash", script});
    REQUIRE(r.started);
    CHECK(r.exit_code == 0);
    auto lines = Lines(r.out);
    // start marker, a run marker per run (2), 10 arguments, end marker
    REQUIRE(lines.size() == 14);
    CHECK(lines.front().rfind("forage-task: start job=77_" + std::to_string(t) + " ", 0) == 0);
    CHECK(lines[1] == "forage-task: run " + tasks[t][0]);
    CHECK(lines[2] == "forage-task: run " + tasks[t][1]);
    CHECK(lines.back() == "forage-task: end job=77_" + std::to_string(t) + " rc=0");
    const std::vector<std::string> args(lines.begin() + 3, lines.end() - 1);
    CHECK(args[0] == "run");
    CHECK(args[1] == o.suite_path);
    CHECK(args[2] == "--out");
    CHECK(args[3] == o.out_dir);
    CHECK(args[4] == "--jobs");
    CHECK(args[5] == "1");
    // One --only per run id, each id whole (cell names hold commas).
    CHECK(args[6] == "--only");
    CHECK(args[7] == tasks[t][0]);
    CHECK(args[8] == "--only");
    CHECK(args[9] == tasks[t][1]);
  }
  // Outside a Slurm array the script refuses to guess.
  const CommandResult r = RunCommand({"env", "-u", "SLURM_ARRAY_TASK_ID", "bash", script});
  CHECK(r.exit_code != 0);
  CHECK(r.out.find("--only") == std::string::npos);
}
