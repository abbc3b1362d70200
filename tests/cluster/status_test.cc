// `forage status` (src/cluster/status.h): the classification of hand-made results
// directories (run directories, temporary directories of runs in progress named as
// results/publish.h names them, scripts and task logs), and the summary table.
#include "cluster/status.h"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <climits>
#include <filesystem>
#include <string>
#include <vector>

#include "cluster/process.h"
#include "cluster_test_files.h"
#include "results/publish.h"
#include "results/schema.h"

using namespace forage;
using namespace forage::cluster_test;
using namespace forage::testing;
namespace fs = std::filesystem;

namespace {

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

// A manifest as the runner writes one, with the fields status reads.
std::string Manifest(const std::string& sha, const std::string& cell, std::int64_t seed,
                     const std::string& status = "complete") {
  return "{\n  \"suite\": \"s\",\n  \"cell\": \"" + cell +
         "\",\n  \"approach\": \"marl\",\n  \"seed\": " + std::to_string(seed) +
         ",\n  \"config_sha256\": \"" + sha + "\",\n  \"status\": \"" + status +
         "\",\n  \"training_episodes\": 1,\n  \"eval_episodes\": 1,\n  \"eval_successes\": 0,\n"
         "  \"wall_s\": 1.5,\n  \"config\": {},\n  \"files\": {" +
         EmptyFiles() + "}\n}\n";
}

// A complete run as status reads it, at DIR = .../<cell>/seed-<k>: every run file (empty)
// and a manifest of that cell and seed listing them.
void WriteRun(const std::string& dir, const std::string& sha) {
  for (const std::string& name : results::RunFiles()) WriteText(dir + "/" + name, "");
  const fs::path p(dir);
  const std::string seed = p.filename().string().substr(5);
  WriteText(dir + "/manifest.json",
            Manifest(sha, p.parent_path().filename().string(), std::stoll(seed)));
}

const RunStatus& Find(const std::vector<RunStatus>& all, const std::string& id) {
  for (const RunStatus& s : all) {
    if (s.id == id) return s;
  }
  FAIL("no status for " << id);
  return all.front();
}

}  // namespace

