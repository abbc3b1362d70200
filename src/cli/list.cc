// `forage list`: the cells and runs of suites, and what they will cost.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "learn/cost_model.h"
#include "numerics/numerics.h"
#include "results/run_dir.h"
#include "suite/loader.h"
#include "train/probe.h"

namespace forage::cli {
namespace {

// The rates of a Google Benchmark JSON written by `make bench` (bench/baseline.json): the
// medians' CPU times of one update, one forward pass and one simulator step. nullopt when
// the file is absent; throws ResultsError when it is there but not such a file.
std::optional<EstimateRates> RatesFromBaseline(const std::string& path) {
  const auto text = results::ReadText(path);
  if (!text) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or a number's overflow
    throw results::ResultsError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  auto median_s = [&](const std::string& name) {
    for (const auto& b : j.value("benchmarks", nlohmann::json::array())) {
      if (b.value("name", "") != name + "_median" && b.value("name", "") != name) continue;
      const std::string unit = b.value("time_unit", "ns");
      const double scale = unit == "ms" ? 1e-3 : unit == "us" ? 1e-6 : unit == "s" ? 1 : 1e-9;
      return b.value("cpu_time", 0.0) * scale;
    }
    throw results::ResultsError(path + ": no benchmark " + name + " (a `make bench` JSON has it)");
  };
  const double update = median_s("BM_Update"), forward = median_s("BM_Forward1"),
               env = median_s("BM_EnvStep");
  char source[160];
  std::snprintf(source, sizeof source, "%s (update %.2f ms, forward %.0f us, env step %.1f us)",
                path.c_str(), update * 1e3, forward * 1e6, env * 1e6);
  return RatesFromBench(Config{}, update, forward, env, source);
}

class ListCommand : public Command {
 public:
  const char* Name() const override { return "list"; }
  const char* Help() const override {
    return "print the cells and runs of suites and their estimated cost";
  }
  void AddOptions(CLI::App& c) override {
    c.add_option("suites", files_, "suite files")->required();
    c.add_flag("--csv", csv_,
               "print CSV (suite,cell,approach,runs,estimated_s,peak_bytes,train_s,eval_s,"
               "expected_s): estimated_s is the per-run floor (train_s + eval_s) that "
               "forage_report compute-floor compares measured CPU time against; expected_s "
               "is what a run takes on this CPU (bench/calibration.json)");
    c.add_option("--seeds", seeds_, "count only the runs of these seeds, as forage run --seeds")
        ->delimiter(',');
    c.add_option("-j,--jobs", jobs_,
                 "runs at once, as forage run --jobs: the wall time divides by it")
        ->check(CLI::Range(1, 256));
    c.add_flag("--no-probe", no_probe_,
               "expect each run's time from bench/calibration.json (the record's factors per "
               "CPU model) instead of measuring a few steps of each distinct network now");
    baseline_opt_ = c.add_option("--baseline", baseline_,
                                 "the rates from this `make bench` JSON; without it, "
                                 "bench/baseline.json when it exists, else compiled-in rates");
  }

  // The probe trains a few steps: under the numerics forage run would use.
  bool Computes() const override { return !no_probe_; }

  int Run(const Context&) override {
    const Calibration calibration = LoadCalibration();
    ProbedEstimates probed;
    const std::string cpu = numerics::CpuModel();
    std::string note;
    EstimateRates rates;
    if (auto from_file = RatesFromBaseline(baseline_)) {
      rates = *from_file;
    } else if (*baseline_opt_) {
      std::fprintf(stderr, "forage: list: cannot read %s\n", baseline_.c_str());
      return kExitBadInput;
    }
    double total = 0, expected_total = 0;
    if (csv_) {
      std::printf("suite,cell,approach,runs,estimated_s,peak_bytes,train_s,eval_s,expected_s\n");
    }
    for (const std::string& f : files_) {
      const Suite s = LoadSuite(f);
      if (!csv_) std::printf("%s (suite %s)\n", f.c_str(), s.name.c_str());
      for (const auto& c : s.cells) {
        std::size_t runs = 0;
        for (std::int64_t seed : c.config.run.seeds) {
          runs += seeds_.empty() || std::find(seeds_.begin(), seeds_.end(), seed) != seeds_.end();
        }
        if (runs == 0) continue;
        const RunEstimate floor = EstimateRunParts(c.config, rates);
        const double expected = no_probe_ ? ExpectedRunSeconds(c.config, calibration, cpu, &note)
                                          : probed.Expected(c.config);
        const auto peak = static_cast<long long>(EstimatePeakMemory(c.config).total());
        total += floor.total() * runs;
        expected_total += expected * runs;
        if (csv_) {
          std::printf("%s,%s,%s,%zu,%.3f,%lld,%.3f,%.3f,%.3f\n", results::CsvField(s.name).c_str(),
                      results::CsvField(c.name).c_str(), c.config.run.approach.c_str(), runs,
                      floor.total(), peak, floor.train_s, floor.eval_s, expected);
        } else {
          std::printf("  %-48s %-12s %zu run(s)  ~%.0f s, ~%s each\n", c.name.c_str(),
                      c.config.run.approach.c_str(), runs, expected, FormatBytes(peak).c_str());
        }
      }
    }
    if (csv_) return kExitOk;
    if (!note.empty()) std::printf("note: %s\n", note.c_str());
    std::printf(
        "floor: %.0f s of network work and simulation (rates: %s); expected on %s: %.0f s\n",
        total, rates.source.c_str(), cpu.c_str(), expected_total);
    const std::string source =
        no_probe_ ? calibration.source
                  : "measured now: a few steps of each of " + std::to_string(probed.probes()) +
                        " distinct network(s)";
    std::printf(
        "estimated compute: %.0f s (%.1f min with --jobs %d, before sharing identical "
        "runs; %s)\n",
        expected_total, expected_total / 60 / jobs_, jobs_, source.c_str());
    return kExitOk;
  }

 private:
  std::vector<std::string> files_;
  std::vector<std::int64_t> seeds_;
  bool csv_ = false;
  bool no_probe_ = false;
  int jobs_ = 2;
  std::string baseline_ = "bench/baseline.json";
  CLI::Option* baseline_opt_ = nullptr;
};

[[maybe_unused]] const bool kRegistered = Register(std::make_unique<ListCommand>());

}  // namespace
}  // namespace forage::cli
