// Every approach run.approach accepts (config/approaches.h: one row each) is built by the
// factory, has a cost model by its row's layout, and saves the model files its layout
// names: a new approach fails here until it has its header, its row and its factory line
// (docs/adding-an-approach.md; its place in the figures: tests/plots/test_approaches.py).
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "config/config.h"
#include "learn/cost_model.h"
#include "learn/team.h"

// Last: CHECK is Catch's, not c10's.
#include "support/catch_after_torch.h"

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

TEST_CASE("every approach's model files load into a fresh learner as the same networks") {
  for (const std::string& name : Accepted()) {
    INFO("approach " << name);
    const forage::Config c = Tiny(name);
    auto trained = forage::MakeTeamLearner(c, 1);
    trained->EndLifetime(0);  // sharing: the allies' mutated copies exist from here
    const auto files = trained->ModelFiles();
    // One file per network that acts in evaluation, named as its row's layout says.
    const forage::ApproachRow* row = forage::FindApproachRow(name);
    REQUIRE(row != nullptr);
    std::vector<std::string> names;
    for (const auto& f : files) names.push_back(f.first);
    CHECK(names == forage::ModelFileNames(row->layout, c.world.env.allies));
    for (const auto& [file, bytes] : files) {
      CHECK(file.ends_with(forage::model_files::kSuffix));
      CHECK(!bytes.empty());
    }
    // torch::save of the same parameters gives the same bytes.
    CHECK(trained->ModelFiles() == files);
    auto read = [&](const std::string& file) -> std::string {
      for (const auto& f : files) {
        if (f.first == file) return f.second;
      }
      throw forage::ModelError("no " + file);
    };
    auto fresh = forage::MakeTeamLearner(c, 2);  // another seed: other initial weights
    CHECK(fresh->ActingParameterBytes() != trained->ActingParameterBytes());
    fresh->LoadModels(read);
    CHECK(fresh->ActingParameterBytes() == trained->ActingParameterBytes());
    CHECK(fresh->ModelFiles() == files);

    // A missing file, a file that is not a network, a network of another shape: a clear
    // error naming the file, and the learner's networks unchanged.
    auto other = forage::MakeTeamLearner(c, 3);
    const std::string before = other->ActingParameterBytes();
    const std::string last = files.back().first;
    auto without_last = [&](const std::string& file) -> std::string {
      if (file == last) throw forage::ModelError("the run has no " + file);
      return read(file);
    };
    CHECK_THROWS_WITH(other->LoadModels(without_last), Catch::Contains(last));
    auto garbage = [&](const std::string& file) -> std::string {
      return file == last ? std::string("not a network") : read(file);
    };
    CHECK_THROWS_AS(other->LoadModels(garbage), forage::ModelError);
    CHECK_THROWS_WITH(other->LoadModels(garbage), Catch::Contains(last));
    forage::Config wider = c;
    wider.network.hidden = c.network.hidden * 2;
    auto wide = forage::MakeTeamLearner(wider, 1);
    wide->EndLifetime(0);
    const auto wide_files = wide->ModelFiles();
    auto read_wide = [&](const std::string& file) -> std::string {
      for (const auto& f : wide_files) {
        if (f.first == file) return f.second;
      }
      throw forage::ModelError("no " + file);
    };
    CHECK_THROWS_WITH(other->LoadModels(read_wide),
                      Catch::Contains("fc1.weight") && Catch::Contains("needs"));
    CHECK(other->ActingParameterBytes() == before);
  }
}
