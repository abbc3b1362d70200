// forage: the command line. Subcommands: simulate, run, validate, params.
#include <malloc.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <set>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "learn/cost_model.h"
#include "learn/team.h"
#include "core/files.h"
#include "run/runner.h"
#include "run/simulate.h"
#include "run/version.h"
// ---- slurm (issue 6) ----
#include "run/slurm.h"
// ---- end slurm ----
#include "suite/loader.h"
#include "results/run_dir.h"
#include "results/schema.h"
#include "verify/verify.h"

namespace {
using forage::results::CsvField;

// The suite files named, each once (the same file by another path too), in order.
std::vector<std::string> DistinctFiles(const std::vector<std::string>& files) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const std::string& f : files) {
    std::error_code ec;
    if (seen.insert(std::filesystem::weakly_canonical(f, ec).string()).second) out.push_back(f);
  }
  return out;
}

// Page faults cost about 10 us each on these machines. With glibc's defaults every
// tensor over 128 KiB is mapped afresh per call; keep freed memory in the heap instead.
void TuneMalloc() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
}

std::string VersionText() {
  return std::string("forage ") + forage::kForageVersion + " (" + forage::kForageGitCommit +
         ")\n" + forage::numerics::FactsText(forage::NumericsFacts());
}

}  // namespace

