// The suite loader: every kind of mistake gives a message with file:line:col, the key and
// a specific hint; defaults, the resolved spawn_sigma, and the ResolvedToml round trip.
#include "suite/loader.h"

#include <toml++/toml.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <tuple>
#include <vector>

#include "config/config.h"
#include "core/sha256.h"
#include "suite/select.h"
#include "support/test_files.h"

using namespace forage;
using namespace forage::testing;
using Catch::Matchers::Contains;

namespace {

// Parses `text` as x.toml and returns the error; fails the test when there is none.
SuiteError ErrorOf(const std::string& text) {
  try {
    ParseSuite(text, "x.toml");
  } catch (const SuiteError& e) {
    return e;
  }
  FAIL("no SuiteError for:\n" << text);
  throw std::logic_error("unreachable");
}

// The message names the file, line:col and the key, and contains every hint.
void ExpectError(const std::string& text, int line, int column, const std::string& key,
                 const std::vector<std::string>& hints) {
  const SuiteError e = ErrorOf(text);
  const std::string what = e.what();
  INFO("text:\n" << text << "\nmessage: " << what);
  CHECK(e.file() == "x.toml");
  CHECK(e.line() == line);
  CHECK(e.column() == column);
  CHECK(e.key() == key);
  CHECK_THAT(what, Contains("x.toml:" + std::to_string(line) + ":" + std::to_string(column) + ":"));
  CHECK_THAT(what, Contains(key));
  for (const std::string& h : hints) CHECK_THAT(what, Contains(h));
}

Config Parse(const std::string& text) {
  const Suite s = ParseSuite(text, "x.toml");
  REQUIRE(s.cells.size() == 1);
  return s.cells[0].config;
}

}  // namespace

TEST_CASE("Unknown key: did you mean", "[loader]") {
  ExpectError("[env]\nsise = 5\n", 2, 1, "env.sise",
              {"unknown key in [env]", "did you mean 'size'"});
  ExpectError("[env]\nsize = 5\n  densty = 0.2\n", 3, 3, "env.densty", {"did you mean 'density'"});
  ExpectError("[dqn]\nlerning_rate = 0.1\n", 2, 1, "dqn.lerning_rate",
              {"did you mean 'learning_rate'"});
}

TEST_CASE("Unknown key with nothing close lists the valid keys", "[loader]") {
  ExpectError("[reward]\nbanana = 1\n", 2, 1, "reward.banana",
              {"unknown key in [reward]", "valid keys: collect, w_adversary, w_ally"});
}

TEST_CASE("Misspelt table: did you mean", "[loader]") {
  ExpectError("# a comment\n\n[evn]\nsize = 5\n", 3, 2, "evn",
              {"unknown table [evn]", "did you mean [env]"});
  ExpectError("[enviroment]\nsize = 5\n", 1, 2, "enviroment",
              {"unknown table [enviroment]", "did you mean [env]"});
  ExpectError("[environment]\nsize = 5\n", 1, 2, "environment", {"did you mean [env]"});
  ExpectError("[rewards]\ncollect = 1.0\n", 1, 2, "rewards", {"did you mean [reward]"});
  std::vector<std::string> hints = {"unknown table [zzzzzzzz]", "valid tables: ", "suite"};
  for (std::string_view t : AllTables()) hints.emplace_back(t);
  ExpectError("[zzzzzzzz]\n", 1, 2, "zzzzzzzz", hints);
}

TEST_CASE("Key in the wrong table names the right one", "[loader]") {
  ExpectError("[env]\nlearning_rate = 0.01\n", 2, 1, "env.learning_rate",
              {"unknown key in [env]", "'learning_rate' belongs in [dqn]"});
  ExpectError("[run]\nsize = 10\n", 2, 1, "run.size", {"'size' belongs in [env]"});
  ExpectError("[dqn]\nw_adversary = 0.1\n", 2, 1, "dqn.w_adversary",
              {"'w_adversary' belongs in [reward]"});
}

TEST_CASE("Key at the top level, outside a table", "[loader]") {
  ExpectError("size = 30\n", 1, 1, "size", {"keys must sit in a table", "'size' belongs in [env]"});
  ExpectError("\nfoo = 1\n", 2, 1, "foo", {"keys must sit in a table", "no table has a key 'foo'"});
  ExpectError("env = 5\n", 1, 1, "env", {"[env] must be a table"});
}

TEST_CASE("Wrong type", "[loader]") {
  ExpectError("[env]\nsize = \"big\"\n", 2, 8, "env.size", {"expected integer, got a string"});
  ExpectError("[env]\nsize = 5.5\n", 2, 8, "env.size", {"expected integer, got a float"});
  ExpectError("[env]\nsteps = true\n", 2, 9, "env.steps", {"expected integer, got a boolean"});
  ExpectError("[dqn]\nlearning_rate = \"fast\"\n", 2, 17, "dqn.learning_rate",
              {"expected number, got a string"});
  ExpectError("[run]\napproach = 3\n", 2, 12, "run.approach", {"expected string, got an integer"});
  ExpectError("[run]\nseeds = 3\n", 2, 9, "run.seeds",
              {"expected list of integers, got an integer"});
  ExpectError("[run]\nseeds = [1, \"a\"]\n", 2, 13, "run.seeds",
              {"expected a list of integers", "an element of type a string"});
}

TEST_CASE("An integer is accepted for a float key", "[loader]") {
  const Config c = Parse("[env]\ndensity = 1\n[reward]\ncollect = 3\n");
  CHECK(c.world.env.density == 1.0);
  CHECK(c.world.reward.collect == 3.0);
}

TEST_CASE("Out of range", "[loader]") {
  ExpectError("[env]\ndensity = 1.5\n", 2, 11, "env.density",
              {"value 1.5 is out of range", "0.0 to 1.0"});
  ExpectError("[env]\ndensity = -0.1\n", 2, 11, "env.density", {"out of range"});
  ExpectError("[env]\nradius = 0\n", 2, 10, "env.radius", {"value 0 is out of range", "1 to 4096"});
  ExpectError("[env]\nsize = 1\n", 2, 8, "env.size", {"value 1 is out of range", "2 to 4096"});
  ExpectError("[env]\nsteps = 0\n", 2, 9, "env.steps", {"out of range"});
  ExpectError("[env]\nsize = 5000000000\n", 2, 8, "env.size", {"out of range"});
  ExpectError("[dqn]\ndiscount = 1.01\n", 2, 12, "dqn.discount", {"out of range", "0.0 to 1.0"});
  ExpectError("[run]\nseeds = [1, -2]\n", 2, 9, "run.seeds", {"element -2 is out of range"});
}

