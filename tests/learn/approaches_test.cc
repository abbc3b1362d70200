// Every approach run.approach accepts (config/learn_settings.h kApproaches) is built by
// the factory and has a cost model: a new approach fails here until it is registered in
// both (docs/adding-an-approach.md; its place in the figures: tests/plots/test_approaches.py).
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "config/config.h"
#include "learn/cost_model.h"
#include "learn/team.h"

namespace {

std::vector<std::string> Accepted() {
  std::vector<std::string> names;
  std::string_view rest = forage::kApproaches;
  while (!rest.empty()) {
    const size_t bar = rest.find('|');
    names.emplace_back(rest.substr(0, bar));
    rest = bar == std::string_view::npos ? std::string_view() : rest.substr(bar + 1);
  }
  return names;
}

forage::Config Tiny(const std::string& approach) {
  forage::Config c;
  c.run.approach = approach;
  c.world.env.size = 20;
  c.world.env.radius = 3;
  c.world.env.allies = 2;
  c.world.env.adversaries = 2;
  return c;
}

}  // namespace

TEST_CASE("every accepted approach is built by the factory and has a cost model") {
  const auto names = Accepted();
  REQUIRE(names.size() >= 3);
  for (const std::string& name : names) {
    INFO("approach " << name);
    const forage::Config c = Tiny(name);
    CHECK(forage::HasApproach(name));
    CHECK_NOTHROW(forage::EstimateRunSeconds(c));
    CHECK_NOTHROW(forage::EstimatePeakMemory(c));
    auto team = forage::MakeTeamLearner(c, 0);
    REQUIRE(team != nullptr);
    CHECK(!team->ParameterBytes().empty());
  }
}

TEST_CASE("an approach that is not registered is caught") {
  const forage::Config c = Tiny("no-such-approach");
  CHECK_FALSE(forage::HasApproach("no-such-approach"));
  CHECK_THROWS_WITH(forage::EstimateRunSeconds(c), Catch::Contains("no estimate for approach"));
  CHECK_THROWS(forage::EstimatePeakMemory(c));
}
