#include "train/plan.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <set>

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
// Why forage cannot prove it wrote everything in run.dir, or "": its manifest must parse,
// be this seed's and list its files, and the directory hold nothing else.
std::string NotProvablyForages(const RunRequest& run, const results::RunCheck& check) {
  const std::string advice =
      ": forage replaces only a directory it can prove it wrote, so it is left as it is; "
      "move it away";
  if (!check.manifest) {
    return run.dir + "/" + results::kManifest + " is no manifest forage can read (" +
           check.problem + ")" + advice;
  }
  const results::Manifest& m = *check.manifest;
  if (m.seed != run.seed) {
    return run.dir + "/" + results::kManifest + " says seed " + std::to_string(m.seed) + advice;
  }
  if (!m.has_files) return run.dir + "/" + results::kManifest + " lists no files" + advice;
  std::vector<std::string> listed = {results::kManifest};
  for (const results::FileEntry& f : m.files) listed.push_back(f.name);
  if (const std::string extra = results::UnlistedEntries(run.dir, listed); !extra.empty()) {
    return run.dir + " holds what its manifest does not list (" + extra + ")" + advice;
  }
  return "";
}

// Whether forage may write run.dir: absent, a damaged run of forage's (rerun, said so), or
// forage's results of another config only with --force; in every case only what forage
// can prove it wrote (NotProvablyForages). Returns the reason it may not, or "".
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
  if (const std::string why = NotProvablyForages(run, check); !why.empty()) return why;
  if (check.state == results::RunState::kDamaged) {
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

namespace {
std::int64_t MemInfoBytes(const char* format) {
  FILE* f = std::fopen("/proc/meminfo", "r");
  if (!f) return 0;
  char line[256];
  std::int64_t kb = 0;
  while (std::fgets(line, sizeof line, f)) {
    if (std::sscanf(line, format, &kb) == 1) break;
  }
  std::fclose(f);
  return kb * 1024;
}
}  // namespace

std::int64_t AvailableMemory() { return MemInfoBytes("MemAvailable: %ld kB"); }
std::int64_t TotalMemory() { return MemInfoBytes("MemTotal: %ld kB"); }

namespace {

// A run to make, and the runs of the same config to copy from it once it is complete.
struct Candidate {
  RunRequest run;
  std::string sha;
  std::vector<RunRequest> copies;
};

// The invocation's runs between phases; each phase drops candidates by predicate, a
// candidate dropped as refused taking its copies with it.
struct Candidates {
  std::vector<Candidate> runs;                                  // in suite order
  std::vector<std::pair<std::string, RunRequest>> done_by_sha;  // complete already
  std::vector<std::string> plan_conflicts;
  int refused = 0;

  void Refuse(const Candidate& c) { refused += 1 + static_cast<int>(c.copies.size()); }
};

// Every run of the suites (or --only's): complete ones skipped, those that may not be
// written refused, and runs of one config made once, the others copied from it.
Candidates Collect(const std::vector<const Suite*>& suites, const RunnerOptions& options) {
  Candidates c;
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
        c.plan_conflicts.push_back(r.dir);
        continue;
      }
      std::fprintf(stderr, "skip %s: complete results exist\n", r.id.c_str());
      c.done_by_sha.emplace_back(sha, r);
      continue;
    }
    if (const std::string refusal = RefuseToReplace(r, check, options); !refusal.empty()) {
      std::fprintf(stderr, "forage: run %s refused: %s\n", r.id.c_str(), refusal.c_str());
      ++c.refused;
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
    const auto same = std::find_if(c.runs.begin(), c.runs.end(), [&](const Candidate& k) {
      return k.sha == sha && CanCopy(k.run, r);
    });
    if (same != c.runs.end()) {
      same->copies.push_back(r);
    } else {
      c.runs.push_back({r, sha, {}});
    }
  }
  return c;
}

