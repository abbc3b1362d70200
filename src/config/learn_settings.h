// The parameters of learning and of a run: tables [run], [network], [dqn], [epsilon] and
// [mutation] of a suite file. Torch-free, so that the suite loader and the docs read them
// without linking LibTorch.
#pragma once

#include <string>
#include <string_view>

#include "config/approaches.h"
#include "core/param.h"

namespace forage {

#define FORAGE_RUN_PARAMS(X)                                                                 \
  X(std::string, approach, "sharing", OneOf(kApproaches), "",                                \
    "sharing: one DQN leader, allies on mutated copies; marl: every team agent learns; "     \
    "centralised: one DQN acts for the whole team; shared-dqn (beyond the paper): one DQN "  \
    "every team agent acts on and trains on all their transitions (parameter sharing)")      \
  X(int, lifetimes, 10, Range(1, 1000000), "lifetimes",                                      \
    "training lifetimes; the leader's model is shared at the end of each")                   \
  X(int, episodes_per_lifetime, 40, Range(1, 100000000), "episodes",                         \
    "training episodes per lifetime")                                                        \
  X(int, total_episodes, 0, Range(0, 100000000), "episodes",                                 \
    "declared training total: when > 0, lifetimes x episodes_per_lifetime must equal it")    \
  X(int, eval_episodes, 50, Range(0, 100000000), "episodes",                                 \
    "evaluation episodes after training: epsilon 0, no learning, no sharing")                \
  X(IntList, seeds, (IntList{0}), NonEmptyList(0), "", "seeds to run, one run per seed")     \
  X(int, trace_eval, 0, Range(0, 100000000).With(kOutputOnly), "episodes",                   \
    "write trace.csv and resources.csv of this many evaluation episodes of each run "        \
    "(output only: not part of config_sha256)")                                              \
  X(bool, save_models, false, ParamCheck{}.With(kOutputOnly | kRecordedWhenSet), "",         \
    "write the team's final networks beside the results (leader.pt and ally-K.pt, "          \
    "agent-K.pt, central.pt or shared.pt; LibTorch's format) for forage eval (output only: " \
    "not part of config_sha256; named in config.toml and the manifest only when true)")      \
  X(std::string, plan, "", ParamCheck{}.With(kOutputOnly | kNotRecorded), "",                \
    "the analysis plan the runs answer to: a file, relative to the directory of the suite "  \
    "file (or absolute), that must exist; each run's manifest records it as plan and the "   \
    "sha256 of its bytes as plan_sha256, and forage run refuses to skip a complete run "     \
    "made under another plan; \"\": no plan (output only: not part of config_sha256 nor "    \
    "config.toml; set in [run], not a sweep axis)")

#define FORAGE_NETWORK_PARAMS(X)                         \
  X(int, conv1_channels, 16, Range(1, 4096), "channels", \
    "output channels of the 3x3 conv (padding 1)")       \
  X(int, conv2_channels, 32, Range(1, 4096), "channels", \
    "output channels of the 3x3 stride-2 conv")          \
  X(int, hidden, 128, Range(1, 65536), "units", "units of the fully connected hidden layer")

#define FORAGE_DQN_PARAMS(X)                                                                \
  X(double, learning_rate, 0.001, Range(0, 10), "",                                         \
    "step size of dqn.optimizer (the paper's Table II gives 0.01)")                         \
  X(std::string, optimizer, "adam", OneOf("adam|sgd|rmsprop").With(kRecordedWhenSet), "",   \
    "open (the paper gives only \"learning rate 0.01\" and the tabular update rule): adam " \
    "(SPEC, torch defaults); sgd: plain gradient steps, no momentum; rmsprop: torch "       \
    "defaults (alpha 0.99, eps 1e-8)")                                                      \
  X(double, discount, 0.8, Range(0, 1), "", "gamma, the discount factor")                   \
  X(int, batch_size, 32, Range(1, 65536), "transitions", "minibatch size of one update")    \
  X(int, replay_capacity, 10000, Range(1, 100000000), "transitions",                        \
    "replay memory size per learner (oldest overwritten)")                                  \
  X(int, warmup, 1000, Range(0, 100000000), "transitions",                                  \
    "transitions stored before the first update")                                           \
  X(int, update_every, 4, Range(1, 1000000), "steps", "one optimiser update every K steps") \
  X(int, target_update, 250, Range(1, 100000000), "updates",                                \
    "hard copy of the online network into the target network every N updates")              \
  X(double, grad_clip, 10.0, Range(0, 1e12), "", "gradient-norm clip; 0 disables it")       \
  X(double, huber_delta, 1.0, Range(1e-12, 1e12), "", "Huber loss threshold")

#define FORAGE_EPSILON_PARAMS(X)                                                             \
  X(std::string, schedule, "multiplicative", OneOf("multiplicative|exponential"), "",        \
    "multiplicative: eps <- max(min, eps * decay) once per episode; exponential: "           \
    "eps = max(min, start * exp(-decay * episode)), the paper's formula read literally")     \
  X(double, start, 1.0, Range(0, 1), "probability", "epsilon at the first training episode") \
  X(double, decay, 0.995, Range(0, 1e6), "",                                                 \
    "decay factor (multiplicative) or rate (exponential)")                                   \
  X(double, min, 0.1, Range(0, 1), "probability", "floor of epsilon")

// Model sharing's channel: what reaches each ally at a sharing. Every default is today's
// perfect channel, so a suite that sets none of them has the bits and config_sha256 it had.
#define FORAGE_CHANNEL_PARAMS(X)                                                            \
  X(std::string, precision, "fp32", OneOf("fp32|fp16|int8").With(kRecordedWhenSet), "",    \
    "each sent weight as fp32 (SPEC), fp16, or int8 with one fp32 scale per tensor "        \
    "(max |value| / 127); the ally acts on the decoded weights, the leader keeps its fp32") \
  X(double, loss, 0.0, Range(0, 1).With(kRecordedWhenSet), "probability",                   \
    "each transmission to each ally is lost with this probability (its own stream); a "     \
    "lost share leaves the ally on its last received model (the leader's initial network "  \
    "before any)")                                                                           \
  X(double, top_fraction, 1.0, Range(0, 1).With(kRecordedWhenSet), "fraction",              \
    "1 (SPEC): the whole network; below 1: only the change since the ally's last received " \
    "model, that fraction of the weights with the largest change by magnitude, each with " \
    "a 4-byte index")

#define FORAGE_MUTATION_PARAMS(X)                                                           \
  X(double, sigma, 0.01, Range(0, 1e6), "",                                                 \
    "std dev of the noise added to each parameter at a sharing")                            \
  X(std::string, mode, "absolute", OneOf("absolute|relative"), "",                          \
    "absolute: p + sigma N(0,1); relative: p + sigma mean|p| N(0,1), per tensor")           \
  X(double, probability, 1.0, Range(0, 1).With(kRecordedWhenSet), "probability",            \
    "open (each parameter is \"evaluated for potential mutation\"): each scalar is "        \
    "perturbed with this probability; 1 (SPEC): every scalar")                              \
  X(std::string, lineage, "fresh", OneOf("fresh|persistent").With(kRecordedWhenSet), "",    \
    "open: fresh (SPEC): at every sharing each ally gets the leader plus new noise; "       \
    "persistent: each ally's noise is drawn once and kept, so ally k stays one individual " \
    "across lifetimes")

struct RunParams {
  FORAGE_RUN_PARAMS(FORAGE_DECLARE_FIELD)
  int training_episodes() const { return lifetimes * episodes_per_lifetime; }
};
struct NetworkParams {
  FORAGE_NETWORK_PARAMS(FORAGE_DECLARE_FIELD)
};
struct DqnParams {
  FORAGE_DQN_PARAMS(FORAGE_DECLARE_FIELD)
};
struct EpsilonParams {
  FORAGE_EPSILON_PARAMS(FORAGE_DECLARE_FIELD)
};
struct ChannelParams {
  FORAGE_CHANNEL_PARAMS(FORAGE_DECLARE_FIELD)
  // Today's perfect channel: the whole fp32 network, never lost.
  bool perfect() const { return precision == "fp32" && loss == 0 && top_fraction >= 1; }
};
struct MutationParams {
  FORAGE_MUTATION_PARAMS(FORAGE_DECLARE_FIELD)
};

}  // namespace forage
