// The world's rules on small hand-drawn grids: moves and borders, collection and
// contests, the reward formula, observations, spawning, and determinism.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "agents/scripted.h"
#include "core/random.h"
#include "core/types.h"
#include "env/world.h"

using namespace forage;

namespace {

WorldConfig Cfg(int size, int allies, int adversaries, int radius = 2) {
  WorldConfig c;
  c.env.size = size;
  c.env.allies = allies;
  c.env.adversaries = adversaries;
  c.env.radius = radius;
  c.env.density = 0.1;
  c.env.spawn_sigma = -1;
  c.env.steps = 10;
  return c;
}

// One step with the given actions (one per agent id).
std::vector<StepOutcome> Step(World& w, const std::vector<Action>& actions, Stream& contest) {
  std::vector<StepOutcome> out(w.num_agents());
  w.Step(actions, contest, out);
  return out;
}

std::vector<StepOutcome> Step(World& w, const std::vector<Action>& actions) {
  Stream contest(0, "test/contest");
  return Step(w, actions, contest);
}

int CountResources(const World& w) {
  int n = 0;
  for (int y = 0; y < w.size(); ++y)
    for (int x = 0; x < w.size(); ++x) n += w.resource({x, y});
  return n;
}

void CheckNothing(const StepOutcome& o) {
  CHECK_FALSE(o.collected);
  CHECK(o.r_c == 0.0);
  CHECK(o.r_e == 0.0);
  CHECK(o.r_a == 0.0);
}

constexpr Action U = Action::kUp, D = Action::kDown, L = Action::kLeft, R = Action::kRight;

}  // namespace

TEST_CASE("Agent ids and roles", "[world]") {
  World w(Cfg(5, 3, 2));
  REQUIRE(w.num_agents() == 6);
  CHECK(w.num_allies() == 3);
  CHECK(w.first_adversary() == 4);
  CHECK(w.role(0) == Role::kLeader);
  CHECK(w.role(1) == Role::kAlly);
  CHECK(w.role(3) == Role::kAlly);
  CHECK(w.role(4) == Role::kAdversary);
  CHECK(w.role(5) == Role::kAdversary);
  CHECK(w.team() == std::vector<AgentId>{0, 1, 2, 3});
  CHECK(w.centre() == Pos{2, 2});
  CHECK(w.observation_size() == 3 * 5 * 5);
}

TEST_CASE("Moves: up is y-1, down y+1, left x-1, right x+1", "[world]") {
  World w(Cfg(5, 0, 0));
  w.ClearResources();
  const std::vector<std::pair<Action, Pos>> cases = {
      {U, {2, 1}}, {D, {2, 3}}, {L, {1, 2}}, {R, {3, 2}}};
  for (const auto& [a, expected] : cases) {
    w.SetPosition(0, {2, 2});
    Step(w, {a});
    INFO("action " << ActionName(a));
    CHECK(w.position(0) == expected);
  }
}

TEST_CASE("Hard borders: a move off the grid leaves the agent in place", "[world]") {
  World w(Cfg(5, 0, 0));
  w.ClearResources();
  struct Case {
    Pos from;
    Action a;
    Pos to;
  };
  const std::vector<Case> cases = {
      // corners
      {{0, 0}, U, {0, 0}}, {{0, 0}, L, {0, 0}}, {{0, 0}, D, {0, 1}}, {{0, 0}, R, {1, 0}},
      {{4, 0}, U, {4, 0}}, {{4, 0}, R, {4, 0}}, {{4, 0}, L, {3, 0}}, {{4, 0}, D, {4, 1}},
      {{0, 4}, D, {0, 4}}, {{0, 4}, L, {0, 4}}, {{0, 4}, U, {0, 3}}, {{0, 4}, R, {1, 4}},
      {{4, 4}, D, {4, 4}}, {{4, 4}, R, {4, 4}}, {{4, 4}, U, {4, 3}}, {{4, 4}, L, {3, 4}},
      // edges
      {{2, 0}, U, {2, 0}}, {{2, 0}, D, {2, 1}},
      {{2, 4}, D, {2, 4}}, {{2, 4}, U, {2, 3}},
      {{0, 2}, L, {0, 2}}, {{0, 2}, R, {1, 2}},
      {{4, 2}, R, {4, 2}}, {{4, 2}, L, {3, 2}},
  };
  for (const Case& c : cases) {
    w.SetPosition(0, c.from);
    Step(w, {c.a});
    INFO("from (" << c.from.x << "," << c.from.y << ") " << ActionName(c.a));
    CHECK(w.position(0) == c.to);
  }
  // Pushing into a wall repeatedly never leaves the grid.
  w.SetPosition(0, {0, 0});
  for (int i = 0; i < 10; ++i) Step(w, {L});
  CHECK(w.position(0) == Pos{0, 0});
  for (int i = 0; i < 10; ++i) Step(w, {R});
  CHECK(w.position(0) == Pos{4, 0});
}

TEST_CASE("Agents may share a cell", "[world]") {
  World w(Cfg(5, 1, 1));
  w.ClearResources();
  w.SetPosition(0, {1, 2});
  w.SetPosition(1, {3, 2});
  w.SetPosition(2, {2, 1});
  const auto out = Step(w, {R, L, D});
  CHECK(w.position(0) == Pos{2, 2});
  CHECK(w.position(1) == Pos{2, 2});
  CHECK(w.position(2) == Pos{2, 2});
  for (const auto& o : out) CheckNothing(o);
}