int main(int argc, char** argv) {
  TuneMalloc();
  // Past a file-size limit, write() then fails with EFBIG and the run ends with a clear
  // error, instead of the process being killed mid-write by SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"forage: a reproducible benchmark of model sharing in robotic foraging teams"};
  app.require_subcommand(0, 1);
  app.fallthrough();  // --numerics after the subcommand too
  bool version = false;
  app.add_flag("--version", version,
               "print forage's version and every fact that decides the bits of a run");
  std::string numerics_mode = "portable";
  app.add_option("--numerics", numerics_mode,
                 "portable: the same kernels (AVX2) on every x86-64 machine, so the same bits; "
                 "native: this CPU's fastest kernels, the same bits only on this kind of CPU")
      ->check(CLI::IsMember({"portable", "native"}))
      ->capture_default_str();

  auto* simulate = app.add_subcommand("simulate", "play episodes of a suite's world, no learning");
  std::string sim_suite, sim_trace, sim_policy = "greedy";
  int sim_episodes = 1;
  std::uint64_t sim_seed = 0;
  simulate->add_option("suite", sim_suite, "suite file (TOML)")->required();
  simulate->add_option("--episodes", sim_episodes, "episodes to play")->check(CLI::PositiveNumber);
  simulate->add_option("--seed", sim_seed, "seed of the run's random streams")
      ->check(CLI::Range(std::uint64_t{0}, static_cast<std::uint64_t>(INT64_MAX)));
  simulate->add_option("--team-policy", sim_policy, "scripted policy of the team")
      ->check(CLI::IsMember({"greedy", "random"}));
  simulate->add_option("--trace", sim_trace, "directory for trace.csv, resources.csv, config.toml")
      ->required();

  auto* run = app.add_subcommand("run", "train and evaluate every run of one or more suites");
  std::vector<std::string> run_suites;
  forage::RunnerOptions run_options;
  std::string run_root;
  run->add_option("suites", run_suites, "suite files (TOML)")->required();
  auto* out_opt = run->add_option("--out", run_options.out_dir, "results as DIR/<cell>/seed-<k>/");
  auto* root_opt = run->add_option("--root", run_root, "results as DIR/<suite>/<cell>/seed-<k>/");
  out_opt->excludes(root_opt);
  run->callback([&]() {
    if (!*out_opt && !*root_opt) throw CLI::RequiredError("--out or --root");
    if (DistinctFiles(run_suites).size() > 1 && *out_opt) {
      throw CLI::ValidationError("--out", "several suites need --root (results per suite)");
    }
  });
  run->add_option("--jobs", run_options.jobs, "runs at once, one thread each")
      ->check(CLI::Range(1, 256));
  // One id per --only, never split: cell names hold commas.
  run->add_option("--only", run_options.only,
                  "a run id (CELL/seed-K, or SUITE/CELL/seed-K with --root) to run; repeat "
                  "for more; the others are skipped")
      ->allow_extra_args(false);

  run->add_option("--max-memory", run_options.max_memory,
                  "bytes the runs at once may take (suffixes K, M, G); default: the memory "
                  "available now")
      ->transform(CLI::AsSizeValue(false));
  run->add_flag("--force", run_options.force,
                "replace run directories that hold forage's results of another config");
  run->add_option("--seeds", run_options.seeds,
                  "only the runs of these seeds (e.g. --seeds 0 for one seed of every cell)")
      ->delimiter(',');

  auto* validate = app.add_subcommand("validate", "check suite files without running them");
  std::vector<std::string> validate_files;
  validate->add_option("suites", validate_files, "suite files")->required();

  auto* list = app.add_subcommand("list", "print the cells and runs of suites and their estimated cost");
  std::vector<std::string> list_files;
  list->add_option("suites", list_files, "suite files")->required();
  bool list_csv = false;
  list->add_flag("--csv", list_csv,
                 "print CSV (suite,cell,approach,runs,estimated_s): the per-run floor that "
                 "plots/compute_floor.py compares measured CPU time against");

  auto* params = app.add_subcommand("params", "print every suite key with its default and meaning");

  auto* verify = app.add_subcommand(
      "verify", "check new results against a published record: bit-identical runs, runs that "
                "agree statistically, runs that differ, and the claims' verdicts (exit 0 all "
                "agree, 1 something differs, 2 bad input)");
  forage::verify::Options verify_options;
  verify->add_option("reference", verify_options.reference, "results root of the record (e.g. results)")
      ->required();
  verify->add_option("new", verify_options.candidate, "results root to check (e.g. out/reproduce)")
      ->required();
  verify->add_option("--report", verify_options.report,
                     "report prefix: writes FILE.md and FILE.csv (default NEW/verification)");

  auto* schema = app.add_subcommand("schema", "print the run directory's format: files, manifest keys by kind, timing columns");
  bool schema_json = false;
  schema->add_flag("--json", schema_json, "as JSON (what plots/schema.json holds)");

  // ---- slurm (issue 6): `forage submit` and `forage status`, see src/run/slurm.h ----
  auto* submit = app.add_subcommand(
      "submit", "run a suite on Slurm: one job array, a task per run (tiny runs share one)");
  std::string submit_suite;
  forage::SubmitOptions submit_options;
  bool submit_dry_run = false;
  submit->add_option("suite", submit_suite, "suite file (TOML)")->required();
  submit->add_option("--out", submit_options.out_dir, "results as DIR/<cell>/seed-<k>/, as forage run --out")
      ->required();
  submit->add_option("--partition", submit_options.partition, "Slurm partition (default: the cluster's)");
  submit->add_option("--time", submit_options.time, "time limit of each array task, as sbatch --time");
  submit->add_option("--array-limit", submit_options.array_limit, "at most N tasks at once (--array=...%N)")
      ->check(CLI::PositiveNumber);
  submit->add_option("--runs-per-task", submit_options.runs_per_task,
                     "K runs per task (default: runs estimated under 60 s share tasks of about 60 s)")
      ->check(CLI::PositiveNumber);
  submit->add_flag("--dry-run", submit_dry_run, "print the batch script; write and submit nothing");
  auto* status_cmd = app.add_subcommand(
      "status", "which runs of a results directory are done, running, interrupted, failed or missing");
  std::string status_dir, status_suite;
  status_cmd->add_option("dir", status_dir, "results directory (the --out of forage run or submit)")
      ->required();
  status_cmd->add_option("suite", status_suite, "suite file (TOML): report exactly its runs");
  // ---- end slurm ----

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);  // prints help or the error
    return rc == 0 ? 0 : 2;      // a usage error is exit 2, like bad input
  }
  if (version || *run || *simulate) {
    // Before anything computes: the kernels that decide the bits, and a BLAS that can.
    // (The other subcommands only read and write files, on any machine.)
    forage::numerics::Mode mode = forage::numerics::Mode::kPortable;
    forage::numerics::ParseMode(numerics_mode, &mode);
    std::string problem = forage::numerics::SetUp(mode);
    if (problem.empty()) problem = forage::numerics::BlasProblem(forage::numerics::LoadedFacts());
    if (!problem.empty()) {
      std::fprintf(stderr, "forage: %s\n", problem.c_str());
      return 2;
    }
    forage::InitLearningThread();
  }
  if (version) {
    std::cout << VersionText();
    return 0;
  }
  try {
    if (*simulate) {
      const forage::Suite suite = forage::LoadSuite(sim_suite);
      forage::SimulateOptions o;
      o.episodes = sim_episodes;
      o.seed = sim_seed;
      o.team_policy = sim_policy == "random" ? forage::TeamPolicy::kRandom : forage::TeamPolicy::kGreedy;
      o.trace_dir = sim_trace;
      forage::Simulate(suite.cells.front().config, o);
      return 0;
    }
    if (*run) {
      // The same file twice is one suite; two files with one suite name would share (and
      // overwrite) one results directory.
      const std::vector<std::string> files = DistinctFiles(run_suites);
      std::vector<forage::Suite> suites;
      for (const std::string& f : files) {
        suites.push_back(forage::LoadSuite(f));
        for (size_t i = 0; i + 1 < suites.size(); ++i) {
          if (suites[i].name == suites.back().name) {
            std::fprintf(stderr, "forage: %s and %s both name their suite '%s': one invocation "
                         "writes each suite to its own directory, so rename one ([suite] name)\n",
                         files[i].c_str(), f.c_str(), suites.back().name.c_str());
            return 2;
          }
        }
      }
      std::vector<const forage::Suite*> pointers;
      for (const auto& s : suites) pointers.push_back(&s);
      if (!run_root.empty()) {
        run_options.out_dir = run_root;
        run_options.per_suite = true;
      }
      run_options.progress = ::isatty(2);
      if (!run_options.seeds.empty() && forage::ExpandRuns(pointers, run_options).empty()) {
        std::fprintf(stderr, "forage: --seeds: no cell of %s has any of these seeds\n",
                     pointers.size() == 1 ? "the suite" : "the suites");
        return 2;
      }
      // An id that names no run is a mistake (a typo, or a suite other than the one meant).
      if (!run_options.only.empty()) {
        const auto expanded = forage::ExpandRuns(pointers, run_options);
        for (const std::string& id : run_options.only) {
          const bool known = std::any_of(expanded.begin(), expanded.end(),
                                         [&](const forage::RunRequest& r) { return r.id == id; });
          if (!known) {
            std::fprintf(stderr, "forage: --only %s: no such run in %s (ids are %s, e.g. %s)\n",
                         id.c_str(), pointers.size() == 1 ? "the suite" : "the suites",
                         run_options.per_suite ? "SUITE/CELL/seed-K" : "CELL/seed-K",
                         expanded.empty() ? "-" : expanded.front().id.c_str());
            return 2;
          }
        }
      }
      // SIGINT and SIGTERM stop the runs cleanly (runner.h RequestStop).
      struct sigaction stop {};
      stop.sa_handler = [](int sig) { forage::RequestStop(sig); };
      sigemptyset(&stop.sa_mask);
      sigaction(SIGINT, &stop, nullptr);
      sigaction(SIGTERM, &stop, nullptr);
      const int failed = forage::RunSuites(pointers, run_options);
      if (const int sig = forage::StopSignal()) return 128 + sig;
      if (failed) {
        std::fprintf(stderr, "forage: %d run(s) failed\n", failed);
        return 1;
      }
      return 0;
    }
    if (*validate) {
      int bad = 0;
      for (const std::string& f : validate_files) {
        try {
          const forage::Suite s = forage::LoadSuite(f);
          std::size_t runs = 0;
          for (const auto& c : s.cells) runs += c.config.run.seeds.size();
          std::printf("%s: ok (%zu cells, %zu runs)\n", f.c_str(), s.cells.size(), runs);
        } catch (const forage::SuiteError& e) {
          std::fprintf(stderr, "forage: %s\n", e.what());
          ++bad;
        }
      }
      return bad ? 1 : 0;
    }
    if (*list) {
      double total = 0;
      if (list_csv) std::printf("suite,cell,approach,runs,estimated_s,peak_bytes\n");
      for (const std::string& f : list_files) {
        const forage::Suite s = forage::LoadSuite(f);
        if (!list_csv) std::printf("%s (suite %s)\n", f.c_str(), s.name.c_str());
        for (const auto& c : s.cells) {
          const double est = forage::EstimateRunSeconds(c.config);
          total += est * c.config.run.seeds.size();
          if (list_csv) {
            std::printf("%s,%s,%s,%zu,%.3f,%lld\n", CsvField(s.name).c_str(), CsvField(c.name).c_str(),
                        c.config.run.approach.c_str(), c.config.run.seeds.size(), est,
                        static_cast<long long>(forage::EstimatePeakMemory(c.config).total()));
          } else {
            std::printf("  %-48s %-12s %zu run(s)  ~%.0f s, ~%s each\n", c.name.c_str(),
                        c.config.run.approach.c_str(), c.config.run.seeds.size(), est,
                        forage::FormatBytes(forage::EstimatePeakMemory(c.config).total()).c_str());
          }
        }
      }
      if (list_csv) return 0;
      std::printf("estimated compute: %.0f s (%.1f min on 2 cores, before sharing identical runs)\n",
                  total, total / 120);
      return 0;
    }
    if (*verify) return forage::verify::Verify(verify_options);
    if (*schema) {
      std::cout << (schema_json ? forage::results::SchemaJson() : forage::results::SchemaText());
      return 0;
    }
    if (*params) {
      std::cout << forage::ParamsMarkdown();
      return 0;
    }
    // ---- slurm (issue 6): `forage submit` and `forage status` ----
    if (*submit) {
      const forage::Suite suite = forage::LoadSuite(submit_suite);
      submit_options.out_dir = forage::AbsolutePath(submit_options.out_dir);
      submit_options.suite_path = forage::AbsolutePath(submit_suite);
      submit_options.forage_binary = forage::SelfExecutable(argv[0]);
      submit_options.suite_name = suite.name;
      forage::RunnerOptions where;
      where.out_dir = submit_options.out_dir;
      std::vector<forage::PlannedRun> planned;
      for (const forage::RunRequest& r : forage::ExpandRuns(suite, where)) {
        planned.push_back({r.id, forage::EstimateRunSeconds(r.cell->config), forage::RunComplete(r)});
      }
      return forage::SubmitCommand(planned, submit_options, submit_dry_run, argv[0]);
    }
    if (*status_cmd) {
      forage::StatusOptions so;
      if (!status_suite.empty()) {
        const forage::Suite suite = forage::LoadSuite(status_suite);
        forage::RunnerOptions where;
        where.out_dir = status_dir;
        so.expected.emplace();
        for (const forage::RunRequest& r : forage::ExpandRuns(suite, where)) {
          so.expected->push_back({r.id, forage::ConfigSha256(r.cell->config, r.seed)});
        }
      }
      std::error_code ec;
      if (std::filesystem::exists(status_dir, ec) && !std::filesystem::is_directory(status_dir, ec)) {
        std::fprintf(stderr, "forage: status: %s is not a directory\n", status_dir.c_str());
        return 2;
      }
      if (status_suite.empty() && !std::filesystem::exists(status_dir, ec)) {
        std::fprintf(stderr, "forage: status: no results directory %s\n", status_dir.c_str());
        return 2;
      }
      const auto statuses = forage::ScanStatus(status_dir, so);
      std::cout << forage::StatusTable(statuses);
      // Scripts can test it: 0 only when every run is done.
      const bool all_done = std::all_of(statuses.begin(), statuses.end(), [](const auto& r) {
        return r.state == forage::RunState::kDone;
      });
      return all_done ? 0 : 1;
    }
    // ---- end slurm ----
    std::cout << app.help();
    return 0;
  } catch (const forage::SuiteError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return 2;
  } catch (const forage::OutputError& e) {
    std::fprintf(stderr, "forage: %s\n", e.what());
    return 3;
  }
}
