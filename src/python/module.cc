// The foraging world for Python (`import forage_env`): the runner's own World, greedy
// adversaries, observations and streams behind two small cores: EnvCore, which
// forage_env/__init__.py dresses as a PettingZoo-style parallel environment, and
// VectorCore (many worlds stepped in one call), which forage_env/vector.py dresses as a
// Gymnasium-style vector environment. Torch-free.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agents/scripted.h"
#include "config/config.h"
#include "env/world.h"
#include "python/value_errors.h"
#include "suite/loader.h"
#include "suite/select.h"

namespace py = pybind11;

namespace forage {
namespace {

Config LoadCell(const std::string& suite_path, const std::string& cell,
                const std::vector<std::pair<std::string, std::string>>& overrides) {
  const Suite suite = LoadSuite(suite_path);
  const Config& base = WorldCell(suite, cell).config;
  if (overrides.empty()) return base;
  return WithOverrides(base, overrides, suite_path + " (overrides)");
}

void CheckPhase(const std::string& phase) {
  if (phase != "simulate" && phase != "eval") {
    throw py::value_error("phase '" + phase + "': it is 'simulate' or 'eval'");
  }
}

// The grid of `world` into out (size x size bytes, [y, x]): 1 where a resource lies.
void WriteResources(const World& world, std::uint8_t* out) {
  for (int y = 0; y < world.size(); ++y)
    for (int x = 0; x < world.size(); ++x) *out++ = world.resource({x, y});
}

// One world as `forage simulate` plays it: the world, the adversaries' greedy policy and
// the world's streams. EnvCore and VectorCore play worlds only through it, so that a
// world of the vector is the parallel environment's world by construction.
class PlayedWorld {
 public:
  explicit PlayedWorld(const WorldConfig& config)
      : world_(config),
        greedy_(config.env.radius),
        actions_(world_.num_agents()),
        outcomes_(world_.num_agents()) {}

  const World& world() const { return world_; }
  int team_size() const { return 1 + world_.num_allies(); }
  bool started() const { return streams_.has_value(); }
  const std::string& phase() const { return phase_; }
  int episode() const { return episode_; }
  int step_count() const { return t_; }
  // The last step's outcome of every agent by id, adversaries included.
  const std::vector<StepOutcome>& outcomes() const { return outcomes_; }

  // A seed starts the streams anew at its first episode; without one the next episode of
  // the same streams is played (seed 0 when there are none yet, or the phase changes).
  // Phase "simulate": the worlds of `forage simulate` (the leader at the centre in the
  // first episode); "eval": those of a run's evaluation (WorldStreams(seed, "eval"),
  // spawned around the centre every episode). `phase` is checked by the caller.
  void Reset(std::optional<std::uint64_t> seed, const std::string& phase) {
    if (seed || !streams_ || phase != phase_) {
      streams_.emplace(seed.value_or(0), phase);
      phase_ = phase;
      episode_ = 0;
    } else {
      ++episode_;
    }
    world_.Reset(world_.num_allies(), /*leader_at_centre=*/phase_ == "simulate" && episode_ == 0,
                 *streams_);
    t_ = 0;
  }

  // The team's actions (index = agent id, each in 0..kNumActions - 1: the caller checks
  // them) and the adversaries' greedy ones, all from the same pre-step state, then one
  // joint step.
  template <typename Int>
  void Step(const Int* team_actions) {
    for (int id = 0; id < team_size(); ++id) actions_[id] = static_cast<Action>(team_actions[id]);
    for (AgentId id = world_.first_adversary(); id < world_.num_agents(); ++id) {
      actions_[id] = greedy_.Choose(world_, id, streams_->adversaries);
    }
    world_.Step(actions_, *streams_, outcomes_);
    ++t_;
  }

  // The team's observations, agent after agent, each written in place by World::Observe.
  void ObserveTeam(float* out) const {
    for (int id = 0; id < team_size(); ++id) {
      world_.Observe(id, out + static_cast<std::size_t>(id) * world_.observation_size());
    }
  }