TEST_CASE("A single agent on a resource collects it", "[world]") {
  WorldConfig cfg = Cfg(5, 0, 0);
  cfg.reward.collect = 3.0;
  World w(cfg);
  w.ClearResources();
  w.SetResource({2, 2}, true);
  w.SetResource({4, 4}, true);
  REQUIRE(w.resources_left() == 2);
  w.SetPosition(0, {1, 2});
  const auto out = Step(w, {R});
  CHECK(out[0].collected);
  CHECK(out[0].r_c == 3.0);
  CHECK(out[0].r_e == 0.0);  // no adversaries
  CHECK(out[0].r_a == 0.0);  // no other team agent
  CHECK(out[0].reward() == 3.0);
  CHECK_FALSE(w.resource({2, 2}));
  CHECK(w.resource({4, 4}));
  CHECK(w.resources_left() == 1);
  CHECK(CountResources(w) == 1);

  // Nothing regrows; standing on the emptied cell collects nothing.
  const auto again = Step(w, {U});
  CheckNothing(again[0]);
  const auto back = Step(w, {D});
  CHECK(w.position(0) == Pos{2, 2});
  CheckNothing(back[0]);
  CHECK(w.resources_left() == 1);
}

TEST_CASE("Moving off a resource does not collect it", "[world]") {
  World w(Cfg(5, 0, 0));
  w.ClearResources();
  w.SetResource({2, 2}, true);
  w.SetPosition(0, {2, 2});
  const auto out = Step(w, {L});
  CheckNothing(out[0]);
  CHECK(w.resource({2, 2}));
  CHECK(w.resources_left() == 1);
}

TEST_CASE("SetResource and ClearResources keep the count", "[world]") {
  World w(Cfg(5, 0, 0));
  w.ClearResources();
  CHECK(w.resources_left() == 0);
  w.SetResource({0, 0}, true);
  w.SetResource({0, 0}, true);  // already there: no double count
  w.SetResource({1, 0}, true);
  CHECK(w.resources_left() == 2);
  w.SetResource({3, 3}, false);  // absent: no change
  CHECK(w.resources_left() == 2);
  w.SetResource({0, 0}, false);
  CHECK(w.resources_left() == 1);
  CHECK(CountResources(w) == 1);
  w.ClearResources();
  CHECK(w.resources_left() == 0);
  CHECK(CountResources(w) == 0);
}

TEST_CASE("Contest: two agents reaching one resource, exactly one collects", "[world]") {
  World w(Cfg(5, 0, 1));  // leader 0, adversary 1
  int leader_wins = 0, adversary_wins = 0;
  constexpr int kSeeds = 200;
  for (int seed = 0; seed < kSeeds; ++seed) {
    w.ClearResources();
    w.SetResource({2, 2}, true);
    w.SetPosition(0, {1, 2});
    w.SetPosition(1, {3, 2});
    Stream contest(seed, "contest");
    const auto out = Step(w, {R, L}, contest);
    REQUIRE(w.position(0) == Pos{2, 2});
    REQUIRE(w.position(1) == Pos{2, 2});
    CHECK(out[0].collected != out[1].collected);
    CHECK_FALSE(w.resource({2, 2}));
    CHECK(w.resources_left() == 0);
    if (out[0].collected) {
      ++leader_wins;
      // The adversary stands on the same cell: d = 0, so Re = 1.
      CHECK(out[0].r_c == 1.0);
      CHECK(out[0].r_e == Approx(0.5));
      CHECK(out[0].r_a == 0.0);
      CheckNothing(out[1]);
    } else {
      ++adversary_wins;
      CheckNothing(out[0]);
      CHECK(out[1].reward() == 0.0);
    }
  }
  CHECK(leader_wins + adversary_wins == kSeeds);
  // Each wins about half the time (binomial sd about 7).
  CHECK(leader_wins > 60);
  CHECK(adversary_wins > 60);
}

TEST_CASE("Contest among three: one winner, each agent wins sometimes", "[world]") {
  World w(Cfg(5, 1, 1));  // leader 0, ally 1, adversary 2
  std::vector<int> wins(3, 0);
  constexpr int kSeeds = 300;
  for (int seed = 0; seed < kSeeds; ++seed) {
    w.ClearResources();
    w.SetResource({2, 2}, true);
    w.SetResource({4, 4}, true);  // untouched
    w.SetPosition(0, {1, 2});
    w.SetPosition(1, {3, 2});
    w.SetPosition(2, {2, 1});
    Stream contest(seed, "contest3");
    const auto out = Step(w, {R, L, D}, contest);
    int winners = 0;
    for (int id = 0; id < 3; ++id) {
      if (out[id].collected) {
        ++winners;
        ++wins[id];
      }
    }
    CHECK(winners == 1);
    CHECK(w.resources_left() == 1);
    CHECK(w.resource({4, 4}));
  }
  for (int id = 0; id < 3; ++id) {
    INFO("agent " << id);
    CHECK(wins[id] > 60);  // expected 100, sd about 8
  }
}

TEST_CASE("Two agents on two different resources both collect", "[world]") {
  World w(Cfg(5, 1, 0));
  w.ClearResources();
  w.SetResource({1, 1}, true);
  w.SetResource({3, 3}, true);
  w.SetPosition(0, {1, 0});
  w.SetPosition(1, {3, 4});
  const auto out = Step(w, {D, U});
  CHECK(out[0].collected);
  CHECK(out[1].collected);
  CHECK(w.resources_left() == 0);
}

TEST_CASE("An adversary collecting gets no reward parts", "[world]") {
  World w(Cfg(5, 0, 1));
  w.ClearResources();
  w.SetResource({2, 1}, true);
  w.SetPosition(0, {4, 4});
  w.SetPosition(1, {1, 1});
  const auto out = Step(w, {D, R});
  CHECK(w.position(1) == Pos{2, 1});
  CHECK(out[1].collected);
  CHECK(out[1].r_c == 0.0);
  CHECK(out[1].r_e == 0.0);
  CHECK(out[1].r_a == 0.0);
  CHECK(out[1].reward() == 0.0);
  CheckNothing(out[0]);
  CHECK_FALSE(w.resource({2, 1}));
}

