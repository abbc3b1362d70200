// `forage simulate`: the trace files' format, reproducibility, and their consistency with
// the rules of the world (moves, collection, reward formula).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/types.h"
#include "core/files.h"
#include "sim/simulate.h"
#include "config/config.h"
#include "suite/loader.h"
#include "support/test_files.h"

using namespace forage;
using namespace forage::testing;
namespace fs = std::filesystem;

namespace {

struct Row {
  int episode, step, agent;
  std::string role;
  int x, y;
  std::string action;
  int collected;
  double r_c, r_e, r_a, reward;
};

std::vector<Row> ReadTrace(const std::string& path, std::string* header) {
  const auto lines = Lines(ReadText(path));
  REQUIRE(!lines.empty());
  *header = lines[0];
  std::vector<Row> rows;
  for (size_t i = 1; i < lines.size(); ++i) {
    const auto f = Split(lines[i]);
    INFO("line " << i + 1 << ": " << lines[i]);
    REQUIRE(f.size() == 12);
    rows.push_back(Row{std::stoi(f[0]), std::stoi(f[1]), std::stoi(f[2]), f[3], std::stoi(f[4]),
                       std::stoi(f[5]), f[6], std::stoi(f[7]), std::stod(f[8]), std::stod(f[9]),
                       std::stod(f[10]), std::stod(f[11])});
  }
  return rows;
}

// episode -> resource cells at reset.
std::map<int, std::set<std::pair<int, int>>> ReadResources(const std::string& path,
                                                           std::string* header) {
  const auto lines = Lines(ReadText(path));
  REQUIRE(!lines.empty());
  *header = lines[0];
  std::map<int, std::set<std::pair<int, int>>> out;
  for (size_t i = 1; i < lines.size(); ++i) {
    const auto f = Split(lines[i]);
    REQUIRE(f.size() == 3);
    const bool fresh = out[std::stoi(f[0])].insert({std::stoi(f[1]), std::stoi(f[2])}).second;
    CHECK(fresh);  // each cell listed once
  }
  return out;
}

Config SmallConfig() {
  Config c;
  c.world.env.size = 7;
  c.world.env.steps = 12;
  c.world.env.radius = 2;
  c.world.env.allies = 2;
  c.world.env.adversaries = 2;
  c.world.env.density = 0.3;
  c.world.env.spawn_sigma = 1.5;
  c.world.reward.collect = 2.0;
  c.world.reward.w_adversary = 0.25;
  c.world.reward.w_ally = 0.75;
  return c;
}

void Run(const Config& config, const std::string& dir, std::uint64_t seed, int episodes = 3,
         TeamPolicy policy = TeamPolicy::kGreedy) {
  SimulateOptions o;
  o.episodes = episodes;
  o.seed = seed;
  o.team_policy = policy;
  o.trace_dir = dir;
  Simulate(config, o);
}

constexpr const char* kTraceHeader = "episode,step,agent,role,x,y,action,collected,r_c,r_e,r_a,reward";

}  // namespace

