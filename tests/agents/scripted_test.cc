// The greedy forager: the closest visible resource, the larger gap first, ties at random.
#include <catch2/catch.hpp>

#include <array>
#include <cstdlib>
#include <map>
#include <vector>

#include "agents/scripted.h"
#include "core/random.h"
#include "core/types.h"
#include "env/world.h"

using namespace forage;

namespace {

// A 7x7 world with only the leader (id 0), no resources.
World Empty(int size = 7, int radius = 2) {
  WorldConfig c;
  c.env.size = size;
  c.env.radius = radius;
  c.env.allies = 0;
  c.env.adversaries = 0;
  World w(c);
  w.ClearResources();
  return w;
}

// How often each action is chosen over `seeds` streams.
std::array<int, kNumActions> Histogram(const World& w, const GreedyPolicy& g, int seeds = 400) {
  std::array<int, kNumActions> counts{};
  for (int seed = 0; seed < seeds; ++seed) {
    Stream s(seed, "greedy");
    ++counts[static_cast<int>(g.Choose(w, 0, s))];
  }
  return counts;
}

int Count(const std::array<int, kNumActions>& h, Action a) { return h[static_cast<int>(a)]; }

}  // namespace

TEST_CASE("Greedy: one visible resource, the axis with the larger gap", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {3, 3});
  struct Case {
    Pos resource;
    Action expected;
  };
  const std::vector<Case> cases = {
      {{3, 2}, Action::kUp},    {{3, 4}, Action::kDown},  {{2, 3}, Action::kLeft},
      {{4, 3}, Action::kRight}, {{4, 1}, Action::kUp},    // dx 1, dy -2
      {{1, 4}, Action::kLeft},                              // dx -2, dy 1
      {{5, 4}, Action::kRight},                             // dx 2, dy 1
      {{2, 5}, Action::kDown},                              // dx -1, dy 2
      {{3, 1}, Action::kUp},    {{5, 3}, Action::kRight},
  };
  for (const Case& c : cases) {
    w.ClearResources();
    w.SetResource(c.resource, true);
    const auto h = Histogram(w, g, 100);
    INFO("resource at (" << c.resource.x << "," << c.resource.y << ")");
    CHECK(Count(h, c.expected) == 100);
  }
}

TEST_CASE("Greedy: the closest resource by Manhattan distance wins", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {3, 3});
  SECTION("d 2 straight up beats d 3 down-right") {
    w.SetResource({3, 1}, true);
    w.SetResource({5, 4}, true);
    CHECK(Count(Histogram(w, g), Action::kUp) == 400);
  }
  SECTION("d 3 to the left beats a d 4 corner") {
    w.SetResource({1, 2}, true);  // dx -2, dy -1: left
    w.SetResource({5, 5}, true);  // dx 2, dy 2
    CHECK(Count(Histogram(w, g), Action::kLeft) == 400);
  }
  SECTION("an adjacent resource beats everything else") {
    w.SetResource({3, 4}, true);  // d 1: down
    w.SetResource({1, 3}, true);
    w.SetResource({5, 1}, true);
    w.SetResource({3, 1}, true);
    CHECK(Count(Histogram(w, g), Action::kDown) == 400);
  }
}

TEST_CASE("Greedy: a resource outside the window is ignored", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);  // window x, y in [1, 5] around (3,3)
  w.SetPosition(0, {3, 3});
  SECTION("the only resource is out of sight: a random move") {
    w.SetResource({3, 0}, true);  // dy -3
    const auto h = Histogram(w, g);
    for (Action a : kAllActions) {
      INFO(ActionName(a));
      CHECK(Count(h, a) > 60);  // expected 100 each
    }
  }
  SECTION("a closer resource outside the square window loses to a farther one inside") {
    w.SetResource({6, 3}, true);  // d 3 but dx 3 > r
    w.SetResource({5, 1}, true);  // d 4, corner of the window: right or up
    const auto h = Histogram(w, g);
    CHECK(Count(h, Action::kLeft) == 0);
    CHECK(Count(h, Action::kDown) == 0);
    CHECK(Count(h, Action::kRight) > 100);
    CHECK(Count(h, Action::kUp) > 100);
  }
  SECTION("the window's corner is visible") {
    w.SetResource({1, 5}, true);  // dx -2, dy 2
    const auto h = Histogram(w, g);
    CHECK(Count(h, Action::kLeft) + Count(h, Action::kDown) == 400);
  }
}