TEST_CASE("Reward by hand, positions after the step's moves", "[world][reward]") {
  // 7x7: D = 12. Rc = 2, we = 0.25, wa = 0.75 so that the two weights cannot be swapped.
  WorldConfig cfg = Cfg(7, 2, 2);
  cfg.reward.collect = 2.0;
  cfg.reward.w_adversary = 0.25;
  cfg.reward.w_ally = 0.75;
  World w(cfg);
  REQUIRE(cfg.env.max_distance() == 12);
  w.ClearResources();
  w.SetResource({1, 0}, true);
  // ids: 0 leader, 1-2 allies, 3-4 adversaries.
  w.SetPosition(0, {0, 0});  // right -> (1,0), collects
  w.SetPosition(2, {3, 4});  // up    -> (3,3)
  w.SetPosition(3, {1, 5});  // left  -> (0,5)
  w.SetPosition(4, {6, 0});  // right -> (6,0), wall

  SECTION("the leader collects") {
    w.SetPosition(1, {6, 6});  // down -> (6,6), wall
    const auto out = Step(w, {R, D, U, L, R});
    REQUIRE(w.position(0) == Pos{1, 0});
    REQUIRE(w.position(1) == Pos{6, 6});
    REQUIRE(w.position(2) == Pos{3, 3});
    REQUIRE(w.position(3) == Pos{0, 5});
    REQUIRE(w.position(4) == Pos{6, 0});
    REQUIRE(out[0].collected);
    // allies at d = 11 and 5: Ra = 16/12; adversaries at d = 6 and 5: Re = 6/12 + 7/12.
    CHECK(out[0].r_c == Approx(2.0));
    CHECK(out[0].r_a == Approx(2.0 * 0.75 * 16.0 / 12.0));
    CHECK(out[0].r_e == Approx(2.0 * 0.25 * 13.0 / 12.0));
    CHECK(out[0].reward() == Approx(2.0 + 2.0 + 13.0 / 24.0));
    for (int id = 1; id < 5; ++id) CheckNothing(out[id]);
    // The same from the public helper, after the fact.
    const StepOutcome again = w.CollectReward(0);
    CHECK(again.r_a == Approx(out[0].r_a));
    CHECK(again.r_e == Approx(out[0].r_e));
  }

  SECTION("an ally and the leader collect in the same step") {
    w.SetPosition(1, {5, 6});  // right -> (6,6), collects
    w.SetResource({6, 6}, true);
    const auto out = Step(w, {R, R, U, L, R});
    REQUIRE(w.position(1) == Pos{6, 6});
    REQUIRE(out[0].collected);
    REQUIRE(out[1].collected);
    CHECK(out[0].r_a == Approx(2.0));
    CHECK(out[0].r_e == Approx(13.0 / 24.0));
    // Ally at (6,6): the leader (1,0) at d = 11, the other ally (3,3) at d = 6 -> Ra = 17/12;
    // adversaries (0,5) at d = 7 and (6,0) at d = 6 -> Re = 5/12 + 6/12.
    CHECK(out[1].r_c == Approx(2.0));
    CHECK(out[1].r_a == Approx(1.5 * 17.0 / 12.0));
    CHECK(out[1].r_e == Approx(0.5 * 11.0 / 12.0));
    CheckNothing(out[2]);
    CheckNothing(out[3]);
    CheckNothing(out[4]);
    CHECK(w.resources_left() == 0);
  }
}

TEST_CASE("CollectReward at the extremes of distance", "[world][reward]") {
  // 5x5: D = 8, default weights Rc = 1, we = wa = 0.5.
  World w(Cfg(5, 1, 1));
  SECTION("others at the opposite corner: Ra = 1, Re = 0") {
    w.SetPosition(0, {0, 0});
    w.SetPosition(1, {4, 4});
    w.SetPosition(2, {4, 4});
    const StepOutcome o = w.CollectReward(0);
    CHECK(o.collected);
    CHECK(o.r_c == 1.0);
    CHECK(o.r_a == Approx(0.5));
    CHECK(o.r_e == Approx(0.0).margin(1e-12));
  }
  SECTION("others on the same cell: Ra = 0, Re = 1") {
    w.SetPosition(0, {3, 1});
    w.SetPosition(1, {3, 1});
    w.SetPosition(2, {3, 1});
    const StepOutcome o = w.CollectReward(0);
    CHECK(o.r_a == 0.0);
    CHECK(o.r_e == Approx(0.5));
  }
  SECTION("a mid placement") {
    w.SetPosition(0, {2, 2});
    w.SetPosition(1, {0, 0});  // d = 4
    w.SetPosition(2, {2, 3});  // d = 1
    const StepOutcome o = w.CollectReward(0);
    CHECK(o.r_a == Approx(0.5 * 4.0 / 8.0));
    CHECK(o.r_e == Approx(0.5 * 7.0 / 8.0));
    // The ally's view: the leader is its team-mate.
    const StepOutcome a = w.CollectReward(1);
    CHECK(a.r_a == Approx(0.5 * 4.0 / 8.0));
    CHECK(a.r_e == Approx(0.5 * (1.0 - 5.0 / 8.0)));
  }
}

