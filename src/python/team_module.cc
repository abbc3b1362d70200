// Saved teams for Python (forage_env.load_team): a run's networks (run.save_models) loaded
// by the same code as `forage eval` (train/saved_team.h) and acting as in evaluation
// (epsilon 0, argmax). Its own extension, so that `import forage_env` alone does not
// load LibTorch.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>
#include <vector>

#include "env/world.h"
#include "numerics/numerics.h"
#include "python/value_errors.h"
#include "suite/loader.h"
#include "train/external.h"
#include "train/saved_team.h"

namespace py = pybind11;

namespace forage {
namespace {

class TeamCore {
 public:
  explicit TeamCore(const std::string& run_dir) : team_(Load(run_dir)), world_(team_.config.world) {
    world_.SetActiveAllies(team_.learner->ActiveAllies(team_.config.run.lifetimes));
    actions_.resize(world_.team().size());
  }

  int team_size() const { return static_cast<int>(world_.team().size()); }
  int window() const { return team_.config.world.env.window(); }
  std::string approach() const { return team_.config.run.approach; }
  std::int64_t seed() const { return team_.seed; }
  std::string config_toml() const { return ResolvedToml(team_.config, team_.seed); }

  // One action per team agent from their observations (team order), as in evaluation.
  std::vector<int> Act(
      const std::vector<py::array_t<float, py::array::c_style | py::array::forcecast>>& obs) {
    const size_t n = world_.team().size(), os = world_.observation_size();
    if (obs.size() != n) throw py::value_error("act() needs one observation per team agent");
    buffer_.resize(n * os);
    for (size_t i = 0; i < n; ++i) {
      if (static_cast<size_t>(obs[i].size()) != os) {
        throw py::value_error("an observation of this team is 3 x " + std::to_string(window()) +
                              " x " + std::to_string(window()) + " floats");
      }
      std::memcpy(buffer_.data() + i * os, obs[i].data(), os * sizeof(float));
    }
    team_.learner->Act(world_, buffer_.data(), /*epsilon=*/0.0, actions_);
    std::vector<int> out;
    for (Action a : actions_) out.push_back(static_cast<int>(a));
    return out;
  }

 private:
  static SavedTeam Load(const std::string& run_dir) {
    // The run's numerics mode, so that its networks compute the run's bits.
    numerics::Mode mode = numerics::Mode::kPortable;
    SavedTeam team = LoadSavedTeam(run_dir);
    numerics::ParseMode(team.manifest.numerics, &mode);
    if (const std::string problem = numerics::SetUp(mode); !problem.empty()) {
      throw std::runtime_error(problem);
    }
    InitLearningThread();
    return team;
  }

  SavedTeam team_;
  World world_;
  std::vector<Action> actions_;
  std::vector<float> buffer_;
};

// forage_env.evaluate's C++ half: POLICY, a Python callable from the team's observations
// (a team x 3 x window x window float32 array, World::team() order) to one action each,
// played on the evaluation worlds of SUITE_PATH's cell CELL and seed SEED and written to
// DIR by WriteExternalRun. SUITE_NAME and CELL_NAME, when given, are what the manifest
// calls them (a run directory's config.toml is a suite of its own).
int EvaluateExternal(const std::string& suite_path, const std::string& cell, std::int64_t seed,
                     const std::string& dir, const ExternalTeam& team, const py::function& policy,
                     const std::string& suite_name, const std::string& cell_name) {
  const Suite suite = LoadSuite(suite_path);
  ExternalRun run{suite_name.empty() ? suite.name : suite_name,
                  cell_name.empty() ? cell : cell_name, ExternalCellConfig(suite, cell), seed, dir};
  const TeamPolicy call = [&](const World& world, const float* obs, std::span<Action> out) {
    const py::ssize_t n = static_cast<py::ssize_t>(out.size()), w = run.config.world.env.window();
    py::array_t<float> batch({n, py::ssize_t{3}, w, w});
    std::memcpy(batch.mutable_data(), obs, n * world.observation_size() * sizeof(float));
    const auto actions =
        py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>(policy(batch));
    if (actions.size() != n) {
      throw py::value_error("the policy returned " + std::to_string(actions.size()) +
                            " actions for a team of " + std::to_string(n));
    }
    for (py::ssize_t i = 0; i < n; ++i) {
      const std::int64_t a = actions.data()[i];
      if (a < 0 || a >= kNumActions) {
        throw py::value_error("the policy returned action " + std::to_string(a) +
                              ": actions are 0..3 (up, down, left, right)");
      }
      out[i] = static_cast<Action>(a);
    }
  };
  return WriteExternalRun(run, team, call);
}

}  // namespace
}  // namespace forage

PYBIND11_MODULE(_forage_team, m) {
  m.doc() = "saved forage teams (the C++ core of forage_env.load_team)";
  forage::RaiseAsValueError<forage::SavedTeamError, forage::SuiteError, std::invalid_argument>();
  py::class_<forage::TeamCore>(m, "TeamCore")
      .def(py::init<const std::string&>(), py::arg("run_dir"))
      .def_property_readonly("team_size", &forage::TeamCore::team_size)
      .def_property_readonly("window", &forage::TeamCore::window)
      .def_property_readonly("approach", &forage::TeamCore::approach)
      .def_property_readonly("seed", &forage::TeamCore::seed)
      .def("config_toml", &forage::TeamCore::config_toml)
      .def("act", &forage::TeamCore::Act, py::arg("observations"));
  py::class_<forage::ExternalTeam>(m, "ExternalTeam")
      .def(py::init<>())
      .def_readwrite("approach", &forage::ExternalTeam::approach)
      .def_readwrite("version", &forage::ExternalTeam::version)
      .def_readwrite("facts", &forage::ExternalTeam::facts)
      .def_readwrite("training_episodes", &forage::ExternalTeam::training_episodes)
      .def_readwrite("training_steps", &forage::ExternalTeam::training_steps)
      .def_readwrite("bytes_shared", &forage::ExternalTeam::bytes_shared)
      .def_readwrite("train_cpu_s", &forage::ExternalTeam::train_cpu_s);
  m.def("evaluate_external", &forage::EvaluateExternal, py::arg("suite_path"), py::arg("cell"),
        py::arg("seed"), py::arg("dir"), py::arg("team"), py::arg("policy"), py::arg("suite_name"),
        py::arg("cell_name"));
}
