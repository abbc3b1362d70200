// `forage submit`: a suite's runs that are not complete, as one Slurm job array
// (batch_script.h), written under the results directory and handed to sbatch. Owns
// talking to sbatch and what submit prints; the script's content is batch_script's.
#pragma once

#include <string>
#include <vector>

#include "cluster/batch_script.h"

namespace forage {

// Submits `script_path` with `<sbatch> --parsable`, returns the job id. Throws
// std::runtime_error with a message a person can act on: sbatch not found, sbatch
// failed (its exit code and stderr), or output that is not a job id.
std::string Sbatch(const std::string& script_path, const std::string& sbatch = "sbatch");

// `forage submit`: groups the runs that are not complete, writes the script atomically
// to out_dir/.slurm/<suite>-<time>.sbatch, and submits it (unless dry_run: then the
// script goes to stdout and nothing is written). Prints what it did and how to follow
// the job; `forage_command` is how a user types `forage status` ("build/forage").
// Returns the exit code: 0 also when nothing is left to run, 1 when sbatch fails, 2 when
// the script cannot be written (a bad -o). Errors go to stderr.
int SubmitCommand(const std::vector<PlannedRun>& runs, const SubmitOptions& options, bool dry_run,
                  const std::string& forage_command, const std::string& sbatch = "sbatch");

}  // namespace forage