 private:
  World world_;
  GreedyPolicy greedy_;
  std::optional<WorldStreams> streams_;
  std::vector<Action> actions_;
  std::vector<StepOutcome> outcomes_;
  std::string phase_ = "simulate";
  int episode_ = 0, t_ = 0;
};

// One environment, so that the same seed and team actions give the same episode as the
// trace of `forage simulate`.
class EnvCore {
 public:
  EnvCore(const std::string& suite_path, const std::string& cell,
          const std::vector<std::pair<std::string, std::string>>& overrides)
      : config_(LoadCell(suite_path, cell, overrides)), played_(config_.world) {}

  int team_size() const { return played_.team_size(); }
  int num_agents() const { return world().num_agents(); }
  int window() const { return config_.world.env.window(); }
  int size() const { return world().size(); }
  int steps() const { return config_.world.env.steps; }
  int step_count() const { return played_.step_count(); }
  int episode() const { return played_.episode(); }
  std::string config_toml() const { return ResolvedToml(config_); }

  // PlayedWorld::Reset's seeds and phases.
  py::list Reset(std::optional<std::uint64_t> seed, const std::string& phase) {
    CheckPhase(phase);
    played_.Reset(seed, phase);
    return Observations();
  }

  // One joint step (PlayedWorld::Step). Returns (observations, outcomes).
  py::tuple Step(const std::vector<int>& team_actions) {
    if (!played_.started()) throw std::logic_error("step() before reset()");
    if (step_count() >= steps()) {
      throw std::logic_error("step() after the episode ended: call reset()");
    }
    if (static_cast<int>(team_actions.size()) != team_size()) {
      throw py::value_error("step() needs one action per team agent");
    }
    for (int action : team_actions) {
      if (action < 0 || action >= kNumActions) {
        throw py::value_error("action " + std::to_string(action) +
                              " is not one of 0..3 (up, down, left, right)");
      }
    }
    played_.Step(team_actions.data());
    py::list outcomes;
    for (const StepOutcome& o : played_.outcomes()) {
      outcomes.append(py::make_tuple(o.collected, o.r_c, o.r_e, o.r_a));
    }
    return py::make_tuple(Observations(), outcomes);
  }

  // Every agent's (x, y), adversaries included.
  std::vector<std::pair<int, int>> Positions() const {
    std::vector<std::pair<int, int>> out;
    for (AgentId id = 0; id < world().num_agents(); ++id)
      out.emplace_back(world().position(id).x, world().position(id).y);
    return out;
  }

  // The grid: 1 where a resource lies, indexed [y, x].
  py::array_t<std::uint8_t> Resources() const {
    py::array_t<std::uint8_t> grid({size(), size()});
    WriteResources(world(), grid.mutable_data());
    return grid;
  }

  // An RGB picture, `scale` pixels per cell: resources green, the leader blue, allies
  // light blue, adversaries red.
  py::array_t<std::uint8_t> Render(int scale) const {
    const int n = size() * scale;
    py::array_t<std::uint8_t> img({n, n, 3});
    auto px = img.mutable_unchecked<3>();
    auto fill = [&](Pos p, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
      for (int dy = 0; dy < scale; ++dy)
        for (int dx = 0; dx < scale; ++dx) {
          px(p.y * scale + dy, p.x * scale + dx, 0) = r;
          px(p.y * scale + dy, p.x * scale + dx, 1) = g;
          px(p.y * scale + dy, p.x * scale + dx, 2) = b;
        }
    };
    for (int y = 0; y < size(); ++y)
      for (int x = 0; x < size(); ++x)
        world().resource({x, y}) ? fill({x, y}, 60, 170, 60) : fill({x, y}, 255, 255, 255);
    for (AgentId id = 0; id < world().num_agents(); ++id) {
      const Role role = world().role(id);
      if (role == Role::kAdversary) fill(world().position(id), 210, 40, 40);
      if (role == Role::kAlly) fill(world().position(id), 110, 170, 230);
    }
    fill(world().position(0), 20, 60, 200);
    return img;
  }

 private:
  const World& world() const { return played_.world(); }

  // One new array per team agent, written in place by World::Observe: the only copy.
  py::list Observations() const {
    py::list out;
    const int w = window();
    for (int id = 0; id < team_size(); ++id) {
      py::array_t<float> obs({kObsChannels, w, w});
      world().Observe(id, obs.mutable_data());
      out.append(std::move(obs));
    }
    return out;
  }

