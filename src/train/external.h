// A team trained outside forage (forage_env.evaluate from Python), played on the
// evaluation worlds of a suite's cell (the worlds of WorldStreams(seed, "eval"), the
// episodes a forage run of that cell plays) and written as a run directory in the results
// format by forage's own writers, marked external in its manifest, so that status,
// verify and the analysis package read it like any run.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "config/config.h"
#include "env/world.h"
#include "suite/loader.h"

namespace forage {

// What the caller says of its team; forage records it and checks only its form.
struct ExternalTeam {
  std::string approach;  // its name: lower-case letters, digits, '-'; none of forage's
  std::string version;   // its code's version ("" when not given)
  std::string facts;     // what decided its bits, where known ("" when not given)
  // Reported, not measured: training episodes and steps, CPU seconds, bytes sent.
  std::int64_t training_episodes = 0, training_steps = 0, bytes_shared = 0;
  double train_cpu_s = 0;
};

// Chooses an action for every team agent: OBS holds their observations in World::team()
// order, each world.observation_size() floats; out[i] is team()[i]'s action. It may throw.
using TeamPolicy = std::function<void(const World& world, const float* obs, std::span<Action> out)>;

struct ExternalRun {
  std::string suite;  // the suite's name, for the manifest
  std::string cell;   // the played cell's name, or "" for the suite's world (the
                      // manifest's cell is the team's name, as its directory)
  Config config;      // that cell's resolved config
  std::int64_t seed = 0;
  std::string dir;  // where the run directory goes: <out>/<approach>/seed-K
};

// The config of SUITE's cell CELL_NAME; with an empty name, the suite's one world: every
// cell must play the same world ([env], [reward]) and evaluation episodes. Throws
// SuiteError naming the cells.
const Config& ExternalCellConfig(const Suite& suite, const std::string& cell_name);

// The run's config_sha256: its own, never a forage run's (so no run is taken for a copy
// of it): the sha256 of the team's name, version and the played cell's config_sha256.
std::string ExternalConfigSha256(const ExternalRun& run, const ExternalTeam& team);

// Plays POLICY on RUN's evaluation worlds and publishes RUN.dir: eval.csv, rewards.csv
// (its header: training happened elsewhere), roles.csv (the evaluation rows), cost.csv
// (what TEAM reports, with the evaluation's CPU seconds), the manifest. Replaces only an
// external run directory forage provably wrote. Returns the evaluation wins. Throws
// std::invalid_argument for a bad name, OutputError when it may not or cannot write.
int WriteExternalRun(const ExternalRun& run, const ExternalTeam& team, const TeamPolicy& policy);

}  // namespace forage