TEST_CASE("spawn_sigma must be >= 0 or exactly -1", "[loader]") {
  ExpectError("[env]\nspawn_sigma = -0.5\n", 2, 15, "env.spawn_sigma",
              {"must be >= 0, or -1 for size/10"});
}

TEST_CASE("Seeds: empty list, duplicate seed", "[loader]") {
  ExpectError("[run]\nseeds = []\n", 2, 9, "run.seeds", {"must not be empty"});
  ExpectError("[run]\n\nseeds = [4, 2, 4]\n", 3, 9, "run.seeds", {"lists a seed twice"});
}

TEST_CASE("Suite and cell names must be usable as results directories", "[loader]") {
  ExpectError("[[sweep]]\n\"env.size\" = [30, 40]\nname = [\"a/b\", \"c\"]\n", 3, 9, "sweep.name",
              {"cell name 'a/b' must not contain '/'"});
  ExpectError("[[sweep]]\n\"env.size\" = [30, 40]\nname = [\"ok\", \".hidden\"]\n", 3, 15,
              "sweep.name", {"must not start with '.'"});
  ExpectError("[[sweep]]\n\"env.size\" = [30]\nname = [\"\"]\n", 3, 9, "sweep.name",
              {"must not be empty"});
  ExpectError("[suite]\nname = \"..\"\n", 2, 8, "suite.name",
              {"suite name '..' cannot name a results directory"});
  ExpectError("[suite]\nname = \"a\\tb\"\n", 2, 8, "suite.name", {"control characters"});
  ExpectError("[suite]\nname = \"\"\n", 2, 8, "suite.name", {"must not be empty"});
  // Commas, '=' and spaces are fine (generated names hold the first two).
  CHECK(ParseSuite("[[sweep]]\n\"env.size\" = [30]\nname = [\"w=1, big\"]\n", "x.toml")
            .cells[0]
            .name == "w=1, big");
}

TEST_CASE("Bad choice of a string key", "[loader]") {
  ExpectError("[run]\napproach = \"dqn\"\n", 2, 12, "run.approach",
              {"\"dqn\"", "must be one of sharing|marl|centralised"});
  ExpectError("[epsilon]\nschedule = \"linear\"\n", 2, 12, "epsilon.schedule",
              {"must be one of multiplicative|exponential"});
  ExpectError("[mutation]\nmode = \"Absolute\"\n", 2, 8, "mutation.mode",
              {"must be one of absolute|relative"});
}

TEST_CASE("epsilon.min must not exceed epsilon.start", "[loader]") {
  ExpectError("[epsilon]\nstart = 0.2\nmin = 0.5\n", 3, 7, "epsilon.min",
              {"must not exceed epsilon.start"});
  // With min left at its default (0.1), the error names the key the file wrote.
  ExpectError("[epsilon]\nstart = 0.05\n", 2, 9, "epsilon.start",
              {"must not exceed epsilon.start"});
}

TEST_CASE("TOML syntax error", "[loader]") {
  const SuiteError e = ErrorOf("[env]\nsize = 5\ndensity = \n");
  INFO(e.what());
  CHECK(e.line() == 3);
  CHECK(e.key().empty());
  CHECK_THAT(std::string(e.what()), Contains("x.toml:3:"));
  CHECK_THAT(std::string(e.what()), Contains("TOML syntax error"));

  const SuiteError unclosed = ErrorOf("[env\nsize = 5\n");
  CHECK(unclosed.line() == 1);
  CHECK_THAT(std::string(unclosed.what()), Contains("TOML syntax error"));

  const SuiteError twice = ErrorOf("[env]\nsize = 5\nsize = 6\n");
  CHECK(twice.line() == 3);
  CHECK_THAT(std::string(twice.what()), Contains("TOML syntax error"));
  CHECK_THAT(std::string(twice.what()), Contains("a key or table defined twice"));
}

TEST_CASE("The [suite] table", "[loader]") {
  const Suite s = ParseSuite("[suite]\nname = \"mine\"\ndescription = \"a test\"\n", "dir/x.toml");
  CHECK(s.name == "mine");
  CHECK(s.description == "a test");
  CHECK(s.path == "dir/x.toml");
  ExpectError("[suite]\nnmae = \"a\"\n", 2, 1, "suite.nmae",
              {"unknown key in [suite]", "did you mean 'name'"});
  ExpectError("[suite]\nname = 3\n", 2, 8, "suite.name", {"expected a string"});
  ExpectError("suite = 3\n", 1, 1, "suite", {"[suite] must be a table"});
}