  Config config_;
  PlayedWorld played_;
};

// "(2, 5)": a shape as numpy prints it, for the messages.
std::string ShapeText(const py::array& a) {
  std::string text = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) {
    text += (d ? ", " : "") + std::to_string(a.shape(d));
  }
  return text + (a.ndim() == 1 ? ",)" : ")");
}

int CheckedNumEnvs(int num_envs) {
  if (num_envs < 1) {
    throw py::value_error("num_envs " + std::to_string(num_envs) + ": it is 1 or more");
  }
  return num_envs;
}

// What one VectorCore::Step returns, allocated with the GIL held; the step writes every
// element, so nothing is initialised here.
struct VectorStepArrays {
  VectorStepArrays(int num_envs, int team, int window)
      : observations({num_envs, team, kObsChannels, window, window}),
        rewards({num_envs, team}),
        r_c({num_envs, team}),
        r_e({num_envs, team}),
        r_a({num_envs, team}),
        terminations({num_envs, team}),
        truncations({num_envs, team}),
        collected({num_envs, team}),
        stepped(num_envs) {}

  // Gymnasium's (observations, rewards, terminations, truncations, infos), the infos
  // with its masks: "_r_c" and the others are True where the world stepped. Built here,
  // not in Python, as it is most of a call's cost at a few worlds.
  py::tuple Tuple() const {
    py::dict infos;
    infos["r_c"] = r_c;
    infos["r_e"] = r_e;
    infos["r_a"] = r_a;
    infos["collected"] = collected;
    for (const char* mask : {"_r_c", "_r_e", "_r_a", "_collected"}) infos[mask] = stepped;
    return py::make_tuple(observations, rewards, terminations, truncations, infos);
  }

  py::array_t<float> observations;
  py::array_t<double> rewards, r_c, r_e, r_a;
  py::array_t<bool> terminations, truncations, collected;
  py::array_t<bool> stepped;  // per world: false where it auto-reset instead of stepping
};

// The same arrays' memory, written by the worlds while the GIL is released.
struct VectorStepOut {
  explicit VectorStepOut(VectorStepArrays& a)
      : observations(a.observations.mutable_data()),
        rewards(a.rewards.mutable_data()),
        r_c(a.r_c.mutable_data()),
        r_e(a.r_e.mutable_data()),
        r_a(a.r_a.mutable_data()),
        terminations(a.terminations.mutable_data()),
        truncations(a.truncations.mutable_data()),
        collected(a.collected.mutable_data()),
        stepped(a.stepped.mutable_data()) {}

  float* observations;
  double *rewards, *r_c, *r_e, *r_a;
  bool *terminations, *truncations, *collected, *stepped;
};

// num_envs worlds of one cell stepped in one call, with Gymnasium's next-step autoreset:
// the step after a world's last one starts its next episode. World i is the PlayedWorld
// an EnvCore plays, seeded as documented in docs/python.md.
class VectorCore {
 public:
  VectorCore(const std::string& suite_path, const std::string& cell,
             const std::vector<std::pair<std::string, std::string>>& overrides, int num_envs)
      : config_(LoadCell(suite_path, cell, overrides)),
        worlds_(CheckedNumEnvs(num_envs), PlayedWorld(config_.world)) {}

  int num_envs() const { return static_cast<int>(worlds_.size()); }
  int team_size() const { return worlds_.front().team_size(); }
  int num_agents() const { return worlds_.front().world().num_agents(); }
  int window() const { return config_.world.env.window(); }
  int size() const { return config_.world.env.size; }
  int steps() const { return config_.world.env.steps; }
  std::string config_toml() const { return ResolvedToml(config_); }

