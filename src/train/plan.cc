#include "train/plan.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "core/files.h"
#include "core/sha256.h"
#include "learn/cost_model.h"
#include "numerics/numerics.h"
#include "results/manifest.h"
#include "results/publish.h"
#include "results/run_dir.h"
#include "results/schema.h"

namespace forage {
namespace fs = std::filesystem;

namespace {

// Whether the results of `from` hold every output-only file `to` asks for: as many traces,
// and the model files if it asks for them.
bool CoversOutputs(const RunRequest& from, const RunRequest& to) {
  const RunParams &a = from.cell->config.run, &b = to.cell->config.run;
  return a.trace_eval >= b.trace_eval && (a.save_models || !b.save_models);
}

// Whether TO may be a copy of FROM's results: FROM holds the outputs TO asks for, and was
// made under the same analysis plan (a copy of a run made before the plan, or under
// another, would record a plan that was not in force when it was trained).
bool CanCopy(const RunRequest& from, const RunRequest& to) {
  return CoversOutputs(from, to) && from.suite->plan_sha256 == to.suite->plan_sha256;
}

// Why the complete results in run.dir (CHECK) may not be skipped as this run's: they were
// made under another analysis plan than the one the suite names now, or "".
std::string PlanConflict(const RunRequest& run, const results::RunCheck& check) {
  const std::string& there = check.manifest->plan_sha256;
  const std::string& now = run.suite->plan_sha256;
  if (there == now) return "";
  const std::string made =
      there.empty() ? "under no analysis plan" : "under the analysis plan with sha256 " + there;
  const std::string named =
      now.empty() ? "names no analysis plan (run.plan)"
                  : "names the plan " + run.suite->plan_file + ", whose sha256 is now " + now;
  return run.dir + " holds complete results made " + made + ", but suite " + run.suite->path + " " +
         named + ": restore the plan they were made under, or move the directory away " +
         "(it is left as it is)";
}

// Whether a complete run directory holds model files (run.save_models).
bool HasModels(const results::RunCheck& check) {
  if (!check.manifest) return false;
  for (const results::FileEntry& f : check.manifest->files) {
    if (results::IsModelFile(f.name)) return true;
  }
  return false;
}

}  // namespace

void CopyRun(const RunRequest& from, const RunRequest& to) {
  std::vector<std::pair<std::string, std::string>> files;
  for (const auto& entry : fs::directory_iterator(from.dir)) {
    const std::string name = entry.path().filename().string();
    std::string text = ReadFile(entry.path().string());
    if (name == results::kManifest) {
      text = results::CopiedManifestText(results::ParseManifest(text, entry.path().string()),
                                         to.suite->name, to.cell->name, from.id,
                                         to.cell->config.run.plan, to.suite->plan_sha256);
    }
    files.emplace_back(name, text);
  }
  results::PublishRun(to.dir, files);
}

std::vector<RunRequest> ExpandRuns(const std::vector<const Suite*>& suites,
                                   const RunnerOptions& options) {
  std::vector<RunRequest> runs;
  for (const Suite* suite : suites) {
    const std::string base =
        options.per_suite ? options.out_dir + "/" + suite->name : options.out_dir;
    for (const Cell& cell : suite->cells) {
      for (std::int64_t seed : cell.config.run.seeds) {
        if (!options.seeds.empty() &&
            std::find(options.seeds.begin(), options.seeds.end(), seed) == options.seeds.end()) {
          continue;
        }
        RunRequest r{suite, &cell, seed, "", ""};
        r.id = (options.per_suite ? suite->name + "/" : "") + cell.name + "/seed-" +
               std::to_string(seed);
        r.dir = base + "/" + cell.name + "/seed-" + std::to_string(seed);
        runs.push_back(r);
      }
    }
  }
  return runs;
}

std::string ConfigSha256(const Config& config, std::int64_t seed) {
  return Sha256Hex(ResolvedToml(config, seed, /*results_only=*/true));
}

namespace {
// Whether CHECK (of run.dir) is complete results of this run's config and numerics, with
// the model files when the run asks for them.
bool CompleteFor(const results::RunCheck& check, const RunRequest& run) {
  return check.state == results::RunState::kComplete &&
         check.manifest->config_sha256 == ConfigSha256(run.cell->config, run.seed) &&
         results::KeyText(*check.manifest, "numerics") ==
             numerics::ModeName(numerics::CurrentMode()) &&
         (!run.cell->config.run.save_models || HasModels(check));
}
}  // namespace

bool RunComplete(const RunRequest& run) { return CompleteFor(results::InspectRun(run.dir), run); }

namespace {
// Whether forage may write run.dir: absent, a damaged run of forage's (rerun, said so), or
// forage's results of another config only with --force. A user's file or folder there is
// never replaced. Returns the reason it may not, or "".
// CHECK is InspectRun(run.dir), made once by the caller.
std::string RefuseToReplace(const RunRequest& run, const results::RunCheck& check,
                            const RunnerOptions& options) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(run.dir, ec))) return "";
  if (!fs::is_directory(fs::symlink_status(run.dir, ec))) {
    return run.dir + " exists and is not a directory forage wrote: move it away";
  }
  if (check.state == results::RunState::kMissing) {
    return run.dir + " exists and holds no forage manifest" +
           (check.problem.empty() ? "" : " (" + check.problem + ")") +
           ": it is not forage's results, move it away";
  }
  if (check.state == results::RunState::kDamaged) {  // a manifest.json is there: forage's
    std::fprintf(stderr, "rerun %s: damaged results: %s\n", run.id.c_str(), check.problem.c_str());
    return "";
  }
  const std::string sha = ConfigSha256(run.cell->config, run.seed);
  const std::string numerics_there = results::KeyText(*check.manifest, "numerics");
  const std::string numerics_now(numerics::ModeName(numerics::CurrentMode()));
  if (check.manifest->config_sha256 == sha && numerics_there != numerics_now && !options.force) {
    return run.dir + " holds this config's results made under " +
           (numerics_there.empty() ? std::string("the numerics before forage 0.2")
                                   : "--numerics " + numerics_there) +
           ", not --numerics " + numerics_now +
           " (one record, one numerics setting): --force replaces them";
  }
  if (check.manifest->config_sha256 != sha && !options.force) {
    return run.dir + " holds the results of another config (suite " + check.manifest->suite +
           ", cell " + check.manifest->cell + ", config_sha256 " +
           check.manifest->config_sha256.substr(0, 12) + "; this run's is " + sha.substr(0, 12) +
           "): --force replaces them";
  }
  return "";
}
}  // namespace

