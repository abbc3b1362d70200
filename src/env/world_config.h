// The parameters of the world: tables [env] and [reward] of a suite file.
#pragma once

#include "core/param.h"

namespace forage {

// X(type, name, default, check, unit, doc). Key names are fixed: other tools read them.
#define FORAGE_ENV_PARAMS(X)                                                                \
  X(int, size, 100, Range(2, 4096), "cells", "cells per side of the square grid")           \
  X(double, density, 0.1, Range(0, 1), "probability",                                       \
    "probability that a cell no agent stands on holds a resource at reset")                 \
  X(int, steps, 200, Range(1, 100000000), "steps", "time steps per episode")                \
  X(int, radius, 10, Range(1, 4096), "cells",                                               \
    "visible area radius of every agent; the window is 2r+1 cells a side")                  \
  X(double, spawn_sigma, -1.0, Range(-1, 1e6), "cells",                                     \
    "std dev per axis of the normal spawn around the centre; -1 means size/10")             \
  X(int, allies, 4, Range(0, 10000), "agents", "allies besides the leader")                 \
  X(int, adversaries, 5, Range(0, 10000), "agents", "greedy adversaries")                   \
  X(std::string, move_order, "simultaneous",                                                \
    OneOf("simultaneous|sequential|shuffled").With(kRecordedWhenSet), "",                   \
    "open (the paper does not say how moves and collections are ordered): simultaneous "    \
    "(SPEC): every agent moves, then contested cells go to one contender at random; "       \
    "sequential: agents move and collect one after another in id order (leader, allies, "   \
    "adversaries), so the first mover takes a contested cell; shuffled: the same in a new " \
    "random order each step, drawn from the contest stream")                                \
  X(double, sensor_noise, 0.0, Range(0, 1).With(kRecordedWhenSet), "probability",           \
    "beyond the paper: each cell an agent sees is misread with this probability (a "        \
    "resource seen where there is none, or missed), fresh each step, from the sensor "      \
    "stream; the greedy adversaries read the same noisy view of their window")              \
  X(double, actuator_failure, 0.0, Range(0, 1).With(kRecordedWhenSet), "probability",       \
    "beyond the paper: each chosen move is replaced by staying in place with this "         \
    "probability, from the actuator stream")                                                \
  X(std::string, limits_apply_to, "all", OneOf("all|team").With(kRecordedWhenSet), "",      \
    "whom sensor_noise and actuator_failure affect: all (the team and the adversaries "     \
    "alike) or team")

#define FORAGE_REWARD_PARAMS(X)                                                                    \
  X(double, collect, 1.0, Range(0, 1e9), "reward", "Rc: base reward for collecting a resource")    \
  X(double, w_adversary, 0.5, Range(-1e9, 1e9), "weight",                                          \
    "we: weight of Re, the reward for collecting close to adversaries")                            \
  X(double, w_ally, 0.5, Range(-1e9, 1e9), "weight",                                               \
    "wa: weight of Ra, the reward for collecting far from the other team agents")                  \
  X(std::string, shaping, "on_collect", OneOf("on_collect|every_step").With(kRecordedWhenSet), "", \
    "open (\"R = Rc + Rc(we Re + wa Ra)\"): on_collect (SPEC): the whole of R is paid when "       \
    "a resource is collected; every_step: we Re + wa Ra is paid every step (Rc not "               \
    "factored in) and Rc on collection")

struct EnvParams {
  FORAGE_ENV_PARAMS(FORAGE_DECLARE_FIELD)
  // spawn_sigma with the -1 default resolved.
  double ResolvedSpawnSigma() const { return spawn_sigma < 0 ? size / 10.0 : spawn_sigma; }
  int window() const { return 2 * radius + 1; }
  int max_distance() const { return 2 * (size - 1); }
};

struct RewardParams {
  FORAGE_REWARD_PARAMS(FORAGE_DECLARE_FIELD)
};

struct WorldConfig {
  EnvParams env;
  RewardParams reward;
};

}  // namespace forage
