// The probe behind forage list's expectation: it measures, and one probe serves every config
// whose step costs the same.
#include <catch2/catch.hpp>

#include "config/config.h"
#include "train/probe.h"

// Last: CHECK is Catch's, not c10's.
#include "support/catch_after_torch.h"

namespace forage {
namespace {

Config Small(const std::string& approach) {
  Config c;
  c.world.env.size = 15;
  c.world.env.radius = 3;
  c.world.env.steps = 20;
  c.run.approach = approach;
  c.run.lifetimes = 2;
  c.run.episodes_per_lifetime = 2;
  c.run.eval_episodes = 2;
  return c;
}

TEST_CASE("probe: every approach's steps take measurable time, training more than evaluation") {
  for (const char* approach : {"sharing", "marl", "centralised", "shared-dqn"}) {
    INFO(approach);
    const StepProbe p = ProbeSteps(Small(approach), 20);
    CHECK(p.train_step_s > 0);
    CHECK(p.eval_step_s > 0);
    CHECK(p.setup_s >= 0);
    // Training acts too, and updates on top: never cheaper than acting alone by much.
    CHECK(p.train_step_s > 0.5 * p.eval_step_s);
  }
}

TEST_CASE("probe: configs with the same step share a probe, and the estimate is the floor's shape") {
  ProbedEstimates probed;
  Config a = Small("marl");
  Config b = a;
  b.dqn.learning_rate = 0.01;  // not a step cost
  b.run.seeds = {7};
  const double ea = probed.Expected(a);
  const double eb = probed.Expected(b);
  CHECK(probed.probes() == 1);
  CHECK(ea == eb);
  // Twice the episodes, twice the time beyond the setup (the floor is linear in them).
  Config twice = a;
  twice.run.episodes_per_lifetime = 4;
  twice.run.eval_episodes = 4;
  const double et = probed.Expected(twice);
  CHECK(probed.probes() == 1);
  Config none = a;
  none.run.episodes_per_lifetime = 0;
  none.run.eval_episodes = 0;
  const double setup = probed.Expected(none);
  CHECK(et - setup == Approx(2 * (ea - setup)).epsilon(1e-9));
  probed.Expected(Small("shared-dqn"));
  CHECK(probed.probes() == 2);
}

}  // namespace
}  // namespace forage
