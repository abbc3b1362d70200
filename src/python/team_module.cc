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

}  // namespace
}  // namespace forage

PYBIND11_MODULE(_forage_team, m) {
  m.doc() = "saved forage teams (the C++ core of forage_env.load_team)";
  forage::RaiseAsValueError<forage::SavedTeamError, forage::SuiteError>();
  py::class_<forage::TeamCore>(m, "TeamCore")
      .def(py::init<const std::string&>(), py::arg("run_dir"))
      .def_property_readonly("team_size", &forage::TeamCore::team_size)
      .def_property_readonly("window", &forage::TeamCore::window)
      .def_property_readonly("approach", &forage::TeamCore::approach)
      .def_property_readonly("seed", &forage::TeamCore::seed)
      .def("config_toml", &forage::TeamCore::config_toml)
      .def("act", &forage::TeamCore::Act, py::arg("observations"));
}