TEST_CASE("Inactive allies take no part", "[world][reward]") {
  World w(Cfg(5, 2, 1));  // leader 0, allies 1-2, adversary 3
  w.SetActiveAllies(0);
  CHECK(w.team() == std::vector<AgentId>{0});
  CHECK(w.active(0));
  CHECK_FALSE(w.active(1));
  CHECK_FALSE(w.active(2));
  CHECK(w.active(3));

  w.ClearResources();
  w.SetResource({1, 0}, true);
  w.SetResource({2, 2}, true);
  w.SetPosition(0, {0, 0});  // right -> (1,0), collects
  w.SetPosition(1, {4, 4});  // inactive: would give Ra if counted
  w.SetPosition(2, {2, 3});  // inactive: up would reach the resource at (2,2)
  w.SetPosition(3, {3, 0});  // up -> wall, d = 2 from (1,0)
  const auto out = Step(w, {R, U, U, U});
  CHECK(w.position(1) == Pos{4, 4});
  CHECK(w.position(2) == Pos{2, 3});  // did not move
  REQUIRE(out[0].collected);
  CHECK(out[0].r_a == 0.0);  // lifetime 1: the sum over allies is empty
  CHECK(out[0].r_e == Approx(0.5 * (1.0 - 2.0 / 8.0)));
  CheckNothing(out[1]);
  CheckNothing(out[2]);
  CHECK(w.resource({2, 2}));
  CHECK(w.resources_left() == 1);

  SECTION("one active ally counts, the other does not") {
    w.SetActiveAllies(1);
    CHECK(w.team() == std::vector<AgentId>{0, 1});
    CHECK(w.active(1));
    CHECK_FALSE(w.active(2));
    const StepOutcome o = w.CollectReward(0);  // leader (1,0), ally 1 at (4,4): d = 7
    CHECK(o.r_a == Approx(0.5 * 7.0 / 8.0));
  }
}

TEST_CASE("A whole lifetime-1 episode gives the leader Ra = 0", "[world][reward]") {
  WorldConfig cfg = Cfg(9, 3, 3);
  cfg.env.density = 0.4;
  World w(cfg);
  WorldStreams streams(11, "test");
  GreedyPolicy greedy(cfg.env.radius);
  w.Reset(0, true, streams.spawn, streams.resources);
  std::vector<Action> actions(w.num_agents(), U);
  int leader_collected = 0;
  for (int t = 0; t < 40; ++t) {
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      actions[id] = greedy.Choose(w, id, streams.adversaries);
    }
    const auto out = Step(w, actions, streams.contest);
    if (out[0].collected) {
      ++leader_collected;
      CHECK(out[0].r_a == 0.0);
      CHECK(out[0].r_c == 1.0);
    }
    for (AgentId id = 1; id <= 3; ++id) CHECK_FALSE(out[id].collected);
  }
  CHECK(leader_collected > 0);  // the check above must have been exercised
}

TEST_CASE("Observation at a corner", "[world][observe]") {
  // 5x5, radius 2: a 5x5 window, plane 25. Index = channel * 25 + wy * 5 + wx.
  World w(Cfg(5, 1, 2));  // leader 0, ally 1, adversaries 2-3
  w.ClearResources();
  w.SetResource({1, 0}, true);
  w.SetResource({0, 2}, true);
  w.SetResource({2, 2}, true);
  w.SetResource({4, 4}, true);  // outside the leader's window
  w.SetPosition(0, {0, 0});
  w.SetPosition(1, {1, 1});
  w.SetPosition(2, {2, 0});
  w.SetPosition(3, {3, 3});  // outside the leader's window
  std::vector<float> obs(w.observation_size(), -1.0f);

  SECTION("seen by the leader at (0,0)") {
    // wx = x + 2, wy = y + 2.
    w.Observe(0, obs.data());
    std::vector<float> expected(75, 0.0f);
    expected[2 * 5 + 3] = 1;            // resource (1,0)
    expected[4 * 5 + 2] = 1;            // resource (0,2)
    expected[4 * 5 + 4] = 1;            // resource (2,2)
    expected[25 + 3 * 5 + 3] = 1;       // ally (1,1)
    expected[50 + 2 * 5 + 4] = 1;       // adversary (2,0)
    CHECK(obs == expected);
  }
  SECTION("seen by the ally at (1,1): the leader is in the allies channel") {
    // wx = x + 1, wy = y + 1.
    w.Observe(1, obs.data());
    std::vector<float> expected(75, 0.0f);
    expected[1 * 5 + 2] = 1;            // resource (1,0)
    expected[3 * 5 + 1] = 1;            // resource (0,2)
    expected[3 * 5 + 3] = 1;            // resource (2,2)
    expected[25 + 1 * 5 + 1] = 1;       // leader (0,0)
    expected[50 + 1 * 5 + 3] = 1;       // adversary (2,0)
    expected[50 + 4 * 5 + 4] = 1;       // adversary (3,3)
    CHECK(obs == expected);
  }
  SECTION("an inactive ally is not seen") {
    w.SetActiveAllies(0);
    w.Observe(0, obs.data());
    for (int i = 25; i < 50; ++i) CHECK(obs[i] == 0.0f);
    CHECK(obs[50 + 2 * 5 + 4] == 1.0f);
  }
}

TEST_CASE("Observation at the opposite corner and inside the grid", "[world][observe]") {
  SECTION("bottom-right corner") {
    World w(Cfg(5, 0, 1, 2));
    w.ClearResources();
    w.SetResource({4, 3}, true);  // wx = 2, wy = 1
    w.SetResource({3, 4}, true);  // wx = 1, wy = 2
    w.SetResource({2, 1}, true);  // outside (wy = -1)
    w.SetPosition(0, {4, 4});
    w.SetPosition(1, {2, 2});     // wx = 0, wy = 0
    std::vector<float> obs(w.observation_size(), -1.0f);
    w.Observe(0, obs.data());
    std::vector<float> expected(75, 0.0f);
    expected[1 * 5 + 2] = 1;
    expected[2 * 5 + 1] = 1;
    expected[50 + 0] = 1;
    CHECK(obs == expected);
  }
  SECTION("window wholly inside, agent on a resource") {
    // 7x7, radius 1: a 3x3 window, plane 9; agent at (5,4) sees x 4..6, y 3..5.
    World w(Cfg(7, 0, 0, 1));
    w.ClearResources();
    w.SetResource({6, 3}, true);  // wx 2, wy 0
    w.SetResource({4, 5}, true);  // wx 0, wy 2
    w.SetResource({5, 4}, true);  // under the agent: centre
    w.SetResource({3, 4}, true);  // outside
    w.SetResource({6, 6}, true);  // outside
    w.SetPosition(0, {5, 4});
    std::vector<float> obs(w.observation_size(), -1.0f);
    REQUIRE(obs.size() == 27);
    w.Observe(0, obs.data());
    std::vector<float> expected(27, 0.0f);
    expected[0 * 3 + 2] = 1;
    expected[2 * 3 + 0] = 1;
    expected[1 * 3 + 1] = 1;
    CHECK(obs == expected);
  }
}

