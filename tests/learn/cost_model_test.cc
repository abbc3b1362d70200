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
