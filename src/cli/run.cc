// `forage run`: every run of one or more suites, trained, evaluated and written
// (src/train/runner.h), resumable, stopped cleanly by SIGINT and SIGTERM.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <regex>
#include <set>

#include "cli/command.h"
#include "core/files.h"
#include "suite/loader.h"
#include "suite/select.h"
#include "train/runner.h"

namespace forage::cli {
namespace {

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

// --set KEY=VALUE pairs as (key, TOML value); a bare word is a string. nullopt, said,
// when one has no '='.
std::optional<std::vector<std::pair<std::string, std::string>>> ParseSets(
    const std::vector<std::string>& sets) {
  std::vector<std::pair<std::string, std::string>> out;
  static const std::regex kLiteral(R"(^(-?[0-9].*|[+-]?(inf|nan)|true|false|\[.*|".*"|'.*')$)");
  for (const std::string& s : sets) {
    const size_t eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "forage: --set %s: write KEY=VALUE, e.g. --set env.allies=2\n",
                   s.c_str());
      return std::nullopt;
    }
    std::string value = s.substr(eq + 1);
    if (!std::regex_match(value, kLiteral)) value = "\"" + value + "\"";
    out.emplace_back(s.substr(0, eq), value);
  }
  return out;
}

class RunCommand : public Command {
 public:
  const char* Name() const override { return "run"; }
  const char* Help() const override {
    return "train and evaluate every run of one or more suites (resumes: complete runs are "
           "skipped)";
  }
  bool Computes() const override { return true; }

  void AddOptions(CLI::App& c) override {
    c.add_option("suites", suites_, "suite files (TOML)")->required();
    auto* out = c.add_option("-o,--out", options_.out_dir, "results as DIR/<cell>/seed-<k>/");
    auto* root = c.add_option("--root", root_, "results as DIR/<suite>/<cell>/seed-<k>/");
    out->excludes(root);
    c.callback([this, out, root]() {
      if (!*out && !*root) throw CLI::RequiredError("--out or --root");
      if (DistinctFiles(suites_).size() > 1 && *out) {
        throw CLI::ValidationError("--out", "several suites need --root (results per suite)");
      }
    });
    c.add_option("-j,--jobs", options_.jobs, "runs at once, one thread each")
        ->check(CLI::Range(1, 256));
    // One id per --only, never split: cell names hold commas.
    c.add_option("--only", options_.only,
                 "a run id (CELL/seed-K, or SUITE/CELL/seed-K with --root) to run; repeat for "
                 "more; the others are skipped")
        ->allow_extra_args(false);
    c.add_option("--max-memory", options_.max_memory,
                 "bytes the runs at once may take (suffixes K, M, G); 0: the memory available now")
        ->transform(CLI::AsSizeValue(false));
    c.add_flag("--force", options_.force,
               "replace run directories that hold forage's results of another config");
    c.add_option("--seeds", options_.seeds,
                 "only the runs of these seeds (e.g. --seeds 0 for one seed of every cell)")
        ->delimiter(',');
    c.add_option("--set", sets_,
                 "KEY=VALUE: set a suite key in every cell (e.g. --set env.allies=2; a VALUE "
                 "that is no TOML number, bool, list or quoted string is taken as a string); "
                 "repeat for more. Recorded in each run's config like any key")
        ->allow_extra_args(false);
  }

  int Run(const Context&) override {
    const std::int64_t total = TotalMemory();
    if (options_.max_memory < 0 || (total > 0 && options_.max_memory > total)) {
      std::fprintf(stderr,
                   "forage: --max-memory %lld: must be 0 (the memory available) or a size up to "
                   "the %lld bytes this machine has\n",
                   static_cast<long long>(options_.max_memory), static_cast<long long>(total));
      return kExitBadInput;
    }
    // The same file twice is one suite; two files with one suite name would share (and
    // overwrite) one results directory.
    const std::vector<std::string> files = DistinctFiles(suites_);
    std::vector<Suite> suites;
    const auto overrides = ParseSets(sets_);
    if (!overrides) return kExitBadInput;
    for (const std::string& f : files) {
      suites.push_back(LoadSuite(f));
      for (Cell& cell : suites.back().cells) {
        cell.config = WithOverrides(cell.config, *overrides, f + " --set");
      }
      for (size_t i = 0; i + 1 < suites.size(); ++i) {
        if (suites[i].name == suites.back().name) {
          std::fprintf(stderr,
                       "forage: %s and %s both name their suite '%s': one invocation "
                       "writes each suite to its own directory, so rename one ([suite] name)\n",
                       files[i].c_str(), f.c_str(), suites.back().name.c_str());
          return kExitBadInput;
        }
      }
    }
    std::vector<const Suite*> pointers;
    for (const auto& s : suites) pointers.push_back(&s);
    if (!root_.empty()) {
      options_.out_dir = root_;
      options_.per_suite = true;
    }
    // An output directory that cannot be made or written is a bad option, found before
    // anything is loaded or written.
    if (const std::string problem = ProbeWritable(options_.out_dir); !problem.empty()) {
      std::fprintf(stderr, "forage: %s %s: %s\n", root_.empty() ? "--out" : "--root",
                   options_.out_dir.c_str(), problem.c_str());
      return kExitBadInput;
    }
    options_.progress = ::isatty(2) ? Progress::kTerminal : Progress::kLines;
    const auto expanded = ExpandRuns(pointers, options_);
    const char* which = pointers.size() == 1 ? "the suite" : "the suites";
    if (!options_.seeds.empty() && expanded.empty()) {
      std::fprintf(stderr, "forage: --seeds: no cell of %s has any of these seeds\n", which);
      return kExitBadInput;
    }
    // An id that names no run is a mistake (a typo, or a suite other than the one meant).
    for (const std::string& id : options_.only) {
      if (std::none_of(expanded.begin(), expanded.end(),
                       [&](const RunRequest& r) { return r.id == id; })) {
        std::fprintf(stderr, "forage: --only %s: no such run in %s (ids are %s, e.g. %s)\n",
                     id.c_str(), which, options_.per_suite ? "SUITE/CELL/seed-K" : "CELL/seed-K",
                     expanded.empty() ? "-" : expanded.front().id.c_str());
        return kExitBadInput;
      }
    }
    // SIGINT, SIGTERM and SIGHUP (a closed terminal) stop the runs cleanly (runner.h
    // RequestStop).
    struct sigaction stop {};
    stop.sa_handler = [](int sig) { RequestStop(sig); };
    sigemptyset(&stop.sa_mask);
    sigaction(SIGINT, &stop, nullptr);
    sigaction(SIGTERM, &stop, nullptr);
    struct sigaction hup {};
    sigaction(SIGHUP, nullptr, &hup);
    if (hup.sa_handler != SIG_IGN) sigaction(SIGHUP, &stop, nullptr);  // nohup's stays ignored
    const int failed = RunSuites(pointers, options_);
    if (const int sig = StopSignal()) return 128 + sig;
    if (failed) {
      std::fprintf(stderr, "forage: %d run(s) failed\n", failed);
      return kExitFailed;
    }
    return kExitOk;
  }

 private:
  std::vector<std::string> suites_;
  std::string root_;
  std::vector<std::string> sets_;
  RunnerOptions options_;
};

[[maybe_unused]] const bool kRegistered = Register(std::make_unique<RunCommand>());

}  // namespace
}  // namespace forage::cli