TEST_CASE("Defaults when keys are omitted", "[loader]") {
  const Suite s = ParseSuite("", "some/where/x.toml");
  CHECK(s.name == "x");  // the file's stem
  REQUIRE(s.cells.size() == 1);
  CHECK(s.cells[0].name == "default");
  const Config& c = s.cells[0].config;
  // docs/spec.md: the paper's values and this project's defaults.
  CHECK(c.world.env.size == 100);
  CHECK(c.world.env.density == 0.1);
  CHECK(c.world.env.steps == 200);
  CHECK(c.world.env.radius == 10);
  CHECK(c.world.env.spawn_sigma == 10.0);  // size/10
  CHECK(c.world.env.allies == 4);
  CHECK(c.world.env.adversaries == 5);
  CHECK(c.world.reward.collect == 1.0);
  CHECK(c.world.reward.w_adversary == 0.5);
  CHECK(c.world.reward.w_ally == 0.5);
  CHECK(c.run.approach == "sharing");
  CHECK(c.run.lifetimes == 10);
  CHECK(c.run.episodes_per_lifetime == 40);
  CHECK(c.run.training_episodes() == 400);
  CHECK(c.run.eval_episodes == 50);
  CHECK(c.run.seeds == IntList{0});
  CHECK(c.network.conv1_channels == 16);
  CHECK(c.network.conv2_channels == 32);
  CHECK(c.network.hidden == 128);
  CHECK(c.dqn.learning_rate == 0.001);
  CHECK(c.dqn.discount == 0.8);
  CHECK(c.dqn.batch_size == 32);
  CHECK(c.dqn.replay_capacity == 10000);
  CHECK(c.dqn.warmup == 1000);
  CHECK(c.dqn.update_every == 4);
  CHECK(c.dqn.target_update == 250);
  CHECK(c.dqn.grad_clip == 10.0);
  CHECK(c.epsilon.schedule == "multiplicative");
  CHECK(c.epsilon.start == 1.0);
  CHECK(c.epsilon.decay == 0.995);
  CHECK(c.epsilon.min == 0.1);
  CHECK(c.mutation.sigma == 0.01);

  // Setting one key leaves the others at their defaults.
  const Config one = Parse("[env]\nsteps = 7\n");
  CHECK(one.world.env.steps == 7);
  CHECK(one.world.env.size == 100);
  CHECK(one.dqn.discount == 0.8);
}

TEST_CASE("spawn_sigma -1 resolves to size/10", "[loader]") {
  CHECK(Parse("[env]\nsize = 30\n").world.env.spawn_sigma == 3.0);
  CHECK(Parse("[env]\nsize = 7\nspawn_sigma = -1\n").world.env.spawn_sigma == 0.7);
  CHECK(Parse("[env]\nsize = 7\nspawn_sigma = -1.0\n").world.env.spawn_sigma == 0.7);
  CHECK(Parse("[env]\nsize = 30\nspawn_sigma = 0\n").world.env.spawn_sigma == 0.0);
  CHECK(Parse("[env]\nsize = 30\nspawn_sigma = 4.5\n").world.env.spawn_sigma == 4.5);
}

TEST_CASE("ResolvedToml round trip", "[loader]") {
  const std::string text = R"([suite]
name = "rt"

[env]
size = 12
density = 0.123456789012345
steps = 7
radius = 3
spawn_sigma = 2.5
allies = 2
adversaries = 3

[reward]
collect = 2
w_adversary = -0.25
w_ally = 1e-7

[run]
approach = "marl"
lifetimes = 3
episodes_per_lifetime = 4
eval_episodes = 0
seeds = [5, 3, 9]

[network]
conv1_channels = 8
conv2_channels = 4
hidden = 17

[dqn]
learning_rate = 0.01
discount = 0.3
batch_size = 5
replay_capacity = 77
warmup = 6
update_every = 2
target_update = 9
grad_clip = 0
huber_delta = 0.1

[epsilon]
schedule = "exponential"
start = 0.9
decay = 0.01
min = 0.05

[mutation]
sigma = 0.1
mode = "relative"
)";
  const Config a = Parse(text);
  // What was written is what was read.
  CHECK(a.world.env.size == 12);
  CHECK(a.world.env.density == 0.123456789012345);
  CHECK(a.world.reward.w_ally == 1e-7);
  CHECK(a.run.seeds == IntList{5, 3, 9});
  CHECK(a.run.approach == "marl");
  CHECK(a.epsilon.schedule == "exponential");
  CHECK(a.mutation.mode == "relative");
  CHECK(a.dqn.huber_delta == 0.1);

  const std::string resolved = ResolvedToml(a);
  INFO(resolved);
  const Config b = Parse(resolved);
  for (const ParamSpec& p : AllParams()) {
    INFO(p.path());
    CHECK(p.get(a) == p.get(b));
  }
  CHECK(ResolvedToml(b) == resolved);

  SECTION("with one seed") {
    const Config one = Parse(ResolvedToml(a, 3));
    CHECK(one.run.seeds == IntList{3});
    CHECK(one.world.env.size == 12);
  }
}

TEST_CASE("ResolvedToml includes every recorded key, and only known keys", "[loader]") {
  // Keys added after the record appear only when set away from their default.
  const std::string late =
      "[env]\nmove_order = \"shuffled\"\nsensor_noise = 0.1\nactuator_failure = 0.2\n"
      "limits_apply_to = \"team\"\n[reward]\nshaping = \"every_step\"\n"
      "[dqn]\noptimizer = \"sgd\"\n[mutation]\nprobability = 0.5\nlineage = \"persistent\"\n"
      "[run]\nsave_models = true\n[channel]\nprecision = \"int8\"\nloss = 0.1\n"
      "top_fraction = 0.5\n";
  for (const std::string& text : {std::string(), late}) {
    const Config config = Parse(text);
    const toml::table root = toml::parse(ResolvedToml(config));
    size_t keys = 0, recorded = 0;
    for (auto&& [table, node] : root) {
      REQUIRE(node.is_table());
      keys += node.as_table()->size();
      for (auto&& [key, value] : *node.as_table()) {
        INFO(table.str() << "." << key.str());
        CHECK(FindParam(table.str(), key.str()) != nullptr);
      }
    }
    for (const ParamSpec& p : AllParams()) {
      INFO(p.path());
      recorded += Recorded(p, config);
      CHECK((root[p.table][p.key].node() != nullptr) == Recorded(p, config));
    }
    CHECK(keys == recorded);
    // [channel] holds only keys added after the record: absent while they keep their defaults.
    CHECK(root.size() == AllTables().size() - (text.empty() ? 1 : 0));
    // Reading the text back gives the same config.
    CHECK(ResolvedToml(Parse(ResolvedToml(config))) == ResolvedToml(config));
    // run.plan never is: the manifest records the plan (plan, plan_sha256).
    if (!text.empty()) CHECK(recorded == AllParams().size() - 1);
    if (text.empty()) CHECK(recorded == AllParams().size() - 13);
  }
  // Registry sanity: the tables a suite file has.
  CHECK(AllTables() == std::vector<std::string_view>{"env", "reward", "run", "network", "dqn",
                                                     "epsilon", "mutation", "channel"});
}