  // Every world starts an episode. seeds[i] starts world i's streams anew; without seeds
  // each world plays its next episode, except on the first reset and when the phase
  // changes, where world i takes seed i (as seeds [0, 1, ...] would).
  py::array_t<float> Reset(std::optional<std::vector<std::uint64_t>> seeds,
                           const std::string& phase) {
    CheckPhase(phase);
    if (seeds && static_cast<int>(seeds->size()) != num_envs()) {
      throw py::value_error(std::to_string(seeds->size()) + " seeds for " +
                            std::to_string(num_envs()) + " worlds: give one per world");
    }
    const PlayedWorld& first = worlds_.front();
    const bool restart = seeds || !first.started() || phase != first.phase();
    for (int i = 0; i < num_envs(); ++i) {
      std::optional<std::uint64_t> seed;
      if (restart) seed = seeds ? (*seeds)[i] : static_cast<std::uint64_t>(i);
      worlds_[i].Reset(seed, phase);
    }
    py::array_t<float> observations({num_envs(), team_size(), kObsChannels, window(), window()});
    float* out = observations.mutable_data();
    for (const PlayedWorld& played : worlds_) {
      played.ObserveTeam(out);
      out += static_cast<std::size_t>(team_size()) * played.world().observation_size();
    }
    return observations;
  }

  // One step of every world, actions[i, id] for team agent id of world i. Returns
  // VectorStepArrays::Tuple().
  py::tuple Step(const py::array& actions) {
    if (!worlds_.front().started()) throw std::logic_error("step() before reset()");
    const py::array_t<std::int64_t> checked = CheckedActions(actions);
    VectorStepArrays arrays(num_envs(), team_size(), window());
    const VectorStepOut out(arrays);
    {
      // The worlds touch no Python object: other Python threads run meanwhile.
      py::gil_scoped_release release;
      for (int i = 0; i < num_envs(); ++i) {
        StepWorld(i, checked.data() + static_cast<std::size_t>(i) * team_size(), out);
      }
    }
    return arrays.Tuple();
  }

  // [i, id] = (x, y) of agent id of world i, the team first (leader 0), then the
  // adversaries.
  py::array_t<int> Positions() const {
    py::array_t<int> out({num_envs(), num_agents(), 2});
    int* p = out.mutable_data();
    for (const PlayedWorld& played : worlds_) {
      for (AgentId id = 0; id < num_agents(); ++id) {
        *p++ = played.world().position(id).x;
        *p++ = played.world().position(id).y;
      }
    }
    return out;
  }

  // [i, y, x] = 1 where a resource lies in world i.
  py::array_t<std::uint8_t> Resources() const {
    py::array_t<std::uint8_t> out({num_envs(), size(), size()});
    std::uint8_t* p = out.mutable_data();
    for (const PlayedWorld& played : worlds_) {
      WriteResources(played.world(), p);
      p += static_cast<std::size_t>(size()) * size();
    }
    return out;
  }

  std::vector<int> Episodes() const {
    std::vector<int> out;
    for (const PlayedWorld& played : worlds_) out.push_back(played.episode());
    return out;
  }

  std::vector<int> StepCounts() const {
    std::vector<int> out;
    for (const PlayedWorld& played : worlds_) out.push_back(played.step_count());
    return out;
  }

 private:
  // The actions as a C-ordered int64 array, or the error naming what is wrong with them:
  // the dtype (TypeError), the shape or a value (ValueError).
  py::array_t<std::int64_t> CheckedActions(const py::array& actions) const {
    const char kind = actions.dtype().kind();
    if (kind != 'i' && kind != 'u') {
      throw py::type_error("actions of dtype " + std::string(py::str(actions.dtype())) +
                           ": step() takes integers 0..3 (up, down, left, right)");
    }
    if (actions.ndim() != 2 || actions.shape(0) != num_envs() || actions.shape(1) != team_size()) {
      throw py::value_error("actions of shape " + ShapeText(actions) +
                            ": step() takes (num_envs, team agents) = (" +
                            std::to_string(num_envs()) + ", " + std::to_string(team_size()) + ")");
    }
    auto checked =
        py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(actions);
    if (!checked) throw py::type_error("actions: not convertible to int64");
    const std::int64_t* values = checked.data();
    for (py::ssize_t k = 0; k < checked.size(); ++k) {
      const std::int64_t a = values[k];
      // An unsigned value beyond int64 reads as negative here, and is refused all the same.
      if (a < 0 || a >= kNumActions) {
        throw py::value_error("actions[" + std::to_string(k / team_size()) + ", " +
                              std::to_string(k % team_size()) + "] = " + std::to_string(a) +
                              " is not one of 0..3 (up, down, left, right)");
      }
    }
    return checked;
  }

