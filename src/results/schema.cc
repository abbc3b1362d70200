#include "results/schema.h"

#include <nlohmann/json.hpp>

namespace forage::results {

const std::vector<std::string>& RunFiles() {
  static const std::vector<std::string> v = {"train.csv", "eval.csv",  "rewards.csv", "roles.csv",
                                             "timing.csv", "cost.csv", "config.toml"};
  return v;
}

const std::vector<std::string>& TraceFiles() {
  static const std::vector<std::string> v = {"trace.csv", "resources.csv"};
  return v;
}

const std::vector<std::string>& BitDecidingKeys() {
  static const std::vector<std::string> v = {"numerics",   "torch_version",   "openblas_core",
                                             "onednn_version", "onednn_isa", "aten_capability",
                                             "threads"};
  return v;
}

const std::vector<std::string>& MachineKeys() {
  static const std::vector<std::string> v = {"blas", "openblas", "blas_variant", "blas_core",
                                             "openblas_coretype"};
  return v;
}

const std::vector<std::string>& ProvenanceKeys() {
  // same_as: a copy names the run it copies; an executed run with the same bits does not.
  static const std::vector<std::string> v = {"cpu_model",   "forage_version", "git_commit",
                                             "started_utc", "finished_utc",   "same_as"};
  return v;
}

const std::vector<std::string>& TimingKeys() {
  static const std::vector<std::string> v = {"wall_s", "cpu_s"};
  return v;
}

bool IsTimingColumn(std::string_view name) {
  return name.size() >= 2 && name.substr(name.size() - 2) == "_s";
}

bool IsTimingMetric(std::string_view metric) {
  return metric.size() >= 6 && metric.substr(metric.size() - 6) == "_cpu_s";
}

std::string SchemaText() {
  auto list = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "" : " ") + s;
    return out;
  };
  return "run_files " + list(RunFiles()) + "\n" + "trace_files " + list(TraceFiles()) + "\n" +
         "manifest " + kManifest + "\n" + "bit_deciding_keys " + list(BitDecidingKeys()) + "\n" +
         "machine_keys " + list(MachineKeys()) + "\n" + "provenance_keys " +
         list(ProvenanceKeys()) + "\n" + "timing_keys " + list(TimingKeys()) + "\n" +
         "integrity_key " + kFilesKey + "\n" +
         "timing_columns names ending in _s (every CSV)\n"
         "timing_metrics cost.csv metrics ending in _cpu_s\n";
}

std::string SchemaJson() {
  nlohmann::ordered_json j;
  j["run_files"] = RunFiles();
  j["trace_files"] = TraceFiles();
  j["manifest"] = kManifest;
  j["bit_deciding_keys"] = BitDecidingKeys();
  j["machine_keys"] = MachineKeys();
  j["provenance_keys"] = ProvenanceKeys();
  j["timing_keys"] = TimingKeys();
  j["integrity_key"] = kFilesKey;
  j["timing_column_suffix"] = "_s";
  j["timing_metric_suffix"] = "_cpu_s";
  return j.dump(2) + "\n";
}

}  // namespace forage::results