TEST_CASE("run.save_models is named only when true, and outside config_sha256's text", "[loader]") {
  Config c = Parse("");
  CHECK(ResolvedToml(c).find("save_models") == std::string::npos);
  const std::string results_text = ResolvedToml(c, 0, /*results_only=*/true);
  c.run.save_models = true;
  CHECK(ResolvedToml(c).find("save_models = true\n") != std::string::npos);
  CHECK(ResolvedToml(c, 0, /*results_only=*/true) == results_text);
  // config.toml with it reads back as it was.
  CHECK(Parse(ResolvedToml(c)).run.save_models);
}

TEST_CASE("ClosestMatch", "[loader]") {
  const std::vector<std::string> keys = {"size", "steps", "density", "radius"};
  CHECK(ClosestMatch("sise", keys) == "size");
  CHECK(ClosestMatch("SIZE", keys) == "size");
  CHECK(ClosestMatch("radious", keys) == "radius");
  CHECK(ClosestMatch("zzzzzzzz", keys).empty());
  CHECK(ClosestMatch("x", {}).empty());
}

TEST_CASE("LoadSuite: files, a missing file, a directory", "[loader]") {
  TempDir dir("loader-test");
  SECTION("a file") {
    const std::string path = dir / "mine.toml";
    WriteText(path, "[env]\nsize = 9\n");
    const Suite s = LoadSuite(path);
    CHECK(s.name == "mine");
    CHECK(s.path == path);
    CHECK(s.cells[0].config.world.env.size == 9);
  }
  SECTION("an error in a file names the file") {
    const std::string path = dir / "bad.toml";
    WriteText(path, "[env]\nsise = 9\n");
    try {
      LoadSuite(path);
      FAIL("no error");
    } catch (const SuiteError& e) {
      CHECK_THAT(std::string(e.what()), Contains(path + ":2:1:"));
      CHECK_THAT(std::string(e.what()), Contains("did you mean 'size'"));
    }
  }
  SECTION("a missing file") {
    const std::string path = dir / "none.toml";
    try {
      LoadSuite(path);
      FAIL("no error");
    } catch (const SuiteError& e) {
      CHECK(e.file() == path);
      CHECK_THAT(std::string(e.what()), Contains(path));
      CHECK_THAT(std::string(e.what()), Contains("no such file"));
    }
  }
  SECTION("a directory") {
    try {
      LoadSuite(dir.path().string());
      FAIL("no error");
    } catch (const SuiteError& e) {
      CHECK_THAT(std::string(e.what()), Contains(dir.path().string()));
      CHECK_THAT(std::string(e.what()), Contains("is a directory"));
    }
  }
}

TEST_CASE("The shipped suites load", "[loader]") {
  const Suite quick = LoadSuite(std::string(FORAGE_SOURCE_DIR) + "/suites/quick.toml");
  CHECK(quick.name == "quick");
  const Config& c = quick.cells[0].config;
  CHECK(c.world.env.size == 15);
  CHECK(c.world.env.steps == 50);
  CHECK(c.world.env.radius == 3);
  CHECK(c.world.env.spawn_sigma == 3.0);
  CHECK(c.dqn.warmup == 200);
  // Every TOML file there is a suite, except the analysis plans suites name (run.plan) and
  // the tuning's record of its rates (a [tuned] table, written by forage_report tuning).
  namespace fs = std::filesystem;
  std::vector<fs::path> suites, plans;
  for (const auto& entry :
       fs::recursive_directory_iterator(std::string(FORAGE_SOURCE_DIR) + "/suites")) {
    if (entry.path().extension() != ".toml") continue;
    if (forage::testing::ReadText(entry.path()).find("\n[tuned]\n") != std::string::npos) continue;
    suites.push_back(fs::canonical(entry.path()));
  }
  for (const fs::path& path : suites) {
    try {
      const Suite s = LoadSuite(path.string());
      if (!s.plan_file.empty()) plans.push_back(fs::canonical(s.plan_file));
    } catch (const SuiteError&) {
    }
  }
  for (const fs::path& path : suites) {
    if (std::find(plans.begin(), plans.end(), path) != plans.end()) continue;
    INFO(path);
    CHECK_NOTHROW(LoadSuite(path.string()));
  }
}

// ---------------------------------------------------------------------------------------
// Sweeps: [[sweep]] axes, their product, the cell names, and the errors of a sweep.

TEST_CASE("without a sweep a suite is one cell named default", "[sweep]") {
  const Suite s = ParseSuite("[run]\nseeds = [3, 4]\n", "x.toml");
  REQUIRE(s.cells.size() == 1);
  CHECK(s.cells[0].name == "default");
  CHECK(s.cells[0].config.run.seeds == IntList{3, 4});
}

TEST_CASE("a sweep's axes multiply; keys of one axis vary together", "[sweep]") {
  const Suite s = ParseSuite(
      "[run]\ntotal_episodes = 400\n"
      "[[sweep]]\n\"run.lifetimes\" = [2, 10]\n\"run.episodes_per_lifetime\" = [200, 40]\n"
      "[[sweep]]\nreward.w_ally = [0.0, 1.5]\n",
      "x.toml");
  REQUIRE(s.cells.size() == 4);
  // First axis outermost; names in the order the keys are written, from their values.
  CHECK(s.cells[0].name == "lifetimes=2,episodes_per_lifetime=200,w_ally=0.0");
  CHECK(s.cells[1].name == "lifetimes=2,episodes_per_lifetime=200,w_ally=1.5");
  CHECK(s.cells[2].name == "lifetimes=10,episodes_per_lifetime=40,w_ally=0.0");
  CHECK(s.cells[3].name == "lifetimes=10,episodes_per_lifetime=40,w_ally=1.5");
  CHECK(s.cells[2].config.run.lifetimes == 10);
  CHECK(s.cells[2].config.run.episodes_per_lifetime == 40);
  CHECK(s.cells[3].config.world.reward.w_ally == 1.5);
  CHECK(s.cells[0].config.world.reward.w_ally == 0.0);
}

