// The run directory's format: its files, the manifest's keys by kind, and which parts of
// a result file are timing. One place, read by the runner, status, copy and verify, and
// printed by `forage schema` for the Python side.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace forage::results {

inline constexpr const char* kManifest = "manifest.json";

// The files of a complete run besides the manifest (traces only with run.trace_eval).
const std::vector<std::string>& RunFiles();
const std::vector<std::string>& TraceFiles();
// The files of a complete external run (a team trained elsewhere, train/external.h).
const std::vector<std::string>& ExternalRunFiles();
// Model files (run.save_models): one per network that acts in evaluation, named by the
// learners (learn/team.h model_files), every one ending in kModelSuffix; LibTorch's format.
inline constexpr const char* kModelSuffix = ".pt";
// True for a model file's name: lower-case letters, digits and '-', then kModelSuffix.
bool IsModelFile(std::string_view name);
// True for a file a run directory may hold besides the manifest: a run, trace or model
// file. A manifest that lists any other name is damaged.
bool IsKnownFile(std::string_view name);

// Manifest keys that decide the bits of a run: two runs of one config agree byte for
// byte when these agree (numerics/numerics.h).
const std::vector<std::string>& BitDecidingKeys();
// Machine facts recorded but shown not to decide the bits (the BLAS file and variant:
// every OpenBLAS build gives the same bits on one thread, tests/run/numerics_test.sh).
const std::vector<std::string>& MachineKeys();
// Provenance: when, with what build, on what CPU model.
const std::vector<std::string>& ProvenanceKeys();
// Timing: differ from run to run.
const std::vector<std::string>& TimingKeys();
// Integrity: sizes and sha256 of the files (they cover the timing columns too).
inline constexpr const char* kFilesKey = "files";

// True for a CSV column that holds timing (its name ends in "_s").
bool IsTimingColumn(std::string_view name);
// True for a cost.csv metric that holds timing (a *_cpu_s row).
bool IsTimingMetric(std::string_view metric);

// The schema as text (`forage schema`): files, key kinds, timing rules.
std::string SchemaText();
// The same as JSON (`forage schema --json`; plots/schema.json is a copy the Python side
// reads, kept equal by the schema_doc test).
std::string SchemaJson();
// The same as a Markdown page (`forage schema --markdown`, docs/results-format.md).
std::string SchemaMarkdown();

}  // namespace forage::results
