// The four ways a team decides and learns, behind one torch-free interface so that the
// runner, the CLI and the simulator never include torch.
//
//   sharing      one DQN leader learns; at the end of every lifetime each ally receives a
//                deep copy of the leader's online network with mutated parameters, and
//                acts greedily on it without learning. Lifetime 0 has no allies.
//   marl         every team agent is an independent DQN learner.
//   centralised  one DQN sees every team agent's window (stacked channels) and has a
//                head of Q-values per agent.
//   shared-dqn   one DQN every team agent acts on, trained on all their transitions
//                (parameter sharing, beyond the paper).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "config/config.h"
#include "core/types.h"
#include "env/world.h"
#include "numerics/numerics.h"

namespace forage {

// What an approach spends and sends, for cost.csv.
struct LearnCost {
  std::int64_t updates = 0;             // optimiser steps
  std::int64_t update_samples = 0;      // transitions through those updates
  std::int64_t act_forwards = 0;        // network evaluations to choose actions, per agent
  std::int64_t sharings = 0;            // model-sharing events
  std::int64_t params_per_copy = 0;     // parameters in one shared network
  std::int64_t bytes_shared = 0;        // parameter bytes sent to allies, all sharings
  std::int64_t central_obs_bytes = 0;   // observation bytes sent to a central learner
  std::int64_t learners = 0;            // networks that are trained
  std::int64_t parameters_trained = 0;  // parameters over all trained networks
};

// The model files of run.save_models: config/approaches.h model_files.

// A model file that is missing, is not a network forage wrote, or does not fit the
// network of the run's config (its shape names both).
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Returns the bytes of the model file NAME; throws ModelError when there is none.
using ReadModelFile = std::function<std::string(const std::string& name)>;

class TeamLearner {
 public:
  virtual ~TeamLearner() = default;

  // How many allies take part in lifetime `lifetime` (0-based).
  virtual int ActiveAllies(int lifetime) const = 0;

  // Chooses an action for every active team agent. obs holds their observations in
  // World::team() order, each world.observation_size() floats; out[i] is the action of
  // team()[i]. epsilon is the exploration rate of the learners (0 in evaluation).
  virtual void Act(const World& world, const float* obs, double epsilon, std::span<Action> out) = 0;

  // Stores the step's transitions (training only): obs and next_obs as for Act,
  // outcomes indexed by agent id.
  virtual void Record(const World& world, const float* obs, std::span<const Action> actions,
                      std::span<const StepOutcome> outcomes, const float* next_obs) = 0;

  // One optimiser update of each learner that is due one (training only).
  virtual void Learn() = 0;

  // End of a training lifetime: model sharing in `sharing`, nothing otherwise.
  virtual void EndLifetime(int lifetime) = 0;

  virtual LearnCost cost() const = 0;

  // The raw bytes of every parameter of every network, online and target, for tests.
  virtual std::string ParameterBytes() const = 0;

  // The networks that act in evaluation as they are now, as (file name, torch::save
  // bytes), in a fixed order (model_files names them). Sharing: the leader and the
  // allies' mutated networks (none before the first sharing).
  virtual std::vector<std::pair<std::string, std::string>> ModelFiles() const = 0;

  // Replaces the acting networks by those of ModelFiles(), read through READ_FILE, so
  // that Act at epsilon 0 acts as the saved team did (a loaded team evaluates; targets,
  // optimisers and replay are not restored). Throws ModelError naming the file when one
  // is missing, unreadable, or of another shape than this config's network.
  virtual void LoadModels(const ReadModelFile& read_file) = 0;

  // The raw bytes of the parameters of the networks ModelFiles() saves, for tests.
  virtual std::string ActingParameterBytes() const = 0;
};

// The learners of config.run.approach (learn/factory.cc).
std::unique_ptr<TeamLearner> MakeTeamLearner(const Config& config, std::uint64_t seed);
// Whether the factory can build NAME (every value of kApproaches must be there).
bool HasApproach(std::string_view name);

// Call at the start of every thread that runs a learner: one torch and BLAS thread.
void InitLearningThread();

// Versions for `forage --version` and the manifest.
std::string TorchVersion();
int TorchThreads();

// Every fact that decides the bits of a run, as loaded in this process (numerics/
// numerics.h), with LibTorch's version and ATen's CPU capability filled in.
numerics::Facts NumericsFacts();

// Epsilon for training episode `episode` (0-based), carried across lifetimes.
double EpsilonAt(const EpsilonParams& params, int episode);

}  // namespace forage