TEST_CASE("a sweep axis may name its values", "[sweep]") {
  const Suite s = ParseSuite(
      "[[sweep]]\n\"run.approach\" = [\"sharing\", \"marl\"]\nname = [\"ours\", \"baseline\"]\n",
      "x.toml");
  REQUIRE(s.cells.size() == 2);
  CHECK(s.cells[0].name == "ours");
  CHECK(s.cells[1].name == "baseline");
  CHECK(s.cells[1].config.run.approach == "marl");
}

TEST_CASE("a split that does not multiply to the declared total names its line", "[sweep]") {
  const std::string text =
      "[run]\ntotal_episodes = 400\n"
      "[[sweep]]\n"
      "\"run.lifetimes\" = [2, 4, 8]\n"
      "\"run.episodes_per_lifetime\" = [200, 100, 60]\n";
  const SuiteError e = ErrorOf(text);
  INFO(e.what());
  CHECK(e.line() == 4);  // the lifetimes value 8 ...
  CHECK(e.column() == 26);
  CHECK_THAT(std::string(e.what()), Contains("8 x 60 = 480"));
  CHECK_THAT(std::string(e.what()), Contains("total_episodes 400"));
  CHECK_THAT(std::string(e.what()), Contains("line 5"));  // ... and where 60 stands
}

TEST_CASE("sweep errors", "[sweep]") {
  ExpectError("[[sweep]]\n\"run.lifetimes\" = [2, 4]\n\"run.episodes_per_lifetime\" = [1]\n", 3, 31,
              "sweep.run.episodes_per_lifetime", {"lists 1 values", "vary together"});
  ExpectError("[[sweep]]\n\"run.lifetime\" = [2, 4]\n", 2, 1, "sweep.run.lifetime",
              {"unknown parameter", "did you mean 'run.lifetimes'?"});
  ExpectError("[[sweep]]\n\"run.seeds\" = [[1], [2]]\n", 2, 1, "sweep.run.seeds",
              {"not a sweep axis"});
  ExpectError("[[sweep]]\n\"env.density\" = [0.1, 1.5]\n", 2, 23, "env.density",
              {"value 1.5", "out of range"});
  ExpectError("[[sweep]]\n\"env.size\" = []\n", 2, 14, "sweep.env.size", {"non-empty list"});
  ExpectError("[sweep]\n\"env.size\" = [10]\n", 1, 2, "sweep", {"[[sweep]]"});
  ExpectError("[[sweep]]\n\"run.approach\" = [\"marl\", \"marl\"]\n", 1, 1, "sweep",
              {"two cells are both named 'approach=marl'"});
}

TEST_CASE("the paper suites expand to the cells SPEC lists", "[sweep]") {
  const std::string dir = FORAGE_SOURCE_DIR "/suites/paper/";
  const Suite sharing = LoadSuite(dir + "sharing.toml");
  REQUIRE(sharing.cells.size() == 6);
  for (const Cell& c : sharing.cells) {
    CHECK(c.config.run.training_episodes() == 400);
    CHECK(c.config.run.eval_episodes == 50);
    CHECK(c.config.run.seeds.size() == 5);
    CHECK(c.config.run.approach == "sharing");
  }
  CHECK(sharing.cells[4].name == "lifetimes=10,episodes_per_lifetime=40");
  const Suite approaches = LoadSuite(dir + "approaches.toml");
  // The paper's three approaches, and parameter sharing (beyond the paper).
  REQUIRE(approaches.cells.size() == 4);
  CHECK(approaches.cells[3].config.run.approach == "shared-dqn");
  const Suite paper_lr = LoadSuite(dir + "paper-lr.toml");
  REQUIRE(paper_lr.cells.size() == 3);
  for (const Cell& c : paper_lr.cells) CHECK(c.config.dqn.learning_rate == 0.01);
  // The 10 x 40 sharing cell is the same run in two suites: same resolved config.
  CHECK(ResolvedToml(sharing.cells[4].config, 0) == ResolvedToml(approaches.cells[0].config, 0));
}

// Found with the fuzz target (tests/fuzz/suite_fuzz.cc, UBSan) on a hand-made input:
// lifetimes x episodes_per_lifetime was computed in int (training_episodes()) while checking
// it against total_episodes, and the factors' own ranges let it overflow: undefined
// behaviour, there and in `forage list`'s estimate.
TEST_CASE("a split of more training episodes than a run may have is an error and no overflow",
          "[loader]") {
  ExpectError("[run]\nlifetimes = 1000000\nepisodes_per_lifetime = 100000000\ntotal_episodes = 1\n",
              2, 13, "run.lifetimes",
              {"1000000 x 100000000 = 100000000000000 training episodes", "at most 100000000"});
  ExpectError("[run]\nepisodes_per_lifetime = 100000000\n", 2, 25, "run.episodes_per_lifetime",
              {"= 1000000000 training episodes", "at most 100000000"});
  ExpectError(
      "[[sweep]]\n\"run.lifetimes\" = [1, 3000]\n\"run.episodes_per_lifetime\" = [5, 1000000]\n", 2,
      23, "run.lifetimes", {"3000 x 1000000 = 3000000000"});
  const Config most = Parse("[run]\nlifetimes = 1\nepisodes_per_lifetime = 100000000\n");
  CHECK(most.run.training_episodes() == 100000000);
}

// Found by the fuzz target (a timeout): the duplicate-name check compared every pair of
// cells, so a small file of eight 4-value [[sweep]] tables (65536 cells) took 4.7 s to load,
// twice as many cells four times as long, and a few more axes hung and took all the memory.
// Names are now checked in a set, and more than 100000 cells is an error before any is made.
TEST_CASE("sweeps that expand to more than 100000 cells are an error", "[sweep]") {
  const std::vector<std::string> keys = {"env.size",
                                         "env.steps",
                                         "env.radius",
                                         "env.allies",
                                         "env.adversaries",
                                         "run.eval_episodes",
                                         "run.trace_eval",
                                         "network.conv1_channels",
                                         "network.conv2_channels",
                                         "network.hidden",
                                         "dqn.batch_size",
                                         "dqn.replay_capacity",
                                         "dqn.warmup",
                                         "dqn.update_every",
                                         "dqn.target_update",
                                         "reward.collect",
                                         "reward.w_ally"};
  auto sweeps = [&](size_t n) {
    std::string text;
    for (size_t i = 0; i < n; ++i) text += "[[sweep]]\n\"" + keys[i] + "\" = [2, 3]\n";
    return text;
  };
  // 2^17 = 131072 cells: the error names the last [[sweep]] table.
  ExpectError(sweeps(17), 33, 1, "sweep",
              {"the 17 [[sweep]] axes expand to more than 100000 cells"});
  // 2^10 = 1024 cells load, each with its own name.
  const Suite s = ParseSuite(sweeps(10), "x.toml");
  REQUIRE(s.cells.size() == 1024);
  CHECK(s.cells.back().name ==
        "size=3,steps=3,radius=3,allies=3,adversaries=3,eval_episodes=3,"
        "trace_eval=3,conv1_channels=3,conv2_channels=3,hidden=3");
}

