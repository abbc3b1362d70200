// A run directory (<out>/<cell>/seed-<k>/) as forage writes and reads it: the manifest
// as a struct (JSON through nlohmann), whether the run is complete or damaged (every
// file the manifest lists must have its size and sha256), and the deterministic content
// of a result file (timing apart), for copies, status and verify.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace forage::results {

class ResultsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FileEntry {
  std::int64_t bytes = 0;
  std::string sha256;
};

struct Manifest {
  std::string suite, cell, approach, status, config_sha256, same_as;
  std::int64_t seed = 0;
  int training_episodes = 0, eval_episodes = 0, eval_successes = 0;
  std::map<std::string, FileEntry> files;  // what the run wrote, with sizes and sha256
  bool has_files = false;                  // false in manifests written before forage 0.2
  nlohmann::ordered_json json;             // every key, as written
};

// Parses DIR/manifest.json. Throws ResultsError naming the file and what is wrong.
Manifest ReadManifest(const std::string& path);

// The value of a manifest key as text ("" when absent): facts are compared as text.
std::string KeyText(const Manifest& m, const std::string& key);

// "key=value" of every bit-deciding key, ";"-joined: equal signatures, equal bits.
std::string FactsSignature(const Manifest& m);

enum class RunState { kMissing, kDamaged, kComplete };

struct RunCheck {
  RunState state = RunState::kMissing;
  std::string problem;              // for kDamaged: the file and what is wrong with it
  std::optional<Manifest> manifest;  // when it parses
};

// Whether DIR holds a complete run: the manifest parses, its status is complete, and
// every file it lists has its recorded size and sha256 (a manifest from before the
// checksums: every run file exists and is not empty).
RunCheck InspectRun(const std::string& dir);

// The lines of a result file that must be identical between two runs of one config with
// the same bit-deciding facts: CSVs without their timing columns (and cost.csv without
// its *_cpu_s rows); manifest.json reduced to the keys that are results (no facts,
// provenance, timing or checksums), one "key: value" a line.
std::vector<std::string> DeterministicLines(const std::string& name, const std::string& text);

// A whole file, or nullopt when it cannot be read.
std::optional<std::string> ReadText(const std::string& path);

// A CSV field, quoted (RFC 4180): cell names hold commas.
std::string CsvField(const std::string& value);

// A CSV (RFC 4180: quoted fields may hold commas and quotes) as rows of fields.
std::vector<std::vector<std::string>> ParseCsv(const std::string& text);

// Every run directory under ROOT (a directory holding manifest.json; hidden directories
// are skipped), as paths relative to ROOT, sorted.
std::vector<std::string> FindRuns(const std::string& root);

}  // namespace forage::results
