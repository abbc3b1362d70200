#include "results/schema.h"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "config/config.h"

namespace forage::results {

const std::vector<std::string>& RunFiles() {
  static const std::vector<std::string> v = {"train.csv",  "eval.csv", "rewards.csv", "roles.csv",
                                             "timing.csv", "cost.csv", "config.toml"};
  return v;
}

const std::vector<std::string>& ExternalRunFiles() {
  static const std::vector<std::string> v = {"eval.csv", "rewards.csv", "roles.csv", "cost.csv"};
  return v;
}

const std::vector<std::string>& TraceFiles() {
  static const std::vector<std::string> v = {"trace.csv", "resources.csv"};
  return v;
}

bool IsModelFile(std::string_view name) {
  const std::string_view suffix = kModelSuffix;
  if (name.size() <= suffix.size() || !name.ends_with(suffix)) return false;
  for (char c : name.substr(0, name.size() - suffix.size())) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) return false;
  }
  return true;
}

bool IsKnownFile(std::string_view name) {
  auto in = [&](const std::vector<std::string>& v) {
    return std::find(v.begin(), v.end(), name) != v.end();
  };
  return in(RunFiles()) || in(TraceFiles()) || IsModelFile(name);
}

const std::vector<std::string>& BitDecidingKeys() {
  static const std::vector<std::string> v = {"numerics",       "torch_version", "openblas_core",
                                             "onednn_version", "onednn_isa",    "aten_capability",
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
  // plan, plan_sha256: the analysis plan a run answers to (run.plan), only when it names one.
  // external: a team trained outside forage, played on a cell's evaluation worlds.
  static const std::vector<std::string> v = {"cpu_model",   "forage_version", "git_commit",
                                             "started_utc", "finished_utc",   "same_as",
                                             "plan",        "plan_sha256",    "external"};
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
         "external_run_files " + list(ExternalRunFiles()) + "\n" + "model_file_suffix " +
         kModelSuffix + "\n" + "manifest " + kManifest + "\n" + "bit_deciding_keys " +
         list(BitDecidingKeys()) + "\n" + "machine_keys " + list(MachineKeys()) + "\n" +
         "provenance_keys " + list(ProvenanceKeys()) + "\n" + "timing_keys " + list(TimingKeys()) +
         "\n" + "integrity_key " + kFilesKey + "\n" +
         "timing_columns names ending in _s (every CSV)\n"
         "timing_metrics cost.csv metrics ending in _cpu_s\n";
}

namespace {
// What each file holds, for docs/results-format.md.
struct FileDoc {
  const char* name;
  const char* doc;
};
constexpr FileDoc kFileDocs[] = {
    {"manifest.json",
     "what the run is (suite, cell, approach, seed, config_sha256 of the resolved config, status, "
     "training and evaluation episodes, evaluation wins), the facts that decide its bits, machine "
     "facts, provenance, timing, the size and sha256 of every other file, and the resolved config"},
    {"train.csv",
     "a row per training episode: lifetime, active allies, epsilon, team and adversary resources, "
     "per team agent its resources and reward parts r_c, r_e, r_a, and the mean step time"},
    {"eval.csv",
     "a row per evaluation episode (epsilon 0, no learning): team and adversary resources, "
     "success, per agent its resources, per team agent its reward parts"},
    {"rewards.csv", "training totals per team agent: resources and reward parts"},
    {"roles.csv",
     "per phase (train, eval) and team agent: resources, reward parts and their shares of its "
     "total, mean distance to the nearest adversary and teammate at its collections, cells covered "
     "per episode"},
    {"timing.csv",
     "per phase of a training step (observe, act, adversaries, env, learn, share, step): count, "
     "mean, variance, p50 and p99 of its wall time"},
    {"cost.csv",
     "metric,value,unit: optimiser updates, transitions through them, forward passes, sharings, "
     "parameters and bytes shared, observation bytes sent to a central learner, CPU seconds"},
    {"config.toml", "the resolved parameters: itself a suite that reruns the run"},
    {"trace.csv",
     "with run.trace_eval: a row per agent per step of the first evaluation episodes (position, "
     "action, collection, reward parts)"},
    {"resources.csv", "with run.trace_eval: the resources of those episodes at reset"},
    {"leader.pt, ally-K.pt",
     "with run.save_models, sharing: the leader's online network and each ally's mutated copy "
     "(K = 1..env.allies) at the end of training, LibTorch's serialisation (torch::save); "
     "forage eval plays them again"},
    {"agent-K.pt", "with run.save_models, marl: agent K's online network (K = 0..env.allies)"},
    {"central.pt", "with run.save_models, centralised: the central online network"},
    {"shared.pt", "with run.save_models, shared-dqn: the one network every team agent acts on"},
};
}  // namespace

std::string SchemaMarkdown() {
  auto list = [](const std::vector<std::string>& v) {
    std::string out;
    for (const auto& s : v) out += (out.empty() ? "`" : ", `") + s + "`";
    return out;
  };
  std::string out =
      "# The results format\n\n"
      "Generated by `forage schema --markdown` (the `schema_doc` test keeps this file equal to "
      "it; `make schema-doc` rewrites it). `forage schema --json` is the same for programs "
      "(plots/schema.json).\n\n"
      "A run's results are a directory `<out>/<cell>/seed-<k>/` (or "
      "`<root>/<suite>/<cell>/seed-<k>/`), "
      "written into a hidden temporary directory `.seed-<k>.tmp-<pid>@<host>` and renamed into "
      "place when complete, under the run's lock (an open-file-description lock on the hidden "
      "`.seed-<k>.lock` beside it), so two runners never make one run at once. A run is "
      "complete when its manifest parses, agrees with its place (a `seed-<k>` directory holds "
      "seed k's manifest, in its cell's directory) and with itself (counts not negative, a "
      "config table), its status is `complete`, and every file it lists is a regular file "
      "of its recorded size and sha256; otherwise, with a manifest there, it is damaged. "
      "forage run reruns a damaged run only when it can prove it wrote the directory (its "
      "manifest parses, is this seed's and lists every file there); it never deletes a file "
      "forage did not write.\n\n"
      "## Files\n\n| file | holds |\n|---|---|\n";
  for (const FileDoc& f : kFileDocs) out += std::string("| `") + f.name + "` | " + f.doc + " |\n";
  out += "\n## Manifest keys by kind\n\n| kind | keys | meaning |\n|---|---|---|\n";
  out += "| bit-deciding | " + list(BitDecidingKeys()) +
         " | two runs of one config agree byte for byte (timing apart) when these agree |\n";
  out += "| machine | " + list(MachineKeys()) +
         " | recorded, shown not to decide the bits (every OpenBLAS build gives the same bits on "
         "one thread) |\n";
  out += "| provenance | " + list(ProvenanceKeys()) +
         " | when, with what build, on what CPU; `same_as` names the run a copy copies; `plan` "
         "(the suite's `run.plan`, as written) and `plan_sha256` (the sha256 of the plan file's "
         "bytes when the suite was loaded) only when the suite names an analysis plan |\n";
  out += "| timing | " + list(TimingKeys()) + " | wall and CPU seconds of the run |\n";
  out += std::string("| integrity | `") + kFilesKey +
         "` | size and sha256 of every file the run wrote |\n";
  out +=
      "\n## Analysis plan\n\nA suite that sets `run.plan` ties its runs to that file: the "
      "suite's runs record `plan` and `plan_sha256` (one hash per invocation, read when the "
      "suite is loaded; the key is output only, so `config_sha256`, `config.toml` and the "
      "manifest's `config` do not change). `forage run` neither skips nor replaces a complete run "
      "whose `plan_sha256` differs from the plan's sha256 now (or that has one while the suite "
      "names none, or none while it names one): it names the run directory and both hashes and "
      "exits 2 before it writes anything. A copy (`same_as`) is made only from a run of the same "
      "plan.\n";
  out +=
      "\n## External runs\n\nA team trained outside forage and played by "
      "`forage_env.evaluate` on a cell's evaluation worlds (the worlds and episodes a forage "
      "run of that cell and seed plays) is a run directory `<out>/<approach>/seed-<k>/` "
      "holding " +
      list(ExternalRunFiles()) +
      " and its manifest, written by forage's own writers. Its manifest's `external` object "
      "holds the team's `version` and `facts` (what decided its bits, where known) as the "
      "caller gave them, and which cell and seed it `played`; `approach` and `cell` are the "
      "team's name; `config` holds the played cell's `run`, `env` and `reward` tables "
      "(`run.approach` the team's name; no learner tables); `config_sha256` hashes the "
      "name, the version and the played cell's `config_sha256`, so no forage run is taken "
      "for a copy of it. `rewards.csv` is its header (training happened elsewhere), "
      "`roles.csv` holds the evaluation rows, and `cost.csv` the training steps, bytes and "
      "CPU seconds the caller reported (every other count 0), its `total_cpu_s` and the "
      "manifest's `cpu_s` adding the evaluation's. forage status, verify and the "
      "analysis package read it like any run; no claim's family takes it in.\n";
  out +=
      "\n## Timing\n\nColumns whose names end in `_s` (every CSV) and `cost.csv` metrics "
      "ending in `_cpu_s` are timing: they differ from run to run. Everything else is "
      "deterministic: the same suite, seed and bit-deciding facts give the same bytes.\n";
  return out;
}

std::string SchemaJson() {
  nlohmann::ordered_json j;
  j["run_files"] = RunFiles();
  j["trace_files"] = TraceFiles();
  j["external_run_files"] = ExternalRunFiles();
  j["model_file_suffix"] = kModelSuffix;
  j["manifest"] = kManifest;
  j["bit_deciding_keys"] = BitDecidingKeys();
  j["machine_keys"] = MachineKeys();
  j["provenance_keys"] = ProvenanceKeys();
  j["timing_keys"] = TimingKeys();
  j["integrity_key"] = kFilesKey;
  j["timing_column_suffix"] = "_s";
  j["timing_metric_suffix"] = "_cpu_s";
  // Config keys that change what is written but no result (their rows' kOutputOnly): runs
  // of one experiment may differ in them.
  std::vector<std::string> output_only;
  for (const ParamSpec& p : AllParams()) {
    if (p.check.Has(kOutputOnly)) output_only.push_back(p.path());
  }
  j["output_only_config_keys"] = output_only;
  // Config keys a manifest records only when they are not their default (their rows'
  // kRecordedWhenSet): a config without one of them holds this value.
  static const Config defaults;
  nlohmann::ordered_json unrecorded = nlohmann::ordered_json::object();
  for (const ParamSpec& p : AllParams()) {
    if (!p.check.Has(kRecordedWhenSet)) continue;
    std::visit([&](const auto& x) { unrecorded[p.path()] = x; }, p.get(defaults));
  }
  j["defaults_when_unrecorded"] = unrecorded;
  // The approaches (config/approaches.h), in their order: the figures' labels and marks.
  nlohmann::ordered_json approaches = nlohmann::ordered_json::array();
  for (const ApproachRow& row : kApproachRows) {
    approaches.push_back({{"name", row.name},
                          {"label", row.label},
                          {"short_label", row.short_label},
                          {"colour", row.colour},
                          {"marker", row.marker},
                          {"hatch", row.hatch},
                          {"in_paper", row.in_paper}});
  }
  j["approaches"] = approaches;
  return j.dump(2) + "\n";
}

}  // namespace forage::results