// ---------------------------------------------------------------------------------------
// Issues: a key in two [[sweep]] tables, path components longer than a file name may be,
// suites of millions of runs, and an integer beyond 32 bits without its range.

TEST_CASE("a key swept in two [[sweep]] tables is an error naming both places", "[sweep]") {
  // One table's value must not replace the other's: the cell 'size=12,size=16' would run size 16.
  ExpectError(
      "[[sweep]]\n\"env.size\" = [12]\n[[sweep]]\n\"env.size\" = [16]\n", 4, 1, "sweep.env.size",
      {"in two [[sweep]] tables", "x.toml:2:1", "x.toml:4:1", "vary in one [[sweep]] table"});
  // Tables in between, and the quoted and the dotted spelling of one key.
  ExpectError(
      "[[sweep]]\n\"reward.w_ally\" = [0.5, 1.0]\n[[sweep]]\n\"env.steps\" = [10]\n"
      "[[sweep]]\nreward.w_ally = [0.25]\n",
      6, 8, "sweep.reward.w_ally", {"x.toml:2:1", "x.toml:6:8"});
  // Twice in one table, once quoted and once dotted (TOML allows both).
  ExpectError("[[sweep]]\n\"env.size\" = [12, 14]\nenv.size = [16, 18]\n", 3, 5, "sweep.env.size",
              {"twice in one [[sweep]] table", "x.toml:2:1", "x.toml:3:5"});
  // Different keys in two tables are fine.
  CHECK(
      ParseSuite("[[sweep]]\n\"env.size\" = [12, 16]\n[[sweep]]\n\"env.steps\" = [10]\n", "x.toml")
          .cells.size() == 2);
}

TEST_CASE("every path component a suite makes fits a file name (255 bytes)", "[loader]") {
  const std::string n255(255, 'a');
  const std::string n300(300, 'b');
  // A name of its own: the error stands at the name and gives its length.
  ExpectError("[[sweep]]\n\"env.size\" = [30, 40]\nname = [\"ok\", \"" + n300 + "\"]\n", 3, 15,
              "sweep.name", {"cell name 'bbbb", "is 300 bytes", "at most 255 bytes"});
  ExpectError("[suite]\nname = \"" + n300 + "\"\n", 2, 8, "suite.name",
              {"suite name 'bbbb", "is 300 bytes", "at most 255 bytes"});
  // Bytes, not characters: 128 two-byte characters are 256 bytes.
  std::string wide;
  for (int i = 0; i < 128; ++i) wide += "\xc3\xa9";
  ExpectError("[suite]\nname = \"" + wide + "\"\n", 2, 8, "suite.name", {"is 256 bytes"});
  // A name made from the values: 17 axes of long values.
  std::string text;
  const std::vector<std::string> keys = {"env.size",
                                         "env.steps",
                                         "env.radius",
                                         "env.allies",
                                         "env.adversaries",
                                         "run.eval_episodes",
                                         "run.trace_eval",
                                         "network.conv1_channels",
                                         "network.conv2_channels",
                                         "network.hidden",
                                         "dqn.batch_size",
                                         "dqn.replay_capacity",
                                         "dqn.warmup",
                                         "dqn.update_every",
                                         "dqn.target_update",
                                         "reward.collect",
                                         "reward.w_ally"};
  for (const std::string& k : keys) {
    text +=
        "[[sweep]]\n\"" + k + "\" = [" + (k.rfind("reward.", 0) == 0 ? "1.125" : "1000") + "]\n";
  }
  const SuiteError e = ErrorOf(text);
  INFO(e.what());
  CHECK(e.key() == "sweep");
  CHECK(e.line() == 2 * static_cast<int>(keys.size()) - 1);
  CHECK_THAT(std::string(e.what()), Contains("cell name 'size=1000,steps=1000"));
  CHECK_THAT(std::string(e.what()),
             Contains("bytes; a results directory name is at most 255 bytes"));
  CHECK_THAT(std::string(e.what()), Contains("name = ["));
  // 255 bytes is fine, for a cell and for a suite.
  CHECK(ParseSuite("[[sweep]]\n\"env.size\" = [30]\nname = [\"" + n255 + "\"]\n", "x.toml")
            .cells[0]
            .name == n255);
  CHECK(ParseSuite("[suite]\nname = \"" + n255 + "\"\n", "x.toml").name == n255);
  // The suite name taken from the file's name, when [suite] does not give one.
  try {
    ParseSuite("[env]\nsize = 30\n", "dir/" + n300 + ".toml");
    FAIL("no error");
  } catch (const SuiteError& err) {
    CHECK_THAT(std::string(err.what()), Contains("suite name"));
    CHECK_THAT(std::string(err.what()), Contains("is 300 bytes"));
  }
}

