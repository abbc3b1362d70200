// A team a run saved (run.save_models): the run read through forage_results and checked
// (complete, its config.toml giving its config_sha256, each model file's sha256 as its
// manifest says), its learners built and their networks loaded. Shared by `forage eval`
// and the Python module (forage_env.load_team). Torch-free.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "config/config.h"
#include "learn/team.h"
#include "results/manifest.h"

namespace forage {

class SavedTeamError : public std::runtime_error {
 public:
  // no_run: RUN_DIR holds no run at all (bad input), rather than a run that cannot be used.
  SavedTeamError(const std::string& message, bool no_run)
      : std::runtime_error(message), no_run_(no_run) {}
  bool no_run() const { return no_run_; }

 private:
  bool no_run_;
};

struct SavedTeam {
  results::Manifest manifest;
  Config config;          // the run's, from its config.toml
  std::int64_t seed = 0;  // the run's seed
  std::unique_ptr<TeamLearner> learner;
};

// Throws SavedTeamError naming RUN_DIR and what is wrong.
SavedTeam LoadSavedTeam(const std::string& run_dir);

}  // namespace forage
