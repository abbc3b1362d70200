#include "train/saved_team.h"

#include "core/sha256.h"
#include "results/run_dir.h"
#include "results/schema.h"
#include "suite/loader.h"
#include "train/runner.h"

namespace forage {

SavedTeam LoadSavedTeam(const std::string& run_dir) {
  const results::RunCheck check = results::InspectRun(run_dir);
  if (check.state == results::RunState::kMissing) {
    throw SavedTeamError(run_dir + " holds no forage run (no " + results::kManifest + ")",
                         /*no_run=*/true);
  }
  if (check.state == results::RunState::kDamaged) {
    throw SavedTeamError(run_dir + " is not a complete run: " + check.problem, false);
  }
  SavedTeam team;
  team.manifest = *check.manifest;
  const results::Manifest& m = team.manifest;
  bool has_models = false;
  for (const results::FileEntry& f : m.files) has_models |= results::IsModelFile(f.name);
  if (!has_models) {
    throw SavedTeamError(run_dir +
                             " has no model files: the run was made without "
                             "run.save_models = true (set it in its suite and run it again)",
                         false);
  }
  // config.toml is itself a suite of the one run.
  const Suite suite = LoadSuite(run_dir + "/config.toml");
  if (suite.cells.size() != 1 || suite.cells[0].config.run.seeds.size() != 1) {
    throw SavedTeamError(run_dir + "/config.toml is not the config of one run", true);
  }
  team.config = suite.cells[0].config;
  team.seed = team.config.run.seeds[0];
  if (ConfigSha256(team.config, team.seed) != m.config_sha256) {
    throw SavedTeamError(run_dir +
                             "/config.toml does not give the manifest's config_sha256 (made "
                             "by another forage version?)",
                         false);
  }
  team.learner = MakeTeamLearner(team.config, static_cast<std::uint64_t>(team.seed));
  // Each model file read again and checked against the manifest as it is loaded.
  auto read_model = [&](const std::string& name) -> std::string {
    const results::FileEntry* entry = m.FindFile(name);
    if (!entry) {
      throw ModelError("its manifest lists no " + name + " (a " + team.config.run.approach +
                       " run saves it)");
    }
    const auto text = results::ReadText(run_dir + "/" + name);
    if (!text || Sha256Hex(*text) != entry->sha256) {
      throw ModelError(name + ": missing, or its sha256 differs from the manifest's");
    }
    return *text;
  };
  try {
    team.learner->LoadModels(read_model);
  } catch (const ModelError& e) {
    throw SavedTeamError(run_dir + ": " + e.what(), false);
  }
  return team;
}

}  // namespace forage
