// Processes (src/cluster/process.h): paths made absolute, the running executable, and
// RunCommand's exit codes, separate stdout and stderr, and its errors.
#include "cluster/process.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "cluster_test_files.h"

using namespace forage;
using namespace forage::cluster_test;
using namespace forage::testing;
namespace fs = std::filesystem;

TEST_CASE("paths made absolute", "[slurm]") {
  const std::string cwd = fs::current_path().string();
  CHECK(AbsolutePath("results/x/") == cwd + "/results/x");
  CHECK(AbsolutePath("./a/../b") == cwd + "/b");
  CHECK(AbsolutePath("/abs/dir") == "/abs/dir");
  CHECK(fs::path(SelfExecutable("whatever")).is_absolute());
}

TEST_CASE("RunCommand: exit code, stdout and stderr apart, errors", "[slurm]") {
  const CommandResult ok = RunCommand({"bash", "-c", "echo out; echo err >&2; exit 3"});
  REQUIRE(ok.started);
  CHECK(ok.exit_code == 3);
  CHECK(ok.out == "out\n");
  CHECK(ok.err == "err\n");
  // stdin is /dev/null: a command that reads it ends at once.
  CHECK(RunCommand({"cat"}).out.empty());
  CHECK(RunCommand({"bash", "-c", "kill -TERM $$"}).exit_code == 128 + 15);

  TempDir tmp("cluster-test");
  const CommandResult absent = RunCommand({"forage-no-such-command-on-path"});
  CHECK(!absent.started);
  CHECK(absent.error.find("not found on PATH") != std::string::npos);
  WriteText(tmp / "not-executable", "#!/bin/bash\n");
  CHECK(!RunCommand({tmp / "not-executable"}).started);
  CHECK(!RunCommand({}).started);
}