TEST_CASE("Simulate writes the three files in the documented format", "[simulate]") {
  TempDir tmp("simulate-test");
  const Config config = SmallConfig();
  const std::string dir = tmp / "nested/trace";  // parents are created
  Run(config, dir, 4);
  REQUIRE(fs::exists(dir + "/trace.csv"));
  REQUIRE(fs::exists(dir + "/resources.csv"));
  REQUIRE(fs::exists(dir + "/config.toml"));
  // Nothing half-written is left behind.
  for (const auto& e : fs::directory_iterator(dir)) {
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  }

  std::string header;
  const std::vector<Row> rows = ReadTrace(dir + "/trace.csv", &header);
  CHECK(header == kTraceHeader);
  std::string res_header;
  ReadResources(dir + "/resources.csv", &res_header);
  CHECK(res_header == "episode,x,y");

  // 3 episodes x (1 + 12 steps) x 5 agents, in episode, step, agent order.
  const int agents = 5, steps = 12;
  REQUIRE(rows.size() == static_cast<size_t>(3 * (steps + 1) * agents));
  size_t i = 0;
  for (int ep = 0; ep < 3; ++ep) {
    for (int t = 0; t <= steps; ++t) {
      for (int id = 0; id < agents; ++id, ++i) {
        const Row& r = rows[i];
        INFO("row " << i);
        CHECK(r.episode == ep);
        CHECK(r.step == t);
        CHECK(r.agent == id);
        CHECK(r.role == (id == 0 ? "leader" : id <= 2 ? "ally" : "adversary"));
        CHECK(r.x >= 0);
        CHECK(r.x < 7);
        CHECK(r.y >= 0);
        CHECK(r.y < 7);
        if (t == 0) {
          CHECK(r.action == "none");
          CHECK(r.collected == 0);
          CHECK(r.reward == 0.0);
        } else {
          CHECK((r.action == "up" || r.action == "down" || r.action == "left" ||
                 r.action == "right"));
        }
      }
    }
  }
  // The leader starts at the centre in the first episode.
  CHECK(rows[0].x == 3);
  CHECK(rows[0].y == 3);

  // config.toml is a suite that reruns this run.
  const Suite s = ParseSuite(ReadText(dir + "/config.toml"), dir + "/config.toml");
  const Config& back = s.cells[0].config;
  CHECK(back.run.seeds == IntList{4});
  CHECK(back.world.env.size == 7);
  CHECK(back.world.env.steps == 12);
  CHECK(back.world.env.spawn_sigma == 1.5);
  CHECK(back.world.reward.w_ally == 0.75);
  Config expected = config;
  expected.run.seeds = {4};
  for (const ParamSpec& p : AllParams()) {
    INFO(p.path());
    CHECK(p.get(back) == p.get(expected));
  }
}

TEST_CASE("Simulate follows the rules of the world", "[simulate]") {
  TempDir tmp("simulate-test");
  const Config config = SmallConfig();
  const double rc = 2.0, we = 0.25, wa = 0.75, d_max = 12.0;
  const int agents = 5;
  for (TeamPolicy policy : {TeamPolicy::kGreedy, TeamPolicy::kRandom}) {
    for (std::uint64_t seed : {1, 2, 3}) {
      const std::string dir = tmp / ("s" + std::to_string(seed) +
                                     (policy == TeamPolicy::kGreedy ? "g" : "r"));
      Run(config, dir, seed, 4, policy);
      std::string header;
      const std::vector<Row> rows = ReadTrace(dir + "/trace.csv", &header);
      auto resources = ReadResources(dir + "/resources.csv", &header);
      REQUIRE(rows.size() == static_cast<size_t>(4 * 13 * agents));

      int total_collected = 0;
      for (int ep = 0; ep < 4; ++ep) {
        std::set<std::pair<int, int>> left = resources[ep];
        const size_t at_reset = left.size();
        int collected = 0;
        const Row* prev = &rows[ep * 13 * agents];
        // No resource under any agent at reset.
        for (int id = 0; id < agents; ++id) CHECK(left.count({prev[id].x, prev[id].y}) == 0);
        for (int t = 1; t <= 12; ++t) {
          const Row* cur = &rows[(ep * 13 + t) * agents];
          // Moves: one cell in the named direction, or none at a wall.
          for (int id = 0; id < agents; ++id) {
            int dx = 0, dy = 0;
            if (cur[id].action == "up") dy = -1;
            if (cur[id].action == "down") dy = 1;
            if (cur[id].action == "left") dx = -1;
            if (cur[id].action == "right") dx = 1;
            int ex = prev[id].x + dx, ey = prev[id].y + dy;
            if (ex < 0 || ey < 0 || ex >= 7 || ey >= 7) ex = prev[id].x, ey = prev[id].y;
            INFO("episode " << ep << " step " << t << " agent " << id);
            CHECK(cur[id].x == ex);
            CHECK(cur[id].y == ey);
            CHECK(std::abs(cur[id].x - prev[id].x) + std::abs(cur[id].y - prev[id].y) <= 1);
          }
          // Collection: every still-present resource cell with an agent on it is collected
          // by exactly one of them; no other row collects.
          std::map<std::pair<int, int>, int> winners;
          for (int id = 0; id < agents; ++id) {
            if (cur[id].collected) ++winners[{cur[id].x, cur[id].y}];
          }
          for (int id = 0; id < agents; ++id) {
            const std::pair<int, int> cell{cur[id].x, cur[id].y};
            INFO("episode " << ep << " step " << t << " agent " << id);
            if (left.count(cell)) {
              CHECK(winners.count(cell) == 1);
              if (winners.count(cell)) CHECK(winners.at(cell) == 1);
            } else {
              CHECK(cur[id].collected == 0);
            }
          }
          for (const auto& [cell, n] : winners) {
            CHECK(left.erase(cell) == 1);
            collected += n;
          }
          // Rewards: the formula with the positions after the step's moves.
          for (int id = 0; id < agents; ++id) {
            const Row& r = cur[id];
            INFO("episode " << ep << " step " << t << " agent " << id);
            CHECK(r.reward == Approx(r.r_c + r.r_e + r.r_a).margin(1e-8));
            if (!r.collected || r.role == "adversary") {
              CHECK(r.r_c == 0.0);
              CHECK(r.r_e == 0.0);
              CHECK(r.r_a == 0.0);
              continue;
            }
            double re = 0, ra = 0;
            for (int other = 0; other < agents; ++other) {
              if (other == id) continue;
              const double d = std::abs(cur[other].x - r.x) + std::abs(cur[other].y - r.y);
              if (cur[other].role == "adversary") re += 1 - d / d_max;
              else ra += d / d_max;
            }
            CHECK(r.r_c == Approx(rc));
            CHECK(r.r_e == Approx(rc * we * re).margin(1e-8));
            CHECK(r.r_a == Approx(rc * wa * ra).margin(1e-8));
          }
          prev = cur;
        }
        CHECK(collected <= static_cast<int>(at_reset));
        CHECK(collected == static_cast<int>(at_reset - left.size()));
        total_collected += collected;
      }
      CHECK(total_collected > 0);  // the checks above were exercised
    }
  }
}