TEST_CASE("a suite expands to at most 100000 runs (cells x seeds)", "[sweep]") {
  // 5 axes of 10 values: 100000 cells, each of two seeds.
  auto sweeps = [](const std::string& seeds) {
    std::string text = "[run]\nseeds = " + seeds + "\n";
    for (const char* k : {"env.size", "env.steps", "env.radius", "env.allies", "env.adversaries"}) {
      text += "[[sweep]]\n\"" + std::string(k) + "\" = [2, 3, 4, 5, 6, 7, 8, 9, 10, 11]\n";
    }
    return text;
  };
  ExpectError(sweeps("[0, 1]"), 2, 9, "run.seeds",
              {"100000 cells x 2 seeds = 200000 runs", "at most 100000 runs"});
  // A list of seeds longer than any suite may run is refused before it is expanded.
  std::string seeds = "[0";
  for (int i = 1; i <= 100000; ++i) seeds += ", " + std::to_string(i);
  seeds += "]";
  ExpectError("[run]\nseeds = " + seeds + "\n", 2, 9, "run.seeds",
              {"lists 100001 seeds", "at most 100000 runs"});
  // 100000 runs load: one cell of 100000 seeds.
  seeds = "[0";
  for (int i = 1; i < 100000; ++i) seeds += ", " + std::to_string(i);
  seeds += "]";
  CHECK(ParseSuite("[run]\nseeds = " + seeds + "\n", "x.toml").cells[0].config.run.seeds.size() ==
        100000);
}

TEST_CASE("an integer beyond 32 bits names the key's range", "[loader]") {
  ExpectError("[env]\nsteps = 9223372036854775807\n", 2, 9, "env.steps",
              {"value 9223372036854775807 is out of range", "must be 1 to 100000000"});
  ExpectError("[env]\nsize = -9223372036854775808\n", 2, 8, "env.size",
              {"value -9223372036854775808 is out of range", "must be 2 to 4096"});
  ExpectError("[[sweep]]\n\"run.lifetimes\" = [1, 4294967296]\n", 2, 23, "run.lifetimes",
              {"value 4294967296 is out of range", "must be 1 to 1000000"});
}

// The bad-suite corpus (tests/data/bad, which tests/cli_test.sh runs through the CLI): each
// file fails to load at its place, naming its key, with its hint.
TEST_CASE("a float that underflows is an error; -0.0 is 0.0", "[loader]") {
  ExpectError("[dqn]\nlearning_rate = 1e-400\n", 2, 17, "dqn.learning_rate", {"underflows to 0.0"});
  ExpectError("[dqn]\nlearning_rate = 0.5e-999\n", 2, 17, "dqn.learning_rate",
              {"underflows to 0.0"});
  CHECK(Parse("[dqn]\nlearning_rate = 0.0e-400\n").dqn.learning_rate == 0.0);
  // Two zeros of a sweep are one value: one cell name twice, or, named apart, one config
  // (the same resolved text, so the same sha: trained once and copied).
  CHECK_THROWS_WITH(ParseSuite("[[sweep]]\n\"mutation.sigma\" = [0.0, -0.0]\n", "x.toml"),
                    Contains("two cells are both named"));
  const Suite s =
      ParseSuite("[[sweep]]\n\"mutation.sigma\" = [0.0, -0.0]\nname = [\"a\", \"b\"]\n", "x.toml");
  REQUIRE(s.cells.size() == 2);
  CHECK(ResolvedToml(s.cells[0].config) == ResolvedToml(s.cells[1].config));
}

TEST_CASE("the bad-suite corpus fails with the expected messages", "[loader]") {
  struct Entry {
    std::string file, where, key, hint;
  };
  const std::vector<Entry> corpus = {
      {"unknown_key.toml", "3:1", "env.sise", "did you mean 'size'"},
      {"misspelt_table.toml", "1:2", "enviroment", "did you mean [env]"},
      {"wrong_table.toml", "3:1", "env.learning_rate", "belongs in [dqn]"},
      {"wrong_type.toml", "2:8", "env.size", "expected integer, got a string"},
      {"float_for_int.toml", "2:9", "env.steps", "expected integer, got a float"},
      {"out_of_range.toml", "3:11", "env.density", "out of range"},
      {"empty_seeds.toml", "2:9", "run.seeds", "must not be empty"},
      {"duplicate_seed.toml", "2:9", "run.seeds", "lists a seed twice"},
      {"bad_choice.toml", "2:12", "run.approach", "must be one of sharing|marl|centralised"},
      {"syntax_error.toml", "3:", "", "TOML syntax error"},
      {"top_level_key.toml", "1:1", "size", "belongs in [env]"},
      {"cell_name_path.toml", "4:18", "sweep.name",
       "cell name '..' cannot name a results directory"},
      {"cell_name_seed.toml", "4:18", "sweep.name",
       "cell name 'seed-0' must not have the form seed-<k>"},
      {"sweep_key_twice.toml", "5:1", "sweep.env.size",
       "in two [[sweep]] tables (tests/data/bad/sweep_key_twice.toml:3:1"},
      {"cell_name_too_long.toml", "4:9", "sweep.name",
       "is 300 bytes; a results directory name is at most 255 bytes"},
      {"too_many_runs.toml", "3:9", "run.seeds",
       "100000 cells x 2 seeds = 200000 runs; a suite expands to at most 100000 runs"},
      {"int_beyond_range.toml", "3:9", "env.steps",
       "value 9223372036854775807 is out of range: must be 1 to 100000000"},
      {"key_twice_in_a_sweep.toml", "3:", "", "a key or table defined twice"},
  };
  std::vector<std::string> listed;
  for (const Entry& entry : corpus) {
    listed.push_back(entry.file);
    const std::string path = "tests/data/bad/" + entry.file;
    INFO(path);
    REQUIRE(std::filesystem::exists(std::string(FORAGE_SOURCE_DIR) + "/" + path));
    // Relative to the source directory, as the CLI test runs it.
    const std::filesystem::path cwd = std::filesystem::current_path();
    std::filesystem::current_path(FORAGE_SOURCE_DIR);
    std::string what;
    try {
      LoadSuite(path);
    } catch (const SuiteError& e) {
      what = e.what();
    }
    std::filesystem::current_path(cwd);
    INFO("message: " << what);
    CHECK_THAT(what, Contains(path + ":" + entry.where));
    if (!entry.key.empty()) CHECK_THAT(what, Contains(" " + entry.key + ": "));
    CHECK_THAT(what, Contains(entry.hint));
  }
  for (const auto& f :
       std::filesystem::directory_iterator(std::string(FORAGE_SOURCE_DIR) + "/tests/data/bad")) {
    INFO(f.path());
    CHECK(std::find(listed.begin(), listed.end(), f.path().filename().string()) != listed.end());
  }
}