TEST_CASE("Observation with a window larger than the grid", "[world][observe]") {
  // 5x5 grid, radius 6: a 13x13 window; from (1,3) the grid spans wx = x + 5, wy = y + 3.
  World w(Cfg(5, 0, 1, 6));
  w.ClearResources();
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) w.SetResource({x, y}, true);
  w.SetPosition(0, {1, 3});
  w.SetPosition(1, {4, 0});  // wx 9, wy 3
  std::vector<float> obs(w.observation_size(), -1.0f);
  REQUIRE(obs.size() == 3 * 13 * 13);
  w.Observe(0, obs.data());
  for (int wy = 0; wy < 13; ++wy) {
    for (int wx = 0; wx < 13; ++wx) {
      const bool inside = wx >= 5 && wx <= 9 && wy >= 3 && wy <= 7;
      INFO("wx " << wx << " wy " << wy);
      CHECK(obs[wy * 13 + wx] == (inside ? 1.0f : 0.0f));
      CHECK(obs[169 + wy * 13 + wx] == 0.0f);
      CHECK(obs[338 + wy * 13 + wx] == (wx == 9 && wy == 3 ? 1.0f : 0.0f));
    }
  }
}

TEST_CASE("Reset: the leader at the centre when asked", "[world][spawn]") {
  for (int size : {6, 7}) {
    World w(Cfg(size, 2, 2));
    for (int seed = 0; seed < 30; ++seed) {
      Stream spawn(seed, "spawn"), resources(seed, "resources");
      w.Reset(2, true, spawn, resources);
      INFO("size " << size << " seed " << seed);
      CHECK(w.position(0) == Pos{size / 2, size / 2});
    }
  }
}

TEST_CASE("Reset: spawns lie within the grid, clamped", "[world][spawn]") {
  WorldConfig cfg = Cfg(5, 3, 3);
  cfg.env.spawn_sigma = 50;  // far wider than the grid: most draws are clamped
  World w(cfg);
  std::set<int> xs, ys;
  for (int seed = 0; seed < 100; ++seed) {
    Stream spawn(seed, "spawn"), resources(seed, "resources");
    w.Reset(3, seed % 2 == 0, spawn, resources);
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      const Pos p = w.position(id);
      CHECK(w.InBounds(p));
      xs.insert(p.x);
      ys.insert(p.y);
    }
  }
  CHECK(xs.count(0) == 1);
  CHECK(xs.count(4) == 1);
  CHECK(ys.count(0) == 1);
  CHECK(ys.count(4) == 1);
}

TEST_CASE("Reset: no resource under any agent", "[world][spawn]") {
  SECTION("density 1: every other cell holds one") {
    WorldConfig cfg = Cfg(6, 4, 5);
    cfg.env.density = 1.0;
    World w(cfg);
    for (int seed = 0; seed < 20; ++seed) {
      Stream spawn(seed, "spawn"), resources(seed, "resources");
      w.Reset(4, seed == 0, spawn, resources);
      std::set<std::pair<int, int>> occupied;
      for (AgentId id = 0; id < w.num_agents(); ++id) {
        occupied.insert({w.position(id).x, w.position(id).y});
      }
      for (int y = 0; y < 6; ++y) {
        for (int x = 0; x < 6; ++x) {
          CHECK(w.resource({x, y}) == (occupied.count({x, y}) == 0));
        }
      }
      CHECK(w.resources_left() == 36 - static_cast<int>(occupied.size()));
    }
  }
  SECTION("density 0: none at all") {
    WorldConfig cfg = Cfg(6, 1, 1);
    cfg.env.density = 0.0;
    World w(cfg);
    Stream spawn(1, "spawn"), resources(1, "resources");
    w.Reset(1, true, spawn, resources);
    CHECK(w.resources_left() == 0);
    CHECK(CountResources(w) == 0);
  }
  SECTION("density 0.5 over many seeds") {
    WorldConfig cfg = Cfg(7, 4, 5);
    cfg.env.density = 0.5;
    World w(cfg);
    for (int seed = 0; seed < 100; ++seed) {
      Stream spawn(seed, "spawn"), resources(seed, "resources");
      w.Reset(4, false, spawn, resources);
      for (AgentId id = 0; id < w.num_agents(); ++id) CHECK_FALSE(w.resource(w.position(id)));
      CHECK(w.resources_left() == CountResources(w));
    }
  }
}

TEST_CASE("Reset: resource density is about `density`", "[world][spawn]") {
  WorldConfig cfg = Cfg(200, 4, 5);
  cfg.env.density = 0.3;
  World w(cfg);
  Stream spawn(3, "spawn"), resources(3, "resources");
  w.Reset(4, true, spawn, resources);
  const int n = CountResources(w);
  CHECK(w.resources_left() == n);
  // 40000 cells: mean 12000, sd about 92; at most 10 cells are cleared under agents.
  CHECK(std::abs(n - 12000) < 500);
  // Roughly even over the grid: each quadrant about a quarter.
  int top_left = 0;
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 100; ++x) top_left += w.resource({x, y});
  CHECK(std::abs(top_left - 3000) < 300);
}