TEST_CASE("status of a hand-made results directory", "[slurm]") {
  TempDir tmp("cluster-test");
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
  WriteText(
      out + "/.slurm/10_0.out",
      "forage-task: start job=10_0 host=node1 pid=1\n"
      "forage-task: run failed,x=1/seed-0\n"
      "forage-task: run done/seed-1\n"
      "done done/seed-1\n"
      "forage: run failed,x=1/seed-0 failed: cannot write results/x: No space left on device\n"
      "forage: 1 run(s) failed\n"
      "forage-task: end job=10_0 rc=1\n");
  WriteRun(out + "/done/seed-1", "bbb");
  WriteText(
      out + "/.slurm/10_1.out",
      "forage-task: start job=10_1 host=node1 pid=2\n"
      "forage-task: run timeout/seed-0\n"
      "slurmstepd: error: *** JOB 11 ON node1 CANCELLED AT 2024-01-01T00:00:00 DUE TO TIME LIMIT "
      "***\n");
  WriteText(out + "/.slurm/10_2.out",
            "forage-task: start job=10_2 host=node7 pid=5\n"
            "forage-task: run remote/seed-0\n"
            "forage-task: run remote/seed-1\n");
  WriteText(out + "/.slurm/10_3.out",
            "forage-task: start job=10_3 host=node1 pid=" + std::to_string(dead_shell) +
                "\nforage-task: run gone/seed-0\n");
  WriteText(out + "/.slurm/10_4.out",
            "forage-task: start job=10_4 host=node1 pid=" + std::to_string(live_shell) +
                "\nforage-task: run local/seed-0\n");
  WriteText(out + "/.slurm/10_5.out",
            "forage-task: start job=10_5 host=node1 pid=3\n"
            "forage-task: run crashed/seed-0\n"
            "forage-task: end job=10_5 rc=139\n");
  // An older job failed this one; the newer one (a resubmission) is what counts.
  WriteText(out + "/.slurm/9_0.out",
            "forage-task: start job=9_0 host=node1 pid=4\n"
            "forage-task: run retried/seed-0\n"
            "forage: run retried/seed-0 failed: boom\n"
            "forage-task: end job=9_0 rc=1\n");
  WriteText(out + "/.slurm/12_0.out",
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
    CHECK(Find(st, "failed,x=1/seed-0").detail.find("No space left on device") !=
          std::string::npos);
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
  TempDir tmp("cluster-test");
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
  // Another node's, with no lock held on it: its runner would hold one while it works.
  CHECK(st[2].state == RunState::kInterrupted);
  CHECK(st[2].detail.find("another-node") != std::string::npos);
  st.pop_back();
  REQUIRE(st.size() == 2);
  CHECK(st[0].id == "c/seed-0");
  CHECK(st[0].state == RunState::kRunning);
  CHECK(st[1].id == "c/seed-1");
  CHECK(st[1].state == RunState::kInterrupted);
}

TEST_CASE("status: temporary directories as results/publish.h names them", "[slurm]") {
  TempDir tmp("cluster-test");
  const std::string out = tmp / "res";
  const std::string here = results::ThisHost();
  const std::int64_t live = 5001, dead = 5002;
  StatusOptions so;  // the host is this one, as results::ThisHost says
  so.pid_alive = [&](std::int64_t pid) { return pid == live || pid == ::getpid(); };
  // This process's own, as PublishRun makes it; this host's by name; another node's.
  fs::create_directories(results::TempDirFor(out + "/mine/seed-0"));
  fs::create_directories(out + "/dead/.seed-3.tmp-" + std::to_string(dead) + "@" + here);
  fs::create_directories(out + "/live/.seed-1.tmp-" + std::to_string(live) + "@" + here);
  fs::create_directories(out + "/away/.seed-2.tmp-" + std::to_string(dead) + "@not-" + here);
  // A name with "@" and no host is this host's, as ClearStaleTemps takes it.
  fs::create_directories(out + "/nohost/.seed-4.tmp-" + std::to_string(live) + "@");
  // Temporaries that are not of a run: another name, or a file's.
  fs::create_directories(out + "/c/.notes.tmp-" + std::to_string(live));
  fs::create_directories(out + "/c/.seed-x.tmp-" + std::to_string(live));
  WriteText(out + "/c/.seed-5.tmp-" + std::to_string(live), "a file, not a directory");

  const auto st = ScanStatus(out, so);
  REQUIRE(st.size() == 5);
  CHECK(Find(st, "mine/seed-0").state == RunState::kRunning);
  CHECK(Find(st, "mine/seed-0").detail ==
        "pid " + std::to_string(::getpid()) + " on " + here + " (writing results)");
  CHECK(Find(st, "live/seed-1").state == RunState::kRunning);
  CHECK(Find(st, "dead/seed-3").state == RunState::kInterrupted);
  CHECK(Find(st, "dead/seed-3").detail.find(std::to_string(dead)) != std::string::npos);
  // Another node's runner would hold the run's lock on the shared file system.
  CHECK(Find(st, "away/seed-2").state == RunState::kInterrupted);
  CHECK(Find(st, "away/seed-2").detail.find("a temporary directory of not-" + here) == 0);
  CHECK(Find(st, "nohost/seed-4").state == RunState::kRunning);
}

TEST_CASE("status: a run's lock decides running, whatever its temporary directories say",
          "[slurm]") {
  TempDir tmp("cluster-test");
  const std::string out = tmp / "res";
  const std::string here = results::ThisHost();
  StatusOptions so;
  so.pid_alive = [](std::int64_t) { return true; };  // every pid looks alive
  // A live-looking pid and another host's directory, their locks free: interrupted.
  fs::create_directories(out + "/c/.seed-0.tmp-4242@" + here);
  fs::create_directories(out + "/c/.seed-1.tmp-4242@not-" + here);
  // Lock files no one holds: left by runners that died (a holder removes its own).
  WriteText(out + "/c/.seed-0.lock", "");
  WriteText(out + "/c/.seed-1.lock", "");
  // A held lock: running, with no temporary directory at all.
  const results::RunLock held(out + "/c/seed-2");
  REQUIRE(held.held());
  fs::create_directories(out + "/c/.seed-2.tmp-1@" + here);
  const auto st = ScanStatus(out, so);
  CHECK(Find(st, "c/seed-0").state == RunState::kInterrupted);
  CHECK(Find(st, "c/seed-1").state == RunState::kInterrupted);
  CHECK(Find(st, "c/seed-2").state == RunState::kRunning);
  CHECK(Find(st, "c/seed-2").detail == "a forage process holds its lock (writing results)");
}

TEST_CASE("a run's lock is held by one holder at a time and tested without taking it") {
  TempDir tmp("cluster-test");
  const std::string run = tmp / "res/c/seed-0";
  CHECK(results::RunLockState(run) == results::LockState::kNone);
  {
    const results::RunLock first(run);
    REQUIRE(first.held());
    CHECK(results::RunLockState(run) == results::LockState::kHeld);
    const results::RunLock second(run);  // another description, even in this process
    CHECK_FALSE(second.held());
    CHECK(results::RunLockState(run) == results::LockState::kHeld);
  }
  // The holder removed its file as it let go; one left by a dead runner is free.
  CHECK(results::RunLockState(run) == results::LockState::kNone);
  WriteText(results::LockPathFor(run), "");
  CHECK(results::RunLockState(run) == results::LockState::kFree);
  const results::RunLock again(run);
  CHECK(again.held());
}
