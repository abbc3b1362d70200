// A short measurement of one training step and one evaluation step of a config on this
// machine now, for the expected time of its runs: the cost model's floor
// (learn/cost_model.h) times measured / floor. A VM's speed changes from day to day under
// one CPU model name, so `forage list` measures rather than trusting a file of rates.
#pragma once

#include <map>
#include <string>

#include "config/config.h"
#include "learn/cost_model.h"

namespace forage {

// Thread CPU seconds of a step, averaged over STEPS steps after untimed warm-up episodes
// (training before and after the first sharing, and evaluation): in training (acting,
// storing, the updates due) and in evaluation (acting only), with the team of the run's
// second lifetime on the field and the replay warm-up cut to one batch.
struct StepProbe {
  double train_step_s = 0, eval_step_s = 0;
  double setup_s = 0;  // making the world and the learners, once a run
};
StepProbe ProbeSteps(const Config& config, int steps = 40);

// Expected CPU seconds of runs from probes, one probe per distinct step (approach, world,
// team, network and update settings), shared by the configs that have it.
class ProbedEstimates {
 public:
  double Expected(const Config& config);
  int probes() const { return static_cast<int>(factors_.size()); }

 private:
  struct Probed {
    TimeFactors factors;
    double setup_s = 0;
  };
  std::map<std::string, Probed> factors_;
};

}  // namespace forage