TEST_CASE("Reset: spawn_sigma 0 puts everyone at the centre", "[world][spawn]") {
  WorldConfig cfg = Cfg(9, 4, 5);
  cfg.env.spawn_sigma = 0;
  World w(cfg);
  for (int seed = 0; seed < 10; ++seed) {
    Stream spawn(seed, "spawn"), resources(seed, "resources");
    w.Reset(4, false, spawn, resources);
    for (AgentId id = 0; id < w.num_agents(); ++id) CHECK(w.position(id) == Pos{4, 4});
  }
}

TEST_CASE("Reset: the default spawn is normal around the centre with sigma size/10",
          "[world][spawn]") {
  WorldConfig cfg = Cfg(100, 4, 5);
  cfg.env.density = 0.0;
  World w(cfg);
  double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  int n = 0, diagonal = 0;
  Stream spawn(5, "spawn"), resources(5, "resources");
  for (int episode = 0; episode < 200; ++episode) {
    w.Reset(4, false, spawn, resources);
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      const Pos p = w.position(id);
      sx += p.x;
      sy += p.y;
      sxx += p.x * p.x;
      syy += p.y * p.y;
      sxy += p.x * p.y;
      diagonal += p.x == p.y;
      ++n;
    }
  }
  const double mx = sx / n, my = sy / n;
  CHECK(mx == Approx(50).margin(1.0));  // sd of the mean about 0.22
  CHECK(my == Approx(50).margin(1.0));
  CHECK(std::sqrt(sxx / n - mx * mx) == Approx(10).margin(1.0));
  CHECK(std::sqrt(syy / n - my * my) == Approx(10).margin(1.0));
  // The two axes are drawn independently: no correlation, few agents on the diagonal
  // (P(x = y) is about 1 / (2 sigma sqrt(pi)) = 0.03).
  const double corr = (sxy / n - mx * my) / std::sqrt((sxx / n - mx * mx) * (syy / n - my * my));
  CHECK(std::abs(corr) < 0.1);  // sd about 0.022
  CHECK(diagonal < n / 10);
}

TEST_CASE("Reset activates the requested allies", "[world][spawn]") {
  World w(Cfg(7, 3, 2));
  Stream spawn(1, "spawn"), resources(1, "resources");
  w.Reset(0, true, spawn, resources);
  CHECK(w.team() == std::vector<AgentId>{0});
  w.Reset(2, true, spawn, resources);
  CHECK(w.team() == std::vector<AgentId>{0, 1, 2});
  CHECK_FALSE(w.active(3));
  CHECK(w.active(4));
  CHECK(w.active(5));
}

namespace {

// A whole episode: greedy adversaries, random team; everything observable recorded.
using Record = std::vector<std::tuple<int, int, int, bool, double, double, double>>;

Record PlayEpisode(std::uint64_t seed, std::string_view phase = "test") {
  WorldConfig cfg = Cfg(9, 2, 3);
  cfg.env.density = 0.3;
  World w(cfg);
  WorldStreams streams(seed, phase);
  Stream team(seed, "test/team");
  GreedyPolicy greedy(cfg.env.radius);
  w.Reset(2, true, streams.spawn, streams.resources);
  Record rec;
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x)
      if (w.resource({x, y})) rec.emplace_back(-1, x, y, true, 0, 0, 0);
  std::vector<Action> actions(w.num_agents());
  for (int t = 0; t < 30; ++t) {
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      actions[id] = w.role(id) == Role::kAdversary ? greedy.Choose(w, id, streams.adversaries)
                                                   : RandomAction(team);
    }
    const int before = w.resources_left();
    const auto out = Step(w, actions, streams.contest);
    int collected = 0;
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      const Pos p = w.position(id);
      rec.emplace_back(id, p.x, p.y, out[id].collected, out[id].r_c, out[id].r_e, out[id].r_a);
      collected += out[id].collected;
    }
    CHECK(w.resources_left() == before - collected);
  }
  return rec;
}

}  // namespace

TEST_CASE("A whole episode is determined by its streams", "[world][determinism]") {
  const Record a = PlayEpisode(21);
  CHECK(a == PlayEpisode(21));
  CHECK(a != PlayEpisode(22));
  CHECK(a != PlayEpisode(21, "other"));
}

TEST_CASE("The World is a copyable value", "[world]") {
  WorldConfig cfg = Cfg(7, 1, 1);
  cfg.env.density = 0.5;
  World w(cfg);
  Stream spawn(2, "spawn"), resources(2, "resources");
  w.Reset(1, true, spawn, resources);
  World copy = w;
  Stream c1(9, "contest"), c2(9, "contest");
  const std::vector<Action> actions = {R, D, L};
  for (int i = 0; i < 3; ++i) {
    Step(w, actions, c1);
    Step(copy, actions, c2);
  }
  for (AgentId id = 0; id < w.num_agents(); ++id) CHECK(w.position(id) == copy.position(id));
  CHECK(w.resources_left() == copy.resources_left());
  // The copy is independent: moving it leaves the original.
  copy.SetPosition(0, {0, 0});
  CHECK(w.position(0) != Pos{0, 0});
}

// --- Readings of the paper's open points: env.move_order, reward.shaping --------------