  // World i's part of a step. A world whose episode ended on the previous step starts its
  // next episode instead and ignores its actions (rewards 0, nothing collected, not
  // truncated, stepped false); any other world takes one joint step.
  void StepWorld(int i, const std::int64_t* team_actions, const VectorStepOut& out) {
    PlayedWorld& played = worlds_[i];
    const bool autoreset = played.step_count() >= steps();
    if (autoreset) {
      played.Reset(std::nullopt, played.phase());
    } else {
      played.Step(team_actions);
    }
    const bool truncated = !autoreset && played.step_count() >= steps();
    const std::size_t first = static_cast<std::size_t>(i) * team_size();
    for (int id = 0; id < team_size(); ++id) {
      const StepOutcome o = autoreset ? StepOutcome{} : played.outcomes()[id];
      out.rewards[first + id] = o.reward();
      out.r_c[first + id] = o.r_c;
      out.r_e[first + id] = o.r_e;
      out.r_a[first + id] = o.r_a;
      out.collected[first + id] = o.collected;
      out.terminations[first + id] = false;  // the episode has no terminal state
      out.truncations[first + id] = truncated;
    }
    out.stepped[i] = !autoreset;
    played.ObserveTeam(out.observations + first * played.world().observation_size());
  }

  Config config_;
  std::vector<PlayedWorld> worlds_;
};

}  // namespace
}  // namespace forage

PYBIND11_MODULE(_forage_env, m) {
  m.doc() = "forage's foraging world (the C++ core of forage_env)";
  forage::RaiseAsValueError<forage::SuiteError>();
  py::class_<forage::EnvCore>(m, "EnvCore")
      .def(py::init<const std::string&, const std::string&,
                    const std::vector<std::pair<std::string, std::string>>&>(),
           py::arg("suite"), py::arg("cell"), py::arg("overrides"))
      .def_property_readonly("team_size", &forage::EnvCore::team_size)
      .def_property_readonly("num_agents", &forage::EnvCore::num_agents)
      .def_property_readonly("window", &forage::EnvCore::window)
      .def_property_readonly("size", &forage::EnvCore::size)
      .def_property_readonly("steps", &forage::EnvCore::steps)
      .def_property_readonly("step_count", &forage::EnvCore::step_count)
      .def_property_readonly("episode", &forage::EnvCore::episode)
      .def("config_toml", &forage::EnvCore::config_toml)
      .def("reset", &forage::EnvCore::Reset, py::arg("seed") = py::none(),
           py::arg("phase") = "simulate")
      .def("step", &forage::EnvCore::Step, py::arg("team_actions"))
      .def("positions", &forage::EnvCore::Positions)
      .def("resources", &forage::EnvCore::Resources)
      .def("render", &forage::EnvCore::Render, py::arg("scale") = 4);

  py::class_<forage::VectorCore>(m, "VectorCore")
      .def(py::init<const std::string&, const std::string&,
                    const std::vector<std::pair<std::string, std::string>>&, int>(),
           py::arg("suite"), py::arg("cell"), py::arg("overrides"), py::arg("num_envs"))
      .def_property_readonly("num_envs", &forage::VectorCore::num_envs)
      .def_property_readonly("team_size", &forage::VectorCore::team_size)
      .def_property_readonly("num_agents", &forage::VectorCore::num_agents)
      .def_property_readonly("window", &forage::VectorCore::window)
      .def_property_readonly("size", &forage::VectorCore::size)
      .def_property_readonly("steps", &forage::VectorCore::steps)
      .def("config_toml", &forage::VectorCore::config_toml)
      .def("reset", &forage::VectorCore::Reset, py::arg("seeds") = py::none(),
           py::arg("phase") = "simulate")
      .def("step", &forage::VectorCore::Step, py::arg("actions"))
      .def("positions", &forage::VectorCore::Positions)
      .def("resources", &forage::VectorCore::Resources)
      .def("episodes", &forage::VectorCore::Episodes)
      .def("step_counts", &forage::VectorCore::StepCounts);
}
