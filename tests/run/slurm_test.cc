// `forage submit` and `forage status` (src/run/slurm.h): the job array's batch script
// (its size, limit, run ids, grouping, paths, and what a task actually executes), the
// sbatch error paths, and the classification of a hand-made results directory.
#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/files.h"
#include "results/schema.h"
#include "run/slurm.h"

using namespace forage;
namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("forage-slurm-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

void Write(const std::string& path, const std::string& text) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

void WriteExecutable(const std::string& path, const std::string& text) {
  Write(path, text);
  fs::permissions(path, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// The values of "#SBATCH --key=value" lines.
std::vector<std::string> SbatchValues(const std::string& script, const std::string& key) {
  std::vector<std::string> out;
  for (const std::string& line : Lines(script)) {
    const std::string prefix = "#SBATCH --" + key + "=";
    if (line.rfind(prefix, 0) == 0) out.push_back(line.substr(prefix.size()));
  }
  return out;
}

std::vector<PlannedRun> Runs(const std::vector<std::string>& ids, double estimate_s) {
  std::vector<PlannedRun> runs;
  for (const auto& id : ids) runs.push_back({id, estimate_s, false});
  return runs;
}

std::vector<std::string> Flatten(const std::vector<std::vector<std::string>>& tasks) {
  std::vector<std::string> out;
  for (const auto& t : tasks) out.insert(out.end(), t.begin(), t.end());
  return out;
}

SubmitOptions Options(const std::string& out_dir) {
  SubmitOptions o;
  o.forage_binary = "/opt/forage/bin/forage";
  o.suite_path = "/home/me/suites/quick.toml";
  o.out_dir = out_dir;
  o.suite_name = "quick";
  return o;
}

// A manifest as the runner writes one, with the fields status reads.
// Every run file, listed as empty (the sha256 of no bytes).
std::string EmptyFiles() {
  std::string out;
  for (const std::string& name : results::RunFiles()) {
    out += (out.empty() ? "" : ", ") + std::string("\"") + name +
           "\": {\"bytes\": 0, \"sha256\": "
           "\"e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855\"}";
  }
  return out;
}

std::string Manifest(const std::string& sha, const std::string& status = "complete") {
  return "{\n  \"suite\": \"s\",\n  \"cell\": \"c\",\n  \"approach\": \"marl\",\n  \"seed\": 0,\n"
         "  \"config_sha256\": \"" + sha + "\",\n  \"status\": \"" + status +
         "\",\n  \"training_episodes\": 1,\n  \"eval_episodes\": 1,\n  \"eval_successes\": 0,\n"
         "  \"wall_s\": 1.5,\n  \"files\": {" + EmptyFiles() + "}\n}\n";
}

// A complete run as status reads it: every run file (empty) and a manifest listing them.
void WriteRun(const std::string& dir, const std::string& sha) {
  for (const std::string& name : results::RunFiles()) Write(dir + "/" + name, "");
  Write(dir + "/manifest.json", Manifest(sha));
}

const RunStatus& Find(const std::vector<RunStatus>& all, const std::string& id) {
  for (const RunStatus& s : all) {
    if (s.id == id) return s;
  }
  FAIL("no status for " << id);
  return all.front();
}

}  // namespace

TEST_CASE("runs per task: K given, or tiny runs packed up to the target", "[slurm]") {
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) ids.push_back("c/seed-" + std::to_string(i));

  SECTION("K per task, the last has the rest") {
    for (int k : {1, 2, 3, 7, 10}) {
      const auto tasks = GroupRuns(Runs(ids, 1000), k);
      CHECK(tasks.size() == (ids.size() + k - 1) / k);
      for (size_t t = 0; t + 1 < tasks.size(); ++t) CHECK(tasks[t].size() == static_cast<size_t>(k));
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
    CHECK(std::regex_search(s, std::regex(R"("\$forage" run "\$suite" --out "\$out" --jobs 1 "\$\{only\[@\]\}")")));
  }
  SECTION("paths made absolute") {
    const std::string cwd = fs::current_path().string();
    CHECK(AbsolutePath("results/x/") == cwd + "/results/x");
    CHECK(AbsolutePath("./a/../b") == cwd + "/b");
    CHECK(AbsolutePath("/abs/dir") == "/abs/dir");
    CHECK(fs::path(SelfExecutable("whatever")).is_absolute());
  }
}

TEST_CASE("a task of the script runs forage run with its own run ids", "[slurm]") {
  TempDir tmp;
  const std::string fake = tmp / "bin/forage";
  // A stand-in forage: prints each argument on a line, and the task id it ran under.
  WriteExecutable(fake, "#!/bin/bash\nfor a in \"$@\"; do printf '%s\\n' \"$a\"; done\n");
  std::vector<std::vector<std::string>> tasks;
  for (int t = 0; t < 4; ++t) {
    tasks.push_back({"cell,lr=0." + std::to_string(t) + "/seed-0", "other/seed-" + std::to_string(t)});
  }
  SubmitOptions o = Options(tmp / "out dir");  // a blank in the path, quoted all the way
  o.forage_binary = fake;
  const std::string script = tmp / "job.sbatch";
  Write(script, BatchScript(tasks, o));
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

TEST_CASE("sbatch: job id, missing command, failure with its stderr", "[slurm]") {
  TempDir tmp;
  const std::string script = tmp / "x.sbatch";
  Write(script, "#!/bin/bash\n");
  const std::string good = tmp / "good-sbatch";
  WriteExecutable(good, "#!/bin/bash\necho \"$@\" > \"$0.args\"\necho '4242;cluster'\n");
  CHECK(Sbatch(script, good) == "4242");
  CHECK(forage::ReadFile(good + ".args") == "--parsable " + script + "\n");

  const std::string bad = tmp / "bad-sbatch";
  WriteExecutable(bad, "#!/bin/bash\necho 'sbatch: error: invalid partition specified: gpu' >&2\nexit 1\n");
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
  TempDir tmp;
  const std::string out = tmp / "results";
  const std::string sbatch = tmp / "sbatch";
  // Keeps a copy of what it was given, says job 99.
  WriteExecutable(sbatch, "#!/bin/bash\ncp \"$2\" \"$0.got\"\necho 99\n");
  std::vector<PlannedRun> runs = Runs({"a/seed-0", "a/seed-1", "b/seed-0", "b/seed-1", "c/seed-0"}, 5);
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
    StatusOptions so;
    so.host = "here";
    const auto st = ScanStatus(out, so);
    REQUIRE(st.size() == 3);
    for (const auto& s : st) {
      CHECK(s.state == RunState::kMissing);
      CHECK(s.detail.find("job 99") != std::string::npos);
    }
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
  SECTION("sbatch missing or failing: an error exit") {
    CHECK(SubmitCommand(runs, o, false, "forage", tmp / "no-sbatch") != 0);
    const std::string failing = tmp / "failing";
    WriteExecutable(failing, "#!/bin/bash\necho nope >&2\nexit 3\n");
    CHECK(SubmitCommand(runs, o, false, "forage", failing) != 0);
    // The scripts stay for a person to look at; status does not take them for jobs.
    StatusOptions so;
    so.host = "here";
    const auto st = ScanStatus(out, so);
    REQUIRE(st.size() == 3);
    for (const auto& s : st) {
      CHECK(s.state == RunState::kMissing);
      CHECK(s.detail.find("no job id") != std::string::npos);
    }
  }
}

TEST_CASE("status of a hand-made results directory", "[slurm]") {
  TempDir tmp;
  const std::string out = tmp / "res";
  const std::int64_t live = 4001, dead = 4002, live_shell = 4003, dead_shell = 4004;
  StatusOptions so;
  so.host = "node1";
  so.pid_alive = [&](std::int64_t pid) { return pid == live || pid == live_shell; };

  WriteRun(out + "/done/seed-0", "aaa");
  WriteRun(out + "/stale/seed-0", "old");
  fs::create_directories(out + "/running/.seed-0.tmp-" + std::to_string(live));
  fs::create_directories(out + "/interrupted/.seed-0.tmp-" + std::to_string(dead));
  // One task failed a run and finished the other; one hit its time limit; one runs on
  // another node; one's shell died here; one ran another run and exited non-zero.
  Write(out + "/.slurm/10_0.out",
        "forage-task: start job=10_0 host=node1 pid=1\n"
        "forage-task: run failed,x=1/seed-0\n"
        "forage-task: run done/seed-1\n"
        "done done/seed-1\n"
        "forage: run failed,x=1/seed-0 failed: cannot write results/x: No space left on device\n"
        "forage: 1 run(s) failed\n"
        "forage-task: end job=10_0 rc=1\n");
  WriteRun(out + "/done/seed-1", "bbb");
  Write(out + "/.slurm/10_1.out",
        "forage-task: start job=10_1 host=node1 pid=2\n"
        "forage-task: run timeout/seed-0\n"
        "slurmstepd: error: *** JOB 11 ON node1 CANCELLED AT 2024-01-01T00:00:00 DUE TO TIME LIMIT ***\n");
  Write(out + "/.slurm/10_2.out",
        "forage-task: start job=10_2 host=node7 pid=5\n"
        "forage-task: run remote/seed-0\n"
        "forage-task: run remote/seed-1\n");
  Write(out + "/.slurm/10_3.out",
        "forage-task: start job=10_3 host=node1 pid=" + std::to_string(dead_shell) + "\nforage-task: run gone/seed-0\n");
  Write(out + "/.slurm/10_4.out",
        "forage-task: start job=10_4 host=node1 pid=" + std::to_string(live_shell) + "\nforage-task: run local/seed-0\n");
  Write(out + "/.slurm/10_5.out",
        "forage-task: start job=10_5 host=node1 pid=3\n"
        "forage-task: run crashed/seed-0\n"
        "forage-task: end job=10_5 rc=139\n");
  // An older job failed this one; the newer one (a resubmission) is what counts.
  Write(out + "/.slurm/9_0.out",
        "forage-task: start job=9_0 host=node1 pid=4\n"
        "forage-task: run retried/seed-0\n"
        "forage: run retried/seed-0 failed: boom\n"
        "forage-task: end job=9_0 rc=1\n");
  Write(out + "/.slurm/12_0.out",
        "forage-task: start job=12_0 host=node7 pid=6\n"
        "forage-task: run retried/seed-0\n");

  SECTION("from the directory alone") {
    const auto st = ScanStatus(out, so);
    auto state = [&](const std::string& id) { return Find(st, id).state; };
    CHECK(state("done/seed-0") == RunState::kDone);
    CHECK(state("done/seed-1") == RunState::kDone);
    CHECK(state("stale/seed-0") == RunState::kDone);  // no suite: any complete manifest
    CHECK(state("running/seed-0") == RunState::kRunning);
    CHECK(Find(st, "running/seed-0").detail.find(std::to_string(live)) != std::string::npos);
    CHECK(state("interrupted/seed-0") == RunState::kInterrupted);
    CHECK(state("failed,x=1/seed-0") == RunState::kFailed);
    CHECK(Find(st, "failed,x=1/seed-0").detail.find("No space left on device") != std::string::npos);
    CHECK(state("timeout/seed-0") == RunState::kFailed);
    CHECK(Find(st, "timeout/seed-0").detail.find("TIME LIMIT") != std::string::npos);
    CHECK(state("remote/seed-0") == RunState::kRunning);
    CHECK(state("remote/seed-1") == RunState::kRunning);
    CHECK(Find(st, "remote/seed-1").detail.find("node7") != std::string::npos);
    CHECK(state("gone/seed-0") == RunState::kInterrupted);
    CHECK(state("local/seed-0") == RunState::kRunning);
    CHECK(state("crashed/seed-0") == RunState::kFailed);
    CHECK(Find(st, "crashed/seed-0").detail.find("139") != std::string::npos);
    CHECK(state("retried/seed-0") == RunState::kRunning);
    CHECK(st.size() == 13);
    const std::string table = StatusTable(st);
    CHECK(Lines(table).size() == st.size() + 2);  // header, one per run, summary
    CHECK(Lines(table).back() ==
          "13 runs: 3 done, 5 running, 2 interrupted, 3 failed, 0 damaged, 0 missing");
  }
  SECTION("with the suite's runs: only those, configs checked, absent ones missing") {
    so.expected = std::vector<ExpectedRun>{{"done/seed-0", "aaa"},
                                           {"stale/seed-0", "new"},
                                           {"never/seed-0", "ccc"},
                                           {"never/seed-1", "ddd"},
                                           {"running/seed-0", "eee"}};
    const auto st = ScanStatus(out, so);
    REQUIRE(st.size() == so.expected->size());
    for (size_t i = 0; i < st.size(); ++i) CHECK(st[i].id == (*so.expected)[i].id);
    CHECK(st[0].state == RunState::kDone);
    CHECK(st[1].state == RunState::kMissing);
    CHECK(st[1].detail.find("another config") != std::string::npos);
    CHECK(st[2].state == RunState::kMissing);
    CHECK(st[3].state == RunState::kMissing);
    CHECK(st[4].state == RunState::kRunning);
    CHECK(Lines(StatusTable(st)).back() ==
          "5 runs: 1 done, 1 running, 0 interrupted, 0 failed, 0 damaged, 3 missing");
  }
  SECTION("runs of a per-suite tree are found one level deeper") {
    WriteRun(tmp / "tree/suiteA/cell/seed-2", "z");
    const auto st = ScanStatus(tmp / "tree", so);
    REQUIRE(st.size() == 1);
    CHECK(st[0].id == "suiteA/cell/seed-2");
    CHECK(st[0].state == RunState::kDone);
  }
}

TEST_CASE("status: the default liveness check of a temporary directory's pid", "[slurm]") {
  TempDir tmp;
  const std::string out = tmp / "res";
  // This test binary is a forage process; INT_MAX is no process at all.
  CHECK(ForagePidAlive(::getpid()));
  CHECK(!ForagePidAlive(INT_MAX));
  CHECK(!ForagePidAlive(0));
  fs::create_directories(out + "/c/.seed-0.tmp-" + std::to_string(::getpid()));
  fs::create_directories(out + "/c/.seed-1.tmp-" + std::to_string(INT_MAX));
  fs::create_directories(out + "/d/.seed-0.tmp-" + std::to_string(INT_MAX) + "@another-node");
  auto st = ScanStatus(out, StatusOptions{});
  REQUIRE(st.size() == 3);
  CHECK(st[2].id == "d/seed-0");
  CHECK(st[2].state == RunState::kRunning);  // another node's: not judged by a pid here
  CHECK(st[2].detail.find("another-node") != std::string::npos);
  st.pop_back();
  REQUIRE(st.size() == 2);
  CHECK(st[0].id == "c/seed-0");
  CHECK(st[0].state == RunState::kRunning);
  CHECK(st[1].id == "c/seed-1");
  CHECK(st[1].state == RunState::kInterrupted);
}