TEST_CASE("move_order sequential: the first mover takes a contested cell", "[world][readings]") {
  WorldConfig c = Cfg(5, 0, 1);  // leader 0, adversary 1
  c.env.move_order = "sequential";
  World w(c);
  for (int seed = 0; seed < 50; ++seed) {
    w.ClearResources();
    w.SetResource({2, 2}, true);
    w.SetPosition(0, {1, 2});
    w.SetPosition(1, {3, 2});
    Stream contest(seed, "contest");
    const auto out = Step(w, {R, L}, contest);
    REQUIRE(w.position(1) == Pos{2, 2});
    CHECK(out[0].collected);  // always the leader, id 0, moving first
    // Paid where the others stand when it collects: the adversary has not moved yet (d = 1
    // of D = 8).
    CHECK(out[0].r_e == Approx(0.5 * (1.0 - 1.0 / 8.0)));
    CheckNothing(out[1]);
  }
}

TEST_CASE("move_order sequential: a collection is paid before the later movers move",
          "[world][readings]") {
  WorldConfig c = Cfg(7, 1, 0);  // leader 0, ally 1
  c.env.move_order = "sequential";
  World w(c);
  w.ClearResources();
  w.SetResource({3, 3}, true);
  w.SetPosition(0, {2, 3});
  w.SetPosition(1, {4, 3});
  const auto out = Step(w, {R, U});  // the leader collects; the ally then moves away
  CHECK(out[0].collected);
  // Ra from where the ally stands when the leader collects, (4, 3): d = 1 of 12 (after
  // its move it is 2 away, which a simultaneous step would pay).
  CHECK(out[0].r_a == Approx(0.5 * 1.0 / 12.0));
  CHECK(w.position(1) == Pos{4, 2});
}

TEST_CASE("move_order shuffled: each wins sometimes, the same streams the same winner",
          "[world][readings]") {
  WorldConfig c = Cfg(5, 0, 1);
  c.env.move_order = "shuffled";
  World w(c);
  int leader_wins = 0;
  std::vector<int> first, second;
  for (int round = 0; round < 2; ++round) {
    for (int seed = 0; seed < 200; ++seed) {
      w.ClearResources();
      w.SetResource({2, 2}, true);
      w.SetPosition(0, {1, 2});
      w.SetPosition(1, {3, 2});
      Stream contest(seed, "contest");
      const auto out = Step(w, {R, L}, contest);
      CHECK(out[0].collected != out[1].collected);
      (round == 0 ? first : second).push_back(out[0].collected);
      leader_wins += round == 0 && out[0].collected;
    }
  }
  CHECK(first == second);
  CHECK(leader_wins > 60);
  CHECK(leader_wins < 140);
}

TEST_CASE("reward.shaping every_step: we Re + wa Ra every step, Rc on collection",
          "[world][readings][reward]") {
  WorldConfig c = Cfg(7, 1, 1);  // leader 0, ally 1, adversary 2; D = 12
  c.reward.shaping = "every_step";
  c.reward.collect = 2.0;
  World w(c);
  w.ClearResources();
  w.SetResource({1, 0}, true);
  w.SetPosition(0, {0, 0});
  w.SetPosition(1, {6, 6});
  w.SetPosition(2, {0, 6});
  const auto out = Step(w, {R, U, U});  // leader collects at (1, 0); ally (6, 5); adversary (0, 5)
  CHECK(out[0].collected);
  CHECK(out[0].r_c == 2.0);  // Rc alone on collection, not Rc-weighted shaping
  CHECK(out[0].r_e == Approx(0.5 * (1.0 - 6.0 / 12.0)));
  CHECK(out[0].r_a == Approx(0.5 * 10.0 / 12.0));
  // The ally collects nothing and is paid its shaping all the same.
  CHECK_FALSE(out[1].collected);
  CHECK(out[1].r_c == 0.0);
  CHECK(out[1].r_e == Approx(0.5 * (1.0 - 6.0 / 12.0)));
  CHECK(out[1].r_a == Approx(0.5 * 10.0 / 12.0));
  CheckNothing(out[2]);  // adversaries are paid nothing
  c.reward.shaping = "on_collect";
  World on(c);
  on.ClearResources();
  on.SetResource({1, 0}, true);
  on.SetPosition(0, {0, 0});
  on.SetPosition(1, {6, 6});
  on.SetPosition(2, {0, 6});
  const auto spec = Step(on, {R, U, U});
  CHECK(spec[0].r_e == Approx(2.0 * 0.5 * 0.5));
  CheckNothing(spec[1]);
}

// --- the robots' limits: env.sensor_noise, env.actuator_failure, env.limits_apply_to ---

namespace {

// An episode of greedy agents (team and adversaries) from seed 5's streams: every
// position after every step, and the observations of agent 0.
struct Played {
  std::vector<Pos> positions;
  std::vector<float> observations;
};
Played PlayGreedy(const WorldConfig& c, int steps, WorldStreams& streams) {
  World w(c);
  GreedyPolicy greedy(c.env.radius);
  w.Reset(c.env.allies, true, streams);
  std::vector<Action> a(w.num_agents());
  std::vector<StepOutcome> out(w.num_agents());
  std::vector<float> obs(w.observation_size());
  Played p;
  for (int t = 0; t < steps; ++t) {
    w.Observe(0, obs.data());
    p.observations.insert(p.observations.end(), obs.begin(), obs.end());
    for (AgentId id = 0; id < w.num_agents(); ++id) a[id] = greedy.Choose(w, id, streams.adversaries);
    w.Step(a, streams, out);
    for (AgentId id = 0; id < w.num_agents(); ++id) p.positions.push_back(w.position(id));
  }
  return p;
}

}  // namespace

TEST_CASE("limits at 0 change nothing, and draw nothing from their streams", "[world][limits]") {
  WorldConfig plain = Cfg(16, 2, 3, 3);
  WorldConfig zero = plain;
  zero.env.sensor_noise = 0;
  zero.env.actuator_failure = 0;
  zero.env.limits_apply_to = "team";
  WorldStreams a(5, "test"), b(5, "test");
  const Played pa = PlayGreedy(plain, 40, a), pb = PlayGreedy(zero, 40, b);
  CHECK(pa.positions == pb.positions);
  CHECK(pa.observations == pb.observations);
  CHECK(a.sensor.Next() == WorldStreams(5, "test").sensor.Next());
  CHECK(a.actuator.Next() == WorldStreams(5, "test").actuator.Next());
}

