// The memory estimate of a run: the replay memory is never larger than what the run can
// store, and each term is what the config says (hand-computed for a small world).
#include <catch2/catch.hpp>

#include "learn/cost_model.h"
#include "config/config.h"

namespace forage {
namespace {

TEST_CASE("memory estimate: replay capped at the run's transitions, terms by hand") {
  Config c;  // paper sizes: radius 10 (window 21), 200 steps
  c.run.lifetimes = 1;
  c.run.episodes_per_lifetime = 2;
  c.run.total_episodes = 2;
  c.dqn.replay_capacity = 100000000;
  CHECK(ReplaySlots(c) == 2 * 200);  // 400 transitions can ever be stored
  c.run.approach = "marl";
  const MemoryEstimate m = EstimatePeakMemory(c);
  const std::int64_t slot = 2 * 3 * 21 * 21 * 4 + 12;  // obs + next obs, action, reward
  CHECK(m.replay == 5 * 400 * slot);  // five learners
  CHECK(m.grid == 100 * 100 * (16 + 10));  // the grid, and a visit map per agent
  c.dqn.replay_capacity = 100;
  CHECK(ReplaySlots(c) == 100);
  CHECK(EstimatePeakMemory(c).replay == 5 * 100 * slot);
}

TEST_CASE("memory estimate: a huge team is counted in networks") {
  Config c;
  c.world.env.allies = 10000;
  CHECK(EstimatePeakMemory(c).networks > (20ll << 30));  // 10000 copies of 415,332 floats, twice
  CHECK(FormatBytes(3ll << 30) == "3.0 GB");
  CHECK(FormatBytes(5ll << 20) == "5 MB");
}

}  // namespace
}  // namespace forage

TEST_CASE("calibration: expected seconds are the floor's parts times the CPU's factors") {
  const forage::Calibration cal = forage::ParseCalibration(
      R"({"format": "forage-calibration-1", "fitted_from": "3 runs", "cpus": {
            "CPU A": {"marl": {"train": 2.0, "eval": 0.5, "runs": 2},
                      "sharing": {"train": 4.0, "eval": 1.5, "runs": 1}},
            "CPU B": {"marl": {"train": 3.0, "eval": 1.0, "runs": 1}}}})",
      "cal.json");
  forage::Config c;
  c.run.approach = "marl";
  c.run.eval_episodes = 20;
  const forage::RunEstimate floor = forage::EstimateRunParts(c);
  REQUIRE(floor.train_s > 0);
  REQUIRE(floor.eval_s > 0);
  CHECK(forage::ExpectedRunSeconds(c, cal, "CPU A") ==
        Approx(2.0 * floor.train_s + 0.5 * floor.eval_s));
  std::string note;
  // An approach the CPU lacks: the mean of its others; a CPU the file lacks: the mean of the
  // CPUs' factors for the approach. Both say so.
  c.run.approach = "centralised";
  const forage::RunEstimate central = forage::EstimateRunParts(c);
  CHECK(forage::ExpectedRunSeconds(c, cal, "CPU A", &note) ==
        Approx(3.0 * central.train_s + 1.0 * central.eval_s));
  CHECK_THAT(note, Catch::Contains("no calibration of centralised on CPU A"));
  c.run.approach = "marl";
  note.clear();
  CHECK(forage::ExpectedRunSeconds(c, cal, "CPU C", &note) ==
        Approx(2.5 * floor.train_s + 0.75 * floor.eval_s));
  CHECK_THAT(note, Catch::Contains("no calibration for CPU 'CPU C'"));
  // No file: the floor itself.
  CHECK(forage::ExpectedRunSeconds(c, forage::Calibration{}, "CPU A") == Approx(floor.total()));
  CHECK_THAT(cal.source, Catch::Contains("cal.json (3 runs)"));
}

TEST_CASE("calibration: a damaged file is refused, naming the key") {
  auto parse = [](const std::string& text) { return forage::ParseCalibration(text, "cal.json"); };
  CHECK_THROWS_WITH(parse("{"), Catch::Contains("cal.json: not valid JSON"));
  CHECK_THROWS_WITH(parse(R"({"format": "x", "cpus": {}})"), Catch::Contains("format"));
  CHECK_THROWS_WITH(parse(R"({"format": "forage-calibration-1"})"), Catch::Contains("cpus"));
  CHECK_THROWS_WITH(
      parse(R"({"format": "forage-calibration-1", "cpus": {"A": {"marl": {"train": 1}}}})"),
      Catch::Contains("cpus.A.marl.eval: missing"));
  CHECK_THROWS_WITH(
      parse(R"({"format": "forage-calibration-1", "cpus": {"A": {"marl": {"train": -1, "eval": 1}}}})"),
      Catch::Contains("cpus.A.marl.train: not a factor"));
  CHECK_THROWS_WITH(
      parse(R"({"format": "forage-calibration-1", "cpus": {"A": {"marl": {"train": 1e999, "eval": 1}}}})"),
      Catch::Contains("not valid JSON"));
  CHECK_NOTHROW(parse(R"({"format": "forage-calibration-1", "cpus": {}})"));
}

TEST_CASE("calibration: the committed file parses") {
  CHECK_NOTHROW(forage::LoadCalibration());
  CHECK_THAT(forage::LoadCalibration().source, Catch::Contains("calibration.json"));
}