TEST_CASE("Simulate is reproducible", "[simulate]") {
  TempDir tmp("simulate-test");
  const Config config = SmallConfig();
  Run(config, tmp / "a", 7);
  Run(config, tmp / "b", 7);
  Run(config, tmp / "c", 8);
  Run(config, tmp / "d", 7, 3, TeamPolicy::kRandom);
  for (const char* f : {"trace.csv", "resources.csv", "config.toml"}) {
    INFO(f);
    CHECK(ReadText(tmp / ("a/" + std::string(f))) == ReadText(tmp / ("b/" + std::string(f))));
  }
  CHECK(ReadText(tmp / "a/trace.csv") != ReadText(tmp / "c/trace.csv"));
  CHECK(ReadText(tmp / "a/resources.csv") != ReadText(tmp / "c/resources.csv"));
  CHECK(ReadText(tmp / "a/config.toml") != ReadText(tmp / "c/config.toml"));  // the seed
  CHECK(ReadText(tmp / "a/trace.csv") != ReadText(tmp / "d/trace.csv"));
  // Resets draw only from the world's own streams, so the resources at reset do not
  // depend on the team's policy.
  CHECK(ReadText(tmp / "a/resources.csv") == ReadText(tmp / "d/resources.csv"));

  SECTION("rerunning into the same directory replaces the files") {
    Run(config, tmp / "a", 8);
    CHECK(ReadText(tmp / "a/trace.csv") == ReadText(tmp / "c/trace.csv"));
  }
}

TEST_CASE("Simulate reports an unwritable trace directory", "[simulate]") {
  TempDir tmp("simulate-test");
  WriteText(tmp / "file", "x");
  SimulateOptions o;
  o.trace_dir = tmp / "file/sub";
  try {
    Simulate(SmallConfig(), o);
    FAIL("no OutputError");
  } catch (const OutputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Matchers::Contains(o.trace_dir));
  }
}