// A complete run elsewhere under the same --root, outside this invocation's suites: a run
// of its config_sha256, numerics and plan may be copied from it.
struct Source {
  std::string sha, numerics, plan_sha256;
  RunRequest run;  // its dir and id (CopyRun reads only these)
  int trace_eval = 0;
  bool models = false;
};

std::vector<Source> RootSources(const RunnerOptions& options, const Candidates& c) {
  std::vector<Source> out;
  if (!options.per_suite || c.runs.empty()) return out;
  std::set<std::string> own;
  for (const Candidate& k : c.runs) own.insert(k.run.dir);
  for (const auto& [sha, r] : c.done_by_sha) own.insert(r.dir);
  for (const std::string& rel : results::FindRuns(options.out_dir)) {
    const std::string dir = options.out_dir + "/" + rel;
    if (own.count(dir)) continue;
    const results::RunCheck check = results::InspectRun(dir);
    if (check.state != results::RunState::kComplete) continue;
    const results::Manifest& m = *check.manifest;
    const auto& run = m.config.contains("run") ? m.config["run"] : nlohmann::ordered_json();
    Source s{m.config_sha256,
             results::KeyText(m, "numerics"),
             m.plan_sha256,
             RunRequest{nullptr, nullptr, m.seed, dir, rel},
             0,
             HasModels(check)};
    if (run.is_object() && run.contains("trace_eval") && run["trace_eval"].is_number_integer()) {
      s.trace_eval = run["trace_eval"].get<int>();
    }
    out.push_back(std::move(s));
  }
  return out;
}

// Whether run K may be a copy of source S: the same config, numerics and plan, and S holds
// the outputs K asks for.
bool CanCopyFrom(const Source& s, const Candidate& k) {
  const RunParams& want = k.run.cell->config.run;
  return s.sha == k.sha && s.numerics == numerics::ModeName(numerics::CurrentMode()) &&
         s.plan_sha256 == k.run.suite->plan_sha256 && s.trace_eval >= want.trace_eval &&
         (s.models || !want.save_models);
}

// Copies FROM into TO; a failed copy is a failed run (counted as refused).
void CopyOrFail(const RunRequest& from, const RunRequest& to, Candidates& c, bool say) {
  try {
    CopyRun(from, to);
    if (say) std::fprintf(stderr, "copy %s: same config as %s\n", to.id.c_str(), from.id.c_str());
  } catch (const std::exception& e) {
    ++c.refused;
    std::fprintf(stderr, "forage: run %s failed: %s\n", to.id.c_str(), e.what());
  }
}

// A run identical to one already complete (of this invocation's suites, or any run under
// the same --root) is copied from it, with its copies, not rerun.
void CopyFromComplete(Candidates& c, const RunnerOptions& options) {
  const std::vector<Source> sources = RootSources(options, c);
  std::erase_if(c.runs, [&](const Candidate& k) {
    const RunRequest* from = nullptr;
    const auto done = std::find_if(c.done_by_sha.begin(), c.done_by_sha.end(), [&](const auto& d) {
      return d.first == k.sha && CanCopy(d.second, k.run);
    });
    if (done != c.done_by_sha.end()) {
      from = &done->second;
    } else if (const auto s = std::find_if(sources.begin(), sources.end(),
                                           [&](const Source& s) { return CanCopyFrom(s, k); });
               s != sources.end()) {
      from = &s->run;
    }
    if (!from) return false;
    CopyOrFail(*from, k.run, c, /*say=*/true);
    for (const RunRequest& copy : k.copies) CopyOrFail(*from, copy, c, /*say=*/false);
    return true;
  });
}

// Every output directory must be creatable and writable before the first episode: a run
// (or a copy waiting on one) that cannot write its results is refused now, not after the
// training. The probe leaves nothing: a refused run makes no directory.
void RefuseUnwritable(Candidates& c) {
  auto unwritable = [](const RunRequest& r) {
    const std::string error = ProbeWritable(results::TempDirFor(r.dir));
    if (!error.empty()) {
      std::fprintf(stderr, "forage: run %s refused: %s\n", r.id.c_str(), error.c_str());
    }
    return !error.empty();
  };
  for (Candidate& k : c.runs) c.refused += static_cast<int>(std::erase_if(k.copies, unwritable));
  std::erase_if(c.runs, [&](const Candidate& k) {
    if (!unwritable(k.run)) return false;
    c.Refuse(k);
    return true;
  });
}