TEST_CASE("actuator_failure 1 keeps every affected agent in place", "[world][limits]") {
  for (const std::string applies : {"all", "team"}) {
    WorldConfig c = Cfg(16, 2, 3, 3);
    c.env.actuator_failure = 1.0;
    c.env.limits_apply_to = applies;
    World w(c);
    WorldStreams s(1, "test");
    w.Reset(2, false, s);
    std::vector<Pos> before;
    for (AgentId id = 0; id < w.num_agents(); ++id) before.push_back(w.position(id));
    std::vector<Action> a(w.num_agents(), Action::kRight);
    // Away from the right border: a move that happens changes x.
    for (AgentId id = 0; id < w.num_agents(); ++id) w.SetPosition(id, {2, before[id].y});
    std::vector<StepOutcome> out(w.num_agents());
    w.Step(a, s, out);
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      INFO(applies << " agent " << id);
      const bool adversary = w.role(id) == Role::kAdversary;
      CHECK(w.position(id).x == (applies == "team" && adversary ? 3 : 2));
    }
  }
}

TEST_CASE("actuator_failure p: about p of the moves fail", "[world][limits]") {
  WorldConfig c = Cfg(40, 4, 5, 3);
  c.env.actuator_failure = 0.3;
  World w(c);
  WorldStreams s(2, "test");
  w.Reset(4, false, s);
  std::vector<StepOutcome> out(w.num_agents());
  int moves = 0, failed = 0;
  for (int t = 0; t < 400; ++t) {
    std::vector<Action> a(w.num_agents());
    for (AgentId id = 0; id < w.num_agents(); ++id) {
      const Pos p = w.position(id);
      a[id] = p.x < 20 ? Action::kRight : Action::kLeft;  // always a legal move
    }
    std::vector<Pos> before;
    for (AgentId id = 0; id < w.num_agents(); ++id) before.push_back(w.position(id));
    w.Step(a, s, out);
    for (AgentId id = 0; id < w.num_agents(); ++id, ++moves) failed += w.position(id) == before[id];
  }
  // 4000 moves: the share is within 4 standard errors of 0.3.
  const double share = static_cast<double>(failed) / moves, se = std::sqrt(0.3 * 0.7 / moves);
  CHECK(std::fabs(share - 0.3) < 4 * se);
}

TEST_CASE("sensor_noise misreads cells, one view per step for everyone", "[world][limits]") {
  WorldConfig c = Cfg(20, 1, 1, 3);
  World truth(c);
  c.env.sensor_noise = 1.0;
  World noisy(c);
  WorldStreams a(3, "test"), b(3, "test");
  truth.Reset(1, true, a);
  noisy.Reset(1, true, b);
  std::vector<float> o_true(truth.observation_size()), o_noisy(noisy.observation_size());
  truth.Observe(0, o_true.data());
  noisy.Observe(0, o_noisy.data());
  const int plane = c.env.window() * c.env.window();
  // Noise 1: every cell of the resource plane inside the grid is inverted; the agent planes
  // are not touched.
  const Pos me = noisy.position(0);
  for (int wy = 0; wy < c.env.window(); ++wy) {
    for (int wx = 0; wx < c.env.window(); ++wx) {
      const Pos p{me.x + wx - c.env.radius, me.y + wy - c.env.radius};
      const int i = wy * c.env.window() + wx;
      CHECK(o_noisy[i] == (noisy.InBounds(p) ? 1.0f - o_true[i] : 0.0f));
    }
  }
  CHECK(std::equal(o_true.begin() + plane, o_true.end(), o_noisy.begin() + plane));

  // Noise 0.5: about half the cells misread; twice in one step the same view; the next
  // step another.
  c.env.sensor_noise = 0.5;
  World half(c);
  WorldStreams s(4, "test");
  half.Reset(1, true, s);
  std::vector<float> first(half.observation_size()), again(half.observation_size());
  half.Observe(1, first.data());
  half.Observe(1, again.data());
  CHECK(first == again);
  int misread = 0, cells = 0;
  for (int y = 0; y < half.size(); ++y) {
    for (int x = 0; x < half.size(); ++x, ++cells) {
      misread += half.PerceivedResource(0, {x, y}) != half.resource({x, y});
    }
  }
  CHECK(std::abs(misread - cells / 2) < 4 * std::sqrt(cells * 0.25));
  std::vector<Action> stay(half.num_agents(), Action::kUp);
  std::vector<StepOutcome> out(half.num_agents());
  half.Step(stay, s, out);
  int changed = 0;
  for (int y = 0; y < half.size(); ++y) {
    for (int x = 0; x < half.size(); ++x) changed += half.PerceivedResource(0, {x, y}) != half.resource({x, y});
  }
  CHECK(changed != misread);  // a fresh draw (equal counts: a 1 in ~20 chance; seeds fixed)
}

TEST_CASE("limits_apply_to team: the adversaries see the truth", "[world][limits]") {
  WorldConfig c = Cfg(20, 1, 2, 3);
  c.env.sensor_noise = 1.0;
  c.env.limits_apply_to = "team";
  World w(c);
  WorldStreams s(6, "test");
  w.Reset(1, true, s);
  for (int y = 0; y < w.size(); ++y) {
    for (int x = 0; x < w.size(); ++x) {
      CHECK(w.PerceivedResource(w.first_adversary(), {x, y}) == w.resource({x, y}));
      CHECK(w.PerceivedResource(0, {x, y}) != w.resource({x, y}));
    }
  }
}