TEST_CASE("Overrides are set and checked by the loader", "[loader][select]") {
  const Config base = Parse("[env]\nsize = 30\nradius = 5\n[run]\nseeds = [4]\n");
  const Config c = WithOverrides(base, {{"env.size", "16"}, {"reward.w_ally", "0.25"}}, "o.toml");
  CHECK(c.world.env.size == 16);
  CHECK(c.world.reward.w_ally == 0.25);
  CHECK(c.world.env.radius == 5);  // the base's, not the default
  CHECK(c.run.seeds == IntList{4});
  for (const auto& [key, value, hint] :
       std::vector<std::tuple<std::string, std::string, std::string>>{
           {"env.sise", "3", "did you mean 'size'"},
           {"env.size", "-3", "out of range"},
           {"env.size", "\"big\"", "env.size"},
           {"size", "3", "table.key"}}) {
    try {
      WithOverrides(base, {{key, value}}, "o.toml");
      FAIL("no error for " << key << " = " << value);
    } catch (const SuiteError& e) {
      INFO(e.what());
      CHECK(e.file() == "o.toml");
      CHECK(e.line() == 0);  // the text is forage's, not the user's
      CHECK(e.key() == key);
      CHECK_THAT(e.what(), Contains(hint));
    }
  }
}

TEST_CASE("The world cell: named, or the first when every cell plays one world", "[select]") {
  const Suite one =
      ParseSuite("[env]\nsize = 20\n[[sweep]]\n\"dqn.learning_rate\" = [0.1, 0.2]\n", "one.toml");
  CHECK(&WorldCell(one, "") == &one.cells.front());
  CHECK(&WorldCell(one, one.cells.back().name) == &one.cells.back());
  const Suite two = ParseSuite("[[sweep]]\n\"env.size\" = [20, 30]\n", "two.toml");
  CHECK_THROWS_WITH(WorldCell(two, ""), Contains("play different worlds") && Contains("size=30"));
  CHECK_THROWS_WITH(WorldCell(two, "nope"),
                    Contains("no cell named 'nope'") && Contains("two.toml"));
}

TEST_CASE("run.plan: the plan file, found from the suite file's directory, and its sha256",
          "[loader][plan]") {
  TempDir dir("plan");
  const std::string plan_text = "alpha = 0.05\n";
  WriteText(dir / "study/plan.toml", plan_text);
  WriteText(dir / "study/suite.toml",
            "[run]\nplan = \"plan.toml\"\nseeds = [0, 1]\n[[sweep]]\n\"env.size\" = [14, 16]\n");
  const Suite s = LoadSuite(dir / "study/suite.toml");
  CHECK(s.plan_sha256 == Sha256Hex(plan_text));
  CHECK(s.plan_file == dir / "study/plan.toml");
  REQUIRE(s.cells.size() == 2);
  for (const Cell& c : s.cells) CHECK(c.config.run.plan == "plan.toml");  // as written
  // Output only, and never in the recorded config: config.toml and config_sha256's text
  // are those of the same suite without a plan.
  Config bare = s.cells[0].config;
  bare.run.plan.clear();
  CHECK(ResolvedToml(s.cells[0].config, 0) == ResolvedToml(bare, 0));
  CHECK(ResolvedToml(s.cells[0].config, 0, true) == ResolvedToml(bare, 0, true));
  CHECK(ResolvedToml(s.cells[0].config).find("plan") == std::string::npos);

  // An absolute path is taken as it is; no plan, or "", is no plan.
  WriteText(dir / "elsewhere.toml", "[run]\nplan = \"" + (dir / "study/plan.toml") + "\"\n");
  CHECK(LoadSuite(dir / "elsewhere.toml").plan_sha256 == Sha256Hex(plan_text));
  CHECK(ParseSuite("[run]\nplan = \"\"\n", dir / "x.toml").plan_sha256.empty());
  CHECK(ParseSuite("[run]\nseeds = [0]\n", dir / "x.toml").plan_sha256.empty());
}

TEST_CASE("run.plan: a missing plan, a directory, another type or a sweep axis is an error",
          "[loader][plan]") {
  TempDir dir("plan-errors");
  const std::string suite = dir / "s.toml";
  auto error_of = [&](const std::string& text) -> SuiteError {
    try {
      ParseSuite(text, suite);
    } catch (const SuiteError& e) {
      return e;
    }
    FAIL("no SuiteError for:\n" << text);
    throw std::logic_error("unreachable");
  };
  const SuiteError missing = error_of("[run]\nseeds = [0]\nplan = \"no-plan.toml\"\n");
  CHECK(missing.line() == 3);
  CHECK(missing.column() == 8);
  CHECK(missing.key() == "run.plan");
  CHECK_THAT(missing.what(), Contains(suite + ":3:8: run.plan: "));
  CHECK_THAT(missing.what(), Contains(dir / "no-plan.toml"));
  CHECK_THAT(missing.what(), Contains("does not exist"));
  std::filesystem::create_directories(dir / "plan.d");
  CHECK_THAT(error_of("[run]\nplan = \"plan.d\"\n").what(), Contains("is a directory"));
  CHECK_THAT(error_of("[run]\nplan = \"/dev/null\"\n").what(), Contains("not a regular file"));
  CHECK_THAT(error_of("[run]\nplan = 3\n").what(), Contains("expected string, got an integer"));
  const SuiteError swept = error_of("[[sweep]]\n\"run.plan\" = [\"a.toml\", \"b.toml\"]\n");
  CHECK(swept.key() == "sweep.run.plan");
  CHECK_THAT(swept.what(), Contains("not a sweep axis"));
}

TEST_CASE("Overrides keep the base's plan without looking for it again", "[select][plan]") {
  TempDir dir("plan-overrides");
  WriteText(dir / "study/plan.toml", "x = 1\n");
  WriteText(dir / "study/suite.toml", "[run]\nplan = \"plan.toml\"\n");
  const Config base = LoadSuite(dir / "study/suite.toml").cells[0].config;
  const Config c = WithOverrides(base, {{"env.size", "16"}}, "o.toml");
  CHECK(c.run.plan == "plan.toml");
  CHECK(c.world.env.size == 16);
}