// Memory: refuses a run that cannot fit before anything is allocated; returns how many
// runs fit at once (fewer than --jobs when the largest `jobs` together would not).
int FitMemory(Candidates& c, const RunnerOptions& options) {
  const std::int64_t limit = options.max_memory > 0 ? options.max_memory : AvailableMemory();
  if (limit <= 0) return options.jobs;
  // Runs at once share one process: LibTorch and the process itself (base) count once.
  std::vector<std::int64_t> sizes;
  std::int64_t base = 0;
  std::erase_if(c.runs, [&](const Candidate& k) {
    const MemoryEstimate m = EstimatePeakMemory(k.run.cell->config);
    if (m.total() > limit) {
      std::fprintf(stderr,
                   "forage: run %s refused: it needs about %s (replay %s, networks %s, grid %s), "
                   "more than the %s %s\n",
                   k.run.id.c_str(), FormatBytes(m.total()).c_str(), FormatBytes(m.replay).c_str(),
                   FormatBytes(m.networks).c_str(), FormatBytes(m.grid).c_str(),
                   FormatBytes(limit).c_str(),
                   options.max_memory > 0 ? "of --max-memory" : "this machine has available");
      c.Refuse(k);
      return true;
    }
    sizes.push_back(m.total() - m.base);
    base = std::max(base, m.base);
    return false;
  });
  std::sort(sizes.rbegin(), sizes.rend());
  std::int64_t sum = base;
  int k = 0;
  while (k < options.jobs && k < static_cast<int>(sizes.size()) && sum + sizes[k] <= limit) {
    sum += sizes[k++];
  }
  if (k >= std::min<int>(options.jobs, static_cast<int>(sizes.size()))) return options.jobs;
  const int fit = std::max(1, k);
  std::fprintf(stderr,
               "forage: running %d run(s) at once instead of %d: the largest %d together would "
               "need more than %s\n",
               fit, options.jobs, options.jobs, FormatBytes(limit).c_str());
  return fit;
}

}  // namespace

Plan MakePlan(const std::vector<const Suite*>& suites, const RunnerOptions& options) {
  Candidates c = Collect(suites, options);
  // Results of another plan are neither skipped nor replaced: the invocation stops before
  // it writes anything.
  if (!c.plan_conflicts.empty()) {
    throw results::ResultsError(std::to_string(c.plan_conflicts.size()) +
                                " complete run(s) were made under another analysis plan than "
                                "the suite names now (" +
                                c.plan_conflicts.front() +
                                (c.plan_conflicts.size() > 1 ? ", ..." : "") +
                                "): nothing was run");
  }
  CopyFromComplete(c, options);
  // Leftovers of interrupted runs are never results; clear them, unless their process
  // is still alive (another array task or `forage run` writing its results).
  for (const RunRequest& r : ExpandRuns(suites, options)) results::ClearStaleTemps(r.dir);
  RefuseUnwritable(c);
  const int jobs_that_fit = FitMemory(c, options);
  // Longest first, so that the last runs to finish are short ones.
  std::stable_sort(c.runs.begin(), c.runs.end(), [](const Candidate& a, const Candidate& b) {
    return EstimateRunSeconds(a.run.cell->config) > EstimateRunSeconds(b.run.cell->config);
  });
  Plan plan;
  plan.refused = c.refused;
  plan.jobs = std::max(1, std::min<int>(jobs_that_fit, static_cast<int>(c.runs.size())));
  for (const Candidate& k : c.runs) {
    for (const RunRequest& copy : k.copies) plan.copies.emplace_back(plan.runs.size(), copy);
    plan.runs.push_back(k.run);
  }
  return plan;
}

}  // namespace forage