std::int64_t AvailableMemory() {
  FILE* f = std::fopen("/proc/meminfo", "r");
  if (!f) return 0;
  char line[256];
  std::int64_t kb = 0;
  while (std::fgets(line, sizeof line, f)) {
    if (std::sscanf(line, "MemAvailable: %ld kB", &kb) == 1) break;
  }
  std::fclose(f);
  return kb * 1024;
}

Plan MakePlan(const std::vector<const Suite*>& suites, const RunnerOptions& options) {
  std::vector<RunRequest> runs;                       // to execute
  std::vector<std::pair<size_t, RunRequest>> copies;  // (index in runs or SIZE_MAX, copy)
  std::vector<std::pair<std::string, RunRequest>> done_by_sha;
  std::vector<std::string> run_sha;
  std::vector<std::string> plan_conflicts;
  int refused = 0;
  for (const RunRequest& r : ExpandRuns(suites, options)) {
    if (!options.only.empty() &&
        std::find(options.only.begin(), options.only.end(), r.id) == options.only.end()) {
      continue;
    }
    const std::string sha = ConfigSha256(r.cell->config, r.seed);
    // Each run directory is read and its files hashed once for both questions.
    const results::RunCheck check = results::InspectRun(r.dir);
    if (CompleteFor(check, r)) {
      if (const std::string conflict = PlanConflict(r, check); !conflict.empty()) {
        std::fprintf(stderr, "forage: run %s refused: %s\n", r.id.c_str(), conflict.c_str());
        plan_conflicts.push_back(r.dir);
        continue;
      }
      std::fprintf(stderr, "skip %s: complete results exist\n", r.id.c_str());
      done_by_sha.emplace_back(sha, r);
      continue;
    }
    if (const std::string refusal = RefuseToReplace(r, check, options); !refusal.empty()) {
      std::fprintf(stderr, "forage: run %s refused: %s\n", r.id.c_str(), refusal.c_str());
      ++refused;
      continue;
    }
    if (check.state == results::RunState::kComplete && check.manifest->config_sha256 == sha &&
        r.cell->config.run.save_models && !HasModels(check)) {
      std::fprintf(stderr, "rerun %s: its results have no model files (run.save_models)\n",
                   r.id.c_str());
    }
    // run.trace_eval and run.save_models are left out of the sha (traces and models are
    // extra output, not a different result), so a copy serves only a run that asks for no
    // more traces than its source, and for models only if its source has them.
    size_t same = 0;
    while (same < runs.size() && !(run_sha[same] == sha && CanCopy(runs[same], r))) ++same;
    if (same < runs.size()) {
      copies.emplace_back(same, r);
      continue;
    }
    run_sha.push_back(sha);
    runs.push_back(r);
  }
  // Results of another plan are neither skipped nor replaced: the invocation stops before
  // it writes anything.
  if (!plan_conflicts.empty()) {
    throw results::ResultsError(std::to_string(plan_conflicts.size()) +
                                " complete run(s) were made under another analysis plan than "
                                "the suite names now (" +
                                plan_conflicts.front() +
                                (plan_conflicts.size() > 1 ? ", ..." : "") + "): nothing was run");
  }
  // A run identical to one already complete elsewhere is copied, not rerun.
  for (size_t i = 0; i < runs.size();) {
    auto it = std::find_if(done_by_sha.begin(), done_by_sha.end(), [&](const auto& d) {
      return d.first == run_sha[i] && CanCopy(d.second, runs[i]);
    });
    if (it == done_by_sha.end()) {
      ++i;
      continue;
    }
    try {
      CopyRun(it->second, runs[i]);
      std::fprintf(stderr, "copy %s: same config as %s\n", runs[i].id.c_str(),
                   it->second.id.c_str());
    } catch (const std::exception& e) {
      ++refused;  // a failed copy is a failed run
      std::fprintf(stderr, "forage: run %s failed: %s\n", runs[i].id.c_str(), e.what());
    }
    // Copies waiting on this run can copy from the complete one at once.
    for (auto& c : copies) {
      if (c.first == i) {
        try {
          CopyRun(it->second, c.second);
        } catch (const std::exception& e) {
          ++refused;
          std::fprintf(stderr, "forage: run %s failed: %s\n", c.second.id.c_str(), e.what());
        }
        c.first = SIZE_MAX;
      } else if (c.first != SIZE_MAX && c.first > i) {
        --c.first;
      }
    }
    runs.erase(runs.begin() + static_cast<long>(i));
    run_sha.erase(run_sha.begin() + static_cast<long>(i));
  }
  // Leftovers of interrupted runs are never results; clear them, unless their process
  // is still alive (another array task or `forage run` writing its results).
  for (const RunRequest& r : ExpandRuns(suites, options)) results::ClearStaleTemps(r.dir);
  // Drops runs[i] as failed, and the copies that were to be made of it.
  auto refuse = [&](size_t i) {
    ++refused;
    for (auto& c : copies) {
      if (c.first == i) {
        ++refused;
        c.first = SIZE_MAX;
      } else if (c.first != SIZE_MAX && c.first > i) {
        --c.first;
      }
    }
    runs.erase(runs.begin() + static_cast<long>(i));
    run_sha.erase(run_sha.begin() + static_cast<long>(i));
  };
  // Every output directory must be creatable and writable before the first episode: a run
  // (or a copy waiting on one) that cannot write its results is refused now, not after
  // the training.
  auto unwritable = [](const std::string& dir) {
    const std::string probe = results::TempDirFor(dir);
    std::string error;
    try {
      MakeDirs(probe);
      WriteFileAtomic(probe + "/.probe", "");
    } catch (const OutputError& e) {
      error = e.what();
    }
    std::error_code ec;
    fs::remove_all(probe, ec);
    return error;
  };
  for (auto& [index, copy] : copies) {
    if (index == SIZE_MAX) continue;
    if (const std::string error = unwritable(copy.dir); !error.empty()) {
      std::fprintf(stderr, "forage: run %s refused: %s\n", copy.id.c_str(), error.c_str());
      ++refused;
      index = SIZE_MAX;
    }
  }
  for (size_t i = 0; i < runs.size();) {
    if (const std::string error = unwritable(runs[i].dir); !error.empty()) {
      std::fprintf(stderr, "forage: run %s refused: %s\n", runs[i].id.c_str(), error.c_str());
      refuse(i);
    } else {
      ++i;
    }
  }
  // Memory: refuse a run that cannot fit before anything is allocated, and run fewer at
  // once when the largest `jobs` runs together would not.
  const std::int64_t limit = options.max_memory > 0 ? options.max_memory : AvailableMemory();
  int jobs_that_fit = options.jobs;
  if (limit > 0) {
    // Runs at once share one process: LibTorch and the process itself (base) count once.
    std::vector<std::int64_t> sizes;
    std::int64_t base = 0;
    for (size_t i = 0; i < runs.size();) {
      const MemoryEstimate m = EstimatePeakMemory(runs[i].cell->config);
      if (m.total() > limit) {
        std::fprintf(stderr,
                     "forage: run %s refused: it needs about %s (replay %s, networks %s, grid %s), "
                     "more than the %s %s\n",
                     runs[i].id.c_str(), FormatBytes(m.total()).c_str(),
                     FormatBytes(m.replay).c_str(), FormatBytes(m.networks).c_str(),
                     FormatBytes(m.grid).c_str(), FormatBytes(limit).c_str(),
                     options.max_memory > 0 ? "of --max-memory" : "this machine has available");
        refuse(i);
        continue;
      }
      sizes.push_back(m.total() - m.base);
      base = std::max(base, m.base);
      ++i;
    }
    std::sort(sizes.rbegin(), sizes.rend());
    std::int64_t sum = base;
    int k = 0;
    while (k < options.jobs && k < static_cast<int>(sizes.size()) && sum + sizes[k] <= limit)
      sum += sizes[k++];
    if (k < std::min<int>(options.jobs, static_cast<int>(sizes.size()))) {
      jobs_that_fit = std::max(1, k);
      std::fprintf(stderr,
                   "forage: running %d run(s) at once instead of %d: the largest %d together "
                   "would need more than %s\n",
                   jobs_that_fit, options.jobs, options.jobs, FormatBytes(limit).c_str());
    }
  }
  // Longest first, so that the last runs to finish are short ones.
  std::vector<size_t> order(runs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return EstimateRunSeconds(runs[a].cell->config) > EstimateRunSeconds(runs[b].cell->config);
  });
  Plan plan;
  plan.refused = refused;
  plan.jobs = std::max(1, std::min<int>(jobs_that_fit, static_cast<int>(runs.size())));
  std::vector<size_t> position(runs.size());
  for (size_t k = 0; k < order.size(); ++k) {
    position[order[k]] = k;
    plan.runs.push_back(runs[order[k]]);
  }
  for (const auto& [index, copy] : copies) {
    if (index != SIZE_MAX) plan.copies.emplace_back(position[index], copy);
  }
  return plan;
}

}  // namespace forage
