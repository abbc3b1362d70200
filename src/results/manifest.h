// manifest.json, the record of one run: what it is, the facts that decide its bits, the
// machine and build it ran on, its timing, and the size and sha256 of every file. Written
// and read here only, through nlohmann::json; the key kinds are in results/schema.h.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace forage::results {

class ResultsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FileEntry {
  std::string name;
  std::int64_t bytes = 0;
  std::string sha256;
};

struct Manifest {
  // What the run is. A copy (same config as a run of another suite or cell) names the
  // run it is the same as.
  std::string suite, cell, approach, config_sha256, same_as;
  // The analysis plan (run.plan) as the suite writes it and the sha256 of its bytes; both
  // empty, and absent from the file, without a plan.
  std::string plan, plan_sha256;
  std::string status = "complete";
  // A team trained outside forage and played here on a cell's evaluation worlds
  // (train/external.h): {"version", "facts", "reported"} as its caller gave them; null for
  // forage's own runs, and absent from their files.
  nlohmann::ordered_json external;
  std::int64_t seed = 0;
  int training_episodes = 0, eval_episodes = 0, eval_successes = 0;
  // Facts that decide the bits (BitDecidingKeys) and machine facts (MachineKeys).
  std::string numerics, torch_version, blas, openblas, blas_variant, blas_core, openblas_core,
      onednn_version, onednn_isa, aten_capability, openblas_coretype;
  int threads = 1;
  // Provenance and timing.
  std::string cpu_model, forage_version, git_commit, started_utc, finished_utc;
  double wall_s = 0, cpu_s = 0;
  // What the run wrote, in order; has_files is false when the manifest lists no files
  // (InspectRun then asks only that every run file exists and is not empty).
  std::vector<FileEntry> files;
  bool has_files = true;
  nlohmann::ordered_json config;  // the resolved config, table by table
  // As read: every key, also those of other forage versions (empty when built to write).
  nlohmann::ordered_json json;

  const FileEntry* FindFile(const std::string& name) const;
};

// The entry of a file written with CONTENT: its size and sha256.
FileEntry EntryFor(const std::string& name, const std::string& content);

// The manifest as its file's text: one key a line at the top level, in schema order.
std::string ManifestText(const Manifest& m);

// Parses the text of PATH's manifest. Throws ResultsError naming PATH and what is wrong.
Manifest ParseManifest(const std::string& text, const std::string& path);
// Reads and parses DIR/manifest.json's PATH. Throws ResultsError.
Manifest ReadManifest(const std::string& path);

// The manifest of a copy of FROM's run as suite SUITE, cell CELL under analysis plan PLAN
// (sha256 PLAN_SHA256; both empty for none): every other key as FROM has it (unknown keys
// too), and same_as naming FROM_ID.
std::string CopiedManifestText(const Manifest& from, const std::string& suite,
                               const std::string& cell, const std::string& from_id,
                               const std::string& plan, const std::string& plan_sha256);

// The value of a manifest key as text ("" when absent): facts are compared as text.
std::string KeyText(const Manifest& m, const std::string& key);

// "key=value" of every bit-deciding key, ";"-joined: equal signatures, equal bits.
std::string FactsSignature(const Manifest& m);

}  // namespace forage::results
