// A run directory (<out>/<cell>/seed-<k>/) as forage reads it: whether the run is
// complete or damaged (every file its manifest lists must have its size and sha256), and
// the deterministic content of a result file (timing apart), for copies, status and
// verify. The manifest itself is results/manifest.h; how a directory is written,
// results/publish.h.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "results/manifest.h"

namespace forage::results {

enum class RunState { kMissing, kDamaged, kComplete };

struct RunCheck {
  RunState state = RunState::kMissing;
  std::string problem;               // for kDamaged: the file and what is wrong with it
  std::optional<Manifest> manifest;  // when it parses
};

// Whether DIR holds a complete run: the manifest parses, its status is complete, and
// every file it lists has its recorded size and sha256 (a manifest that lists no files:
// every run file exists and is not empty).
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