TEST_CASE("Greedy: equal gaps choose both axes", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {3, 3});
  w.SetResource({4, 4}, true);
  const auto h = Histogram(w, g);
  CHECK(Count(h, Action::kUp) == 0);
  CHECK(Count(h, Action::kLeft) == 0);
  CHECK(Count(h, Action::kRight) > 140);  // expected 200, sd 10
  CHECK(Count(h, Action::kDown) > 140);
}

TEST_CASE("Greedy: ties between equally close resources are broken at random", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {3, 3});
  SECTION("two") {
    w.SetResource({3, 1}, true);  // up
    w.SetResource({3, 5}, true);  // down
    const auto h = Histogram(w, g);
    CHECK(Count(h, Action::kLeft) == 0);
    CHECK(Count(h, Action::kRight) == 0);
    CHECK(Count(h, Action::kUp) > 140);
    CHECK(Count(h, Action::kDown) > 140);
  }
  SECTION("four, one in each direction") {
    w.SetResource({3, 2}, true);
    w.SetResource({3, 4}, true);
    w.SetResource({2, 3}, true);
    w.SetResource({4, 3}, true);
    const auto h = Histogram(w, g);
    for (Action a : kAllActions) {
      INFO(ActionName(a));
      CHECK(Count(h, a) > 60);
    }
  }
}

TEST_CASE("Greedy: nothing visible gives varied moves", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {3, 3});
  const auto h = Histogram(w, g);
  int total = 0;
  for (Action a : kAllActions) {
    INFO(ActionName(a));
    CHECK(Count(h, a) > 60);
    total += Count(h, a);
  }
  CHECK(total == 400);
}

TEST_CASE("Greedy at the border of the grid", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {0, 0});
  w.SetResource({0, 2}, true);
  CHECK(Count(Histogram(w, g, 50), Action::kDown) == 50);
  w.ClearResources();
  w.SetResource({2, 1}, true);
  CHECK(Count(Histogram(w, g, 50), Action::kRight) == 50);
  w.SetPosition(0, {6, 6});
  w.ClearResources();
  w.SetResource({6, 4}, true);
  CHECK(Count(Histogram(w, g, 50), Action::kUp) == 50);
}

TEST_CASE("Greedy sees resources only, not agents", "[greedy]") {
  WorldConfig c;
  c.env.size = 7;
  c.env.radius = 2;
  c.env.allies = 1;
  c.env.adversaries = 1;
  World w(c);
  w.ClearResources();
  w.SetPosition(0, {3, 3});
  w.SetPosition(1, {3, 2});  // an ally next to it, up
  w.SetPosition(2, {2, 3});  // an adversary next to it, left
  w.SetResource({5, 3}, true);
  const GreedyPolicy g(2);
  CHECK(Count(Histogram(w, g, 50), Action::kRight) == 50);
}

TEST_CASE("Greedy with a larger radius follows its own window", "[greedy]") {
  World w = Empty(11, 4);
  const GreedyPolicy g(4);
  w.SetPosition(0, {5, 5});
  w.SetResource({9, 6}, true);  // dx 4, dy 1: inside radius 4, right
  CHECK(Count(Histogram(w, g, 50), Action::kRight) == 50);
  const GreedyPolicy small(2);  // the same world through a radius-2 window: nothing seen
  const auto h = Histogram(w, small);
  for (Action a : kAllActions) CHECK(Count(h, a) > 60);
}

TEST_CASE("Greedy is a function of the stream", "[greedy]") {
  World w = Empty();
  const GreedyPolicy g(2);
  w.SetPosition(0, {3, 3});
  w.SetResource({4, 4}, true);
  w.SetResource({2, 2}, true);
  std::vector<Action> a, b;
  Stream s1(5, "greedy"), s2(5, "greedy");
  for (int i = 0; i < 50; ++i) {
    a.push_back(g.Choose(w, 0, s1));
    b.push_back(g.Choose(w, 0, s2));
  }
  CHECK(a == b);
}

TEST_CASE("RandomAction is uniform over the four moves", "[greedy]") {
  Stream s(1, "random");
  std::array<int, kNumActions> counts{};
  for (int i = 0; i < 40000; ++i) ++counts[static_cast<int>(RandomAction(s))];
  for (int c : counts) CHECK(std::abs(c - 10000) < 400);  // sd about 87
}
